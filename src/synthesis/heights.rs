//! The waist heights the leg-task plan asks for, as paths in time: a need per frame
//! becomes a path that comes and goes without a jerk of its own.

/// Per frame the most of `need` within 0.1 s, smoothed over 0.05 s: a height change of the
/// waist that comes and goes without a jerk of its own (as the balance filter lowers it).
pub(super) fn spread(need: &[f32], rate: f32) -> Vec<f32> {
    highest(need, (0.1 * rate).round() as usize, rate, |_| 0.0)
}

/// The least path over `need` (per frame, metres) whose fall and rise bend by at most
/// `accel` (m/s²) between the frames it touches: each frame's need is the top of a
/// parabola, and the path is the highest of them, smoothed over 0.05 s. A path that drops
/// 0.2 m within 0.1 s (a push-off the plan rose for) accelerates the waist down faster
/// than gravity, and the ZMP of such a frame is metres from the feet.
pub(super) fn bounded(need: &[f32], accel: f32, rate: f32) -> Vec<f32> {
    let most = need.iter().copied().fold(0.0, f32::max);
    if most <= 0.0 {
        return vec![0.0; need.len()];
    }
    let span = ((2.0 * most / accel).sqrt() * rate).ceil() as usize;
    highest(need, span, rate, |t| 0.5 * accel * t * t)
}

/// Per frame the highest of the needs within `span` frames, each less `fall` of its
/// distance in time (s), and never below 0; smoothed by a Gaussian of 0.05 s.
fn highest(need: &[f32], span: usize, rate: f32, fall: impl Fn(f32) -> f32) -> Vec<f32> {
    let n = need.len();
    let held: Vec<glam::DVec3> = (0..n)
        .map(|f| {
            let lo = f.saturating_sub(span);
            let hi = (f + span + 1).min(n);
            let top = (lo..hi)
                .map(|g| need[g] - fall(f.abs_diff(g) as f32 / rate))
                .fold(0.0, f32::max);
            glam::DVec3::new(top as f64, 0.0, 0.0)
        })
        .collect();
    crate::analysis::smooth::gaussian(&held, 0.05, rate as f64)
        .into_iter()
        .map(|v| v.x as f32)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{bounded, spread};

    /// The most downward bend of a path (m/s²), from its second differences.
    fn most_downward(path: &[f32], rate: f32) -> f32 {
        path.windows(3)
            .map(|w| (w[0] - 2.0 * w[1] + w[2]) * rate * rate)
            .fold(0.0, f32::min)
    }

    #[test]
    fn a_bounded_rise_reaches_its_need_and_comes_down_no_faster_than_its_bound() {
        // 100 frames/s: the waist must be 0.2 m up for 0.1 s.
        let mut need = vec![0.0f32; 400];
        need[200..210].iter_mut().for_each(|x| *x = 0.2);
        let path = bounded(&need, 2.5, 100.0);
        assert!(
            path[200..210].iter().all(|&x| x > 0.19),
            "{:?}",
            &path[200..210]
        );
        let bend = most_downward(&path, 100.0);
        assert!(bend >= -2.5 * 1.02, "{bend}");
        // The spread alone (the most within 0.1 s, smoothed over 0.05 s) bends the same
        // rise down at several times gravity.
        let fast = most_downward(&spread(&need, 100.0), 100.0);
        assert!(fast < -15.0, "{fast}");
        assert!(bounded(&[0.0; 10], 2.5, 100.0).iter().all(|&x| x == 0.0));
    }
}
