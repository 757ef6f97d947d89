//! A primitive of the library as a motion of its own: the averaged joint angles, and the
//! waist rebuilt from its motion relative to where the primitive starts (SPEC §2.7). It
//! starts at the origin facing +x; composition places it with a turn about the vertical and
//! a translation, which moves the whole body rigidly.

use super::SynthesisError;
use crate::analysis::library::Primitive;
use crate::humanoid::{Motion, Pose, DOF};
use glam::{Quat, Vec3};

/// A turn about the vertical then a translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    pub yaw: f32,
    pub translation: Vec3,
}

impl Placement {
    pub const IDENTITY: Placement = Placement {
        yaw: 0.0,
        translation: Vec3::ZERO,
    };

    pub fn rotation(&self) -> Quat {
        Quat::from_rotation_z(self.yaw)
    }

    /// The pose moved rigidly.
    pub fn apply(&self, pose: &Pose) -> Pose {
        let r = self.rotation();
        Pose {
            root_position: r * pose.root_position + self.translation,
            root_orientation: (r * pose.root_orientation).normalize(),
            angles: pose.angles.clone(),
        }
    }
}

/// The primitive's average as a motion starting at the origin, facing +x.
pub fn primitive_motion(p: &Primitive, library: &str) -> Result<Motion, SynthesisError> {
    let a = &p.average;
    let bad = |what: String| SynthesisError::BadPrimitive {
        name: p.name.clone(),
        library: library.into(),
        what,
    };
    let n = a.angles.len();
    if n == 0 {
        return Err(bad("its average has no frames".into()));
    }
    if a.root.len() != n || a.root_height.len() != n || a.root_tilt.len() != n {
        return Err(bad(format!(
            "{} frames of angles but {} of root, {} of root height, {} of root tilt",
            n,
            a.root.len(),
            a.root_height.len(),
            a.root_tilt.len()
        )));
    }
    if !(a.frame_rate.is_finite() && a.frame_rate > 0.0) {
        return Err(bad(format!("frame rate {}", a.frame_rate)));
    }
    let mut frames = Vec::with_capacity(n);
    for f in 0..n {
        if a.angles[f].len() != DOF {
            return Err(bad(format!(
                "frame {f} has {} angles, not {DOF}",
                a.angles[f].len()
            )));
        }
        let [fwd, left, _up, yaw] = a.root[f];
        let t = a.root_tilt[f];
        let values = a.angles[f]
            .iter()
            .chain(&a.root[f])
            .chain(&t)
            .chain(std::iter::once(&a.root_height[f]));
        if values.clone().any(|v| !v.is_finite()) {
            return Err(bad(format!("frame {f} has a value that is not a number")));
        }
        let tilt = Quat::from_xyzw(t[0] as f32, t[1] as f32, t[2] as f32, t[3] as f32);
        let tilt = if tilt.length() > 1e-6 {
            tilt.normalize()
        } else {
            Quat::IDENTITY
        };
        frames.push(Pose {
            root_position: Vec3::new(fwd as f32, left as f32, a.root_height[f] as f32),
            root_orientation: (Quat::from_rotation_z(yaw as f32) * tilt).normalize(),
            angles: a.angles[f].iter().map(|&x| x as f32).collect(),
        });
    }
    Ok(Motion {
        name: p.name.clone(),
        frame_rate: a.frame_rate as f32,
        frames,
    })
}
