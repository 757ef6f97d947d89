//! Synthetic captures whose primitives span the body, for measuring SPEC §2.7 (association
//! across end effectors) against known truth: an arm stroke that always comes with a step
//! of the same side's foot, a gesture of both hands together, an arm stroke alone, and —
//! the distractor — steps of the other foot at random moments, which meet the others only
//! by chance. [`recovery`] scores a library's primitives against the truth.

use super::library::Library;
use super::synthetic::Rng;
use crate::humanoid::{HumanoidError, Model, Motion, Pose};

/// Arm key poses (shoulder pitch, shoulder roll, elbow), as in [`super::synthetic`].
const REST: [f32; 3] = [0.0, 0.15, -0.1];
const FORWARD: [f32; 3] = [-1.5, 0.2, -0.3];
const UP: [f32; 3] = [-2.6, 0.4, -0.4];
const SIDE: [f32; 3] = [-0.2, 1.5, -0.2];
/// A foot lifted in place (hip pitch, knee, ankle pitch): the shank vertical-ish, the foot
/// level, about 12 cm up.
const LIFT: [f32; 3] = [-0.55, 1.1, -0.55];

/// A primitive of the truth: the effectors that move together, and when.
#[derive(Debug, Clone, PartialEq)]
pub struct TruePrimitive {
    pub name: &'static str,
    pub effectors: Vec<&'static str>,
    /// Frames `[start, end)`.
    pub occurrences: Vec<(usize, usize)>,
}

/// A synthetic capture and the primitives it was made of.
pub struct SyntheticBody {
    pub motion: Motion,
    /// The multi-effector primitives (the single-effector arm stroke is not listed).
    pub truth: Vec<TruePrimitive>,
    /// Steps of the distractor foot that happened to overlap another primitive.
    pub chance_meetings: usize,
}

/// Per frame: left arm, right arm, left leg, right leg (three angles each).
type Frame = [[f32; 3]; 4];

fn mj(s: f32) -> f32 {
    10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5)
}

fn lerp(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    std::array::from_fn(|k| a[k] + (b[k] - a[k]) * t)
}

/// Generates `events` events at `rate` frames/s with joint noise `noise_rad` (σ).
pub fn generate(
    model: &Model,
    events: usize,
    rate: f32,
    noise_rad: f32,
    seed: u64,
) -> Result<SyntheticBody, HumanoidError> {
    let mut rng = Rng::new(seed);
    let still: Frame = [REST, REST, [0.0; 3], [0.0; 3]];
    let mut frames: Vec<Frame> = vec![still; (0.6 * rate) as usize];
    let mut stroke_step = Vec::new();
    let mut two_hands = Vec::new();
    for _ in 0..events {
        let kind = (rng.uniform() * 3.0) as usize % 3;
        let tempo = 0.8 + 0.45 * rng.uniform();
        let n = ((0.6 / tempo) * rate as f64) as usize;
        let start = frames.len();
        for half in 0..2 {
            for i in 0..n {
                let s = mj(i as f32 / n as f32);
                let t = if half == 0 { s } else { 1.0 - s };
                let mut f = still;
                match kind {
                    0 => {
                        f[0] = lerp(REST, FORWARD, t);
                        f[2] = lerp([0.0; 3], LIFT, t);
                    }
                    1 => {
                        f[0] = lerp(REST, UP, t);
                        f[1] = lerp(REST, UP, t);
                    }
                    _ => f[0] = lerp(REST, SIDE, t),
                }
                frames.push(f);
            }
        }
        match kind {
            0 => stroke_step.push((start, frames.len())),
            1 => two_hands.push((start, frames.len())),
            _ => {}
        }
        let rest = ((0.4 + 0.4 * rng.uniform()) * rate as f64) as usize;
        frames.extend(std::iter::repeat_n(still, rest));
    }
    // The distractor: the right foot steps at random moments, a third as often as events.
    let total = frames.len();
    let mut chance = 0;
    let busy: Vec<(usize, usize)> = stroke_step.iter().chain(&two_hands).copied().collect();
    let mut at = (0.6 * rate) as usize;
    while at + (1.2 * rate) as usize <= total {
        at += ((1.5 + 4.5 * rng.uniform()) * rate as f64) as usize;
        let n = ((0.5 + 0.2 * rng.uniform()) * rate as f64) as usize;
        if at + 2 * n >= total {
            break;
        }
        for half in 0..2 {
            for i in 0..n {
                let s = mj(i as f32 / n as f32);
                let t = if half == 0 { s } else { 1.0 - s };
                frames[at + half * n + i][3] = lerp([0.0; 3], LIFT, t);
            }
        }
        if busy.iter().any(|&(a, b)| at < b && a < at + 2 * n) {
            chance += 1;
        }
        at += 2 * n;
    }
    let motion = to_motion(model, &frames, rate, noise_rad, &mut rng, seed)?;
    Ok(SyntheticBody {
        motion,
        truth: vec![
            TruePrimitive {
                name: "arm stroke with a step",
                effectors: vec!["left_foot", "left_hand"],
                occurrences: stroke_step,
            },
            TruePrimitive {
                name: "two-hand gesture",
                effectors: vec!["left_hand", "right_hand"],
                occurrences: two_hands,
            },
        ],
        chance_meetings: chance,
    })
}

