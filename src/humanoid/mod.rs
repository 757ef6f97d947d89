//! The 31-DOF humanoid (SPEC §4): its joint table, its glTF model, forward kinematics from
//! (root pose, 31 angles) to link transforms, and joint limits. Every stage that ends in
//! pictures or a robot passes through here, so this module is plain Rust and glam only:
//! it must never touch the GPU, a window or the file system beyond reading its model.

pub mod body_file;
pub mod choreonoid;
pub mod continuity;
pub mod dance;
pub mod design;
mod error;
pub mod export;
pub mod fk;
pub mod geometry;
pub mod gltf_anim;
pub mod gltf_gen;
pub mod heading;
pub mod ik;
mod limb;
pub mod mirror;
mod model;
mod motion;
pub mod retarget;
mod retargeter;

pub use error::HumanoidError;
pub use fk::LinkTransforms;
pub use model::{builtin_files, EndEffector, Joint, Link, Model};
pub use motion::{retime_frames, Motion, Pose, START_JUMP};

/// Degrees of freedom of the humanoid on top of its free-floating root.
pub const DOF: usize = 31;
