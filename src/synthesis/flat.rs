//! A robot-feasible support for what a flat-footed robot cannot copy. A dancer stands on
//! the ball of the foot (relevé) or the toes (pointe); a robot's sole is a rigid plate that
//! holds the floor flat or not at all, so its support polygon is the whole sole, and a
//! tilted sole gives it a polygon of a line. Where a planted foot stands heel-up, it is
//! laid flat about the edge it stands on (its heading kept), as the authors' follow-up work
//! on leg task models for dancing robots does; the legs are then solved for the flat foot,
//! and the support polygon is the flat sole's.
//!
//! The change is blended in and out over [`BLEND_S`], from where the foot lands and to
//! where it lifts off, so the foot never jumps. With feet laid flat the filter holds its
//! worst frame to the input's worst on the sole corners that touch (see `balance`): the
//! input's tilted soles are what the robot cannot stand on.

use super::feet::{Feet, Side};
use super::support::Contact;
use glam::{Affine3A, Quat, Vec3};
use serde::Serialize;

/// A planted foot tilted more than this from level, heel up, stands on its toes (degrees).
pub const TILT_DEG: f32 = 8.0;
/// A planted foot tilted less than [`TILT_DEG`] either way but more than this is a flat
/// foot that the capture or the retargeting tilted (a marker's height, a straight knee):
/// a robot's sole standing so holds the floor on one edge, and rocks (degrees).
pub const LEVEL_DEG: f32 = 0.5;
/// …and less than this: a foot tilted further is not standing on the floor but pointing
/// (degrees).
pub const MAX_TILT_DEG: f32 = 60.0;
/// Laying flat and letting go take this long (seconds): quicker, and the foot's own turn
/// moves the ZMP more than the flat sole helps.
pub const BLEND_S: f32 = 0.25;
/// Only a foot that stays tilted this long is standing on its toes (seconds): a heel
/// strike or a push-off rolls over the sole in less, and a robot's foot does that too.
pub const MIN_S: f32 = 0.25;

/// What laying the feet flat changed.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FlatSupport {
    /// Frames in which each foot (left, right) was laid flat, fully or in part.
    pub frames: [usize; 2],
    /// The largest tilt taken out of a planted foot (degrees).
    pub max_tilt_deg: f64,
}

impl FlatSupport {
    pub fn any(&self) -> bool {
        self.frames.iter().any(|&n| n > 0)
    }
}

/// How far the foot's sole is tilted from level (degrees).
pub(super) fn tilt_deg(foot: &Affine3A) -> f32 {
    let up = foot.transform_vector3(Vec3::Z).normalize_or(Vec3::Z);
    up.z.clamp(-1.0, 1.0).acos().to_degrees()
}

/// To be laid flat: on the ball or the toes, tilted with the heel up (the foot's forward
/// axis points down; not rocked back on the heel, which a robot's flat foot does as well
/// in a step), or nearly level either way.
fn to_lay_flat(foot: &Affine3A) -> bool {
    let t = tilt_deg(foot);
    let heel_up = foot.transform_vector3(Vec3::X).z < 0.0;
    (heel_up && t > TILT_DEG && t < MAX_TILT_DEG) || (t > LEVEL_DEG && t <= TILT_DEG)
}

/// A foot's pose a fraction `w` of the way from `a` to `b`: its rotation slerped, its
/// origin lerped.
pub(super) fn blend(a: &Affine3A, b: &Affine3A, w: f32) -> Affine3A {
    let (_, qa, ta) = a.to_scale_rotation_translation();
    let (_, qb, tb) = b.to_scale_rotation_translation();
    Affine3A::from_rotation_translation(qa.slerp(qb, w), ta.lerp(tb, w))
}

/// The runs of consecutive frames `mask` marks, in order.
pub(super) fn runs(mask: &[bool]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut f = 0;
    while f < mask.len() {
        if !mask[f] {
            f += 1;
            continue;
        }
        let end = (f..mask.len()).find(|&g| !mask[g]).unwrap_or(mask.len());
        out.push(f..end);
        f = end;
    }
    out
}

