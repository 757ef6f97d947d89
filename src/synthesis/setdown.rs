//! A still foot the capture holds just above its floor, set down on it. The contact test
//! calls a foot on the floor within a few centimetres; a capture's floor does not always
//! hold its feet there (CMU 131_01 ends standing a second with the left sole flat 33–53 mm
//! up and the ZMP between the feet; the pirouette's standing foot hovers up to 48 mm). Where
//! the dancer's own ZMP leans on such a foot, it bears weight: the floor is where the
//! capture missed it, not where the foot is. A robot stands on its soles or not at all, so
//! the filter first sets that foot down flat on the floor (its heading and place across the
//! floor kept), its leg solved for it and the waist lowered where the leg cannot reach; the
//! filter then works on that motion, judging its contacts as it judges any input's. The
//! foot is lowered before the still span and raised after it, over [`BLEND_S`] while it
//! moves, as a landing and a lift-off are: a foot held by the filter from the span's first
//! frame jumped by the waist's shift there, and threw 131_01's ZMP 16 m out. Where the foot
//! stands beside the span (still, just under the contact height, or slowly on its way to
//! the floor with the dancer's weight on it), it is lowered and raised over those frames
//! instead, and a foot still over 0.1 s is still whatever a capture's jitter does frame to
//! frame: the pirouette's last 1.6 s, its sole 27–37 mm up and dipping under the contact
//! height and back, is one span, set down throughout. Counting a hovering foot as support
//! where it stays up (a higher contact height) raised the figure and not the robot
//! (BENCHMARKS.md, "The target at a 6 cm contact height"). The same holds for a
//! foot a frame or two from landing or lifting off: see [`super::landing`].
//!
//! A foot held still off the floor with the ZMP elsewhere (a dancer's foot pointed beside
//! the standing one) is a pose, and is left where it is.

use super::feet::{Feet, Side, UNBEND_KNEE};
use super::flat::{laid_flat, lowest_edge, runs, BLEND_S, MIN_S};
use super::frames::LIGHT_LOAD;
use super::still::STILL_SPEED;
use super::support::Contact;
use super::waist::Reach;
use super::{SupportPolygon, SynthesisError};
use crate::humanoid::{Model, Motion};
use glam::{Affine3A, DVec2, DVec3, Vec3};
use serde::Serialize;

/// A still foot whose lowest sole corner is under this (metres) and above the contact
/// height may be set down: the highest still feet of the repository's captures stand 48
/// (the pirouette) and 71 mm (131_01) up; a foot held higher is lifted, not missed.
pub const SET_DOWN_M: f32 = 0.06;

/// The time over which a foot's speed is judged still (seconds).
const STILL_WINDOW_S: f32 = 0.1;

/// At least this share of a still span's frames must have the ZMP leaning on the foot
/// (outside the support the contact test gives, inside it grown by the foot).
pub const LEANING_SHARE: f64 = 0.25;

/// What setting still feet down changed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct SetDown {
    /// Still spans set down, each foot (left, right).
    pub spans: [usize; 2],
    /// Frames in which each foot was moved for it (the spans, and the blends before and
    /// after them).
    pub frames: [usize; 2],
    /// The largest drop of a still foot's lowest sole corner (metres).
    pub max_lowered_m: f64,
    /// The most the waist came down so a leg could reach its foot (metres).
    pub waist_lowered_max_m: f64,
    /// Frames where a leg could not place its foot within 2 mm: a foot moved here, or the
    /// other where the waist came down for it.
    pub missed_frames: usize,
    /// Still spans given up, each foot, because the leg could not reach the foot set down
    /// (its lowest corner over a centimetre off in some frame).
    pub unreached_spans: [usize; 2],
    /// Landings put down sooner, each foot (see [`super::landing`]).
    pub landed_sooner: [usize; 2],
    /// Lift-offs held later, each foot.
    pub lifted_later: [usize; 2],
    /// Frames each foot is held on the floor that the contact test had in the air, at
    /// those landings and lift-offs.
    pub held_frames: [usize; 2],
    /// Frames each foot was moved in for them (held, and its way in or out played faster).
    pub landing_frames: [usize; 2],
}

