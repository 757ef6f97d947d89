//! How a capture's still feet sit against its floor. The contact test calls a foot on the
//! floor when its lowest sole corner is within a few centimetres of it; a capture whose
//! floor does not hold its feet at one height (markers on a shoe, a floor that tilts across
//! the volume, a skeleton fitted with a few centimetres to spare) has feet that stand still
//! above that height, and the filter then judges a standing foot as in the air — CMU
//! 131_01 stands with its feet 0.86 m apart for a second, the ZMP between them, with the
//! left foot 33–52 mm above the floor. Counting such frames says when the contact height
//! is wrong for the capture, which no figure downstream can show.

use super::feet::{Feet, Side};
use crate::humanoid::{HumanoidError, Model, Motion};
use serde::Serialize;

/// A foot slower than this (m/s) is still: a standing foot, not one passing by.
pub(super) const STILL_SPEED: f32 = 0.1;
/// A still foot lower than this (metres) is near the floor: a foot held higher is a pose
/// (a passé, a knee lifted), not a foot the floor should hold.
const NEAR_FLOOR_M: f32 = 0.1;

/// Whether a foot whose lowest sole corner is `lowest` up and whose sole centre moves at
/// `speed` (m/s) is a still foot near the floor.
pub(super) fn still_near_floor(lowest: f32, speed: f32) -> bool {
    speed < STILL_SPEED && lowest < NEAR_FLOOR_M
}

/// The still feet near the floor, over both feet and every frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct StillFeet {
    /// Foot-frames (a frame counts once per foot) of a still foot near the floor.
    pub foot_frames: usize,
    /// Of those, how many stand higher than the contact height: the contact test calls
    /// them in the air.
    pub above_contact_height: usize,
    /// The highest of those feet's lowest sole corners (metres; 0 when there is none).
    pub highest_m: f64,
}

impl StillFeet {
    /// The share of the still feet that stand above the contact height.
    pub fn above_fraction(&self) -> f64 {
        self.above_contact_height as f64 / self.foot_frames.max(1) as f64
    }
}

/// Counts the still feet of `motion` near its floor (z = 0) and those above `contact_height`.
pub fn still_feet(
    model: &Model,
    motion: &Motion,
    contact_height: f32,
) -> Result<StillFeet, HumanoidError> {
    let feet = Feet::new(model)?;
    let t = model.fk_all(&motion.frames)?;
    let rate = motion.frame_rate;
    let mut out = StillFeet::default();
    for f in 1..t.len().saturating_sub(1) {
        for side in [Side::Left, Side::Right] {
            let moved = feet.sole_centre(&t[f + 1], side) - feet.sole_centre(&t[f - 1], side);
            let z = feet.lowest(&t[f], side);
            if !still_near_floor(z, moved.length() * rate / 2.0) {
                continue;
            }
            out.foot_frames += 1;
            if z >= contact_height {
                out.above_contact_height += 1;
                out.highest_m = out.highest_m.max(z as f64);
            }
        }
    }
    Ok(out)
}
