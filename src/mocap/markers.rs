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

/// Removes the frames [`unmeasured_ends`] finds from the clip (its gaps clipped and
/// renumbered with it) and says how many went from each end. What no camera saw is not
/// motion: everything odori computes from a take (its primitives, its ZMP, what a robot is
/// handed) is of the frames some marker was measured in. A clip with no measured frame is
/// left as it is, for the reader's own message.
pub fn cut_unmeasured_ends(clip: &mut MarkerClip) -> (usize, usize) {
    let n = clip.frames.len();
    let (lead, trail) = unmeasured_ends(clip);
    if lead == n || lead + trail == 0 {
        return (0, 0);
    }
    cut_ends(clip, lead, trail);
    (lead, trail)
}

/// The frames at a take's ends in which one of the markers a motion is made of is held by
/// gap filling: before its first measured sample, after its last one.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct HeldEnds {
    pub leading: usize,
    pub trailing: usize,
    /// The markers held at the start (measured first after frame 0) and at the end, by
    /// label, latest first measured (earliest last measured) first.
    pub leading_markers: Vec<String>,
    pub trailing_markers: Vec<String>,
}

/// Where each of the markers `used` (indices into the clip) is held at the take's ends: a
/// marker lost before the take ends is held at its last position by gap filling, so the
/// body part it places stands still while the rest goes on (Motion Analysis' EVaRT walk:
/// its left toe, heel and ankle markers are lost 28, 26 and 13 frames before the end, and
/// the left foot "lands" there on a heel marker frozen mid-swing). None when no frame has
/// every such marker measured before and after it.
pub fn held_ends(clip: &MarkerClip, used: &[usize]) -> HeldEnds {
    let n = clip.measured.len();
    let mut first: Vec<(usize, usize)> = Vec::new();
    let mut last: Vec<(usize, usize)> = Vec::new();
    for &m in used {
        let seen = |f: &usize| clip.measured[*f].get(m).copied().unwrap_or(false);
        let (Some(a), Some(b)) = ((0..n).find(seen), (0..n).rev().find(seen)) else {
            continue;
        };
        first.push((a, m));
        last.push((b, m));
    }
    let leading = first.iter().map(|x| x.0).max().unwrap_or(0);
    let trailing = last.iter().map(|x| n - 1 - x.0).max().unwrap_or(0);
    if leading + trailing >= n {
        return HeldEnds::default();
    }
    first.sort_by_key(|x| std::cmp::Reverse(x.0));
    last.sort_by_key(|x| x.0);
    let names = |v: &[(usize, usize)], held: &dyn Fn(usize) -> bool| -> Vec<String> {
        v.iter()
            .filter(|x| held(x.0))
            .map(|x| clip.labels[x.1].clone())
            .collect()
    };
    HeldEnds {
        leading,
        trailing,
        leading_markers: names(&first, &|f| f > 0),
        trailing_markers: names(&last, &|f| f < n - 1),
    }
}

/// Removes the frames [`held_ends`] finds for the markers `used` from the clip, as
/// [`cut_unmeasured_ends`] does the frames no marker was measured in: a marker held still
/// is no more the performer's motion than a frame held still.
pub fn cut_held_ends(clip: &mut MarkerClip, used: &[usize]) -> HeldEnds {
    let held = held_ends(clip, used);
    if held.leading + held.trailing > 0 {
        cut_ends(clip, held.leading, held.trailing);
    }
    held
}

/// Removes the first `lead` and last `trail` frames (fewer than all), its gaps clipped and
/// renumbered with them.
fn cut_ends(clip: &mut MarkerClip, lead: usize, trail: usize) {
    let n = clip.frames.len();
    let keep = lead..n - trail;
    clip.frames.truncate(keep.end);
    clip.frames.drain(..lead);
    clip.measured.truncate(keep.end);
    clip.measured.drain(..lead);
    clip.gaps = clip
        .gaps
        .iter()
        .filter_map(|g| {
            let start = g.start.max(keep.start);
            let end = (g.start + g.len).min(keep.end);
            (end > start).then(|| Gap {
                marker: g.marker,
                start: start - lead,
                len: end - start,
            })
        })
        .collect();
}