impl SetDown {
    /// Whether any foot was moved: set down, or landed sooner or lifted later.
    pub fn any(&self) -> bool {
        self.still_feet_set_down() || self.landing_frames.iter().any(|&n| n > 0)
    }

    /// Whether a still foot was set down.
    pub fn still_feet_set_down(&self) -> bool {
        self.spans.iter().any(|&n| n > 0)
    }
}

/// The input as the contact test and the ZMP judge it, which the set-down reads.
pub(super) struct Judged<'a> {
    /// The contact test's contacts.
    pub touching: &'a [Contact],
    /// The support polygons of the test's contacts (none where nothing touches).
    pub polygons: &'a [Option<SupportPolygon>],
    /// The input's ZMP and vertical load (body weights) per frame.
    pub zmp: &'a [(DVec2, f64)],
    pub contact_height: f32,
    /// The contact test's speed (m/s).
    pub contact_speed: f32,
}

/// How smoothly the waist comes down for a set-down foot's leg (seconds, one standard
/// deviation).
const WAIST_SMOOTHING_S: f64 = 0.05;

/// How far a placed foot may miss its target (metres).
const MISS_M: f32 = 0.002;

/// A set-down foot whose sole's lowest corner its leg leaves more than this (metres) above
/// or below its target's in any frame of its span is not set down: it is not on the floor.
const UNREACHED_M: f32 = 0.01;

/// The scene's input with every still foot that hovers under [`SET_DOWN_M`] for at least
/// [`MIN_S`] with the ZMP leaning on it set down on the floor, and every landing and
/// lift-off where it leans on the foot put down sooner or lifted later
/// ([`super::landing`]), except a still foot its leg cannot set down ([`UNREACHED_M`]);
/// no motion where nothing was moved, and what was done (or given up) either way.
pub(super) fn set_down(scene: Scene<'_>) -> Result<(Option<Motion>, SetDown), SynthesisError> {
    let n = scene.input.len();
    if n < 3 {
        return Ok((None, SetDown::default()));
    }
    let rate = scene.input.frame_rate;
    let shortest = ((MIN_S * rate).round() as usize).max(1);
    let (feet, original, judged) = (scene.feet, scene.original, scene.judged);
    let spans = [Side::Left, Side::Right]
        .map(|side| still_spans(feet, original, side, judged, rate, shortest));
    let mut kept = [vec![true; spans[0].len()], vec![true; spans[1].len()]];
    // A span whose foot its leg cannot reach is given up, and the rest placed again: a foot
    // set down flat where the knee or the ankle cannot take it is not on the floor but
    // wherever the solver stopped (test_mocapbank's right foot in its kneel, 60–118 mm off
    // its target and into the floor for 36 frames).
    let unreached = |kept: &[Vec<bool>; 2]| [0, 1].map(|i| kept[i].iter().filter(|&&k| !k).count());
    loop {
        let Some(tried) = set_down_spans(scene, &spans, &kept)? else {
            // Nothing left to move, but the spans given up are still reported.
            let out = SetDown {
                unreached_spans: unreached(&kept),
                ..SetDown::default()
            };
            return Ok((None, out));
        };
        let mut given_up = false;
        for (i, kept) in kept.iter_mut().enumerate() {
            for (f, k) in tried.span_of[i].iter().enumerate() {
                if let Some(k) = *k {
                    if kept[k] && tried.misses[f][i] > UNREACHED_M {
                        kept[k] = false;
                        given_up = true;
                    }
                }
            }
        }
        if !given_up {
            let mut out = tried.out;
            out.unreached_spans = unreached(&kept);
            return Ok((Some(tried.motion), out));
        }
    }
}

