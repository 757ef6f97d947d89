//! One join of SPEC §3: the support foot is held still, the second primitive has already
//! been turned and moved so its support foot lands on the first's, and the frames between
//! the first's last pose and the second's first pose are filled in — free foot on a
//! minimum-jerk path, waist in the support foot's frame (position by a minimum-jerk quintic
//! that keeps the velocity continuous; orientation by a slerp blend of both ends carried on
//! at their own angular velocities, so the seam keeps turning), torso likewise, arms by
//! minimum jerk of the hands in the body-centred frame or by minimum joint-angle change,
//! and the legs solved so the feet are exactly where the plan puts them.
//!
//! The join lasts long enough that no interpolated quantity moves faster than the fastest
//! the two primitives themselves move it (minimum-jerk peak speed is 1.875·d/T), so the
//! seam never jumps more than the dance does.

use super::clip::Placement;
use super::feet::{Feet, Side};
use super::minjerk::{angular_velocity, blend_rotation, bump, peak_speed, quintic, s};
use crate::humanoid::ik::{IkSolver, IkTarget};
use crate::humanoid::{HumanoidError, LinkTransforms, Model, Pose};
use glam::{EulerRot, Quat, Vec3};

/// How the arms cross a join (SPEC §3.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ArmBlend {
    /// The palm centres on minimum-jerk paths in the body-centred frame.
    MinJerk,
    /// Each arm joint on its own minimum-jerk curve: the least joint-angle change.
    MinAngleChange,
}

/// The join's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JoinParams {
    /// Shortest and longest join (seconds).
    pub min_duration: f64,
    pub max_duration: f64,
    /// Highest lift of the free foot (metres); a foot moved by d is lifted at most 0.3·d,
    /// which keeps its speed single-peaked.
    pub lift: f32,
    pub arms: ArmBlend,
}

impl Default for JoinParams {
    fn default() -> Self {
        JoinParams {
            min_duration: 0.2,
            max_duration: 2.0,
            lift: 0.04,
            arms: ArmBlend::MinJerk,
        }
    }
}

/// What a join did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct JoinReport {
    pub support: Side,
    /// Inserted frames.
    pub frames: usize,
    pub duration_s: f64,
    /// Largest distance of a foot from its planned pose after the leg solve (metres).
    pub foot_error_m: f32,
}

/// Sole-centre speeds (m/s) of both feet over frames.
fn sole_speeds(feet: &Feet, t: &[LinkTransforms], rate: f32) -> [Vec<f32>; 2] {
    let mut out = [Vec::new(), Vec::new()];
    for side in [Side::Left, Side::Right] {
        out[side.index()] = t
            .windows(2)
            .map(|w| {
                (feet.sole_centre(&w[1], side) - feet.sole_centre(&w[0], side)).length() * rate
            })
            .collect();
    }
    out
}

/// A foot stands on the floor at a seam when its lowest sole corner is this close to it
/// (metres; the balance filter's contact height).
pub const SEAM_CONTACT_HEIGHT: f32 = 0.03;

/// How long before and after a seam the feet are watched for stillness (seconds).
pub const SEAM_WINDOW_S: f32 = 0.1;

/// The frames of [`SEAM_WINDOW_S`] at `rate` (at least two, for one speed).
pub fn seam_frames(rate: f32) -> usize {
    ((SEAM_WINDOW_S * rate).round() as usize).max(2)
}