/// Gap statistics for `odori info`: (gaps, filled samples, longest gap in frames).
pub fn gap_summary(clip: &MarkerClip) -> (usize, usize, usize) {
    let samples = clip.gaps.iter().map(|g| g.len).sum();
    let longest = clip.gaps.iter().map(|g| g.len).max().unwrap_or(0);
    (clip.gaps.len(), samples, longest)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two markers, `seen[f]` saying which are measured in frame f; the clip as the reader
    /// makes it (gaps found and filled).
    fn clip(seen: &[[bool; 2]]) -> MarkerClip {
        let measured: Vec<Vec<bool>> = seen.iter().map(|s| s.to_vec()).collect();
        let mut frames: Vec<Vec<Vec3>> = (0..seen.len())
            .map(|f| vec![Vec3::splat(f as f32), Vec3::splat(-(f as f32))])
            .collect();
        let (gaps, never_seen) = fill_gaps(&mut frames, &measured, 2);
        MarkerClip {
            source: "synthetic.c3d".into(),
            labels: vec!["A".into(), "B".into()],
            kinds: vec![PointKind::Marker; 2],
            frame_rate: 100.0,
            frames,
            measured,
            gaps,
            never_seen,
            fill_method: FILL_METHOD,
            residuals: None,
            conversions: Vec::new(),
            warnings: Vec::new(),
        }
    }

    #[test]
    fn a_takes_unmeasured_ends_are_cut_and_its_gaps_clipped_with_them() {
        // Frames 0–1 and 7–9 have no measured marker; A is also missing in frames 5–9
        // (a gap running into the cut end), B in 0–2 (a gap starting in the cut start).
        let (t, f) = (true, false);
        let seen = [
            [f, f],
            [f, f],
            [t, f],
            [t, t],
            [t, t],
            [f, t],
            [f, t],
            [f, f],
            [f, f],
            [f, f],
        ];
        let mut c = clip(&seen);
        let before = c.frames.clone();
        assert_eq!(cut_unmeasured_ends(&mut c), (2, 3));
        assert_eq!(c.frames, before[2..7].to_vec());
        assert_eq!(c.measured.len(), 5);
        assert!(c.measured[0][0] && !c.measured[0][1]);
        assert!(c.measured[4][1] && !c.measured[4][0]);
        let mut gaps: Vec<(usize, usize, usize)> =
            c.gaps.iter().map(|g| (g.marker, g.start, g.len)).collect();
        gaps.sort();
        assert_eq!(gaps, vec![(0, 3, 2), (1, 0, 1)]);
        assert_eq!(unmeasured_ends(&c), (0, 0));
        // Nothing more to cut; a take measured throughout and one never measured are
        // left as they are.
        assert_eq!(cut_unmeasured_ends(&mut c), (0, 0));
        let mut whole = clip(&[[t, t]; 4]);
        assert_eq!(cut_unmeasured_ends(&mut whole), (0, 0));
        assert_eq!(whole.frames.len(), 4);
        let mut blind = clip(&[[f, f]; 4]);
        assert_eq!(cut_unmeasured_ends(&mut blind), (0, 0));
        assert_eq!(blind.frames.len(), 4);
    }

    #[test]
    fn the_frames_a_used_marker_is_held_in_at_the_ends_are_cut_and_an_unused_one_is_ignored() {
        // A is first measured in frame 1 and last in 6 (of 10); B throughout but frame 8.
        let (t, f) = (true, false);
        let mut seen = [[t, t]; 10];
        seen[0][0] = f;
        for s in &mut seen[7..] {
            s[0] = f;
        }
        seen[8][1] = f;
        let mut c = clip(&seen);
        let both = held_ends(&c, &[0, 1]);
        assert_eq!((both.leading, both.trailing), (1, 3));
        assert_eq!(
            (both.leading_markers, both.trailing_markers),
            (vec!["A".to_string()], vec!["A".to_string()])
        );
        // B alone is measured at both ends (its gap in frame 8 is between measured samples).
        assert_eq!(held_ends(&c, &[1]), HeldEnds::default());
        let before = c.frames.clone();
        let cut = cut_held_ends(&mut c, &[0, 1]);
        assert_eq!((cut.leading, cut.trailing), (1, 3));
        assert_eq!(c.frames, before[1..7].to_vec());
        assert_eq!(held_ends(&c, &[0, 1]), HeldEnds::default());
        // Never measured together: nothing is cut.
        let apart = clip(&[[t, f], [t, f], [f, t], [f, t]]);
        assert_eq!(held_ends(&apart, &[0, 1]), HeldEnds::default());
    }
}
