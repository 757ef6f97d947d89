//! SPEC §2.4: segment distance by DP matching of 3-D trajectories,
//! `S(k,l) = d(k,l) + min(S(k,l−1), S(k−1,l−1), S(k−1,l))`, `D = S(m,n)`, with either the
//! paper's Euclidean local cost or the squared cost with a final square root (the form the
//! peer library dtaidistance computes, so the two can be checked against each other).
//! One kernel ([`accumulate`]) serves every DTW in odori — segment distances, averaging
//! paths and the archive's banded, lower-bounded subsequence search — so a fix or a speed-up
//! reaches all of them. Two rolling rows, no allocation per cell; an optional bound abandons
//! a match as soon as a whole row exceeds it, which never changes a result below the bound.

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
        let limits = |bound: Option<f64>| Limits {
            abandon_above: bound.unwrap_or(f64::INFINITY),
            ..Limits::FULL
        };
        let mut scratch = Scratch::default();
        let (d, _) = match self.cost {
            DtwCost::Euclidean => accumulate(
                a,
                b,
                |x, y| x.distance(y),
                limits(self.max_distance),
                &mut scratch,
            ),
            DtwCost::SquaredSqrt => accumulate(
                a,
                b,
                |x, y| x.distance_squared(y),
                limits(self.max_distance.map(|d| d * d)),
                &mut scratch,
            ),
        };
        match (d, self.cost) {
            (None, _) => f64::INFINITY,
            (Some(d), DtwCost::Euclidean) => d,
            (Some(d), DtwCost::SquaredSqrt) => d.sqrt(),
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
        // The whole matrix, row by row through the same step as every other DTW here.
        let w = n + 1;
        let mut s = vec![f64::INFINITY; (m + 1) * w];
        s[0] = 0.0;
        for (i, &x) in a.iter().enumerate() {
            let (done, rest) = s.split_at_mut((i + 1) * w);
            step(x, b, 0, n - 1, &done[i * w..], &mut rest[..w], &local);
        }
        let at = |i: usize, j: usize| s[(i + 1) * w + j + 1];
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
                .min_by(|p, q| at(p.0, p.1).total_cmp(&at(q.0, q.1)))
                .expect("a predecessor exists");
            i = ni;
            j = nj;
            path.push((i, j));
        }
        path.reverse();
        path
    }
}

/// Rows reused between calls of [`accumulate`]: a search runs it over millions of windows.
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    prev: Vec<f64>,
    cur: Vec<f64>,
}

/// How much of the DP matrix [`accumulate`] computes, and when it gives up.
#[derive(Debug, Clone, Copy)]
pub struct Limits<'a> {
    /// Sakoe–Chiba radius: row k computes columns k−r ..= k+r only (equal lengths).
    pub band: Option<usize>,
    /// Give up once a row's smallest cell, plus `rest[k + 1]`, exceeds this.
    pub abandon_above: f64,
    /// A lower bound of what all rows after row k add, at `rest[k + 1]` (suffix sums of a
    /// per-row bound such as LB_Keogh's); empty for none.
    pub rest: &'a [f64],
}

impl Limits<'_> {
    /// The whole matrix, never abandoned.
    pub const FULL: Limits<'static> = Limits {
        band: None,
        abandon_above: f64::INFINITY,
        rest: &[],
    };
}

/// The one DTW recurrence of odori, S(k, l) = d(k, l) + min(S(k, l−1), S(k−1, l−1),
/// S(k−1, l)), over rows of `a` and columns of `b` with two rolling rows: full or banded,
/// abandoned early or not. Returns S(m, n) (None when abandoned or no path fits the band)
/// and how many cells it computed. Row buffers carry a sentinel column 0 (infinite, except
/// in the virtual row above the first, where it is 0), so the inner loop has no branches.
pub fn accumulate(
    a: &[DVec3],
    b: &[DVec3],
    local: impl Fn(DVec3, DVec3) -> f64,
    limits: Limits<'_>,
    scratch: &mut Scratch,
) -> (Option<f64>, u64) {
    let n = b.len();
    if a.is_empty() || n == 0 {
        return (None, 0);
    }
    let Scratch { prev, cur } = scratch;
    for row in [&mut *prev, &mut *cur] {
        row.clear();
        row.resize(n + 1, f64::INFINITY);
    }
    prev[0] = 0.0;
    let r = limits.band.unwrap_or(usize::MAX);
    let mut cells = 0u64;
    for (k, &x) in a.iter().enumerate() {
        let (lo, hi) = (k.saturating_sub(r), k.saturating_add(r).min(n - 1));
        if lo > hi {
            return (None, cells);
        }
        cur[0] = f64::INFINITY;
        step(x, b, lo, hi, prev, cur, &local);
        cells += (hi - lo + 1) as u64;
        if limits.abandon_above < f64::INFINITY {
            let row_min = cur[lo + 1..=hi + 1]
                .iter()
                .fold(f64::INFINITY, |m, &v| m.min(v));
            let rest = limits.rest.get(k + 1).copied().unwrap_or(0.0);
            if row_min + rest > limits.abandon_above {
                return (None, cells);
            }
        }
        // Left of the band this buffer still holds a cell from two rows up, which the next
        // row would read as its diagonal: it is unreachable. (Right of the band nothing
        // was ever written.)
        if lo > 0 {
            cur[lo] = f64::INFINITY;
        }
        std::mem::swap(prev, cur);
    }
    let d = prev[n];
    (d.is_finite().then_some(d), cells)
}

