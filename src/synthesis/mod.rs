//! Synthesis and the humanoid's balance (SPEC §3 and the ZMP part of §4): new dances joined
//! from the library's primitives, the centre of mass and zero moment point of the full
//! multi-body motion, the feet's contacts and support polygon, and the balance filter that
//! moves the waist so the ZMP stays inside. No GPU, no files: plain motions in and out.

pub mod balance;
pub mod belt;
pub mod clip;
pub mod compose;
mod error;
pub mod feet;
pub mod flat;
pub mod frames;
mod heights;
pub mod join;
pub mod kneel;
pub mod landing;
pub mod legtask;
mod params;
pub mod polish;
mod prepared;
/// The minimum-jerk profiles live below every stage that smooths with them (retargeting
/// spreads a joint jump with the same curve); here under their old name.
pub use crate::minjerk;
pub mod setdown;
pub mod stats;
mod steps;
pub mod still;
pub mod support;
pub mod touch;
pub mod unseen;
pub(crate) mod waist;
pub mod zmp;

pub use compose::{compose, parse_sequence, Composition};
pub use error::SynthesisError;
pub use feet::{Feet, Side};
pub use join::{ArmBlend, JoinParams};
pub use support::{Contact, SupportPolygon};
pub use zmp::{ZmpFrame, ZmpTrack};
