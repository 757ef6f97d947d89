//! The waist heights the leg-task plan and the balance filter ask for, as paths in time: a
//! need per frame becomes a path that comes and goes without a jerk of its own.

/// Per frame the most of `need` within 0.1 s, smoothed over 0.05 s: a height change of the
/// waist that comes and goes without a jerk of its own (as the balance filter lowers it).
pub(super) fn spread(need: &[f32], rate: f32) -> Vec<f32> {
    highest(need, (0.1 * rate).round() as usize, rate, |_| 0.0)
}

/// The waist heights tried where a planted leg misses its foot, nearest first (metres). A
/// leg whose ankle is at its limit reaches a waist moved sideways only at another height: on
/// CMU 131_01 (held out) the right foot swings across the planted left at 3–5.8 m/s with
/// the left ankle at its limit, frames 320–326 took half or a quarter of each pass while
/// their neighbours took all of it, and the waist path's steps threw frames the input had
/// 40 mm out 588 mm out; 1–2 cm up, the leg reaches. Not the only way: a pirouette on the
/// ball of its foot keeps no pass with it, so the filter runs it as one more run.
const TRIED_M: [f32; 6] = [0.01, -0.01, 0.02, -0.02, 0.03, -0.03];

/// Per frame how far the waist must rise (positive) or come down for its planted legs to
/// reach their feet: where `search` marks a frame, the nearest height `reaches(frame,
/// height)` accepts (none where it reaches as it is or at no height tried); elsewhere what
/// `kept` had (a frame that reached last pass at the height it was given keeps it).
pub(super) fn to_reach<E: Send>(
    kept: &[f32],
    search: &[bool],
    reaches: impl Fn(usize, f32) -> Result<bool, E> + Sync,
) -> Result<Vec<f32>, E> {
    use rayon::prelude::*;
    (0..kept.len())
        .into_par_iter()
        .map(|f| {
            if !search[f] || reaches(f, 0.0)? {
                return Ok(if search[f] { 0.0 } else { kept[f] });
            }
            for dz in TRIED_M {
                if reaches(f, dz)? {
                    return Ok(dz);
                }
            }
            Ok(0.0)
        })
        .collect()
}

/// A signed height per frame as a path: each way [`spread`], the rise less the fall.
pub(super) fn spread_signed(need: &[f32], rate: f32) -> Vec<f32> {
    let up: Vec<f32> = need.iter().map(|d| d.max(0.0)).collect();
    let down: Vec<f32> = need.iter().map(|d| (-d).max(0.0)).collect();
    let (up, down) = (spread(&up, rate), spread(&down, rate));
    up.iter().zip(&down).map(|(u, d)| u - d).collect()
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
