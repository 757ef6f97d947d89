//! The humanoid's motion in files other tools read: BVH on the humanoid's own skeleton (the
//! 6 root channels, then one rotation channel per joint, Y up and centimetres as BVH tools
//! expect) and CSV (time, root pose, the 31 angles in radians). Both read back exactly.

use super::model::Model;
use super::motion::{Motion, Pose};
use super::retarget::humanoid_point;
use super::HumanoidError;
use crate::mocap::mapping::Landmark;
use crate::mocap::{Axes, Channel, SkelJoint, SkeletonClip};
use glam::{EulerRot, Mat3, Quat, Vec3};
use std::fmt::Write as _;
use std::path::Path;

/// odori (x fwd, y left, z up) → BVH (x left, y up, z fwd).
fn to_bvh(v: Vec3) -> Vec3 {
    Vec3::new(v.y, v.z, v.x)
}

fn axis_channel(axis: Vec3) -> Channel {
    let b = to_bvh(axis);
    if b.x.abs() > 0.5 {
        Channel::Xrotation
    } else if b.y.abs() > 0.5 {
        Channel::Yrotation
    } else {
        Channel::Zrotation
    }
}

const CM: f64 = 100.0;

/// The motion as a BVH skeletal clip on the humanoid's own skeleton.
pub fn to_skeleton_clip(model: &Model, motion: &Motion) -> SkeletonClip {
    let ends: Vec<(&str, Vec3)> = [
        Landmark::LeftToe,
        Landmark::RightToe,
        Landmark::LeftHandTip,
        Landmark::RightHandTip,
        Landmark::Head,
    ]
    .into_iter()
    .map(humanoid_point)
    .collect();
    let mut joints = Vec::new();
    let mut first = 0;
    for l in &model.links {
        let channels = match l.joint {
            None => vec![
                Channel::Xposition,
                Channel::Yposition,
                Channel::Zposition,
                Channel::Zrotation,
                Channel::Xrotation,
                Channel::Yrotation,
            ],
            Some(j) => vec![axis_channel(model.joints[j].axis)],
        };
        let o = to_bvh(if l.parent.is_none() {
            Vec3::ZERO
        } else {
            l.offset
        });
        let end = ends.iter().find(|(n, _)| *n == l.name).map(|(_, p)| {
            let b = to_bvh(*p);
            [b.x as f64 * CM, b.y as f64 * CM, b.z as f64 * CM]
        });
        joints.push(SkelJoint {
            name: l.name.clone(),
            parent: l.parent,
            offset: [o.x as f64 * CM, o.y as f64 * CM, o.z as f64 * CM],
            channels,
            end_site: end,
            first_channel: first,
        });
        first += joints.last().map_or(0, |j| j.channels.len());
    }
    let p = Mat3::from_cols(Vec3::Y, Vec3::Z, Vec3::X); // BVH → odori
    let frames = motion
        .frames
        .iter()
        .map(|pose| {
            let t = to_bvh(pose.root_position);
            let r = Quat::from_mat3(&(p.transpose() * Mat3::from_quat(pose.root_orientation) * p));
            let (z, x, y) = r.to_euler(EulerRot::ZXY);
            let mut row = vec![
                t.x as f64 * CM,
                t.y as f64 * CM,
                t.z as f64 * CM,
                z.to_degrees() as f64,
                x.to_degrees() as f64,
                y.to_degrees() as f64,
            ];
            for l in &model.links[1..] {
                let j = l.joint.expect("non-root links have joints");
                let sign = to_bvh(model.joints[j].axis).max_element().signum();
                row.push((sign * pose.angles[j]).to_degrees() as f64);
            }
            row
        })
        .collect();
    SkeletonClip {
        source: motion.name.clone().into(),
        joints,
        frame_time: 1.0 / motion.frame_rate as f64,
        frames,
        declared_frames: motion.len() as u64,
        to_metres: 0.01,
        axes: Axes::y_up(),
        conversions: Vec::new(),
        warnings: Vec::new(),
    }
}

