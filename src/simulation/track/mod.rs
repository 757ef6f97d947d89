//! Every filter odori has corrects the human's angles through a model (the ZMP, flat soles,
//! leg tasks), and a robot replaying the result open loop still falls: after a hop lands a
//! few centimetres off, nothing brings it back. The field's answer for a position-controlled
//! character is to search the corrections against the physics itself (sampling-based
//! contact-rich control, Liu et al., SIGGRAPH 2010): the motion is cut into short windows;
//! for each, offsets to the legs' and trunk's joint targets are sampled, every sample is
//! simulated from the states kept so far, and the few whose robot is closest to the motion
//! (waist, centre of mass, feet, their velocity) are kept. Closest is judged a window later
//! than the sample's own, played on with its offsets fading: the state nearest the motion
//! now can be one that no sample holds through the next step (a greedy search got stuck
//! that way in a kneel the untracked robot got through). What is handed
//! over is the motion with the chosen offsets: the targets the robot follows, which
//! `odori simulate` replays from scratch to the same result (the search and the replay
//! step identically; see `RobotWorld::renew` in `world.rs`).
//!
//! It is a proof for this simulated robot, not a controller: the offsets are fitted to
//! this simulation's contacts and servos. The report says how far the search got, how
//! much it changed the angles, and whether the replay stands.

mod backtrack;
mod draws;
mod resume;

use super::{simulate, SimParams, SimulationError, Stage};
use crate::humanoid::{Model, Motion};
use crate::synthesis::feet::Side;
use backtrack::Backtrack;
use draws::Rng;
use rayon::prelude::*;
use resume::earlier_knots;
pub use resume::Resume;
use serde::Serialize;

/// The search's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackParams {
    /// Length of one window between two knots of the offsets (seconds).
    pub window_s: f64,
    /// States kept from window to window.
    pub beam: usize,
    /// Samples simulated per window (shared among the kept states).
    pub samples: usize,
    /// Standard deviation of a sample's new offset on each joint searched (radians).
    pub sigma_rad: f32,
    /// A kept offset carried into the next window shrinks by this factor before the new
    /// sample is added: offsets persist where the robot needs them and fade where not.
    pub decay: f32,
    /// Windows a sample is played on past its own (its offsets fading) before it is
    /// judged: 0 judges it where its window ends (greedy).
    pub lookahead: usize,
    /// Where every sample of a window falls, the search goes back to the states it kept
    /// a few windows earlier and samples again, wider and twice as many, up to this many
    /// times for each place it gets stuck (0: it stops at the first).
    pub backtracks: usize,
    /// How far the robot's centre of mass may stray across the floor from the motion's for
    /// the cost to count it as much as 3 cm of it off its own feet (metres): the search
    /// holds balance over the robot's feet first, and the room's spot by this.
    pub spot_m: f64,
    pub seed: u64,
}

impl Default for TrackParams {
    fn default() -> Self {
        TrackParams {
            window_s: 0.1,
            beam: 10,
            samples: 48,
            sigma_rad: 0.1,
            decay: 0.9,
            lookahead: 1,
            backtracks: 6,
            spot_m: 0.3,
            seed: 1,
        }
    }
}

/// What the search found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackReport {
    pub params: TrackParams,
    /// The joints whose targets were searched.
    pub joints: Vec<String>,
    pub windows: usize,
    /// Where the search went on from an earlier search's offsets (seconds), if it did.
    pub resumed_at_s: Option<f64>,
    /// Times the search went back after every sample of a window fell.
    pub backtracked: usize,
    /// The earliest window start it went back to (seconds), if it went back: before
    /// `resumed_at_s`, it went back into the earlier search's kept part.
    pub went_back_to_s: Option<f64>,
    /// Where every sample of a window fell (seconds into the motion): the search stopped
    /// there and the rest of the motion carries the last offsets. `None`: it reached the
    /// end.
    pub stuck_at_s: Option<f64>,
    /// Up to when the search's own robot stood (seconds): where it got stuck, or the
    /// whole motion. The replay from scratch stands as long, give or take the window the
    /// search stopped in.
    pub searched_to_s: f64,
    /// The offsets over the frames searched (degrees).
    pub rms_change_deg: f64,
    pub max_change_deg: f64,
    /// The kept robot's distance from the motion at the last window: centre of mass
    /// horizontally and the waist's height (metres).
    pub final_com_error_m: f64,
    /// How long the motion as it was, and the tracked motion replayed from scratch, stood
    /// on the robot (seconds; the whole motion where it did not fall).
    pub input_stood_s: f64,
    pub tracked_stood_s: f64,
    /// The tracked motion fell sooner than the input: the input is handed back.
    pub kept_input: bool,
    /// How long the earlier search's file stood, replayed from scratch (seconds), where
    /// the search went on from one.
    pub earlier_stood_s: Option<f64>,
    /// The tracked motion fell sooner than the earlier search's file (and that stood at
    /// least as long as the input): the earlier file is handed back, so going on from a
    /// search never loses what it had found. The offsets' figures above stay the
    /// search's own.
    pub kept_earlier: bool,
    /// Where the search started the robot, and the floor: the replay starts there
    /// (`odori simulate --start-frame --floor`).
    pub start_frame: usize,
    pub floor_m: f64,
    pub seconds: f64,
}