/// One row of the DP: columns `lo..=hi` of `cur` (sentinel-shifted by one) from `prev`.
#[inline]
fn step(
    x: DVec3,
    b: &[DVec3],
    lo: usize,
    hi: usize,
    prev: &[f64],
    cur: &mut [f64],
    local: &impl Fn(DVec3, DVec3) -> f64,
) {
    // NaN never occurs (finite inputs), so a plain comparison is enough.
    let min = |p: f64, q: f64| if p < q { p } else { q };
    let mut left = f64::INFINITY;
    let cols = b[lo..=hi].iter().zip(cur[lo + 1..=hi + 1].iter_mut());
    for ((&y, out), w) in cols.zip(prev[lo..=hi + 1].windows(2)) {
        // w[0] is S(k−1, l−1), w[1] is S(k−1, l).
        let v = local(x, y) + min(left, min(w[0], w[1]));
        *out = v;
        left = v;
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The textbook DP over the whole matrix, cells outside the band left infinite.
    fn reference(a: &[DVec3], b: &[DVec3], band: usize) -> f64 {
        let (m, n) = (a.len(), b.len());
        let mut s = vec![vec![f64::INFINITY; n + 1]; m + 1];
        s[0][0] = 0.0;
        for i in 1..=m {
            for j in 1..=n {
                if i.abs_diff(j) <= band {
                    let best = s[i - 1][j - 1].min(s[i - 1][j]).min(s[i][j - 1]);
                    s[i][j] = a[i - 1].distance(b[j - 1]) + best;
                }
            }
        }
        s[m][n]
    }

    fn series(seed: u64, n: usize) -> Vec<DVec3> {
        let mut x = seed;
        let mut next = move || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| DVec3::new(next(), next(), next())).collect()
    }

    #[test]
    fn the_one_kernel_equals_the_textbook_dp_full_and_banded() {
        let mut scratch = Scratch::default();
        for seed in 1..20u64 {
            let (a, b) = (series(seed, 23), series(seed + 100, 23));
            for band in [0, 1, 3, 7, 30] {
                let limits = Limits {
                    band: Some(band),
                    ..Limits::FULL
                };
                let (d, cells) = accumulate(&a, &b, |x, y| x.distance(y), limits, &mut scratch);
                let want = reference(&a, &b, band);
                assert!((d.unwrap() - want).abs() < 1e-12, "seed {seed} band {band}");
                let in_band = (0..23usize)
                    .map(|k| (k + band).min(22) - k.saturating_sub(band) + 1)
                    .sum::<usize>();
                assert_eq!(cells, in_band as u64);
            }
            let (full, _) = accumulate(&a, &b, |x, y| x.distance(y), Limits::FULL, &mut scratch);
            assert!((full.unwrap() - reference(&a, &b, usize::MAX)).abs() < 1e-12);
        }
    }

    #[test]
    fn abandoning_never_changes_a_distance_under_the_bound() {
        let mut scratch = Scratch::default();
        for seed in 1..20u64 {
            let (a, b) = (series(seed, 17), series(seed + 50, 21));
            let (d, _) = accumulate(&a, &b, |x, y| x.distance(y), Limits::FULL, &mut scratch);
            let d = d.unwrap();
            let above = Limits {
                abandon_above: d * 1.0001,
                ..Limits::FULL
            };
            let (kept, _) = accumulate(&a, &b, |x, y| x.distance(y), above, &mut scratch);
            assert_eq!(kept, Some(d));
            let below = Limits {
                abandon_above: d * 0.9,
                ..Limits::FULL
            };
            // Over the bound it may give up or finish, but never reports less than the truth.
            let (gone, _) = accumulate(&a, &b, |x, y| x.distance(y), below, &mut scratch);
            assert!(gone.is_none_or(|g| g == d), "seed {seed}: {gone:?} for {d}");
        }
    }
}
