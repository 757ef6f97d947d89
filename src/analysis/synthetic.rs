//! Synthetic captures with known ground truth, for measuring the analysis's accuracy: arm
//! strokes between key poses (minimum-jerk, so each stroke is one minimum segment), grouped
//! in phrases that recur with tempo changes, performed by the left arm, the right arm
//! (mirrored) or both, with noise on every joint angle. The truth is each stroke's span and
//! type; [`adjusted_rand_index`] and [`boundary_f1`] score an analysis against it.

use crate::humanoid::{HumanoidError, Model, Motion, Pose};

/// Arm key poses: (shoulder pitch, shoulder roll, elbow) for the left arm; the right arm
/// mirrors the roll.
const KEYS: [[f32; 3]; 4] = [
    [0.0, 0.15, -0.1], // rest, arm down
    [-1.5, 0.2, -0.3], // forward
    [-0.2, 1.5, -0.2], // to the side
    [-2.6, 0.4, -0.4], // up
];

/// Phrases as key-pose sequences; each step between two keys is one stroke.
const PHRASES: [&[usize]; 3] = [&[0, 1, 0], &[0, 2, 3, 2, 0], &[0, 3, 0]];

/// Joint-angle noise of the default synthetic capture, radians (σ): about 0.6°, a few
/// millimetres at the hand, like retargeted optical capture.
pub const DEFAULT_NOISE: f32 = 0.01;

/// Which arm performs a phrase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arm {
    Left,
    Right,
    Both,
}

/// One stroke of the ground truth: frames `[start, end)`, its type `from * 4 + to`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stroke {
    pub start: usize,
    pub end: usize,
    pub kind: usize,
    pub arm: Arm,
}

/// A synthetic capture and its truth.
pub struct Synthetic {
    pub motion: Motion,
    pub strokes: Vec<Stroke>,
}

/// A small deterministic generator (xorshift), so a seed reproduces a capture exactly.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407)
            | 1)
    }
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A standard normal sample (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-12), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// Generates `phrases` phrases at `rate` frames/s with joint-angle noise `noise_rad` (σ),
/// tempo varying ×0.8–1.25, a pause of 0.3–0.6 s between phrases.
pub fn generate(
    model: &Model,
    phrases: usize,
    rate: f32,
    noise_rad: f32,
    seed: u64,
) -> Result<Synthetic, HumanoidError> {
    let mut rng = Rng::new(seed);
    let idx = |n: &str| model.joint_index(n);
    let arms = [
        [
            idx("left_shoulder_pitch")?,
            idx("left_shoulder_roll")?,
            idx("left_elbow_pitch")?,
        ],
        [
            idx("right_shoulder_pitch")?,
            idx("right_shoulder_roll")?,
            idx("right_elbow_pitch")?,
        ],
    ];
    let mut frames: Vec<[[f32; 3]; 2]> = Vec::new();
    let mut strokes = Vec::new();
    let rest = KEYS[0];
    let hold = |frames: &mut Vec<[[f32; 3]; 2]>, n: usize| {
        for _ in 0..n {
            frames.push([rest, rest]);
        }
    };
    hold(&mut frames, (0.5 * rate) as usize);
    for _ in 0..phrases {
        let phrase = PHRASES[(rng.uniform() * PHRASES.len() as f64) as usize % PHRASES.len()];
        let arm = match (rng.uniform() * 3.0) as usize {
            0 => Arm::Left,
            1 => Arm::Right,
            _ => Arm::Both,
        };
        for w in phrase.windows(2) {
            let tempo = 0.8 + 0.45 * rng.uniform();
            let n = ((0.6 / tempo) * rate as f64) as usize;
            let start = frames.len();
            for i in 0..n {
                let s = i as f32 / n as f32;
                let mj = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
                let mut q = [0.0f32; 3];
                for (k, slot) in q.iter_mut().enumerate() {
                    *slot = KEYS[w[0]][k] + (KEYS[w[1]][k] - KEYS[w[0]][k]) * mj;
                }
                frames.push(match arm {
                    Arm::Left => [q, rest],
                    Arm::Right => [rest, q],
                    Arm::Both => [q, q],
                });
            }
            strokes.push(Stroke {
                start,
                end: frames.len(),
                kind: w[0] * 4 + w[1],
                arm,
            });
        }
        hold(
            &mut frames,
            ((0.3 + 0.3 * rng.uniform()) * rate as f64) as usize,
        );
    }
    let mut poses = Vec::with_capacity(frames.len());
    for f in &frames {
        let mut p = Pose::rest();
        for (s, arm) in arms.iter().enumerate() {
            let sign = if s == 0 { 1.0 } else { -1.0 };
            p.angles[arm[0]] = f[s][0] + noise_rad * rng.normal() as f32;
            p.angles[arm[1]] = sign * f[s][1] + noise_rad * rng.normal() as f32;
            p.angles[arm[2]] = f[s][2] + noise_rad * rng.normal() as f32;
        }
        model.clamp_angles(&mut p.angles)?;
        poses.push(p);
    }
    Ok(Synthetic {
        motion: Motion {
            name: format!("synthetic (seed {seed})"),
            frame_rate: rate,
            frames: poses,
        },
        strokes,
    })
}