/// The limbs' three angles per frame as humanoid poses, with joint noise σ `noise_rad`.
fn to_motion(
    model: &Model,
    frames: &[Frame],
    rate: f32,
    noise_rad: f32,
    rng: &mut Rng,
    seed: u64,
) -> Result<Motion, HumanoidError> {
    let j = |n: &str| model.joint_index(n);
    let joints = [
        [
            j("left_shoulder_pitch")?,
            j("left_shoulder_roll")?,
            j("left_elbow_pitch")?,
        ],
        [
            j("right_shoulder_pitch")?,
            j("right_shoulder_roll")?,
            j("right_elbow_pitch")?,
        ],
        [
            j("left_hip_pitch")?,
            j("left_knee_pitch")?,
            j("left_ankle_pitch")?,
        ],
        [
            j("right_hip_pitch")?,
            j("right_knee_pitch")?,
            j("right_ankle_pitch")?,
        ],
    ];
    let mut poses = Vec::with_capacity(frames.len());
    for f in frames {
        let mut p = Pose::rest();
        for (limb, js) in joints.iter().enumerate() {
            // The right arm mirrors the roll.
            let sign = if limb == 1 {
                [1.0, -1.0, 1.0]
            } else {
                [1.0; 3]
            };
            for k in 0..3 {
                p.angles[js[k]] = sign[k] * f[limb][k] + noise_rad * rng.normal() as f32;
            }
        }
        model.clamp_angles(&mut p.angles)?;
        poses.push(p);
    }
    Ok(Motion {
        name: format!("synthetic body (seed {seed})"),
        frame_rate: rate,
        frames: poses,
    })
}

