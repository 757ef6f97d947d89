//! The motion's own clock (`AnalysisParams::tempo`, on by default): a dancer who repeats a
//! phrase slower moves every point slower by the same factor, so every threshold in seconds
//! or m/s (smoothing, shortest segment, rest speed) meets the slow copy at another place
//! than the original, and borderline cuts move. Cutting in a time that runs with the
//! body's activity — each second counted by how fast the body moves, against the
//! capture's usual pace — makes the two copies the same trajectory. Only which cuts there
//! are is decided on this clock; where each lies is then read off the real speed
//! (`segment::effector_cuts`), and segments, shapes and labels stay in real frames.

use glam::DVec3;

/// Seconds of smoothing of the body's activity: long against a stroke (the clock must not
/// bend inside one), short against a phrase.
const ACTIVITY_SIGMA_S: f64 = 0.5;
/// Ticks per second of the clock, whatever the capture's rate (a 30 frames/s capture is
/// read between its frames), so that the cuts do not depend on the frame rate.
pub const TICKS_HZ: f64 = 120.0;
/// The clock runs at most this many times faster or slower than real time.
const MOST: f64 = 2.0;

/// For each tick of the motion's clock (at [`TICKS_HZ`] or the capture's rate if higher),
/// its real frame (fractional), from the recorded effectors' trajectories `smoothed` at
/// σ = `sigma_s`; `rest` is the capture's rest speed ([`super::segment::capture_rest_speed`]:
/// a noisy tracker's jitter is no activity). `None` where the capture barely moves (nothing
/// to set a pace by).
pub fn clock(smoothed: &[&[DVec3]], rate: f64, rest: f64) -> Option<Vec<f64>> {
    let n = smoothed.first()?.len();
    if n < 3 || smoothed.iter().any(|t| t.len() != n) {
        return None;
    }
    let mut activity = vec![0.0; n];
    for t in smoothed {
        let v = super::smooth::speed(t, rate);
        for (a, s) in activity.iter_mut().zip(v) {
            *a += s / smoothed.len() as f64;
        }
    }
    let as_points: Vec<DVec3> = activity.iter().map(|&a| DVec3::new(a, 0.0, 0.0)).collect();
    let sa = ACTIVITY_SIGMA_S;
    let smooth: Vec<f64> = super::smooth::gaussian(&as_points, sa, rate)
        .iter()
        .map(|p| p.x)
        .collect();
    let mut moving: Vec<f64> = smooth.iter().copied().filter(|&a| a >= rest).collect();
    if moving.len() < n / 10 {
        return None;
    }
    let mid = moving.len() / 2;
    let pace = *moving.select_nth_unstable_by(mid, f64::total_cmp).1;
    // Rest keeps real time (a stillness is as long as it lasts); movement runs with its pace.
    let rate_of = |a: f64| {
        if a < rest {
            1.0
        } else {
            (a / pace).clamp(1.0 / MOST, MOST)
        }
    };
    let w: Vec<DVec3> = smooth
        .iter()
        .map(|&a| DVec3::new(rate_of(a), 0.0, 0.0))
        .collect();
    let w: Vec<f64> = super::smooth::gaussian(&w, sa / 2.0, rate)
        .iter()
        .map(|p| p.x)
        .collect();
    // u at each frame, in frames of the clock; then the frame at each whole u.
    let mut u = vec![0.0; n];
    for k in 1..n {
        u[k] = u[k - 1] + 0.5 * (w[k - 1] + w[k]);
    }
    let per_frame = TICKS_HZ.max(rate) / rate;
    let total = (u[n - 1] * per_frame).floor() as usize;
    let mut frames = Vec::with_capacity(total + 1);
    let mut k = 0;
    for j in 0..=total {
        let target = j as f64 / per_frame;
        while k + 1 < n - 1 && u[k + 1] < target {
            k += 1;
        }
        let span = (u[k + 1] - u[k]).max(1e-12);
        frames.push(k as f64 + ((target - u[k]) / span).clamp(0.0, 1.0));
    }
    if let Some(last) = frames.last_mut() {
        *last = (*last).min((n - 1) as f64);
    }
    Some(frames)
}

/// `traj` read at the clock's frames (linear between real frames).
pub fn on_clock(traj: &[DVec3], frames: &[f64]) -> Vec<DVec3> {
    frames
        .iter()
        .map(|&f| {
            let i = (f.floor() as usize).min(traj.len().saturating_sub(2));
            traj[i].lerp(traj[(i + 1).min(traj.len() - 1)], f - i as f64)
        })
        .collect()
}
