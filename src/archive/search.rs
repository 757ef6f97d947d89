//! Search by example: the K stretches of the archive closest to a query trajectory under
//! dynamic time warping.
//!
//! The definition (what "exact" means): every window of the query's length m in every
//! stored trajectory of the same kind (hands with hands, feet with feet — both sides, so a
//! mirrored performance is found and marked) is compared with the query by DTW with the
//! paper's Euclidean local cost inside a Sakoe–Chiba band of `band`·m samples, normalised
//! by 2m (the same form as the analysis, so 0 means identical). A match is a window whose
//! distance is the smallest within half a query length either side in its trajectory;
//! the answer is the K best matches.
//!
//! The work skipped never changes that answer: a window is only dropped when a lower bound
//! of its distance — the first and last samples (LB_Kim), then each sample's distance to
//! the query's band envelope (LB_Keogh) — exceeds the K-th best distance among the matches
//! of trajectories already finished, and DTW abandons a window once a whole row exceeds
//! it. That threshold only falls, and a finished trajectory's matches are final, so every
//! window that could be in the answer is computed in full (`brute_force` checks this).

use super::store::Stored;
use super::ArchiveError;
use crate::analysis::dtw::{accumulate, Limits, Scratch};
use crate::analysis::frames::{Effector, EFFECTORS};
use glam::DVec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// The search's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchParams {
    pub top: usize,
    /// Half-width of the warping band as a fraction of the query's length.
    pub band: f64,
    /// Compute every window in full (for checking the pruning).
    pub brute_force: bool,
}

impl Default for SearchParams {
    fn default() -> Self {
        SearchParams {
            top: 10,
            band: 0.1,
            brute_force: false,
        }
    }
}

/// A query: its trajectory and which effector it is of.
#[derive(Debug, Clone, PartialEq)]
pub struct Query {
    pub effector: Effector,
    pub points: Vec<DVec3>,
    pub rate: f64,
}

/// One match.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Match {
    pub capture: String,
    pub effector: Effector,
    /// On the other side from the query's effector: the movement performed mirrored.
    pub mirrored: bool,
    pub start_s: f64,
    pub end_s: f64,
    /// Sample indices `[start, end)` in the stored trajectory.
    pub start_sample: usize,
    pub end_sample: usize,
    /// Normalised DTW distance (metres per matched sample pair).
    pub distance: f64,
}

/// How much work the search did.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct SearchStats {
    pub trajectories: usize,
    pub windows: u64,
    pub pruned_by_kim: u64,
    pub pruned_by_keogh: u64,
    pub abandoned: u64,
    /// DTW cells computed, and what brute force computes.
    pub cells: u64,
    pub cells_brute_force: u64,
    pub seconds: f64,
}

impl SearchStats {
    /// Fraction of the brute-force DTW cells never computed.
    pub fn pruned_fraction(&self) -> f64 {
        1.0 - self.cells as f64 / self.cells_brute_force.max(1) as f64
    }
}

/// Windows per unit of work.
const UNIT: usize = 2048;

/// Per-dimension envelope of the query over the band: the box every sample it can be
/// matched to lies in.
fn envelope(q: &[DVec3], r: usize) -> Vec<(DVec3, DVec3)> {
    (0..q.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(r), (i + r + 1).min(q.len()));
            q[a..b]
                .iter()
                .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(*p), hi.max(*p))
                })
        })
        .collect()
}

/// Sliding envelope of a whole trajectory: per sample, the box of the samples within ±r
/// (monotone deques, O(n) per dimension).
#[allow(clippy::needless_range_loop)] // indices into several arrays at once
fn sliding_envelope(x: &[DVec3], r: usize) -> Vec<(DVec3, DVec3)> {
    let n = x.len();
    let mut out = vec![(DVec3::ZERO, DVec3::ZERO); n];
    for dim in 0..3 {
        let v = |i: usize| x[i][dim];
        for want_max in [false, true] {
            let mut dq: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
            let better = |a: f64, b: f64| if want_max { a >= b } else { a <= b };
            let mut next = 0usize;
            for i in 0..n {
                let hi = (i + r).min(n - 1);
                while next <= hi {
                    while dq.back().is_some_and(|&b| better(v(next), v(b))) {
                        dq.pop_back();
                    }
                    dq.push_back(next);
                    next += 1;
                }
                while dq.front().is_some_and(|&f| f + r < i) {
                    dq.pop_front();
                }
                let e = v(*dq.front().expect("window holds i"));
                if want_max {
                    out[i].1[dim] = e;
                } else {
                    out[i].0[dim] = e;
                }
            }
        }
    }
    out
}

