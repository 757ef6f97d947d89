//! Supports other than the soles. A dancer kneels, puts a hand down, sits: the body then
//! stands on a knee or a hand as well as the feet, and a support polygon of soles alone
//! calls every such frame unbalanced (test_mocapbank kneels on its right knee for 6 s,
//! CMU 131_01 on its left, CMU 85_02 puts its right hand down). A knee or a hand whose
//! joint centre is within [`ON_FLOOR_M`] of the floor and slower than the contact speed
//! is on it, and its point joins the frame's polygon.

use super::support::SupportPolygon;
use crate::humanoid::{HumanoidError, Model, Motion};
use glam::DVec2;
use std::collections::BTreeMap;

/// A knee's or wrist's joint centre this close to the floor is on it (metres): a knee's
/// centre sits 4–5 cm above the floor it kneels on, a wrist's 2–5 cm above the palm's.
pub const ON_FLOOR_M: f32 = 0.06;

/// The points, by the name the report gives them.
const POINTS: [(&str, &str); 4] = [
    ("left knee", "left_knee_pitch"),
    ("right knee", "right_knee_pitch"),
    ("left hand", "left_wrist_roll"),
    ("right hand", "right_wrist_roll"),
];

/// Per frame, the floor points of the knees and hands that are on the floor; and per
/// point, in how many frames.
pub type OtherSupports = (Vec<Vec<DVec2>>, BTreeMap<String, usize>);

/// The knees and hands on the floor of `motion` (see [`OtherSupports`]).
pub fn other_supports(
    model: &Model,
    motion: &Motion,
    contact_speed: f32,
) -> Result<OtherSupports, HumanoidError> {
    let links: Vec<usize> = POINTS
        .iter()
        .map(|(_, l)| model.link_index(l))
        .collect::<Result<_, _>>()?;
    let at: Vec<Vec<glam::Vec3>> = motion
        .frames
        .iter()
        .map(|p| {
            let t = model.fk(p)?;
            Ok(links.iter().map(|&l| t.origin(l)).collect())
        })
        .collect::<Result<_, HumanoidError>>()?;
    let n = at.len();
    let rate = motion.frame_rate;
    let mut counts = BTreeMap::new();
    let mut out = vec![Vec::new(); n];
    for (k, (name, _)) in POINTS.iter().enumerate() {
        let mut frames = 0;
        for f in 0..n {
            let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
            let speed = if a == b {
                0.0
            } else {
                (at[b][k] - at[a][k]).length() * rate / (b - a) as f32
            };
            let p = at[f][k];
            if p.z < ON_FLOOR_M && speed < contact_speed {
                out[f].push(DVec2::new(p.x as f64, p.y as f64));
                frames += 1;
            }
        }
        if frames > 0 {
            counts.insert(name.to_string(), frames);
        }
    }
    Ok((out, counts))
}

/// Each frame's polygon grown by its other supports (a frame with no foot down but a knee
/// on the floor gets the knee's point).
pub fn add_supports(polygons: &mut [Option<SupportPolygon>], extra: &[Vec<DVec2>]) {
    for (q, e) in polygons.iter_mut().zip(extra) {
        if e.is_empty() {
            continue;
        }
        let mut pts = q.as_ref().map_or_else(Vec::new, |q| q.vertices.clone());
        pts.extend_from_slice(e);
        *q = Some(SupportPolygon::hull(&pts));
    }
}
