//! One heading for every stage: the turn about the vertical (radians, 0 = facing +x) of a
//! forward direction or of a body's forward axis. Analysis, synthesis and the stage all
//! measure "which way it faces" this way, so their angles agree.

use glam::{Quat, Vec3};

/// The turn about the vertical of direction `v` (its horizontal part).
pub fn of_direction(v: Vec3) -> f32 {
    v.y.atan2(v.x)
}

/// The turn about the vertical of orientation `q`'s forward (+x) axis.
pub fn of(q: Quat) -> f32 {
    of_direction(q * Vec3::X)
}
