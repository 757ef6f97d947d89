//! Frames left outside whose ZMP stands over a foot the contact test calls in the air. The
//! test is a threshold on a foot's height and speed; a dancer's weight is not. A foot
//! sliding or pivoting on the floor (CMU 85_12 ends on a right foot gliding at 1 m/s with
//! the ZMP between it and the left), a heel strike turning about the heel, a still foot a
//! capture's floor holds 5 cm up (CMU 131_01): each bears weight the polygon does not count,
//! and the filter shifting the waist to drag the ZMP off it works against the capture's own
//! weight (131_01's waist goes its full 0.2 m and the ZMP stays). Counting those frames says
//! how much of a shortfall is the contact test's and how much the motion's, which the
//! fraction inside cannot say.

use super::feet::{Feet, Side};
use super::frames::FrameZmp;
use super::still::still_near_floor;
use super::support::{feet_corners, Contact};
use super::{SupportPolygon, SynthesisError};
use crate::humanoid::{Model, Motion};
use glam::DVec2;

/// A foot the contact test calls in the air although it is on the floor by its height (its
/// lowest corner within `contact_height`, moving faster than the contact speed) or still
/// just above it (as [`super::still`] counts still feet: slower than 0.1 m/s, under 10 cm).
pub fn called_in_the_air(
    lowest: f32,
    centre_speed: f32,
    contact_height: f32,
    touching: bool,
) -> bool {
    !touching && (lowest < contact_height || still_near_floor(lowest, centre_speed))
}

/// Per frame: whether its ZMP is outside its polygon but inside the polygon grown by the
/// feet [`called_in_the_air`] (false where it is inside, or unsupported, or no such foot).
pub fn over_feet_called_in_the_air(
    model: &Model,
    motion: &Motion,
    per_frame: &[FrameZmp],
    polygons: &[Option<SupportPolygon>],
    touching: &[Contact],
    contact_height: f32,
) -> Result<Vec<bool>, SynthesisError> {
    let feet = Feet::new(model)?;
    let n = motion.len();
    let rate = motion.frame_rate;
    let mut out = vec![false; n];
    for (f, flag) in out.iter_mut().enumerate() {
        let (Some(z), Some(Some(poly)), Some(c)) =
            (per_frame.get(f), polygons.get(f), touching.get(f))
        else {
            continue;
        };
        if z.outside_m.is_none_or(|d| d <= 0.0) {
            continue;
        }
        let t = model.fk(&motion.frames[f])?;
        let (lo, hi) = (f.saturating_sub(1), (f + 1).min(n - 1));
        let (before, after) = (model.fk(&motion.frames[lo])?, model.fk(&motion.frames[hi])?);
        let (left, right) = feet_corners(model, &t)?;
        let mut pts = poly.vertices.clone();
        for (side, corners) in [(Side::Left, &left), (Side::Right, &right)] {
            let moved = feet.sole_centre(&after, side) - feet.sole_centre(&before, side);
            let speed = moved.length() * rate / (hi - lo).max(1) as f32;
            if called_in_the_air(feet.lowest(&t, side), speed, contact_height, c.on(side)) {
                pts.extend(corners.iter().map(|p| DVec2::new(p.x as f64, p.y as f64)));
            }
        }
        if pts.len() > poly.vertices.len() {
            *flag = SupportPolygon::hull(&pts).signed_distance(z.zmp) <= 0.0;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::called_in_the_air;

    #[test]
    fn a_foot_on_the_floor_by_height_or_still_near_it_is_called_in_the_air_unless_touching() {
        // On the floor by height, gliding at 1 m/s.
        assert!(called_in_the_air(0.01, 1.0, 0.03, false));
        // Still, 5 cm up.
        assert!(called_in_the_air(0.05, 0.05, 0.03, false));
        // Already counted by the contact test.
        assert!(!called_in_the_air(0.01, 1.0, 0.03, true));
        // A swing foot 5 cm up and moving, and a still foot held 20 cm up (a passé).
        assert!(!called_in_the_air(0.05, 1.0, 0.03, false));
        assert!(!called_in_the_air(0.2, 0.0, 0.03, false));
    }
}
