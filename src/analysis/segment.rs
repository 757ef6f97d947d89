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
        let mut worst: Option<(usize, f64)> = None;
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
            let bad = if short {
                f64::INFINITY - v
            } else {
                drop_bad.max(rest_bad)
            };
            let fails = short || drop_bad > 0.0 || rest_bad > 0.0;
            if fails && worst.is_none_or(|(_, w)| bad > w) {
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
