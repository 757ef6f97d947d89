//! One limb of the retargeting solve: the first guess decomposed from the capture's
//! directions onto the humanoid's joint axes, and the two-stage, two-start refinement.

use super::ik::{IkSolver, IkTarget};
use super::model::Model;
use super::motion::Pose;
use super::HumanoidError;
use crate::mocap::mapping::Landmark;
use glam::{EulerRot, Mat3, Quat, Vec3};

/// Solves a limb in two stages: its first `SPLIT` joints (hip and knee, or shoulder and
/// elbow) for the first two targets (knee and ankle, elbow and wrist), then the distal joints
/// for the rest (the toe, the hand tip), so an unreachable hand or foot orientation never
/// pulls the wrist or ankle away from its place.
pub(super) const SPLIT: usize = 4;

pub(super) fn solve_limb(
    solver: &IkSolver,
    model: &Model,
    pose: &mut Pose,
    joints: &[usize],
    ts: &[(Landmark, IkTarget)],
    guess: Option<[f32; 4]>,
    reference: Option<&[f32]>,
) -> Result<(), HumanoidError> {
    let t: Vec<IkTarget> = ts.iter().map(|t| t.1).collect();
    let k = t.len().min(2);
    // Two starts for the proximal joints: the warm start (previous frame) and the
    // decomposition of the capture's directions; keep the better, so one bad frame never
    // traps the rest of the clip in a wrong local minimum.
    let warm = pose.clone();
    let e_warm = solver.solve(model, pose, &joints[..SPLIT], &t[..k], reference)?;
    if let Some(guess) = guess {
        let mut alt = warm;
        for (&j, v) in joints[..SPLIT].iter().zip(guess) {
            alt.angles[j] = v.clamp(model.joints[j].lower, model.joints[j].upper);
        }
        let e_alt = solver.solve(model, &mut alt, &joints[..SPLIT], &t[..k], reference)?;
        if e_alt + 1e-4 < e_warm {
            *pose = alt;
        }
    }
    solver.solve(model, pose, &joints[SPLIT..], &t[k..], reference)?;
    Ok(())
}

/// A rotation whose y axis is along `left` and z axis as close to `up` as possible.
pub(super) fn frame_from(left: Vec3, up: Vec3) -> Quat {
    let y = left.normalize_or(Vec3::Y);
    let z = up.reject_from(y).normalize_or(Vec3::Z);
    let x = y.cross(z);
    Quat::from_mat3(&Mat3::from_cols(x, y, z)).normalize()
}

#[derive(Clone, Copy, PartialEq)]
pub(super) enum Limb {
    Leg,
    Arm,
}

/// The capture's limb rotation decomposed onto the humanoid's joint axes. The proximal
/// segment's frame comes from its direction (rest: straight down) and the bending plane:
/// a knee flexes the shank backward (−x) about the thigh's y axis, an elbow the forearm
/// forward (+x). Relative to the parent link, that frame is split into hip yaw–roll–pitch
/// (Rz·Rx·Ry) or shoulder pitch–roll–yaw (Ry·Rx·Rz); the hinge angle is the angle between
/// the two segments (positive knee, negative elbow).
pub(super) fn limb_guess(parent: Quat, root: Vec3, mid: Vec3, end: Vec3, limb: Limb) -> [f32; 4] {
    let d1 = (mid - root).normalize_or(Vec3::NEG_Z);
    let d2 = (end - mid).normalize_or(d1);
    let z = -d1;
    let bend = d2.reject_from(d1);
    let sign = if limb == Limb::Leg { -1.0 } else { 1.0 };
    // A nearly straight limb has no bending plane: its direction is noise. Below about 15°
    // of bend, lean on the parent's forward axis instead.
    let w = ((bend.length() - 0.05) / 0.2).clamp(0.0, 1.0);
    let x = sign * bend.normalize_or_zero() * w + parent * Vec3::X * (1.0 - w);
    let x = x.reject_from(z).normalize_or(Vec3::X);
    let seg = Quat::from_mat3(&Mat3::from_cols(x, z.cross(x), z));
    let rel = parent.inverse() * seg;
    let hinge = d1.angle_between(d2);
    match limb {
        Limb::Leg => {
            let (yaw, roll, pitch) = rel.to_euler(EulerRot::ZXY);
            [yaw, roll, pitch, hinge]
        }
        Limb::Arm => {
            let (pitch, roll, yaw) = rel.to_euler(EulerRot::YXZ);
            [pitch, roll, yaw, -hinge]
        }
    }
}
