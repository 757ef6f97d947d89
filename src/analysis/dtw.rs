//! SPEC §2.4: segment distance by DP matching of 3-D trajectories,
//! `S(k,l) = d(k,l) + min(S(k,l−1), S(k−1,l−1), S(k−1,l))`, `D = S(m,n)`, with either the
//! paper's Euclidean local cost or the squared cost with a final square root (the form the
//! peer library dtaidistance computes, so the two can be checked against each other).
//! Two rolling rows, no allocation per cell; an optional `max_distance` abandons a match
//! as soon as a whole row exceeds it, which never changes a result below the bound.

use super::params::DtwCost;
use glam::DVec3;

/// A DTW configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dtw {
    pub cost: DtwCost,
    /// Give up (return `f64::INFINITY`) once every path exceeds this raw distance.
    pub max_distance: Option<f64>,
}

impl Dtw {
    pub fn new(cost: DtwCost) -> Dtw {
        Dtw {
            cost,
            max_distance: None,
        }
    }

    pub fn with_max_distance(mut self, d: f64) -> Dtw {
        self.max_distance = Some(d);
        self
    }

    /// The raw DTW distance D(m, n).
    pub fn distance(&self, a: &[DVec3], b: &[DVec3]) -> f64 {
        if a.is_empty() || b.is_empty() {
            return if a.len() == b.len() {
                0.0
            } else {
                f64::INFINITY
            };
        }
        match self.cost {
            DtwCost::Euclidean => rows(a, b, self.max_distance, |x, y| x.distance(y)),
            DtwCost::SquaredSqrt => rows(a, b, self.max_distance.map(|d| d * d), |x, y| {
                x.distance_squared(y)
            })
            .sqrt(),
        }
    }

    /// The distance divided by the sum of the two lengths (a bound on the warping path's
    /// length), so one threshold works for short and long segments alike.
    pub fn normalised(&self, a: &[DVec3], b: &[DVec3]) -> f64 {
        let d = self.distance(a, b);
        d / (a.len() + b.len()).max(1) as f64
    }

    /// The optimal warping path as (i, j) pairs from (0, 0) to (m−1, n−1), for averaging.
    pub fn path(&self, a: &[DVec3], b: &[DVec3]) -> Vec<(usize, usize)> {
        let (m, n) = (a.len(), b.len());
        if m == 0 || n == 0 {
            return Vec::new();
        }
        let local = |x: DVec3, y: DVec3| match self.cost {
            DtwCost::Euclidean => x.distance(y),
            DtwCost::SquaredSqrt => x.distance_squared(y),
        };
        let mut s = vec![f64::INFINITY; m * n];
        for i in 0..m {
            for j in 0..n {
                let best = if i == 0 && j == 0 {
                    0.0
                } else {
                    let l = if j > 0 {
                        s[i * n + j - 1]
                    } else {
                        f64::INFINITY
                    };
                    let d = if i > 0 && j > 0 {
                        s[(i - 1) * n + j - 1]
                    } else {
                        f64::INFINITY
                    };
                    let u = if i > 0 {
                        s[(i - 1) * n + j]
                    } else {
                        f64::INFINITY
                    };
                    l.min(d).min(u)
                };
                s[i * n + j] = best + local(a[i], b[j]);
            }
        }
        let (mut i, mut j) = (m - 1, n - 1);
        let mut path = vec![(i, j)];
        while i > 0 || j > 0 {
            let cand = [
                (i.checked_sub(1).zip(j.checked_sub(1))),
                i.checked_sub(1).map(|a| (a, j)),
                j.checked_sub(1).map(|b| (i, b)),
            ];
            let (ni, nj) = cand
                .into_iter()
                .flatten()
                .min_by(|p, q| s[p.0 * n + p.1].total_cmp(&s[q.0 * n + q.1]))
                .expect("a predecessor exists");
            i = ni;
            j = nj;
            path.push((i, j));
        }
        path.reverse();
        path
    }
}

/// The DP over two rolling rows. Row buffers carry a sentinel column 0 (infinite, except
/// the virtual row above the first, where it is 0), so the inner loop has no branches.
#[inline]
fn rows(a: &[DVec3], b: &[DVec3], bound: Option<f64>, local: impl Fn(DVec3, DVec3) -> f64) -> f64 {
    let n = b.len();
    let mut prev = vec![f64::INFINITY; n + 1];
    let mut cur = vec![f64::INFINITY; n + 1];
    prev[0] = 0.0;
    // NaN never occurs (finite inputs), so a plain comparison is enough.
    let min = |p: f64, q: f64| if p < q { p } else { q };
    for &x in a {
        cur[0] = f64::INFINITY;
        let mut left = f64::INFINITY;
        for ((&y, out), w) in b.iter().zip(cur[1..].iter_mut()).zip(prev.windows(2)) {
            // S(i, j) = d + min(S(i, j−1), S(i−1, j−1), S(i−1, j)).
            let v = local(x, y) + min(left, min(w[0], w[1]));
            *out = v;
            left = v;
        }
        if let Some(bd) = bound {
            if cur[1..].iter().all(|&v| v > bd) {
                return f64::INFINITY;
            }
        }
        std::mem::swap(&mut prev, &mut cur);
        prev[0] = f64::INFINITY;
    }
    prev[n]
}

/// All-pairs normalised distances of `series`, in parallel; `out[i][j]`, symmetric, zero
/// diagonal.
pub fn distance_matrix(dtw: &Dtw, series: &[&[DVec3]]) -> Vec<Vec<f64>> {
    distance_matrix_within(dtw, series, f64::INFINITY, &[])
}

/// As [`distance_matrix`], with pairs whose lengths differ by more than `max_ratio` left at
/// infinity without being matched — unless both are marked in `exempt` (still stretches,
/// which are alike whatever their length).
pub fn distance_matrix_within(
    dtw: &Dtw,
    series: &[&[DVec3]],
    max_ratio: f64,
    exempt: &[bool],
) -> Vec<Vec<f64>> {
    use rayon::prelude::*;
    let n = series.len();
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .collect();
    let values: Vec<f64> = pairs
        .par_iter()
        .map(|&(i, j)| {
            let (a, b) = (series[i].len().max(1) as f64, series[j].len().max(1) as f64);
            let both_exempt =
                exempt.get(i).copied().unwrap_or(false) && exempt.get(j).copied().unwrap_or(false);
            if a.max(b) / a.min(b) > max_ratio && !both_exempt {
                f64::INFINITY
            } else {
                dtw.normalised(series[i], series[j])
            }
        })
        .collect();
    let mut m = vec![vec![0.0; n]; n];
    for (&(i, j), v) in pairs.iter().zip(values) {
        m[i][j] = v;
        m[j][i] = v;
    }
    m
}