/// A periodic capture: both feet stepping in place in turn through the whole capture
/// (phase-locked: the right lift starts half way through each cycle, the tempo drifting
/// ±10 % from cycle to cycle), the left hand waving on a clock of its own (0.7 s, drifting
/// independently: a partner only by chance, though it covers most of the capture and a
/// wave starts in nearly every step and a step in nearly every wave), and the right hand
/// reaching forward at random moments. The truth is the feet's primitive.
pub fn generate_periodic(
    model: &Model,
    cycles: usize,
    rate: f32,
    noise_rad: f32,
    seed: u64,
) -> Result<SyntheticBody, HumanoidError> {
    let mut rng = Rng::new(seed);
    let still: Frame = [REST, REST, [0.0; 3], [0.0; 3]];
    let lead = (0.5 * rate) as usize;
    let mut frames: Vec<Frame> = vec![still; lead];
    let mut steps = Vec::new();
    // A lift and lowering of one limb over `n` frames.
    let bump = |i: usize, n: usize| mj(1.0 - (2.0 * i as f32 / n as f32 - 1.0).abs());
    for _ in 0..cycles {
        let period = ((0.9 + 0.2 * rng.uniform()) * rate as f64) as usize;
        let half = period / 2;
        let start = frames.len();
        for i in 0..period {
            let mut f = still;
            if i < half {
                f[2] = lerp([0.0; 3], LIFT, bump(i, half));
            } else {
                f[3] = lerp([0.0; 3], LIFT, bump(i - half, period - half));
            }
            frames.push(f);
        }
        steps.push((start, frames.len()));
    }
    frames.extend(std::iter::repeat_n(still, lead));
    let total = frames.len();
    // The left hand's wave, on its own clock.
    let mut at = lead / 2;
    while at < total {
        let period = ((0.7 * (0.9 + 0.2 * rng.uniform())) * rate as f64) as usize;
        for i in 0..period.min(total - at) {
            frames[at + i][0] = lerp(REST, SIDE, bump(i, period));
        }
        at += period;
    }
    // The right hand now and then.
    let mut at = lead;
    loop {
        at += ((1.0 + 3.0 * rng.uniform()) * rate as f64) as usize;
        let n = ((0.6 + 0.2 * rng.uniform()) * rate as f64) as usize;
        if at + n >= total {
            break;
        }
        for i in 0..n {
            frames[at + i][1] = lerp(REST, FORWARD, bump(i, n));
        }
        at += n;
    }
    let motion = to_motion(model, &frames, rate, noise_rad, &mut rng, seed)?;
    Ok(SyntheticBody {
        motion,
        truth: vec![TruePrimitive {
            name: "steps of both feet in turn",
            effectors: vec!["left_foot", "right_foot"],
            occurrences: steps,
        }],
        chance_meetings: 0,
    })
}

/// How a library's multi-effector primitives match the truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recovery {
    /// Of the library's primitives with two or more effectors, the fraction that is a true
    /// primitive (the same effectors, and at least half its occurrences on the truth's).
    pub precision: f64,
    /// Of the true primitives, the fraction recovered so.
    pub recall: f64,
    pub recovered: usize,
}

fn overlaps(a: (usize, usize), b: (usize, usize)) -> bool {
    let common = a.1.min(b.1).saturating_sub(a.0.max(b.0));
    2 * common >= (a.1 - a.0).min(b.1 - b.0)
}

/// Scores `lib` against `truth`.
pub fn recovery(lib: &Library, truth: &[TruePrimitive]) -> Recovery {
    let multi: Vec<_> = lib
        .primitives
        .iter()
        .filter_map(|p| {
            let mut e: Vec<&str> = p.members.iter().map(|m| m.effector.as_str()).collect();
            e.sort();
            e.dedup();
            (e.len() >= 2).then_some((e, p))
        })
        .collect();
    let matches = |effectors: &[&str], p: &super::library::Primitive, t: &TruePrimitive| {
        let mut te = t.effectors.clone();
        te.sort();
        if effectors != te.as_slice() {
            return false;
        }
        let on = p
            .occurrences
            .iter()
            .filter(|o| {
                t.occurrences
                    .iter()
                    .any(|&w| overlaps((o.start_frame, o.end_frame), w))
            })
            .count();
        2 * on >= p.occurrences.len()
    };
    let good = multi
        .iter()
        .filter(|(e, p)| truth.iter().any(|t| matches(e, p, t)))
        .count();
    let found = truth
        .iter()
        .filter(|t| multi.iter().any(|(e, p)| matches(e, p, t)))
        .count();
    Recovery {
        precision: if multi.is_empty() {
            1.0
        } else {
            good as f64 / multi.len() as f64
        },
        recall: found as f64 / truth.len().max(1) as f64,
        recovered: multi.len(),
    }
}
