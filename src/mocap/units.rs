//! Units and axes on load: captures arrive in metres, centimetres, millimetres, inches or the
//! CMU/ASF length unit, Y-up or Z-up. odori works in metres with Z up (SPEC §1); this module
//! decides the conversion from the data itself and records what it did.

use super::clip::{Axes, SkeletonClip};
use glam::Vec3;

/// Candidate length units: name, metres per unit.
pub const UNITS: [(&str, f64); 5] = [
    ("metres", 1.0),
    ("centimetres", 0.01),
    ("millimetres", 0.001),
    ("inches", 0.0254),
    ("CMU/ASF units (0.45 in⁻¹ × 2.54 cm ≈ 5.644 cm)", 0.056444),
];

/// The unit that makes a performer `height` file-units tall look most like a person
/// (1.0–2.3 m, nearest 1.7 m), or `None` when no unit does.
pub fn guess_unit(height: f64) -> Option<(&'static str, f64)> {
    UNITS
        .iter()
        .copied()
        .filter(|(_, m)| (1.0..=2.3).contains(&(height * m)))
        .min_by(|a, b| {
            let da = (height * a.1 - 1.7).abs();
            let db = (height * b.1 - 1.7).abs();
            da.total_cmp(&db)
        })
}

/// Sets the clip's unit and axes from its rest pose: the vertical axis is the one along which
/// the skeleton extends most from its root; the unit is the one that makes it human-sized.
pub fn normalise_skeleton(clip: &mut SkeletonClip) {
    // Rest pose in file units and axes.
    let mut rest = clip.clone();
    rest.frames = vec![vec![0.0; clip.channel_count()]];
    rest.to_metres = 1.0;
    rest.axes = Axes::z_up();
    let (pos, ends) = rest.positions(0);
    let all: Vec<Vec3> = pos
        .iter()
        .copied()
        .chain(ends.iter().flatten().copied())
        .collect();
    let lo = all
        .iter()
        .fold(Vec3::splat(f32::INFINITY), |a, p| a.min(*p));
    let hi = all
        .iter()
        .fold(Vec3::splat(f32::NEG_INFINITY), |a, p| a.max(*p));
    let ext = hi - lo;
    // BVH is Y-up by convention; accept Z-up when the skeleton is clearly taller along z
    // (a T-pose is wider along x than tall, so x never decides).
    let z_up = ext.z > 1.5 * ext.y;
    clip.axes = if z_up { Axes::z_up() } else { Axes::y_up() };
    let height = if z_up { ext.z } else { ext.y } as f64;
    clip.conversions.push(if z_up {
        "axes: Z up in the file (kept)".to_string()
    } else {
        "axes: Y up, facing +Z in the file → Z up, facing +X".to_string()
    });
    match guess_unit(height) {
        Some((name, m)) => {
            clip.to_metres = m;
            clip.conversions.push(format!(
                "units: {name} (rest-pose height {height:.3} file units = {:.2} m)",
                height * m
            ));
        }
        None => {
            clip.to_metres = 0.01;
            clip.warnings.push(format!(
                "rest-pose height {height:.3} file units fits no known unit; assuming centimetres"
            ));
            clip.conversions.push("units: centimetres (assumed)".into());
        }
    }
}
