//! Synthesis and the humanoid's balance (SPEC §3 and the ZMP part of §4). This first part
//! computes what balance is judged by: the centre of mass, the zero moment point of the full
//! multi-body motion, the feet's contacts and the support polygon. No GPU, no files.

pub mod support;
pub mod zmp;

pub use support::{Contact, SupportPolygon};
pub use zmp::{ZmpFrame, ZmpTrack};
