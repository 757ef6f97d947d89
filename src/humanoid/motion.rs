//! The plain value every stage hands on: a humanoid pose per frame at a frame rate.

use super::DOF;
use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

/// One frame of the humanoid: the free-floating waist and the 31 joint angles (radians,
/// SPEC §4 order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub root_position: Vec3,
    pub root_orientation: Quat,
    pub angles: Vec<f32>,
}

impl Pose {
    /// The rest pose: standing upright at the origin facing +x.
    pub fn rest() -> Pose {
        Pose {
            root_position: Vec3::new(0.0, 0.0, super::design::WAIST_HEIGHT),
            root_orientation: Quat::IDENTITY,
            angles: vec![0.0; DOF],
        }
    }
}

/// A motion of the humanoid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    /// Name shown to the user (file name or built-in name).
    pub name: String,
    /// Frames per second.
    pub frame_rate: f32,
    pub frames: Vec<Pose>,
}

impl Motion {
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Duration in seconds.
    pub fn duration(&self) -> f32 {
        self.frames.len() as f32 / self.frame_rate
    }
}