/// Reads a skeletal clip written by [`to_skeleton_clip`] back into a motion, exactly; `None`
/// when the skeleton is not the humanoid's.
pub fn from_skeleton_clip(model: &Model, clip: &SkeletonClip) -> Option<Motion> {
    if clip.joints.len() != model.links.len()
        || clip
            .joints
            .iter()
            .zip(&model.links)
            .any(|(j, l)| j.name != l.name || j.parent != l.parent)
        || clip.joints[0].channels.len() != 6
        || clip.joints[1..].iter().any(|j| j.channels.len() != 1)
    {
        return None;
    }
    let p = Mat3::from_cols(Vec3::Y, Vec3::Z, Vec3::X);
    let m = clip.to_metres as f32;
    let frames = clip
        .frames
        .iter()
        .map(|row| {
            let mut q = Quat::IDENTITY;
            let mut t = Vec3::ZERO;
            for (c, v) in clip.joints[0].channels.iter().zip(row) {
                let v = *v as f32;
                match c {
                    Channel::Xposition => t.x = v,
                    Channel::Yposition => t.y = v,
                    Channel::Zposition => t.z = v,
                    Channel::Xrotation => q *= Quat::from_rotation_x(v.to_radians()),
                    Channel::Yrotation => q *= Quat::from_rotation_y(v.to_radians()),
                    Channel::Zrotation => q *= Quat::from_rotation_z(v.to_radians()),
                }
            }
            let mut angles = vec![0.0; model.dof()];
            for (l, v) in model.links[1..].iter().zip(&row[6..]) {
                let j = l.joint.expect("non-root links have joints");
                let sign = to_bvh(model.joints[j].axis).max_element().signum();
                angles[j] = sign * (*v as f32).to_radians();
            }
            Pose {
                root_position: p * (t * m),
                root_orientation: Quat::from_mat3(&(p * Mat3::from_quat(q) * p.transpose()))
                    .normalize(),
                angles,
            }
        })
        .collect();
    Some(clip_motion(clip, frames))
}

/// A motion of `frames` named after the clip's file, at its rate.
pub(crate) fn clip_motion(clip: &SkeletonClip, frames: Vec<Pose>) -> Motion {
    Motion {
        name: clip
            .source
            .file_name()
            .map_or("motion".into(), |n| n.to_string_lossy().into_owned()),
        frame_rate: clip.frame_rate() as f32,
        frames,
    }
}

/// The motion as CSV text: `time,root_x,root_y,root_z,root_qw,root_qx,root_qy,root_qz`, then
/// one column per joint (radians), odori's frame and metres.
pub fn to_csv(model: &Model, motion: &Motion) -> String {
    let mut s = String::from("time,root_x,root_y,root_z,root_qw,root_qx,root_qy,root_qz");
    for j in &model.joints {
        s.push(',');
        s.push_str(&j.name);
    }
    s.push('\n');
    for (i, p) in motion.frames.iter().enumerate() {
        let q = p.root_orientation;
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{}",
            i as f64 / motion.frame_rate as f64,
            p.root_position.x,
            p.root_position.y,
            p.root_position.z,
            q.w,
            q.x,
            q.y,
            q.z
        );
        for a in &p.angles {
            let _ = write!(s, ",{a}");
        }
        s.push('\n');
    }
    s
}

/// Whether CSV text is a humanoid motion (rather than markers).
pub fn is_motion_csv(text: &str) -> bool {
    text.lines()
        .find(|l| !l.trim().is_empty())
        .is_some_and(|l| l.starts_with("time,root_x,"))
}

/// Reads a motion CSV written by [`to_csv`]; errors name the line.
pub fn from_csv(model: &Model, text: &str, file: &Path) -> Result<Motion, HumanoidError> {
    let bad = |line: usize, what: String| HumanoidError::Model {
        file: file.to_path_buf(),
        node: format!("line {line}"),
        what,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or_else(|| bad(1, "empty".into()))?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    if cols.len() != 8 + model.dof()
        || cols[8..]
            .iter()
            .zip(&model.joints)
            .any(|(c, j)| *c != j.name)
    {
        return Err(bad(
            1,
            format!(
                "expected time, root pose and the {} joints in order",
                model.dof()
            ),
        ));
    }
    let mut frames = Vec::new();
    let mut times = Vec::new();
    for (i, l) in lines {
        let v: Vec<f32> = l
            .split(',')
            .map(|c| c.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|e| bad(i + 1, format!("not a number: {e}")))?;
        if v.len() != cols.len() || v.iter().any(|x| !x.is_finite()) {
            return Err(bad(
                i + 1,
                format!("{} finite values expected, found {}", cols.len(), v.len()),
            ));
        }
        // The time as written (f64), so the rate reads back to its last bit; see below.
        let time = l.split(',').next().unwrap_or("").trim().parse::<f64>();
        times.push(time.map_err(|e| bad(i + 1, format!("not a number: {e}")))?);
        // A unit quaternion is kept as written: normalising it again can move its last
        // bit, and a simulation replaying the file amplifies that.
        let q = Quat::from_xyzw(v[5], v[6], v[7], v[4]);
        frames.push(Pose {
            root_position: Vec3::new(v[1], v[2], v[3]),
            root_orientation: if (q.length_squared() - 1.0).abs() < 1e-5 {
                q
            } else {
                q.normalize()
            },
            angles: v[8..].to_vec(),
        });
    }
    if frames.len() < 2 {
        return Err(bad(1, "at least two frames are needed".into()));
    }
    // In f64, then rounded: the times are i / rate, so this gives back the f32 rate written.
    let rate = ((frames.len() - 1) as f64 / (times[times.len() - 1] - times[0])) as f32;
    if !rate.is_finite() || rate <= 0.0 {
        return Err(bad(1, "time does not increase".into()));
    }
    Ok(Motion {
        name: file.display().to_string(),
        frame_rate: rate,
        frames,
    })
}
