//! Where a robot's sole really bears weight. The filter's support polygon counts the whole
//! sole of a foot in contact, which is what a robot has once its soles are flat on the
//! floor; a human's foot rolls over its heel at a heel strike, over its toes in a push-off
//! or a relevé, and a rigid sole copying that angle touches the floor on one edge only.
//! This measures the ZMP against the corners that touch, so the report says how much of a
//! motion asks the robot to balance on an edge — the part a position-controlled robot
//! can only follow by tipping its whole body, which the simulation then shows as a fall.

use super::kneel::{add_supports, other_supports};
use super::support::{feet_corners, soles_polygon, Contact, SupportPolygon};
use super::SynthesisError;
use crate::humanoid::{Model, Motion};
use glam::{DVec2, Vec3};

/// A sole corner bears weight when it is no higher than this above its foot's lowest
/// corner (metres): 2.3° of pitch over the humanoid's 25 cm sole, 6° of roll over its 9 cm.
pub const SOLE_TOUCH_M: f32 = 0.01;

/// The hull of the sole corners that touch (within [`SOLE_TOUCH_M`] of their foot's lowest
/// corner) of the feet in contact.
pub fn touching_polygon(contact: Contact, left: &[Vec3], right: &[Vec3]) -> SupportPolygon {
    soles_polygon(contact, left, right, SOLE_TOUCH_M)
}

/// Of the frames `supported` marks, the fraction whose ZMP lies inside the touching soles'
/// polygon (knees and hands on the floor included), and the furthest one outside (metres).
pub fn inside_touching(
    model: &Model,
    motion: &Motion,
    contacts: &[Contact],
    supported: &[bool],
    zmp: &[DVec2],
    contact_speed: f32,
) -> Result<(f64, f64), SynthesisError> {
    let mut polygons = Vec::with_capacity(motion.len());
    for ((pose, &c), &s) in motion.frames.iter().zip(contacts).zip(supported) {
        polygons.push(if s && (c.left || c.right) {
            let (l, r) = feet_corners(model, &model.fk(pose)?)?;
            Some(touching_polygon(c, &l, &r))
        } else {
            None
        });
    }
    let (extra, _) = other_supports(model, motion, contact_speed)?;
    for ((q, e), &s) in polygons.iter_mut().zip(&extra).zip(supported) {
        if s {
            add_supports(std::slice::from_mut(q), std::slice::from_ref(e));
        }
    }
    let (mut n, mut inside, mut worst) = (0usize, 0usize, 0.0f64);
    for ((q, &s), &p) in polygons.iter().zip(supported).zip(zmp) {
        if !s {
            continue;
        }
        n += 1;
        let d = q.as_ref().map_or(f64::INFINITY, |q| q.signed_distance(p));
        if d <= 0.0 {
            inside += 1;
        } else if d.is_finite() {
            worst = worst.max(d);
        }
    }
    Ok((inside as f64 / n.max(1) as f64, worst))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 25 × 9 cm sole, pitched `deg` heel up about its toe edge (x = 0.2 forward).
    fn sole(deg: f32) -> Vec<Vec3> {
        let (s, c) = deg.to_radians().sin_cos();
        [(-0.05, -0.045), (0.2, -0.045), (0.2, 0.045), (-0.05, 0.045)]
            .iter()
            .map(|&(x, y)| Vec3::new(0.2 + (x - 0.2) * c, y, (0.2 - x) * s))
            .collect()
    }

    #[test]
    fn a_raised_heel_is_not_support_and_a_flat_sole_is() {
        let on = Contact {
            left: true,
            right: false,
        };
        let heel = DVec2::new(0.0, 0.0);
        let flat = touching_polygon(on, &sole(0.0), &[]);
        assert_eq!(flat.vertices.len(), 4);
        assert!(flat.signed_distance(heel) < 0.0);
        // 1° of pitch lifts the heel 4 mm: still flat enough.
        assert!(touching_polygon(on, &sole(1.0), &[]).signed_distance(heel) < 0.0);
        // 10° lifts it 43 mm: the foot stands on its toe edge, 0.2 m from the point.
        let up = touching_polygon(on, &sole(10.0), &[]);
        assert_eq!(up.vertices.len(), 2);
        assert!(
            (up.signed_distance(heel) - 0.2).abs() < 1e-3,
            "{}",
            up.signed_distance(heel)
        );
        // The whole sole's polygon, as the filter counts it, still holds the point.
        let whole = SupportPolygon::hull(
            &sole(10.0)
                .iter()
                .map(|p| DVec2::new(p.x as f64, p.y as f64))
                .collect::<Vec<_>>(),
        );
        assert!(whole.signed_distance(heel) < 0.0);
    }
}