/// Adjusted Rand index of two labellings of the same items (1: identical partitions,
/// about 0: chance).
pub fn adjusted_rand_index(a: &[usize], b: &[usize]) -> f64 {
    use std::collections::HashMap;
    let n = a.len() as f64;
    let c2 = |x: f64| x * (x - 1.0) / 2.0;
    let mut table: HashMap<(usize, usize), f64> = HashMap::new();
    let mut ra: HashMap<usize, f64> = HashMap::new();
    let mut rb: HashMap<usize, f64> = HashMap::new();
    for (&x, &y) in a.iter().zip(b) {
        *table.entry((x, y)).or_default() += 1.0;
        *ra.entry(x).or_default() += 1.0;
        *rb.entry(y).or_default() += 1.0;
    }
    let index: f64 = table.values().map(|&v| c2(v)).sum();
    let sa: f64 = ra.values().map(|&v| c2(v)).sum();
    let sb: f64 = rb.values().map(|&v| c2(v)).sum();
    let expected = sa * sb / c2(n).max(1.0);
    let max = 0.5 * (sa + sb);
    if (max - expected).abs() < 1e-12 {
        return 1.0;
    }
    (index - expected) / (max - expected)
}

/// F1 of predicted boundaries against true ones, each true boundary matched at most once
/// within `tolerance` frames.
pub fn boundary_f1(predicted: &[usize], truth: &[usize], tolerance: usize) -> f64 {
    if predicted.is_empty() && truth.is_empty() {
        return 1.0;
    }
    let mut used = vec![false; truth.len()];
    let mut hits = 0;
    for &p in predicted {
        let best = truth
            .iter()
            .enumerate()
            .filter(|(i, &t)| !used[*i] && p.abs_diff(t) <= tolerance)
            .min_by_key(|(_, &t)| p.abs_diff(t));
        if let Some((i, _)) = best {
            used[i] = true;
            hits += 1;
        }
    }
    let precision = hits as f64 / predicted.len().max(1) as f64;
    let recall = hits as f64 / truth.len().max(1) as f64;
    if precision + recall == 0.0 {
        0.0
    } else {
        2.0 * precision * recall / (precision + recall)
    }
}

/// Scores a library against the truth: (ARI over the hand segments, boundary F1 over both
/// hands at ±50 ms).
pub fn score(lib: &super::library::Library, truth: &[Stroke]) -> (f64, f64) {
    let rate = lib.source.frame_rate;
    let tol = (0.05 * rate).round() as usize;
    let (mut pred_labels, mut true_labels) = (Vec::new(), Vec::new());
    let (mut f1_sum, mut f1_n) = (0.0f64, 0.0f64);
    for (name, left) in [("left_hand", true), ("right_hand", false)] {
        let Some(e) = lib.effectors.get(name) else {
            continue;
        };
        let mine: Vec<&Stroke> = truth
            .iter()
            .filter(|s| {
                matches!(
                    (s.arm, left),
                    (Arm::Both, _) | (Arm::Left, true) | (Arm::Right, false)
                )
            })
            .collect();
        for seg in &e.segments {
            let mid = (seg.span.start_frame + seg.span.end_frame) / 2;
            let kind = mine
                .iter()
                .find(|s| s.start <= mid && mid < s.end)
                .map_or(usize::MAX, |s| s.kind);
            true_labels.push(kind);
            pred_labels.push(seg.label[1..].parse::<usize>().unwrap_or(usize::MAX));
        }
        let pred: Vec<usize> = e
            .segments
            .iter()
            .skip(1)
            .map(|s| s.span.start_frame)
            .collect();
        let mut bounds: Vec<usize> = mine.iter().flat_map(|s| [s.start, s.end]).collect();
        bounds.sort();
        bounds.dedup_by(|a, b| a.abs_diff(*b) <= 1);
        f1_sum += boundary_f1(&pred, &bounds, tol);
        f1_n += 1.0;
    }
    (
        adjusted_rand_index(&pred_labels, &true_labels),
        f1_sum / f1_n.max(1.0),
    )
}
