//! SPEC §2.3: minimum segments. A movement's speed rises and falls; the cut points are the
//! speed minima (acceleration crossing zero from negative to positive). Noise makes many
//! shallow minima, so two guards remove cuts until every one is real: each cut must sit
//! well below the speed peaks on both sides (`min_speed_drop`), must separate movements
//! rather than rest (`rest_speed`), and no segment may be shorter than `min_segment_s`.
//! Stillness (speed under `rest_speed` for at least a minimum segment) is a segment of its
//! own, cut where the movement stops and where it starts again.

use super::params::AnalysisParams;

/// Frame indices where the trajectory is cut, including 0 and the last frame.
pub fn cut_points(speed: &[f64], rate: f64, p: &AnalysisParams) -> Vec<usize> {
    let n = speed.len();
    if n < 3 {
        return if n == 0 { vec![] } else { vec![0, n - 1] };
    }
    let min_len = (p.min_segment_s * rate).round().max(1.0) as usize;
    // Rest: runs below `rest_speed` lasting a minimum segment are segments of their own,
    // cut at both ends whatever the guards say.
    let mut forced = std::collections::BTreeSet::new();
    let mut resting = vec![false; n];
    let mut i = 0;
    while i < n {
        if speed[i] < p.rest_speed {
            let start = i;
            while i < n && speed[i] < p.rest_speed {
                i += 1;
            }
            if i - start >= min_len {
                for r in resting.iter_mut().take(i).skip(start) {
                    *r = true;
                }
                if start > 0 {
                    forced.insert(start);
                }
                if i < n {
                    forced.insert(i);
                }
            }
        } else {
            i += 1;
        }
    }
    let mut cuts: Vec<usize> = vec![0];
    for i in 1..n - 1 {
        let minimum = speed[i] < speed[i - 1] && speed[i] <= speed[i + 1];
        if (minimum && !resting[i]) || forced.contains(&i) {
            cuts.push(i);
        }
    }
    cuts.push(n - 1);
    cuts.dedup();
    let peak = |a: usize, b: usize| speed[a..=b].iter().copied().fold(0.0, f64::max);
    loop {
        // The weakest interior cut that breaks a guard, by how far it is from passing.
        // A cut bounding a too-short segment goes first, the least deep of them (the
        // highest speed) before the others; then by how far it is from passing.
        let mut worst: Option<(usize, (bool, f64))> = None;
        for k in 1..cuts.len() - 1 {
            let (a, c, b) = (cuts[k - 1], cuts[k], cuts[k + 1]);
            if forced.contains(&c) {
                continue;
            }
            // Next to a rest segment the rest side has no peak; judge by the moving side.
            let (pl, pr) = (peak(a, c), peak(c, b));
            let low = match (resting[(a + c) / 2], resting[(c + b) / 2]) {
                (true, false) => pr,
                (false, true) => pl,
                _ => pl.min(pr),
            };
            let v = speed[c];
            // Badness ≥ 0 when a guard fails; larger is worse.
            let drop_bad = v - (1.0 - p.min_speed_drop) * low;
            let rest_bad = p.rest_speed - low;
            let short = (c - a < min_len) || (b - c < min_len);
            let bad = (short, if short { v } else { drop_bad.max(rest_bad) });
            let fails = short || drop_bad > 0.0 || rest_bad > 0.0;
            let worse = |w: (bool, f64)| (bad.0 && !w.0) || (bad.0 == w.0 && bad.1 > w.1);
            if fails && worst.is_none_or(|(_, w)| worse(w)) {
                worst = Some((k, bad));
            }
        }
        match worst {
            Some((k, _)) => {
                cuts.remove(k);
            }
            None => break,
        }
    }
    // A too-short first or last segment joins its neighbour.
    if cuts.len() > 2 && cuts[1] - cuts[0] < min_len {
        cuts.remove(1);
    }
    if cuts.len() > 2 && cuts[cuts.len() - 1] - cuts[cuts.len() - 2] < min_len {
        let k = cuts.len() - 2;
        cuts.remove(k);
    }
    cuts
}

/// Segments `[start, end)` in frames from the cut points (the last one includes the end).
pub fn segments(cuts: &[usize]) -> Vec<(usize, usize)> {
    cuts.windows(2)
        .enumerate()
        .map(|(i, w)| (w[0], if i + 2 == cuts.len() { w[1] + 1 } else { w[1] }))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::cut_points;
    use crate::analysis::params::AnalysisParams;

    /// Piecewise-linear speeds through the given (frame, speed) corners.
    fn profile(corners: &[(usize, f64)]) -> Vec<f64> {
        let mut v = Vec::new();
        for w in corners.windows(2) {
            let ((a, x), (b, y)) = (w[0], w[1]);
            for f in a..b {
                v.push(x + (y - x) * (f - a) as f64 / (b - a) as f64);
            }
        }
        v.push(corners.last().unwrap().1);
        v
    }

    #[test]
    fn a_too_short_segment_loses_its_shallower_cut() {
        // 100 frames/s, shortest segment 20 frames. A deep minimum (0.2 m/s) at frame 100
        // and a shallow one (0.5 m/s) 10 frames later: the segment between them is too
        // short, and the cut to drop is the shallow one, whichever comes first.
        let v = profile(&[
            (0, 0.3),
            (50, 1.0),
            (100, 0.2),
            (105, 1.0),
            (110, 0.5),
            (150, 1.0),
            (199, 0.3),
        ]);
        let cuts = cut_points(&v, 100.0, &AnalysisParams::default());
        assert!(
            cuts.contains(&100),
            "the deep minimum was dropped: {cuts:?}"
        );
        assert!(
            !cuts.contains(&110),
            "the shallow minimum was kept: {cuts:?}"
        );
    }
}