/// The joints a sample moves: the legs and the trunk, which carry the balance.
fn searched(model: &Model) -> Vec<usize> {
    model
        .joints
        .iter()
        .filter(|j| {
            ["hip", "knee", "ankle", "chest"]
                .iter()
                .any(|k| j.name.contains(k))
        })
        .map(|j| j.index)
        .collect()
}

/// The cost of a state whose look ahead fell, per frame it fell short: above any state's
/// that stood.
const LOOKED_FELL: f64 = 1e9;

/// One kept state: the robot at a knot, the offsets there, and every knot before it.
#[derive(Clone)]
struct Node {
    world: super::world::RobotWorld,
    knots: Vec<Vec<f32>>,
    cost: f64,
    com_error: f64,
}

/// The offset at frame `f` on the knots `k` placed every `w` frames from `s0`.
fn offset_at(knots: &[Vec<f32>], s0: usize, w: usize, f: usize, out: &mut [f32]) {
    if f < s0 || knots.is_empty() {
        out.fill(0.0);
        return;
    }
    let i = (f - s0) / w;
    let a = &knots[i.min(knots.len() - 1)];
    let Some(b) = knots.get(i + 1) else {
        out.copy_from_slice(a);
        return;
    };
    let t = ((f - s0) - i * w) as f32 / w as f32;
    for ((o, x), y) in out.iter_mut().zip(a).zip(b) {
        *o = x + (y - x) * t;
    }
}

/// The motion's angles at frame `f` with the offsets added.
fn corrected(motion: &Motion, knots: &[Vec<f32>], s0: usize, w: usize, f: usize) -> Vec<f32> {
    let mut d = vec![0.0; motion.frames[f].angles.len()];
    offset_at(knots, s0, w, f, &mut d);
    motion.frames[f]
        .angles
        .iter()
        .zip(&d)
        .map(|(a, d)| a + d)
        .collect()
}

/// How far the robot at the end of frame `f - 1` is from the motion's frame `f`.
fn cost(
    model: &Model,
    stage: &Stage,
    motion: &Motion,
    w: &super::world::RobotWorld,
    f: usize,
    spot_m: f64,
) -> Result<(f64, f64), SimulationError> {
    let pose = w.pose();
    let t = model.fk(&pose)?;
    let r = &stage.reference[f];
    let want = &motion.frames[f];
    let (com, com_r) = (model.centre_of_mass(&t), model.centre_of_mass(r));
    let turn = pose.root_orientation.angle_between(want.root_orientation);
    // Balance is the centre of mass against the feet, not against the room: a robot that
    // landed a hop 20 cm off cannot be pulled back to the motion's spot, only kept over
    // its own feet.
    let (mut feet, mut mid, mut mid_r) = (0.0, glam::Vec3::ZERO, glam::Vec3::ZERO);
    for side in [Side::Left, Side::Right] {
        let (x, y) = (
            stage.feet.sole_centre(&t, side),
            stage.feet.sole_centre(r, side),
        );
        feet += ((x - com) - (y - com_r)).length_squared();
        mid += 0.5 * x;
        mid_r += 0.5 * y;
    }
    let over = ((com - mid) - (com_r - mid_r)).truncate().length();
    let before = &motion.frames[f.saturating_sub(1)];
    let speed = (want.root_position - before.root_position) * stage.rate as f32;
    let dv = (w.waist_velocity() - speed).length();
    let horizontal = (com - com_r).truncate().length() as f64;
    let c = (over as f64 / 0.03).powi(2)
        + (horizontal / spot_m).powi(2)
        + ((com.z - com_r.z) as f64 / 0.05).powi(2)
        + (turn as f64 / 0.1).powi(2)
        + feet as f64 / 0.05f64.powi(2)
        + (dv as f64 / 0.5).powi(2);
    Ok((c, horizontal))
}

