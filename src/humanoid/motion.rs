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

    /// The pose a fraction `f` of the way from `self` to `b`: root position and angles
    /// lerped, orientation slerped.
    pub fn lerp(&self, b: &Pose, f: f32) -> Pose {
        Pose {
            root_position: self.root_position.lerp(b.root_position, f),
            root_orientation: self.root_orientation.slerp(b.root_orientation, f),
            angles: self
                .angles
                .iter()
                .zip(&b.angles)
                .map(|(x, y)| x + (y - x) * f)
                .collect(),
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

/// A joint turning further than this between two frames (radians) is a cut, not motion.
pub const START_JUMP: f32 = 0.5;

impl Motion {
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// The first frame from which the motion goes on without a cut: leading frames (at
    /// most ten) that jump to the next by more than [`START_JUMP`] are not motion (CMU's
    /// cgspeed BVH files begin with a T-pose frame before the take).
    pub fn first_continuous_frame(&self) -> usize {
        Self::first_continuous(&self.frames)
    }

    /// [`Motion::first_continuous_frame`] of bare frames.
    pub fn first_continuous(frames: &[Pose]) -> usize {
        let jump = |f: usize| {
            frames[f]
                .angles
                .iter()
                .zip(&frames[f + 1].angles)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max)
        };
        (0..frames.len().saturating_sub(1).min(10))
            .find(|&f| jump(f) <= START_JUMP)
            .unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Duration in seconds.
    pub fn duration(&self) -> f32 {
        self.frames.len() as f32 / self.frame_rate
    }

    /// `n` poses, pose k interpolated at source frame `at(k)` (clamped to the motion): the
    /// capture played faster, slower or at another rate.
    pub fn retime(&self, n: usize, at: impl Fn(usize) -> f32) -> Vec<Pose> {
        if self.frames.is_empty() {
            return vec![Pose::rest(); n];
        }
        retime_frames(&self.frames, n, at, Pose::lerp)
    }

    /// The same motion sampled at `rate` frames/s.
    pub fn resampled(&self, rate: f32) -> Motion {
        let n = ((self.len().max(1) - 1) as f32 / self.frame_rate * rate).floor() as usize + 1;
        Motion {
            name: self.name.clone(),
            frame_rate: rate,
            frames: self.retime(n, |k| k as f32 / rate * self.frame_rate),
        }
    }
}

/// `n` frames, frame k interpolated by `lerp` at source frame `at(k)` (clamped to the
/// frames): the one resampling every retimed sequence uses (poses here, a capture's
/// landmarks in the repeats benchmark). Empty in, empty out.
pub fn retime_frames<T: Clone>(
    frames: &[T],
    n: usize,
    at: impl Fn(usize) -> f32,
    lerp: impl Fn(&T, &T, f32) -> T,
) -> Vec<T> {
    let Some(last) = frames.len().checked_sub(1) else {
        return Vec::new();
    };
    (0..n)
        .map(|k| {
            let t = at(k).clamp(0.0, last as f32);
            let i = (t.floor() as usize).min(last.saturating_sub(1));
            match frames.get(i + 1) {
                Some(next) => lerp(&frames[i], next, t - i as f32),
                None => frames[i].clone(),
            }
        })
        .collect()
}
