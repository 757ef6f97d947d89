//! Gaussian smoothing with σ in seconds, so the same settings work at 30 and 200 frames/s.
//! The kernel is truncated at 3σ and the signal reflected at its ends (no edge droop), or
//! for what is differentiated twice, through them.

use glam::DVec3;

/// Smooths a trajectory sampled at `rate` frames/s.
pub fn gaussian(x: &[DVec3], sigma_s: f64, rate: f64) -> Vec<DVec3> {
    smoothed(x, sigma_s, rate, false)
}

/// As [`gaussian`], reflected through the end points rather than about them (beyond an end
/// the path goes on at the end's velocity): a clip that starts or stops mid-stride keeps
/// its speed to the last frame instead of braking to a halt in the smoothing, which
/// differentiated twice is a ZMP metres away (a walk cut at 60 frames/s: 2.3 m).
pub fn gaussian_through_ends(x: &[DVec3], sigma_s: f64, rate: f64) -> Vec<DVec3> {
    smoothed(x, sigma_s, rate, true)
}

fn smoothed(x: &[DVec3], sigma_s: f64, rate: f64, through: bool) -> Vec<DVec3> {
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
    let m = n as isize;
    // The sample at any index: reflected about the ends as often as needed (a kernel
    // longer than the signal), or through them (2·end − the mirrored sample).
    let at = |i: isize| -> DVec3 {
        let mut j = i;
        let mut offset = DVec3::ZERO;
        let mut sign = 1.0;
        loop {
            if j < 0 {
                if through {
                    offset += sign * 2.0 * x[0];
                    sign = -sign;
                }
                j = -j;
            } else if j >= m {
                if through {
                    offset += sign * 2.0 * x[n - 1];
                    sign = -sign;
                }
                j = 2 * (m - 1) - j;
            } else {
                return offset + sign * x[j as usize];
            }
        }
    };
    (0..m)
        .map(|i| {
            let mut s = DVec3::ZERO;
            for (k, wk) in w.iter().enumerate() {
                s += at(i + k as isize - half) * *wk;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_walk_keeps_its_speed_to_the_ends_when_smoothed_through_them() {
        // 1.2 m/s along x at 60 frames/s: a straight line, which no smoothing should bend.
        let x: Vec<DVec3> = (0..40)
            .map(|f| DVec3::new(1.2 * f as f64 / 60.0, 0.0, 0.9))
            .collect();
        let through = gaussian_through_ends(&x, 0.04, 60.0);
        for (a, b) in x.iter().zip(&through) {
            assert!((*a - *b).length() < 1e-9, "{a} → {b}");
        }
        // Reflected about the ends, the line bends towards a halt there.
        let about = gaussian(&x, 0.04, 60.0);
        assert!((about[0] - x[0]).length() > 1e-3);
    }
}
