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

/// A leg whose knee is nearly straight has no bending plane to give its hip yaw: the
/// knee's few centimetres off the hip–ankle line (a lateral knee marker moved by a guessed
/// knee width) then turn the whole leg, and the humanoid, whose ankle cannot turn about the
/// vertical, stands with its feet splayed (Plug-in Gait standing: 44° instead of the
/// capture's 7°). So below the bend at which [`limb_guess`] trusts the plane, the hip yaw
/// turns the foot to the capture's ankle → toe heading, fully up to [`STRAIGHT_KNEE`], and the ankle is
/// solved again for the ankle and the toe. `ts` are the leg's targets: knee, ankle, toe.
/// Up to this knee bend (radians, about 9°) the foot's heading alone gives the hip yaw;
/// by 14° the knee's plane has taken over. A wider blend turns the hip back and forth in
/// every step of a walk, whose knee passes through it twice a stride (the treadmill gait's
/// right foot then got four step labels where its left has two).
const STRAIGHT_KNEE: f32 = 0.15;

pub(super) fn face_foot(
    solver: &IkSolver,
    model: &Model,
    pose: &mut Pose,
    joints: &[usize],
    ts: &[(Landmark, IkTarget)],
    reference: Option<&[f32]>,
) -> Result<(), HumanoidError> {
    let (Some(ankle), Some(toe)) = (ts.get(1), ts.get(2)) else {
        return Ok(());
    };
    let (yaw, knee) = (joints[0], joints[3]);
    let straight = 1.0 - ((pose.angles[knee].abs() - STRAIGHT_KNEE) / 0.1).clamp(0.0, 1.0);
    let want = (toe.1.target - ankle.1.target).truncate();
    if straight == 0.0 || want.length() < 1e-3 {
        return Ok(());
    }
    // Two rounds: a bent knee or a pitched hip makes the foot turn a little less than
    // the hip.
    for _ in 0..2 {
        let links = model.fk(pose)?;
        let foot = links.0[model.joints[joints[5]].link];
        let have = foot.transform_vector3(Vec3::X).truncate();
        if have.length() < 1e-3 {
            return Ok(());
        }
        // The hip yaw axis in the world: a turn about it turns the hanging leg's foot.
        let axis = links.0[model.joints[yaw].link].transform_vector3(model.joints[yaw].axis);
        let turn = have.angle_to(want) * straight * axis.z.signum();
        let j = &model.joints[yaw];
        pose.angles[yaw] = (pose.angles[yaw] + turn).clamp(j.lower, j.upper);
    }
    // The hip's roll and pitch and the knee put the ankle back (a bent knee swings it
    // round with the yaw), then the ankle meets the toe.
    let t: Vec<IkTarget> = ts.iter().map(|t| t.1).collect();
    solver.solve(model, pose, &joints[1..SPLIT], &t[..2], reference)?;
    solver.solve(model, pose, &joints[SPLIT..], &t[2..], reference)?;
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
