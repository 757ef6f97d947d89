//! Which way is up in a marker file. C3D leaves it to the lab: Vicon and Motion Analysis
//! labs record Z up, others Y up, and `POINT:X_SCREEN`/`Y_SCREEN` are display hints that
//! are often absent and sometimes wrong (c3d.org's `Dance.c3d` says +Z, its dancer stands
//! along +X). A wrong guess is not a small error: the humanoid lies on its back, every ZMP
//! is metres off, and analysis labels a lying body. So the file's own body decides — the
//! hips above the ankles — and the hint only breaks a tie when the markers name no legs.

use super::clip::MarkerClip;
use super::mapping::Landmark;
use super::marker_map::marker_landmarks;
use glam::Vec3;

/// The file's up axis: an axis index (0 = x, 1 = y, 2 = z) and its sign.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Up {
    pub axis: usize,
    pub positive: bool,
}

impl Up {
    pub const Z: Up = Up {
        axis: 2,
        positive: true,
    };

    fn name(self) -> String {
        format!(
            "{}{}",
            if self.positive { "+" } else { "−" },
            ["X", "Y", "Z"][self.axis]
        )
    }

    /// The proper rotation taking this axis to +Z (a quarter or half turn about a
    /// horizontal axis, so handedness is kept).
    pub fn to_z_up(self, p: Vec3) -> Vec3 {
        match (self.axis, self.positive) {
            (0, true) => Vec3::new(-p.z, p.y, p.x),
            (0, false) => Vec3::new(p.z, p.y, -p.x),
            (1, true) => Vec3::new(p.x, -p.z, p.y),
            (1, false) => Vec3::new(p.x, p.z, -p.y),
            (2, false) => Vec3::new(p.x, -p.y, -p.z),
            _ => p,
        }
    }
}

/// How the up axis was found, for the conversions list.
#[derive(Debug, Clone, PartialEq)]
pub enum Evidence {
    /// The mean direction from the ankles to the hips (its largest component's share).
    Legs(f32),
    /// The markers' tallest extent, signed by the file's `Y_SCREEN` where it names that
    /// axis.
    Extent,
    /// Nothing decided: the lab frame is kept.
    Kept,
}

/// The share of the legs' mean direction its largest component must have to decide.
const LEGS_DECIDE: f32 = 0.8;
/// The tallest extent must be this much larger than the next to decide without legs.
const EXTENT_DECIDE: f32 = 1.5;

/// The up axis of `clip` (points in metres, lab axes) and what decided it. `hint` is the
/// file's `Y_SCREEN` (e.g. "+Z"), if any.
pub fn find_up(clip: &MarkerClip, hint: Option<&str>) -> (Up, Evidence) {
    if let Some(d) = legs_direction(clip) {
        let a = d.abs();
        let axis = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let share = a[axis] / d.length().max(1e-9);
        if share >= LEGS_DECIDE {
            let up = Up {
                axis,
                positive: d[axis] > 0.0,
            };
            return (up, Evidence::Legs(share));
        }
    }
    let hinted = hint.and_then(parse_axis);
    if let Some(axis) = tallest(clip) {
        let positive = hinted.is_none_or(|h| h.axis != axis || h.positive);
        return (Up { axis, positive }, Evidence::Extent);
    }
    (Up::Z, Evidence::Kept)
}

/// Turns the clip so that Z is up, and says so in its conversions.
pub fn make_upright(clip: &mut MarkerClip, hint: Option<&str>) {
    let (up, evidence) = find_up(clip, hint);
    let why = match evidence {
        Evidence::Legs(share) => format!(
            "the hips lie above the ankles along {} ({:.0} % of their mean direction)",
            up.name(),
            share * 100.0
        ),
        Evidence::Extent => format!(
            "the markers extend most along {}{}",
            up.name(),
            hint.map_or(String::new(), |h| format!("; the file's Y_SCREEN says {h}"))
        ),
        Evidence::Kept => "no legs and no clearly tallest axis in the markers".into(),
    };
    if up == Up::Z {
        clip.conversions
            .push(format!("axes: Z up (C3D lab frame, kept: {why})"));
        return;
    }
    for row in &mut clip.frames {
        for p in row.iter_mut() {
            *p = up.to_z_up(*p);
        }
    }
    clip.conversions.push(format!(
        "axes: {} up in the file ({why}) → turned to Z up",
        up.name()
    ));
}

fn parse_axis(s: &str) -> Option<Up> {
    let s = s.trim();
    let (positive, rest) = match s.as_bytes().first()? {
        b'-' => (false, &s[1..]),
        b'+' => (true, &s[1..]),
        _ => (true, s),
    };
    let axis = match rest.trim().to_ascii_uppercase().as_str() {
        "X" => 0,
        "Y" => 1,
        "Z" => 2,
        _ => return None,
    };
    Some(Up { axis, positive })
}