/// Searches offsets to `motion`'s leg and trunk targets that keep the simulated robot on
/// its feet; returns the motion with them and the report. `progress` gets (frame, frames).
pub fn track(
    model: &Model,
    motion: &Motion,
    sim: &SimParams,
    tp: &TrackParams,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Motion, TrackReport), SimulationError> {
    track_from(model, motion, sim, tp, None, progress)
}

/// [`track`], going on from an earlier search's offsets where `resume` says.
pub fn track_from(
    model: &Model,
    motion: &Motion,
    sim: &SimParams,
    tp: &TrackParams,
    resume: Option<Resume<'_>>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Motion, TrackReport), SimulationError> {
    let started = std::time::Instant::now();
    let stage = Stage::new(model, motion, sim)?;
    let n = motion.len();
    let dims = searched(model);
    let joints = motion.frames[0].angles.len();
    let w = ((tp.window_s * stage.rate).round() as usize).max(1);
    // The first knot is the frame after the start: the start frame's step is the one whose
    // velocity a moving start takes from the motion, and the replay must see the same.
    let s0 = (stage.start + 1).min(n - 1);
    let (mut first, _) = stage.robot(model, motion, sim)?;
    if s0 > stage.start {
        stage.play(
            &mut first,
            &motion.frames[stage.start].angles,
            &motion.frames[s0].angles,
        );
    }
    // Going on from an earlier search: up to its last knot kept, the targets are its
    // motion's angles as they are (not rebuilt from the offsets, which rounds: the replay
    // of a search at the edge of falling parts from its search on a last-bit change).
    let earlier = match resume {
        Some(r) => {
            let upto = ((r.at_s * stage.rate).round().max(0.0) as usize).min(n - 1);
            let knots = earlier_knots(motion, r.tracked, s0, w, upto)?;
            Some((r.tracked, knots))
        }
        None => None,
    };
    let kept = earlier
        .as_ref()
        .map(|(tracked, k)| (*tracked, s0 + (k.len() - 1) * w));
    let target = |knots: &[Vec<f32>], f: usize| -> Vec<f32> {
        match kept {
            Some((tracked, upto)) if f <= upto => tracked.frames[f].angles.clone(),
            _ => corrected(motion, knots, s0, w, f),
        }
    };
    let mut beam = vec![Node {
        world: first,
        knots: vec![vec![0.0; joints]],
        cost: 0.0,
        com_error: 0.0,
    }];
    // Plays frames `a..b` on the offsets `knots`; the frame the robot fell in, if it did.
    let play_on = |world: &mut super::world::RobotWorld,
                   knots: &[Vec<f32>],
                   a: usize,
                   b: usize|
     -> Result<Option<usize>, SimulationError> {
        let mut here = target(knots, a);
        for f in a..b {
            let next = target(knots, f + 1);
            stage.play(world, &here, &next);
            let pose = world.pose();
            if !pose.root_position.is_finite() || pose.angles.iter().any(|x| !x.is_finite()) {
                return Ok(Some(f + 1));
            }
            let t = model.fk(&pose)?;
            let mut wanted = motion.frames[f + 1].clone();
            wanted.angles = next.clone();
            let rf = model.fk(&wanted)?;
            let height = pose.root_position.z - stage.floor;
            if stage
                .fallen(sim, &t, height, wanted.root_position.z, &rf)
                .is_some()
            {
                return Ok(Some(f + 1));
            }
            here = next;
        }
        Ok(None)
    };
    let mut stuck_at = None;
    let mut windows = 0usize;
    let mut a = s0;
    // The beams kept at the start of the last windows: where a window leaves no sample
    // standing, the fault is often a step or two earlier (a foot put down where no later
    // correction can hold it), so the search goes back there rather than stop.
    let mut history: std::collections::VecDeque<(usize, Vec<Node>)> = Default::default();
    let mut resumed_at = None;
    if let Some((_, knots)) = &earlier {
        // The earlier offsets replayed window by window, as the earlier search played
        // them: the states on the way are kept, so the search can go back into them.
        let mut node = beam.remove(0);
        for i in 1..knots.len() {
            let b = s0 + i * w;
            progress(a, n);
            // A state kept on the way carries the knots up to its own, as a searched
            // state does: going back to it must not drop the offsets before it.
            node.knots = knots[..i].to_vec();
            history.push_back((a, vec![node.clone()]));
            if history.len() > tp.backtracks + 2 {
                history.pop_front();
            }
            if let Some(f) = play_on(&mut node.world, &knots[..=i], a, b)? {
                return Err(SimulationError::ResumeFell {
                    time_s: f as f64 / stage.rate,
                    at_s: b as f64 / stage.rate,
                });
            }
            a = b;
        }
        node.knots = knots.clone();
        beam = vec![node];
        resumed_at = Some(a as f64 / stage.rate);
    }
    let mut back = Backtrack::new(tp.backtracks);
    let mut went_back_to = None;
    while a + 1 < n {
        let b = (a + w).min(n - 1);
        progress(a, n);
        history.push_back((a, beam.clone()));
        if history.len() > tp.backtracks + 2 {
            history.pop_front();
        }
        let window = (a - s0) / w;
        let retrying = back.retrying(a);
        let (samples, sigma) = if retrying {
            (2 * tp.samples, 1.5 * tp.sigma_rad)
        } else {
            (tp.samples, tp.sigma_rad)
        };
        let seed = tp.seed ^ (back.count as u64).wrapping_mul(0xA24B_AED4_963E_E407);
        let sample = |i: usize| -> Result<Option<Node>, SimulationError> {
            let parent = &beam[i % beam.len()];
            let mut rng = Rng::new(seed, window, i);
            let last = parent
                .knots
                .last()
                .cloned()
                .unwrap_or_else(|| vec![0.0; joints]);
            let mut knot: Vec<f32> = last.iter().map(|x| x * tp.decay).collect();
            // The first sample of each kept state is its offsets carried on unperturbed.
            if i >= beam.len() {
                for &j in &dims {
                    knot[j] += sigma * rng.gauss();
                }
            }
            let mut knots = parent.knots.clone();
            knots.push(knot);
            let mut world = parent.world.clone();
            if play_on(&mut world, &knots, a, b)?.is_some() {
                return Ok(None);
            }
            // The state is judged where it leads, not only where it is: played on past the
            // window with its offsets fading, a state that is closest now but cannot hold the
            // next step loses to one that can.
            let c_end = (b + tp.lookahead * w).min(n - 1);
            let (here_cost, com_error) = cost(model, &stage, motion, &world, b, tp.spot_m)?;
            let c = if c_end > b {
                let mut ahead = world.clone();
                let mut k = knots.clone();
                for _ in 0..tp.lookahead {
                    let faded: Vec<f32> = k[k.len() - 1].iter().map(|x| x * tp.decay).collect();
                    k.push(faded);
                }
                match play_on(&mut ahead, &k, b, c_end)? {
                    // Fell ahead: ranked after every state that did not, later falls first.
                    Some(fell) => LOOKED_FELL * (1.0 + (c_end - fell) as f64),
                    None => cost(model, &stage, motion, &ahead, c_end, tp.spot_m)?.0,
                }
            } else {
                here_cost
            };
            Ok(Some(Node {
                world,
                knots,
                cost: c,
                com_error,
            }))
        };
        let results: Vec<Result<Option<Node>, SimulationError>> = (0..samples.max(beam.len()))
            .into_par_iter()
            .map(sample)
            .collect();
        let mut next: Vec<Node> = Vec::new();
        for r in results {
            if let Some(node) = r? {
                next.push(node);
            }
        }
        windows += 1;
        if next.is_empty() {
            let here = history.pop_back().map(|(_, kept)| kept).unwrap_or_default();
            if let Some(k) = back.stuck(a, here, history.len()) {
                history.truncate(history.len() - k);
                if let Some((at, kept)) = history.pop_back() {
                    went_back_to = Some(went_back_to.map_or(at, |x: usize| x.min(at)));
                    a = at;
                    beam = kept;
                    continue;
                }
            }
            let (at, kept) = back.furthest.take().unwrap_or((a, Vec::new()));
            stuck_at = Some(at as f64 / stage.rate);
            if !kept.is_empty() {
                beam = kept;
            }
            break;
        }
        next.sort_by(|x, y| x.cost.total_cmp(&y.cost));
        next.truncate(tp.beam.max(1));
        beam = next;
        a = b;
        back.advanced(a);
    }
    progress(n, n);
    let best = &beam[0];
    let mut out = motion.clone();
    let (mut sq, mut count, mut worst) = (0.0f64, 0usize, 0.0f64);
    let mut d = vec![0.0; joints];
    for f in s0..n {
        offset_at(&best.knots, s0, w, f, &mut d);
        out.frames[f].angles = target(&best.knots, f);
        for &j in &dims {
            let deg = (d[j] as f64).to_degrees();
            sq += deg * deg;
            count += 1;
            worst = worst.max(deg.abs());
        }
    }
    out.name = format!("{} (tracked)", motion.name);
    // The replay is the proof, and the input is the floor of what is handed over: where
    // the tracked motion falls sooner than the motion as it was, the motion is kept.
    let judge = SimParams {
        after_fall_s: 0.0,
        start: Some((stage.start, stage.floor)),
        ..*sim
    };
    let stood = |m: &Motion| -> Result<f64, SimulationError> {
        let (_, r) = simulate(model, m, &judge, &|_, _| {})?;
        Ok(r.fall.map_or(r.duration_s, |f| f.time_s))
    };
    let (input_stood, tracked_stood) = (stood(motion)?, stood(&out)?);
    let earlier_stood = match &earlier {
        Some((tracked, _)) => Some(stood(tracked)?),
        None => None,
    };
    // The earlier file is a floor as the input is: the longest standing of the three is
    // handed over, the search's own where it ties.
    let kept_earlier = earlier_stood.is_some_and(|e| e > tracked_stood && e >= input_stood);
    let kept_input = !kept_earlier && tracked_stood < input_stood;
    if kept_earlier {
        if let Some((tracked, _)) = &earlier {
            out = (*tracked).clone();
        }
    } else if kept_input {
        out = motion.clone();
    }
    let report = TrackReport {
        params: *tp,
        joints: dims.iter().map(|&j| model.joints[j].name.clone()).collect(),
        windows,
        resumed_at_s: resumed_at,
        backtracked: back.count,
        went_back_to_s: went_back_to.map(|f| f as f64 / stage.rate),
        stuck_at_s: stuck_at,
        searched_to_s: stuck_at.unwrap_or(n as f64 / stage.rate),
        rms_change_deg: (sq / count.max(1) as f64).sqrt(),
        max_change_deg: worst,
        final_com_error_m: best.com_error,
        input_stood_s: input_stood,
        tracked_stood_s: tracked_stood,
        kept_input,
        earlier_stood_s: earlier_stood,
        kept_earlier,
        start_frame: stage.start,
        floor_m: stage.floor as f64,
        seconds: started.elapsed().as_secs_f64(),
    };
    Ok((out, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_run_linearly_between_knots_and_hold_after_the_last() {
        let knots = vec![vec![0.0, 1.0], vec![1.0, 3.0], vec![2.0, 3.0]];
        let mut d = [0.0; 2];
        let at = |f: usize, d: &mut [f32; 2]| {
            offset_at(&knots, 5, 4, f, d);
            *d
        };
        assert_eq!(at(4, &mut d), [0.0, 0.0], "before the first knot: none");
        assert_eq!(at(5, &mut d), [0.0, 1.0]);
        assert_eq!(at(7, &mut d), [0.5, 2.0]);
        assert_eq!(at(9, &mut d), [1.0, 3.0]);
        assert_eq!(at(11, &mut d), [1.5, 3.0]);
        assert_eq!(at(13, &mut d), [2.0, 3.0]);
        assert_eq!(at(40, &mut d), [2.0, 3.0], "after the last: held");
    }
}
