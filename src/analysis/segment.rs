//! SPEC §2.3: minimum segments. A movement's speed rises and falls; the cut points are the
//! speed minima (acceleration crossing zero from negative to positive). Noise makes many
//! shallow minima, so two guards remove cuts until every one is real: each cut must sit
//! well below the speed peaks on both sides (`min_speed_drop`), must separate movements
//! rather than rest (`rest_speed`), and no segment may be shorter than `min_segment_s`.
//! Stillness (speed under `rest_speed` for at least a minimum segment) is a segment of its
//! own, cut where the movement stops and where it starts again.

use super::params::AnalysisParams;
use glam::DVec3;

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

/// One effector's trajectory as the cuts see it.
pub struct Trace {
    /// The smoothed trajectory's speed, m/s.
    pub speed: Vec<f64>,
    /// [`cut_points`] of that speed, at the capture's rest speed ([`capture_rest_speed`]).
    pub cuts: Vec<usize>,
}

/// Speed and cuts of one effector's trajectory, `smooth` already smoothed with σ =
/// `sigma_s`, at rest speed `rest`.
pub fn trace(smooth: &[DVec3], rate: f64, p: &AnalysisParams, rest: f64) -> Trace {
    let speed = super::smooth::speed(smooth, rate);
    let at_rest = AnalysisParams {
        rest_speed: rest,
        ..p.clone()
    };
    let cuts = cut_points(&speed, rate, &at_rest);
    Trace { speed, cuts }
}

/// One minimum segment of one effector: frames `[start, end)`, and whether it is still.
pub struct Cut {
    pub effector: usize,
    pub start: usize,
    pub end: usize,
    pub still: bool,
}

/// How far (seconds) a cut found on the motion's clock may move to the slowest real frame.
const SNAP_S: f64 = 0.08;

/// Every recorded effector's minimum segments (in real frames), and each effector's
/// smoothed trajectory (for the segments' shapes; empty where not recorded): the rest speed
/// is the capture's ([`capture_rest_speed`]), and with `tempo` the cuts are found on the
/// motion's own clock ([`super::tempo`]).
pub fn effector_cuts(
    body: &[Vec<DVec3>; 4],
    recorded: [bool; 4],
    rate: f64,
    p: &AnalysisParams,
) -> (Vec<Cut>, Vec<Vec<DVec3>>) {
    let own: Vec<&[DVec3]> = (0..4)
        .filter(|&k| recorded[k])
        .map(|k| body[k].as_slice())
        .collect();
    let rest = capture_rest_speed(&own, rate, p);
    let smooth: Vec<Vec<DVec3>> = (0..4)
        .map(|k| match recorded[k] {
            true => super::smooth::gaussian(&body[k], p.sigma_s, rate),
            false => Vec::new(),
        })
        .collect();
    let clock = if p.tempo {
        let smoothed: Vec<&[DVec3]> = (0..4)
            .filter(|&k| recorded[k])
            .map(|k| smooth[k].as_slice())
            .collect();
        super::tempo::clock(&smoothed, rate, rest)
    } else {
        None
    };
    let mut cuts = Vec::new();
    for (k, traj) in body.iter().enumerate() {
        if !recorded[k] {
            continue;
        }
        let (t, frame_of): (Trace, Box<dyn Fn(usize) -> usize>) = match &clock {
            Some(frames) => {
                let n = traj.len();
                let last = frames.len() - 1;
                let map = move |j: usize| -> usize {
                    if j >= last {
                        n
                    } else {
                        frames[j].round() as usize
                    }
                };
                // Read on the clock, then smoothed there.
                let ticks = super::tempo::TICKS_HZ.max(rate);
                let on_clock = super::tempo::on_clock(traj, frames);
                let smooth = super::smooth::gaussian(&on_clock, p.sigma_s, ticks);
                (trace(&smooth, ticks, p, rest), Box::new(map))
            }
            None => (trace(&smooth[k], rate, p, rest), Box::new(|j| j)),
        };
        // The clock decides which cuts there are; real time places them. Mapped back, a cut
        // found on the clock lies off the real speed's minimum (the warp moves a minimum
        // towards where the clock runs faster) or off its crossing of the rest speed (where
        // the clock runs fast, its rest speed is a higher real speed): up to 8 frames at 120
        // frames/s on the synthetic captures, whose boundary F1 fell from 0.99 to 0.92.
        let real_speed = match clock.is_some() {
            true => super::smooth::speed(&smooth[k], rate),
            false => Vec::new(),
        };
        let reach = (SNAP_S * rate).round() as usize;
        let spans = segments(&t.cuts);
        let still: Vec<bool> = spans
            .iter()
            .map(|&(a, b)| t.speed[a..b].iter().all(|&v| v < rest))
            .collect();
        let mut start = 0;
        for (i, &(_, b)) in spans.iter().enumerate() {
            let end = if b >= t.speed.len() {
                traj.len()
            } else if real_speed.is_empty() {
                frame_of(b)
            } else {
                let f = frame_of(b).min(real_speed.len() - 1);
                let window =
                    f.saturating_sub(reach).max(start + 1)..=(f + reach).min(real_speed.len() - 1);
                let between_moves = !still[i] && still.get(i + 1) == Some(&false);
                placed_in_real_time(&real_speed, f, window, between_moves, rest)
            };
            if end <= start {
                continue;
            }
            cuts.push(Cut {
                effector: k,
                start,
                end,
                still: still[i],
            });
            start = end;
        }
    }
    (cuts, smooth)
}