/// The local minima (exclusion ±`half`) among computed windows with distance ≤ `tau`.
fn minima(profile: &[f64], half: usize, tau: f64) -> Vec<(usize, f64)> {
    let mut out = Vec::new();
    for (j, &d) in profile.iter().enumerate() {
        if !d.is_finite() || d > tau {
            continue;
        }
        let (a, b) = (j.saturating_sub(half), (j + half + 1).min(profile.len()));
        let beaten = (a..b).any(|k| k != j && (profile[k] < d || (profile[k] == d && k < j)));
        if !beaten {
            out.push((j, d));
        }
    }
    out
}

/// The K best matches of `query` among `stored` (trajectories of the query's kind).
pub fn search(
    query: &Query,
    stored: &[Stored],
    p: &SearchParams,
) -> Result<(Vec<Match>, SearchStats), ArchiveError> {
    let started = std::time::Instant::now();
    let m = query.points.len();
    if m < 4 {
        return Err(ArchiveError::QueryTooShort {
            samples: m,
            needed: 4,
            rate: query.rate,
        });
    }
    if p.top == 0 {
        return Err(ArchiveError::Query {
            what: "--top must be at least 1".into(),
        });
    }
    let hand = query.effector.is_hand();
    let mut candidates: Vec<&Stored> = stored
        .iter()
        .filter(|s| EFFECTORS[s.effector].is_hand() == hand && s.points.len() >= m)
        .collect();
    // The threshold only tightens as trajectories finish, so the likeliest ones go first:
    // ordered by their best first-and-last-sample bound (cheap), the first done alone.
    let kim_min = |s: &Stored| {
        let q = &query.points;
        s.points
            .windows(m)
            .map(|w| (q[0] - w[0]).length() + (q[m - 1] - w[m - 1]).length())
            .fold(f64::INFINITY, f64::min)
    };
    let mut keyed: Vec<(f64, &Stored)> = candidates.iter().map(|s| (kim_min(s), *s)).collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    candidates = keyed.into_iter().map(|k| k.1).collect();
    if candidates.is_empty() {
        return Err(ArchiveError::NothingToSearch {
            kind: if hand { "hand" } else { "foot" }.into(),
        });
    }
    let r = ((p.band * m as f64).ceil() as usize).max(1);
    let env = envelope(&query.points, r);
    let norm = 2.0 * m as f64;
    let q = &query.points;
    let per_window: u64 = (0..m)
        .map(|i| ((i + r).min(m - 1) - i.saturating_sub(r) + 1) as u64)
        .sum();
    let tau_bits = AtomicU64::new(f64::INFINITY.to_bits());
    let best: Mutex<Vec<(f64, usize, usize)>> = Mutex::new(Vec::new());
    let stats: Mutex<SearchStats> = Mutex::new(SearchStats::default());
    // Work comes in units of a few thousand windows of one trajectory, each with half a
    // query length of margin either side — enough to tell its own local minima — so the
    // threshold tightens after the first unit, not after the first whole trajectory.
    let envelopes: Vec<Vec<(DVec3, DVec3)>> = if p.brute_force {
        vec![Vec::new(); candidates.len()]
    } else {
        candidates
            .par_iter()
            .map(|s| sliding_envelope(&s.points, r))
            .collect()
    };
    let half = m / 2;
    let units: Vec<(usize, usize, usize)> = candidates
        .iter()
        .enumerate()
        .flat_map(|(ci, s)| {
            let n = s.points.len() - m + 1;
            (0..n)
                .step_by(UNIT)
                .map(move |a| (ci, a, (a + UNIT).min(n)))
        })
        .collect();
    let visit = |&(ci, a, b): &(usize, usize, usize)| {
        let s = candidates[ci];
        let x = &s.points;
        let n = x.len() - m + 1;
        let (from, to) = (a.saturating_sub(half), (b + half).min(n));
        let tau = if p.brute_force {
            f64::INFINITY
        } else {
            f64::from_bits(tau_bits.load(Ordering::Acquire))
        };
        let limit = tau * norm;
        let mut local = SearchStats {
            windows: (b - a) as u64,
            cells_brute_force: (b - a) as u64 * per_window,
            ..Default::default()
        };
        let mut profile = vec![f64::INFINITY; to - from];
        let mut scratch = Scratch::default();
        // Per window sample: its distance to the query's envelope, then suffix sums.
        let mut rest = vec![0.0f64; m + 1];
        let x_env = &envelopes[ci];
        for j in from..to {
            let w = &x[j..j + m];
            if !p.brute_force {
                let kim = (q[0] - w[0]).length() + (q[m - 1] - w[m - 1]).length();
                if kim > limit {
                    local.pruned_by_kim += 1;
                    continue;
                }
                // Every 8th sample first: a sum over some of the rows is a bound too, and
                // an eighth of the work throws out most of the archive.
                let mut coarse = 0.0;
                for k in (0..m).step_by(8) {
                    let (lo, hi) = env[k];
                    coarse += (w[k] - w[k].clamp(lo, hi)).length();
                }
                if coarse > limit {
                    local.pruned_by_keogh += 1;
                    continue;
                }
                let mut keogh = 0.0;
                let mut done = true;
                for (k, (pt, (lo, hi))) in w.iter().zip(&env).enumerate() {
                    let c = (*pt - pt.clamp(*lo, *hi)).length();
                    rest[k] = c;
                    keogh += c;
                    if keogh > limit {
                        done = false;
                        break;
                    }
                }
                if !done {
                    local.pruned_by_keogh += 1;
                    continue;
                }
                // The other way round: each query sample against the trajectory's envelope.
                let mut reverse = 0.0;
                for (qp, (lo, hi)) in q.iter().zip(&x_env[j..j + m]) {
                    reverse += (*qp - qp.clamp(*lo, *hi)).length();
                    if reverse > limit {
                        break;
                    }
                }
                if reverse > limit {
                    local.pruned_by_keogh += 1;
                    continue;
                }
                rest[m] = 0.0;
                for k in (0..m).rev() {
                    rest[k] += rest[k + 1];
                }
            } else {
                rest.iter_mut().for_each(|v| *v = 0.0);
            }
            // Banded DTW of the window (rows) against the query, abandoned once a row's
            // smallest cell plus the bound of every later row (`rest`) exceeds the limit.
            let limits = Limits {
                band: Some(r),
                abandon_above: limit,
                rest: &rest,
            };
            let (d, cells) = accumulate(w, q, |x, y| (x - y).length(), limits, &mut scratch);
            local.cells += cells;
            match d {
                Some(d) => profile[j - from] = d / norm,
                None => local.abandoned += 1,
            }
        }
        let found: Vec<(usize, f64)> = minima(&profile, half, tau)
            .into_iter()
            .map(|(j, d)| (j + from, d))
            .filter(|&(j, _)| (a..b).contains(&j))
            .collect();
        let mut b = best.lock().expect("not poisoned");
        b.extend(found.into_iter().map(|(j, d)| (d, ci, j)));
        b.sort_by(|a, c| a.0.total_cmp(&c.0).then(a.1.cmp(&c.1)).then(a.2.cmp(&c.2)));
        b.truncate(p.top);
        if b.len() == p.top {
            let kth = b[p.top - 1].0;
            let old = f64::from_bits(tau_bits.load(Ordering::Acquire));
            if kth < old {
                tau_bits.store(kth.to_bits(), Ordering::Release);
            }
        }
        drop(b);
        let mut st = stats.lock().expect("not poisoned");
        st.trajectories += (a == 0) as usize;
        st.windows += local.windows;
        st.pruned_by_kim += local.pruned_by_kim;
        st.pruned_by_keogh += local.pruned_by_keogh;
        st.abandoned += local.abandoned;
        st.cells += local.cells;
        st.cells_brute_force += local.cells_brute_force;
    };
    if let Some(first) = units.first() {
        visit(first);
    }
    units.par_iter().skip(1).for_each(visit);
    let best = best.into_inner().expect("not poisoned");
    let query_left = query.effector.is_left();
    let matches = best
        .into_iter()
        .map(|(d, ci, j)| {
            let s = candidates[ci];
            Match {
                capture: s.capture.clone(),
                effector: EFFECTORS[s.effector],
                mirrored: EFFECTORS[s.effector].is_left() != query_left,
                start_s: j as f64 / s.rate,
                end_s: (j + m) as f64 / s.rate,
                start_sample: j,
                end_sample: j + m,
                distance: d,
            }
        })
        .collect();
    let mut stats = stats.into_inner().expect("not poisoned");
    stats.seconds = started.elapsed().as_secs_f64();
    Ok((matches, stats))
}