/// The support foot for a join: of the feet on the floor (at height `floor`) where the
/// first primitive ends and the second begins, the lowest and stillest. None when no foot
/// is on the floor at both ends.
pub fn choose_support(
    feet: &Feet,
    a: &[LinkTransforms],
    b: &[LinkTransforms],
    rate: f32,
    floor: f32,
) -> Option<Side> {
    let (sa, sb) = (sole_speeds(feet, a, rate), sole_speeds(feet, b, rate));
    let (a_last, b_first) = (a.last()?, b.first()?);
    let heights = |side: Side| {
        (
            feet.lowest(a_last, side) - floor,
            feet.lowest(b_first, side) - floor,
        )
    };
    let score = |side: Side| {
        let i = side.index();
        let (ha, hb) = heights(side);
        if ha > SEAM_CONTACT_HEIGHT || hb > SEAM_CONTACT_HEIGHT {
            return None;
        }
        let speed = sa[i].iter().chain(&sb[i]).copied().sum::<f32>()
            / (sa[i].len() + sb[i].len()).max(1) as f32;
        Some(speed + 10.0 * (ha.max(0.0) + hb.max(0.0)))
    };
    match (score(Side::Left), score(Side::Right)) {
        (Some(l), Some(r)) => Some(if l <= r { Side::Left } else { Side::Right }),
        (Some(_), None) => Some(Side::Left),
        (None, Some(_)) => Some(Side::Right),
        (None, None) => None,
    }
}

/// How high each foot (left, right) is above the floor at the end of `a` and the start of
/// `b` (metres): what a join that has no support reports.
pub fn seam_heights(
    feet: &Feet,
    a_last: &LinkTransforms,
    b_first: &LinkTransforms,
    floor: f32,
) -> [(f32, f32); 2] {
    [Side::Left, Side::Right].map(|side| {
        (
            feet.lowest(a_last, side) - floor,
            feet.lowest(b_first, side) - floor,
        )
    })
}

/// The placement of the second primitive that puts its support foot's sole centre and
/// heading on the first's, horizontally. Vertically it stays where it was captured: every
/// primitive of a library keeps the capture's own floor (its waist heights are absolute),
/// so however many joins, nothing drifts up or down; the few millimetres by which the
/// support sole's height differs between the two ends are met inside the join.
pub fn align(
    feet: &Feet,
    a_last: &LinkTransforms,
    b_first: &LinkTransforms,
    support: Side,
) -> Placement {
    let yaw = feet.heading(a_last, support) - feet.heading(b_first, support);
    let r = Quat::from_rotation_z(yaw);
    let mut translation =
        feet.sole_centre(a_last, support) - r * feet.sole_centre(b_first, support);
    translation.z = 0.0;
    Placement { yaw, translation }
}

fn velocity(a: &[f32], b: &[f32], rate: f32) -> Vec<f64> {
    a.iter()
        .zip(b)
        .map(|(x, y)| ((y - x) * rate) as f64)
        .collect()
}

fn max_speed<T>(frames: &[T], rate: f32, f: impl Fn(&T, &T) -> f32) -> f32 {
    frames
        .windows(2)
        .map(|w| f(&w[0], &w[1]) * rate)
        .fold(0.0, f32::max)
}

fn heading(q: Quat) -> f32 {
    crate::humanoid::heading::of(q)
}