/// Where in real time a cut found on the motion's clock at real frame `f` lies, within
/// `window`: between two movements at the slowest frame, at the edge of a rest where the
/// real speed crosses the rest speed (nearest `f`); `f` where the window has neither.
fn placed_in_real_time(
    real_speed: &[f64],
    f: usize,
    window: std::ops::RangeInclusive<usize>,
    between_moves: bool,
    rest: f64,
) -> usize {
    if between_moves {
        window
            .min_by(|&i, &j| real_speed[i].total_cmp(&real_speed[j]))
            .unwrap_or(f)
    } else {
        let (lo, hi) = (*window.start(), *window.end());
        (lo.max(1)..=hi)
            .filter(|&j| (real_speed[j - 1] < rest) != (real_speed[j] < rest))
            .min_by_key(|&j| j.abs_diff(f))
            .unwrap_or(f)
    }
}

/// The rest speed a capture is cut with: `rest_speed`, or the capture's own jitter
/// ([`jitter_speed`], the worst of its effectors) where that is higher — a still point of
/// a noisy tracker would otherwise cross the rest speed now and then, and its stillness be
/// cut into pieces. A clean capture keeps `rest_speed`: odori's real files have jitter of
/// 0.000–0.013 m/s at σ = 0.06 s (0.054 for the pirouette resampled to 30 frames/s, whose
/// fast spin passes for some jitter there); the synthetic captures' joint noise of 0.01 rad
/// gives 0.055, of 0.04 rad 0.22. One value for the whole capture, so a mirrored repeat's
/// other hand is cut by the same rule.
pub fn capture_rest_speed(trajectories: &[&[DVec3]], rate: f64, p: &AnalysisParams) -> f64 {
    trajectories
        .iter()
        .map(|t| jitter_speed(t, rate, p.sigma_s))
        .fold(p.rest_speed, f64::max)
}

/// The speed (m/s) that a still point's jitter reaches in 1 frame of 10 000 after the
/// smoothing of σ = `sigma_s`: the floor under which no rest speed can mean rest. The
/// jitter is estimated from the raw trajectory's sixth differences (their median): white
/// noise is uncorrelated from frame to frame, while motion's sixth difference is its sixth
/// derivative times dt⁶, small even at 30 frames/s (a second difference takes a
/// pirouette's centripetal acceleration at 30 frames/s for 0.2 m/s of jitter, a fourth
/// still for 0.1 m/s). White noise of σₙ per
/// axis gives a smoothed speed of σₙ · rate / √(4√π σ³) per axis (σ in frames), and the
/// 99.99th percentile of the length of three such axes is 4.93 times that.
pub fn jitter_speed(traj: &[DVec3], rate: f64, sigma_s: f64) -> f64 {
    if traj.len() < 7 {
        return 0.0;
    }
    const C: [f64; 7] = [1.0, -6.0, 15.0, -20.0, 15.0, -6.0, 1.0];
    let mut d6: Vec<f64> = traj
        .windows(7)
        .map(|w| w.iter().zip(C).map(|(x, c)| *x * c).sum::<DVec3>().length())
        .collect();
    let mid = d6.len() / 2;
    let median = *d6.select_nth_unstable_by(mid, f64::total_cmp).1;
    // A sixth difference of white noise has σₙ·√924 per axis (924 = ΣC²); the median
    // length of three such axes is 1.538 of that.
    let sigma_n = median / (1.538 * 924f64.sqrt());
    let sigma_f = (sigma_s * rate).max(0.5);
    let per_axis = sigma_n * rate / (4.0 * std::f64::consts::PI.sqrt() * sigma_f.powi(3)).sqrt();
    4.93 * per_axis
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
    use super::{cut_points, jitter_speed};
    use glam::DVec3;

    /// A deterministic stand-in for Gaussian noise of σ = 1 (the sum of 12 uniforms − 6).
    fn noise(state: &mut u64) -> f64 {
        (0..12)
            .map(|_| {
                *state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (*state >> 11) as f64 / (1u64 << 53) as f64
            })
            .sum::<f64>()
            - 6.0
    }

    #[test]
    fn the_jitter_is_measured_from_the_noise_not_the_motion() {
        // A hand circling at 4 m/s (radius 0.3 m: 53 m/s² towards the centre), 3 s.
        let circle = |rate: f64, n_mm: f64| -> Vec<DVec3> {
            let mut st = 7;
            (0..(3.0 * rate) as usize)
                .map(|k| {
                    let a = 4.0 / 0.3 * k as f64 / rate;
                    let jitter = DVec3::new(noise(&mut st), noise(&mut st), noise(&mut st));
                    DVec3::new(0.3 * a.cos(), 0.3 * a.sin(), 1.0) + jitter * n_mm / 1000.0
                })
                .collect()
        };
        // Clean at 30 and at 120 frames/s: the motion passes for almost no jitter.
        assert!(jitter_speed(&circle(30.0, 0.0), 30.0, 0.06) < 0.03);
        assert!(jitter_speed(&circle(120.0, 0.0), 120.0, 0.06) < 0.001);
        // 5 mm of noise at 120 frames/s: σₙ · rate / √(4√π σ³) · 4.93 with σ = 7.2 frames.
        let expected =
            0.005 * 120.0 / (4.0 * std::f64::consts::PI.sqrt() * 7.2f64.powi(3)).sqrt() * 4.93;
        let got = jitter_speed(&circle(120.0, 5.0), 120.0, 0.06);
        assert!(
            (got / expected - 1.0).abs() < 0.1,
            "{got} m/s, expected {expected}"
        );
    }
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