/// What [`set_down_spans`] made of the spans it was given.
struct Tried {
    motion: Motion,
    out: SetDown,
    /// How far each foot's lowest sole corner is from its target's, per frame of a span
    /// (left, right; metres).
    misses: Vec<[f32; 2]>,
    /// Which of its side's spans moved a foot at a frame.
    span_of: [Vec<Option<usize>>; 2],
}

/// What [`set_down`] reads: the model, the input and its feet's poses (left and right per
/// frame), and how the input is judged.
#[derive(Clone, Copy)]
pub(super) struct Scene<'a> {
    pub model: &'a Model,
    pub feet: &'a Feet,
    pub reach: &'a Reach,
    pub input: &'a Motion,
    pub original: &'a [[Affine3A; 2]],
    pub judged: &'a Judged<'a>,
}

/// [`set_down`] with the spans `kept` of `spans` (each side's), and the landings.
fn set_down_spans(
    scene: Scene<'_>,
    spans: &[Vec<(usize, usize)>; 2],
    kept: &[Vec<bool>; 2],
) -> Result<Option<Tried>, SynthesisError> {
    let Scene {
        model,
        feet,
        reach,
        input,
        original,
        judged,
    } = scene;
    let n = input.len();
    let mut out = SetDown::default();
    let rate = input.frame_rate;
    let half = ((BLEND_S * rate).round() as usize).max(1);
    let mut weight = [vec![0.0f32; n], vec![0.0f32; n]];
    let mut span_of = [vec![None; n], vec![None; n]];
    for i in 0..2 {
        for (k, &(f, end)) in spans[i].iter().enumerate() {
            if !kept[i][k] {
                continue;
            }
            out.spans[i] += 1;
            // Up from 0 at the span's first frame to 1 over `half` frames by a smoothstep,
            // and down again to its last (not at the motion's ends, where the foot has no
            // way in or out).
            for g in f..end {
                let from_start = if f == 0 { half } else { g - f };
                let to_end = if end == n { half } else { end - 1 - g };
                let t = (from_start.min(to_end) as f32 / half as f32).min(1.0);
                let w = t * t * (3.0 - 2.0 * t);
                if w > weight[i][g] {
                    weight[i][g] = w;
                    span_of[i][g] = Some(k);
                }
            }
        }
    }
    let mut targets = original.to_vec();
    let mut moved_side = [vec![false; n], vec![false; n]];
    for side in [Side::Left, Side::Right] {
        let i = side.index();
        for f in 0..n {
            let w = weight[i][f];
            if w <= 0.0 {
                continue;
            }
            out.frames[i] += 1;
            moved_side[i][f] = true;
            targets[f][i] = lowered_about_its_edge(feet, side, &original[f][i], w);
            let lowered = lowest(feet, &original[f][i], side) - lowest(feet, &targets[f][i], side);
            out.max_lowered_m = out.max_lowered_m.max(lowered as f64);
        }
    }
    let (t, m) = (&mut targets, &mut moved_side);
    super::landing::land_sooner(feet, original, t, m, judged, rate, &mut out);
    if !out.any() {
        return Ok(None);
    }
    // How far the waist must come down for the legs to reach (both feet: the other stays
    // where it was), held over ±0.1 s and smoothed.
    let moved = |f: usize| moved_side[0][f] || moved_side[1][f];
    let need: Vec<f32> = (0..n)
        .map(|f| {
            if !moved(f) {
                return 0.0;
            }
            let pose = &input.frames[f];
            [Side::Left, Side::Right]
                .iter()
                .filter(|&&s| moved_side[s.index()][f] || judged.touching[f].on(s))
                .map(|&s| reach.drop(pose, s, &targets[f][s.index()]))
                .fold(0.0, f32::max)
        })
        .collect();
    let window = (0.1 * rate).round() as usize;
    let held: Vec<DVec3> = (0..n)
        .map(|f| {
            let (lo, hi) = (f.saturating_sub(window), (f + window + 1).min(n));
            let m = need[lo..hi].iter().copied().fold(0.0, f32::max);
            DVec3::new(m as f64, 0.0, 0.0)
        })
        .collect();
    let drop = crate::analysis::smooth::gaussian(&held, WAIST_SMOOTHING_S, rate as f64);
    let mut motion = input.clone();
    let mut misses = vec![[0.0f32; 2]; n];
    for (f, pose) in motion.frames.iter_mut().enumerate() {
        let dz = drop[f].x as f32 * 1.02;
        if !moved(f) && dz <= 1e-5 {
            continue;
        }
        pose.root_position -= Vec3::Z * dz;
        out.waist_lowered_max_m = out.waist_lowered_max_m.max(dz as f64);
        // Every foot placed where it is to be: the still foot set down, the other (on the
        // floor, or in the air with the waist lowered) where the input has it.
        let e = feet.place_planted_feet(
            model,
            pose,
            [true, true],
            &targets[f],
            Some(UNBEND_KNEE),
            MISS_M,
        )?;
        out.missed_frames += usize::from(e > MISS_M);
        if span_of[0][f].is_some() || span_of[1][f].is_some() {
            let t = model.fk(pose)?;
            misses[f] = [Side::Left, Side::Right].map(|s| {
                let target = lowest(feet, &targets[f][s.index()], s);
                (feet.lowest(&t, s) - target).abs()
            });
        }
    }
    Ok(Some(Tried {
        motion,
        out,
        misses,
        span_of,
    }))
}

