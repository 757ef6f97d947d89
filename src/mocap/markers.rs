//! Marker positions with gaps: how occluded samples are found, reported and filled. A gap is
//! never a zero: it is filled by linear interpolation between the last and next measured
//! samples of the same marker, and held at the nearest measured sample at the clip's ends.

use super::clip::{Gap, MarkerClip, PointKind};
use glam::Vec3;

/// The fill method, as `odori info` names it.
pub const FILL_METHOD: &str = "linear interpolation between measured neighbours; held at the ends";

/// Finds the gaps in `measured` (frames × markers) and fills `frames` in place.
pub fn fill_gaps(
    frames: &mut [Vec<Vec3>],
    measured: &[Vec<bool>],
    markers: usize,
) -> (Vec<Gap>, Vec<usize>) {
    let n = frames.len();
    let mut gaps = Vec::new();
    let mut never = Vec::new();
    for m in 0..markers {
        let seen: Vec<usize> = (0..n).filter(|&f| measured[f][m]).collect();
        if seen.is_empty() {
            never.push(m);
            continue;
        }
        let mut f = 0;
        while f < n {
            if measured[f][m] {
                f += 1;
                continue;
            }
            let start = f;
            while f < n && !measured[f][m] {
                f += 1;
            }
            gaps.push(Gap {
                marker: m,
                start,
                len: f - start,
            });
            let before = start.checked_sub(1).map(|b| frames[b][m]);
            let after = (f < n).then(|| frames[f][m]);
            for (k, slot) in (start..f).enumerate() {
                frames[slot][m] = match (before, after) {
                    (Some(a), Some(b)) => a.lerp(b, (k + 1) as f32 / (f - start + 1) as f32),
                    (Some(a), None) => a,
                    (None, Some(b)) => b,
                    (None, None) => unreachable!("the marker has measured samples"),
                };
            }
        }
    }
    (gaps, never)
}

/// Classifies labels: points that Vicon and other pipelines store as "points" but that are
/// model outputs (joint angles, forces, moments, powers) are not markers.
pub fn kind_of(label: &str, listed_outputs: &[String]) -> PointKind {
    let l = label.to_ascii_lowercase();
    let suffixes = [
        "angles", "angle", "force", "forces", "moment", "moments", "power", "powers", "grf",
    ];
    if listed_outputs.iter().any(|o| o.eq_ignore_ascii_case(label))
        || suffixes.iter().any(|s| l.ends_with(s))
    {
        PointKind::ModelOutput
    } else {
        PointKind::Marker
    }
}

/// How many frames at the clip's start and at its end have no measured marker at all
/// (leading, trailing). Gap filling holds every marker there, so they are a body frozen in
/// the nearest measured frame, not captured motion: a take whose markers all end 0.4 s
/// before its last frame (Motion Analysis' EVaRT walk) stops dead from walking speed, and
/// that stop throws its ZMP 657 mm out. A clip with no measured frame counts as leading.
pub fn unmeasured_ends(clip: &MarkerClip) -> (usize, usize) {
    let seen = |f: usize| {
        clip.measured[f]
            .iter()
            .zip(&clip.kinds)
            .any(|(&m, &k)| m && k == PointKind::Marker)
    };
    let n = clip.measured.len();
    let leading = (0..n).take_while(|&f| !seen(f)).count();
    let trailing = (leading..n).rev().take_while(|&f| !seen(f)).count();
    (leading, trailing)
}

/// Gap statistics for `odori info`: (gaps, filled samples, longest gap in frames).
pub fn gap_summary(clip: &MarkerClip) -> (usize, usize, usize) {
    let samples = clip.gaps.iter().map(|g| g.len).sum();
    let longest = clip.gaps.iter().map(|g| g.len).max().unwrap_or(0);
    (clip.gaps.len(), samples, longest)
}
