//! SPEC §2.7, last step: a primitive's occurrences are averaged in space and time. Each
//! occurrence is aligned to a reference occurrence (the medoid: the one closest to all
//! others) by the same DTW as the labelling, then every reference frame takes the mean of
//! the samples matched to it — effector trajectories, joint angles and the waist's motion
//! relative to where the occurrence began.
//!
//! A DTW path is a staircase: where the key effector is still (a foot in stance) many
//! frames of one occurrence match one reference frame, and values that are *not* still
//! there (the waist travelling) would be averaged from different moments and jump between
//! frames. So each path becomes a time map — the mean matched frame per reference frame,
//! smoothed with a Gaussian of `warp_sigma` frames and made non-decreasing — and each
//! occurrence is sampled along it by linear interpolation. A smooth occurrence then gives
//! a smooth average, which is what synthesis joins.

use super::dtw::Dtw;
use glam::DVec3;

/// Most occurrences a primitive's reference (medoid) is chosen among.
pub const MEDOID_POOL: usize = 32;

/// One occurrence's samples over its frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    /// The trajectory the alignment is computed on (body-frame effector points).
    pub key: Vec<DVec3>,
    /// Any per-frame values to average (angles, positions…), one row per frame.
    pub values: Vec<Vec<f64>>,
}

/// The mean of the windows after DTW alignment to their medoid: (key, values), as long as
/// the medoid occurrence. Returns the medoid's index too. `warp_sigma` (frames) smooths
/// the time maps; 0 keeps the raw path's mean matched frame.
pub fn dtw_average(
    dtw: &Dtw,
    windows: &[Window],
    warp_sigma: f64,
) -> Option<(usize, Vec<DVec3>, Vec<Vec<f64>>)> {
    if windows.is_empty()
        || windows
            .iter()
            .any(|w| w.key.is_empty() || w.key.len() != w.values.len())
    {
        return None;
    }
    // The reference: the medoid of the occurrences, or, for a primitive that occurs more
    // than MEDOID_POOL times (a long performance), of that many spread evenly over it —
    // all-pairs matching grows with the square of the occurrences, the average only with
    // their number.
    let n = windows.len();
    let pool: Vec<usize> = if n <= MEDOID_POOL {
        (0..n).collect()
    } else {
        (0..MEDOID_POOL).map(|k| k * n / MEDOID_POOL).collect()
    };
    let series: Vec<&[DVec3]> = pool.iter().map(|&i| windows[i].key.as_slice()).collect();
    let d = super::dtw::distance_matrix(dtw, &series);
    let medoid = pool[(0..pool.len())
        .min_by(|&a, &b| {
            d[a].iter()
                .sum::<f64>()
                .total_cmp(&d[b].iter().sum::<f64>())
        })
        .expect("non-empty")];
    let reference = &windows[medoid];
    let m = reference.key.len();
    let width = reference.values[0].len();
    let mut key_sum = vec![DVec3::ZERO; m];
    let mut val_sum = vec![vec![0.0; width]; m];
    let mut count = vec![0usize; m];
    for w in windows {
        // The time map: mean matched frame of `w` per reference frame, smoothed, monotone.
        let path = dtw.path(&reference.key, &w.key);
        let mut sum = vec![0.0f64; m];
        let mut n_at = vec![0usize; m];
        for (i, j) in path {
            sum[i] += j as f64;
            n_at[i] += 1;
        }
        let raw: Vec<DVec3> = (0..m)
            .map(|i| DVec3::new(sum[i] / n_at[i].max(1) as f64, 0.0, 0.0))
            .collect();
        let smooth = super::smooth::gaussian(&raw, warp_sigma, 1.0);
        let last = (w.key.len() - 1) as f64;
        let mut floor = 0.0f64;
        for i in 0..m {
            let t = smooth[i].x.clamp(floor, last);
            floor = t;
            let (j0, frac) = (t.floor() as usize, t - t.floor());
            let j1 = (j0 + 1).min(w.key.len() - 1);
            key_sum[i] += w.key[j0].lerp(w.key[j1], frac);
            for ((acc, a), b) in val_sum[i].iter_mut().zip(&w.values[j0]).zip(&w.values[j1]) {
                *acc += a + (b - a) * frac;
            }
            count[i] += 1;
        }
    }
    let key = key_sum
        .iter()
        .zip(&count)
        .map(|(s, &c)| *s / c as f64)
        .collect();
    let values = val_sum
        .iter()
        .zip(&count)
        .map(|(row, &c)| row.iter().map(|v| v / c as f64).collect())
        .collect();
    Some((medoid, key, values))
}