/// The spans (first frame, end) where the foot of `side` hovers still under [`SET_DOWN_M`]
/// for at least `shortest` frames with the ZMP leaning on it in [`LEANING_SHARE`] of them,
/// joined across the frames where it stands between them and grown over those either side.
fn still_spans(
    feet: &Feet,
    poses: &[[Affine3A; 2]],
    side: Side,
    judged: &Judged<'_>,
    rate: f32,
    shortest: usize,
) -> Vec<(usize, usize)> {
    let (n, i) = (poses.len(), side.index());
    // Over [`STILL_WINDOW_S`], not a frame either side: a capture's still foot jitters by a
    // millimetre a frame (CMU 131_01's left sole, standing 33–53 mm up: 0.02–0.14 m/s
    // frame to frame, under 0.07 m/s over 0.1 s), and each jitter over the limit cut its
    // span in two, the foot raised and lowered again between them.
    let w = ((0.5 * STILL_WINDOW_S * rate).round() as usize).max(1);
    let speed_over = |f: usize, w: usize| {
        let (a, b) = (f.saturating_sub(w), (f + w).min(n - 1));
        let moved =
            poses[b][i].transform_point3(feet.sole[i]) - poses[a][i].transform_point3(feet.sole[i]);
        moved.length() * rate / (b - a) as f32
    };
    let speed = |f: usize| speed_over(f, w);
    let hovering: Vec<bool> = (0..n)
        .map(|f| {
            let z = lowest(feet, &poses[f][i], side);
            !judged.touching[f].on(side)
                && z >= judged.contact_height
                && z < SET_DOWN_M
                && speed(f) < STILL_SPEED
        })
        .collect();
    // A span goes on, up to [`BLEND_S`] each way, over the frames where the foot stands:
    // still on the floor just under the contact height, or hovering under [`SET_DOWN_M`]
    // slower than the contact test's speed (judged as the test judges it, a frame either
    // side: over 0.1 s a landing's last frames were slow) with the ZMP leaning on it. The
    // foot is lowered (raised) over those, not over the span's still frames: a foot lowered
    // from just over the contact height stays off the floor until it is a share of the way
    // down (CMU 131_01's left sole, 31 mm up where it was 29 mm a frame before: six frames
    // out), and one raised again while it turns, 32–39 mm up with the dancer's weight on
    // it, to a contact 0.2 s later, left 25 frames out.
    let half = ((BLEND_S * rate).round() as usize).max(1);
    let standing = |g: usize| {
        if judged.touching[g].on(side) {
            speed(g) < STILL_SPEED
        } else {
            lowest(feet, &poses[g][i], side) < SET_DOWN_M
                && speed_over(g, 1) < judged.contact_speed
                && leans(feet, &poses[g][i], side, judged, g)
        }
    };
    // Runs apart only by frames where the foot stands are one span, the foot set down
    // throughout: the pirouette's left sole stands still 27–37 mm up over its last 1.6 s,
    // dipping under the contact height and back, and its last hover, too short to be set
    // down alone, was left in the air with the dancer's weight on it (15 frames outside).
    let mut spans: Vec<std::ops::Range<usize>> = Vec::new();
    for r in runs(&hovering) {
        match spans.last_mut() {
            Some(s) if (s.end..r.start).all(standing) => s.end = r.end,
            _ => spans.push(r),
        }
    }
    spans
        .into_iter()
        .filter(|r| {
            let leaning = r
                .clone()
                .filter(|&g| leans(feet, &poses[g][i], side, judged, g))
                .count();
            r.len() >= shortest && leaning as f64 >= LEANING_SHARE * r.len() as f64
        })
        .map(|r| {
            let before = (r.start.saturating_sub(half)..r.start)
                .rev()
                .take_while(|&g| standing(g))
                .count();
            let after = (r.end..(r.end + half).min(n))
                .take_while(|&g| standing(g))
                .count();
            (r.start - before, r.end + after)
        })
        .collect()
}