/// The frames strictly between `a`'s last frame and `b`'s first (both already placed in
/// the world; `a` and `b` are the two primitives' frames, at least one each).
pub fn transition(
    model: &Model,
    feet: &Feet,
    a: &[Pose],
    b: &[Pose],
    support: Side,
    rate: f32,
    p: &JoinParams,
) -> Result<(Vec<Pose>, JoinReport), HumanoidError> {
    let (pa, pb) = (a.last().expect("frames"), &b[0]);
    let pa0 = if a.len() > 1 { &a[a.len() - 2] } else { pa };
    let pb1 = if b.len() > 1 { &b[1] } else { pb };
    let ta_all: Vec<LinkTransforms> = model.fk_all(a)?;
    let tb_all: Vec<LinkTransforms> = model.fk_all(b)?;
    let (ta, tb) = (&ta_all[a.len() - 1], &tb_all[0]);
    let (ta0, tb1) = (
        &ta_all[a.len().saturating_sub(2)],
        &tb_all[1.min(b.len() - 1)],
    );
    let free = support.other();

    // How long: no faster than the primitives themselves move each quantity.
    let foot_v = sole_speeds(feet, &ta_all, rate)
        .iter()
        .chain(sole_speeds(feet, &tb_all, rate).iter())
        .flatten()
        .copied()
        .fold(0.0, f32::max);
    let root_v = max_speed(a, rate, |x, y| (y.root_position - x.root_position).length()).max(
        max_speed(b, rate, |x, y| (y.root_position - x.root_position).length()),
    );
    let joint_v = |x: &Pose, y: &Pose| {
        x.angles
            .iter()
            .zip(&y.angles)
            .map(|(u, v)| (v - u).abs())
            .fold(0.0, f32::max)
    };
    let angle_v = max_speed(a, rate, joint_v).max(max_speed(b, rate, joint_v));
    let need = |d: f32, v: f32| {
        if v > 1e-6 {
            peak_speed(d as f64, 1.0) / v as f64
        } else {
            0.0
        }
    };
    let foot_d = (feet.sole_centre(tb, free) - feet.sole_centre(ta, free)).length();
    let duration = need(foot_d, foot_v)
        .max(need((pb.root_position - pa.root_position).length(), root_v))
        .max(need(joint_v(pa, pb), angle_v))
        .clamp(p.min_duration, p.max_duration);
    // Frames strictly between: the last of `a` is t = 0, the first of `b` is t = 1.
    let n = ((duration * rate as f64).round() as usize).max(1);
    let span = (n + 1) as f64 / rate as f64;

    // The support foot's frame at the join. Placement put the second primitive's support
    // sole on the first's horizontally; vertically both stand on the same floor, so any
    // difference left is the sole's own height in each, met smoothly.
    let c_s = feet.sole_centre(ta, support);
    let c_s_b = feet.sole_centre(tb, support);
    let r_s = Quat::from_rotation_z(feet.heading(ta, support));
    let local = |v: Vec3| r_s.inverse() * v;
    let (wa, wb) = (local(pa.root_position - c_s), local(pb.root_position - c_s));
    let (va, vb) = (
        local(pa.root_position - pa0.root_position) * rate,
        local(pb1.root_position - pb.root_position) * rate,
    );
    let (qa, qb) = (pa.root_orientation, pb.root_orientation);
    let dt = 1.0 / rate as f64;
    let (wqa, wqb) = (
        angular_velocity(pa0.root_orientation, qa, dt),
        angular_velocity(pb.root_orientation, pb1.root_orientation, dt),
    );
    let (ang_va, ang_vb) = (
        velocity(&pa0.angles, &pa.angles, rate),
        velocity(&pb.angles, &pb1.angles, rate),
    );

    let foot_q =
        |t: &LinkTransforms, side: Side| Quat::from_mat3a(&feet.pose(t, side).matrix3).normalize();
    let (qs_a, qs_b) = (foot_q(ta, support), foot_q(tb, support));
    let (qf_a, qf_b) = (foot_q(ta, free), foot_q(tb, free));
    let (cf_a, cf_b) = (feet.sole_centre(ta, free), feet.sole_centre(tb, free));
    let horizontal = (cf_b - cf_a).truncate().length();
    let lift = if horizontal > 0.01 {
        p.lift.min(0.3 * horizontal)
    } else {
        0.0
    };

    let chest = ["chest_yaw", "chest_pitch", "chest_roll"]
        .map(|n| model.joint_index(n))
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let chest_q = |x: &Pose| {
        Quat::from_euler(
            EulerRot::ZYX,
            x.angles[chest[0]],
            x.angles[chest[1]],
            x.angles[chest[2]],
        )
    };
    let (cq_a, cq_b) = (chest_q(pa), chest_q(pb));
    let (cw_a, cw_b) = (
        angular_velocity(chest_q(pa0), cq_a, dt),
        angular_velocity(cq_b, chest_q(pb1), dt),
    );

    let arms = [("left_hand", "left"), ("right_hand", "right")]
        .iter()
        .map(|&(e, side)| {
            let eff = model.end_effector(e)?;
            let joints: Vec<usize> = model
                .joints
                .iter()
                .enumerate()
                .filter(|(_, j)| {
                    j.name.starts_with(&format!("{side}_shoulder"))
                        || j.name.starts_with(&format!("{side}_elbow"))
                        || j.name.starts_with(&format!("{side}_wrist"))
                })
                .map(|(i, _)| i)
                .collect();
            Ok((eff.link, eff.point, joints))
        })
        .collect::<Result<Vec<_>, HumanoidError>>()?;
    // A palm centre in the body-centred frame (waist, heading only).
    let body = |x: &Pose, t: &LinkTransforms, link: usize, point: Vec3| {
        Quat::from_rotation_z(-heading(x.root_orientation))
            * (t.point(link, point) - x.root_position)
    };

    let mut frames: Vec<Pose> = Vec::with_capacity(n);
    let mut foot_error = 0.0f32;
    let legs: Vec<usize> = feet.leg_joints.iter().flatten().copied().collect();
    for k in 1..=n {
        let tau = k as f64 / (n + 1) as f64;
        let sv = s(tau) as f32;
        let mut pose = pa.clone();
        for (j, q) in pose.angles.iter_mut().enumerate() {
            *q = quintic(
                pa.angles[j] as f64,
                ang_va[j],
                pb.angles[j] as f64,
                ang_vb[j],
                span,
                tau,
            ) as f32;
        }
        let w = Vec3::from_array(std::array::from_fn(|c| {
            quintic(
                wa[c] as f64,
                va[c] as f64,
                wb[c] as f64,
                vb[c] as f64,
                span,
                tau,
            ) as f32
        }));
        pose.root_position = c_s + r_s * w;
        pose.root_orientation = blend_rotation(qa, wqa, qb, wqb, span, tau);
        let (y, pi, r) = blend_rotation(cq_a, cw_a, cq_b, cw_b, span, tau).to_euler(EulerRot::ZYX);
        for (&j, v) in chest.iter().zip([y, pi, r]) {
            let jt = &model.joints[j];
            pose.angles[j] = v.clamp(jt.lower, jt.upper);
        }
        let reference = pose.angles.clone();
        if p.arms == ArmBlend::MinJerk {
            let yaw_now = Quat::from_rotation_z(heading(pose.root_orientation));
            for (link, point, joints) in &arms {
                let (ha, hb) = (body(pa, ta, *link, *point), body(pb, tb, *link, *point));
                let hva = (ha - body(pa0, ta0, *link, *point)) * rate;
                let hvb = (body(pb1, tb1, *link, *point) - hb) * rate;
                let h = Vec3::from_array(std::array::from_fn(|c| {
                    quintic(
                        ha[c] as f64,
                        hva[c] as f64,
                        hb[c] as f64,
                        hvb[c] as f64,
                        span,
                        tau,
                    ) as f32
                }));
                let target = IkTarget {
                    link: *link,
                    point: *point,
                    target: pose.root_position + yaw_now * h,
                    weight: 1.0,
                };
                let solver = IkSolver {
                    smoothness: 1e-4,
                    ..IkSolver::default()
                };
                solver.solve(model, &mut pose, joints, &[target], Some(&reference))?;
            }
        }
        let support_target =
            feet.foot_with_sole_at(support, qs_a.slerp(qs_b, sv), c_s.lerp(c_s_b, sv));
        let free_target = feet.foot_with_sole_at(
            free,
            qf_a.slerp(qf_b, sv),
            cf_a.lerp(cf_b, sv) + Vec3::Z * (lift * bump(tau) as f32),
        );
        // The legs start from the previous frame's solution: the feet move a little per
        // frame, so the solve stays on the same branch (knees forward) all the way.
        let previous = frames.last().unwrap_or(pa);
        for &j in &legs {
            pose.angles[j] = previous.angles[j];
        }
        let reference = pose.angles.clone();
        let e1 = feet.place(model, &mut pose, support, support_target, Some(&reference))?;
        let e2 = feet.place(model, &mut pose, free, free_target, Some(&reference))?;
        foot_error = foot_error.max(e1).max(e2);
        frames.push(pose);
    }
    Ok((
        frames,
        JoinReport {
            support,
            frames: n,
            duration_s: span,
            foot_error_m: foot_error,
        },
    ))
}