/// The mean of (mid-hips − mid-ankles) over the frames, where the markers name the legs.
fn legs_direction(clip: &MarkerClip) -> Option<Vec3> {
    let track = marker_landmarks(clip, None).ok()?;
    let mut sum = Vec3::ZERO;
    for f in &track.frames {
        let at = |l: Landmark| f.get(&l).copied();
        let (Some(lh), Some(rh), Some(la), Some(ra)) = (
            at(Landmark::LeftHip),
            at(Landmark::RightHip),
            at(Landmark::LeftAnkle),
            at(Landmark::RightAnkle),
        ) else {
            continue;
        };
        let d = 0.5 * (lh + rh) - 0.5 * (la + ra);
        if d.is_finite() {
            sum += d.normalize_or_zero();
        }
    }
    (sum.length() > 0.0).then_some(sum)
}

/// The axis along which the measured markers extend most (median over frames), when it is
/// clearly the tallest.
fn tallest(clip: &MarkerClip) -> Option<usize> {
    let mut ext: [Vec<f32>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for (row, seen) in clip.frames.iter().zip(&clip.measured) {
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        let mut n = 0;
        for (p, _) in row.iter().zip(seen).filter(|(_, s)| **s) {
            lo = lo.min(*p);
            hi = hi.max(*p);
            n += 1;
        }
        if n >= 3 {
            for (a, e) in ext.iter_mut().enumerate() {
                e.push(hi[a] - lo[a]);
            }
        }
    }
    let median = |v: &mut Vec<f32>| {
        v.sort_by(f32::total_cmp);
        v.get(v.len() / 2).copied()
    };
    let m: Vec<f32> = ext.iter_mut().map(median).collect::<Option<_>>()?;
    let axis = (0..3).max_by(|&a, &b| m[a].total_cmp(&m[b]))?;
    let next = (0..3)
        .filter(|&a| a != axis)
        .map(|a| m[a])
        .fold(0.0f32, f32::max);
    (m[axis] > EXTENT_DECIDE * next).then_some(axis)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_turn_is_proper_and_takes_its_axis_to_z() {
        for axis in 0..3 {
            for positive in [true, false] {
                let up = Up { axis, positive };
                let mut v = Vec3::ZERO;
                v[axis] = if positive { 1.0 } else { -1.0 };
                assert!((up.to_z_up(v) - Vec3::Z).length() < 1e-6, "{up:?}");
                let (x, y) = (up.to_z_up(Vec3::X), up.to_z_up(Vec3::Y));
                assert!((x.cross(y) - up.to_z_up(Vec3::Z)).length() < 1e-6, "{up:?}");
            }
        }
    }

    fn clip(points: Vec<Vec3>) -> MarkerClip {
        let n = points.len();
        MarkerClip {
            source: "synthetic.c3d".into(),
            labels: (0..n).map(|i| format!("M{i}")).collect(),
            kinds: vec![super::super::PointKind::Marker; n],
            frame_rate: 100.0,
            frames: vec![points; 3],
            measured: vec![vec![true; n]; 3],
            gaps: Vec::new(),
            never_seen: Vec::new(),
            fill_method: "",
            residuals: None,
            conversions: Vec::new(),
            warnings: Vec::new(),
        }
    }

    #[test]
    fn without_named_legs_the_tallest_axis_decides_and_the_hint_signs_it() {
        // A column of unnamed markers 1.7 m along −Y, 0.3 m wide: −Y up where the file's
        // Y_SCREEN says so, +Y without it (a lab floor is the low side by convention).
        let pts: Vec<Vec3> = (0..10)
            .map(|i| Vec3::new(0.03 * i as f32, -0.17 * i as f32, 0.0))
            .collect();
        let c = clip(pts);
        assert_eq!(
            find_up(&c, Some("-Y")),
            (
                Up {
                    axis: 1,
                    positive: false
                },
                Evidence::Extent
            )
        );
        assert_eq!(
            find_up(&c, None).0,
            Up {
                axis: 1,
                positive: true
            }
        );
        // A cloud with no clearly tallest axis keeps the lab frame.
        let cube: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
            .collect();
        assert_eq!(find_up(&clip(cube), Some("+Y")), (Up::Z, Evidence::Kept));
    }

    #[test]
    fn screen_hints_parse() {
        assert_eq!(parse_axis("+Z"), Some(Up::Z));
        assert_eq!(
            parse_axis("-Y"),
            Some(Up {
                axis: 1,
                positive: false
            })
        );
        assert_eq!(parse_axis("Q"), None);
    }
}