/// The centre of the foot's lowest edge (the sole corners within 1 cm of its lowest), in
/// the foot's frame.
pub(super) fn lowest_edge(feet: &Feet, side: Side, foot: &Affine3A) -> Vec3 {
    let corners = &feet.corners[side.index()];
    let world: Vec<Vec3> = corners.iter().map(|&c| foot.transform_point3(c)).collect();
    let low = world.iter().map(|p| p.z).fold(f32::INFINITY, f32::min);
    let (mut local, mut n) = (Vec3::ZERO, 0.0f32);
    for (c, w) in corners.iter().zip(&world) {
        if w.z <= low + 0.01 {
            local += *c;
            n += 1.0;
        }
    }
    local / n.max(1.0)
}

/// The foot `foot` laid flat about its lowest edge: level, the same heading, the edge's
/// centre where it was across the floor and on it.
pub(super) fn laid_flat(feet: &Feet, side: Side, foot: &Affine3A) -> Affine3A {
    let local = lowest_edge(feet, side, foot);
    let at = foot.transform_point3(local);
    let level = Quat::from_rotation_z(crate::humanoid::heading::of_direction(
        foot.transform_vector3(Vec3::X),
    ));
    // On the floor (z = 0, where contact is judged): a sole laid flat about an edge that a
    // capture put below the floor or above it stood there, one planted sole 2–3.5 cm lower
    // than the other (test_mocapbank), and the robot, both soles flat, stood tilted on two
    // edges of them.
    let at = Vec3::new(at.x, at.y, 0.0);
    Affine3A::from_rotation_translation(level, at - level * local)
}

/// Lays flat every planted foot of `targets` that stands heel-up or nearly level (per frame, left and right foot
/// poses), blended over [`BLEND_S`] at `rate` frames/s; returns what it changed.
pub fn lay_flat(
    feet: &Feet,
    targets: &mut [[Affine3A; 2]],
    touching: &[Contact],
    rate: f32,
) -> FlatSupport {
    let n = targets.len();
    let mut out = FlatSupport::default();
    let half = ((BLEND_S * rate).round() as usize).max(1);
    for side in [Side::Left, Side::Right] {
        let i = side.index();
        let planted = |f: usize| touching.get(f).is_some_and(|c| c.on(side));
        let mut wanted: Vec<bool> = (0..n)
            .map(|f| planted(f) && to_lay_flat(&targets[f][i]))
            .collect();
        let shortest = (MIN_S * rate).round() as usize;
        for run in runs(&wanted) {
            if run.len() < shortest {
                wanted[run].fill(false);
            }
        }
        if !wanted.iter().any(|&w| w) {
            continue;
        }
        // Weight: 1 where wanted, falling smoothly to 0 over `half` frames outside, and
        // only where the foot is planted at all.
        let mut weight = vec![0.0f32; n];
        for (f, weight) in weight.iter_mut().enumerate() {
            if !planted(f) {
                continue;
            }
            let lo = f.saturating_sub(half);
            let hi = (f + half).min(n - 1);
            let nearest = (lo..=hi)
                .filter(|&g| wanted[g])
                .map(|g| g.abs_diff(f))
                .min();
            if let Some(d) = nearest {
                let t = 1.0 - d as f32 / (half + 1) as f32;
                // …and rising from 0 where the foot lands and falling to 0 where it
                // lifts off, over the same time: laid flat at once on its first frame
                // down, a foot's leg jumped in one frame, and the ZMP with it (24 m on
                // CMU 131_01, whose every step lands and leaves tilted).
                let edge = (lo..=hi)
                    .filter(|&g| !planted(g))
                    .map(|g| g.abs_diff(f))
                    .min()
                    .map_or(1.0, |e| (e as f32 / (half + 1) as f32).min(1.0));
                let t = t.min(edge);
                *weight = t * t * (3.0 - 2.0 * t);
            }
        }
        for f in 0..n {
            let w = weight[f];
            if w <= 0.0 {
                continue;
            }
            let original = targets[f][i];
            let flat = laid_flat(feet, side, &original);
            out.max_tilt_deg = out.max_tilt_deg.max((w * tilt_deg(&original)) as f64);
            targets[f][i] = blend(&original, &flat, w);
            out.frames[i] += 1;
        }
    }
    out
}
