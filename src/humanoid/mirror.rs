//! The mirror image of a motion (left and right exchanged through the sagittal plane
//! y = 0): what a performer does who dances the same phrase on the other side. The model
//! is left–right symmetric and every roll and yaw axis is the same on both sides, so a
//! mirrored pose is the other side's joint with roll and yaw negated, pitch kept.

use super::{HumanoidError, Model, Motion, Pose};
use glam::{Quat, Vec3};

/// For each joint: the joint whose angle it takes and the sign.
pub fn mirror_table(model: &Model) -> Result<Vec<(usize, f32)>, HumanoidError> {
    model
        .joints
        .iter()
        .map(|j| {
            let other = if let Some(rest) = j.name.strip_prefix("left_") {
                format!("right_{rest}")
            } else if let Some(rest) = j.name.strip_prefix("right_") {
                format!("left_{rest}")
            } else {
                j.name.clone()
            };
            let sign = if j.name.ends_with("_pitch") {
                1.0
            } else {
                -1.0
            };
            Ok((model.joint_index(&other)?, sign))
        })
        .collect()
}

/// The pose mirrored through y = 0.
pub fn mirror_pose(table: &[(usize, f32)], pose: &Pose) -> Pose {
    let q = pose.root_orientation;
    Pose {
        root_position: pose.root_position * Vec3::new(1.0, -1.0, 1.0),
        root_orientation: Quat::from_xyzw(-q.x, q.y, -q.z, q.w),
        angles: table.iter().map(|&(j, s)| s * pose.angles[j]).collect(),
    }
}

/// The motion mirrored through y = 0.
pub fn mirror(model: &Model, motion: &Motion) -> Result<Motion, HumanoidError> {
    let table = mirror_table(model)?;
    Ok(Motion {
        name: format!("{} (mirrored)", motion.name),
        frame_rate: motion.frame_rate,
        frames: motion
            .frames
            .iter()
            .map(|p| mirror_pose(&table, p))
            .collect(),
    })
}