/// Whether at frame `f` the input's ZMP leans on the foot of `side` at `foot`: outside
/// the support the contact test gives (or, with none, the floor carrying over
/// [`LIGHT_LOAD`]), and inside that support grown by the foot.
pub(super) fn leans(
    feet: &Feet,
    foot: &Affine3A,
    side: Side,
    judged: &Judged<'_>,
    f: usize,
) -> bool {
    let (z, load) = judged.zmp[f];
    let mut pts: Vec<DVec2> = corners(feet, foot, side)
        .map(|p| DVec2::new(p.x as f64, p.y as f64))
        .collect();
    match &judged.polygons[f] {
        Some(q) if q.signed_distance(z) <= 0.0 => return false,
        Some(q) => pts.extend(q.vertices.iter().copied()),
        None if load <= LIGHT_LOAD => return false,
        None => {}
    }
    SupportPolygon::hull(&pts).signed_distance(z) <= 0.0
}

/// The foot `foot` a fraction `w` of the way to [`laid_flat`]: turned by the same share of
/// the rotation about its lowest edge, which comes straight down (blended about the ankle,
/// a toe-down sole's toe went 6 mm into the floor on the way).
fn lowered_about_its_edge(feet: &Feet, side: Side, foot: &Affine3A, w: f32) -> Affine3A {
    let down = laid_flat(feet, side, foot);
    let local = lowest_edge(feet, side, foot);
    let (from, to) = (foot.transform_point3(local), down.transform_point3(local));
    let (_, qa, _) = foot.to_scale_rotation_translation();
    let (_, qb, _) = down.to_scale_rotation_translation();
    let q = qa.slerp(qb, w);
    Affine3A::from_rotation_translation(q, from.lerp(to, w) - q * local)
}

fn corners<'a>(feet: &'a Feet, t: &'a Affine3A, side: Side) -> impl Iterator<Item = Vec3> + 'a {
    feet.corners[side.index()]
        .iter()
        .map(|&c| t.transform_point3(c))
}

pub(super) fn lowest(feet: &Feet, t: &Affine3A, side: Side) -> f32 {
    corners(feet, t, side)
        .map(|p| p.z)
        .fold(f32::INFINITY, f32::min)
}
