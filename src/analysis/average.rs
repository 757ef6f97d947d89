//! SPEC §2.7, last step: a primitive's occurrences are averaged in space and time. Each
//! occurrence is aligned to a reference occurrence (the medoid: the one closest to all
//! others) by the same DTW as the labelling, then every reference frame takes the mean of
//! the samples matched to it — effector trajectories, joint angles and the waist's motion
//! relative to where the occurrence began.

use super::dtw::Dtw;
use glam::DVec3;

/// One occurrence's samples over its frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    /// The trajectory the alignment is computed on (body-frame effector points).
    pub key: Vec<DVec3>,
    /// Any per-frame values to average (angles, positions…), one row per frame.
    pub values: Vec<Vec<f64>>,
}

/// The mean of the windows after DTW alignment to their medoid: (key, values), as long as
/// the medoid occurrence. Returns the medoid's index too.
pub fn dtw_average(dtw: &Dtw, windows: &[Window]) -> Option<(usize, Vec<DVec3>, Vec<Vec<f64>>)> {
    if windows.is_empty()
        || windows
            .iter()
            .any(|w| w.key.is_empty() || w.key.len() != w.values.len())
    {
        return None;
    }
    let n = windows.len();
    let series: Vec<&[DVec3]> = windows.iter().map(|w| w.key.as_slice()).collect();
    let d = super::dtw::distance_matrix(dtw, &series);
    let medoid = (0..n)
        .min_by(|&a, &b| {
            d[a].iter()
                .sum::<f64>()
                .total_cmp(&d[b].iter().sum::<f64>())
        })
        .expect("non-empty");
    let reference = &windows[medoid];
    let m = reference.key.len();
    let width = reference.values[0].len();
    let mut key_sum = vec![DVec3::ZERO; m];
    let mut val_sum = vec![vec![0.0; width]; m];
    let mut count = vec![0usize; m];
    for w in windows {
        // Each reference frame gets the mean of the samples of `w` matched to it.
        let path = dtw.path(&reference.key, &w.key);
        let mut local_key = vec![DVec3::ZERO; m];
        let mut local_val = vec![vec![0.0; width]; m];
        let mut local_n = vec![0usize; m];
        for (i, j) in path {
            local_key[i] += w.key[j];
            for (acc, v) in local_val[i].iter_mut().zip(&w.values[j]) {
                *acc += v;
            }
            local_n[i] += 1;
        }
        for i in 0..m {
            let k = local_n[i].max(1) as f64;
            key_sum[i] += local_key[i] / k;
            for (acc, v) in val_sum[i].iter_mut().zip(&local_val[i]) {
                *acc += v / k;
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
