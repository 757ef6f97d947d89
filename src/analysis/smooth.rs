//! Gaussian smoothing with σ in seconds, so the same settings work at 30 and 200 frames/s.
//! The kernel is truncated at 3σ and the signal reflected at its ends (no edge droop).

use glam::DVec3;

/// Smooths a trajectory sampled at `rate` frames/s.
pub fn gaussian(x: &[DVec3], sigma_s: f64, rate: f64) -> Vec<DVec3> {
    let n = x.len();
    let sigma = sigma_s * rate;
    if n < 2 || sigma < 0.3 {
        return x.to_vec();
    }
    let half = (3.0 * sigma).ceil() as isize;
    let w: Vec<f64> = (-half..=half)
        .map(|k| (-(k * k) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let total: f64 = w.iter().sum();
    let reflect = |i: isize| -> usize {
        let m = n as isize;
        let mut j = i;
        // Reflect about the ends as often as needed (a kernel longer than the signal).
        loop {
            if j < 0 {
                j = -j;
            } else if j >= m {
                j = 2 * (m - 1) - j;
            } else {
                return j as usize;
            }
        }
    };
    (0..n as isize)
        .map(|i| {
            let mut s = DVec3::ZERO;
            for (k, wk) in w.iter().enumerate() {
                s += x[reflect(i + k as isize - half)] * *wk;
            }
            s / total
        })
        .collect()
}

/// Speed (m/s) by central differences (one-sided at the ends).
pub fn speed(x: &[DVec3], rate: f64) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            if a == b {
                0.0
            } else {
                (x[b] - x[a]).length() * rate / (b - a) as f64
            }
        })
        .collect()
}
