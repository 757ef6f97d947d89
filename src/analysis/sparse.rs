//! Labels for long captures (SPEC §2.5 at the scale of a performance): single linkage
//! needs only the pairs closer than the threshold, so most pairs need no DP matching at
//! all. Segments are ordered by length, and only those within the duration ratio are
//! candidates (still stretches with each other always); a pair already linked through
//! others is skipped; two lower bounds (LB_Kim: every warping path matches the first
//! points and the last points; and every point matched no nearer than the other series'
//! bounding box) drop a pair that cannot be close, and the DP abandons a match as soon as
//! it exceeds the threshold. No distance matrix is held: the clusters equal the
//! all-pairs method's exactly, and so do the medoids and each segment's distance to its
//! centre for clusters of up to `MEDOID_POOL` members (`tests/suite/analysis.rs` checks it).

use super::cluster::Clusters;
use super::dtw::Dtw;
use super::params::DtwCost;
use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// Most members a label's centre (medoid) is chosen among: beyond it, the exact all-pairs
/// medoid is replaced by the medoid of an even sample (the labels stay exact).
pub const MEDOID_POOL: usize = 256;

/// Pairs (i < j) closer than `threshold` (normalised DTW), with their exact distances:
/// enough of them to link every cluster single linkage makes, not all. Segments are taken
/// in order, and a candidate already linked to the segment (through pairs found before) is
/// not matched at all: a long capture's common movement has hundreds of members, all close
/// to each other, and matching every pair of them was most of an hour's analysis (19
/// million DP matchings, 15 million of them inside clusters already joined).
pub fn close_pairs(
    dtw: &Dtw,
    series: &[&[DVec3]],
    max_ratio: f64,
    exempt: &[bool],
    threshold: f64,
) -> Vec<(usize, usize, f64)> {
    let len = |i: usize| series[i].len().max(1) as f64;
    let still = |i: usize| exempt.get(i).copied().unwrap_or(false);
    let mut order: Vec<usize> = (0..series.len()).collect();
    order.sort_by(|&a, &b| len(a).total_cmp(&len(b)).then(a.cmp(&b)));
    let boxes: Vec<[DVec3; 2]> = series.iter().map(|s| bounding_box(s)).collect();
    let close = |i: usize, j: usize| -> Option<(usize, usize, f64)> {
        let (i, j) = (i.min(j), i.max(j));
        let (a, b) = (series[i], series[j]);
        let norm = (a.len() + b.len()).max(1) as f64;
        if lower_bound(dtw.cost, a, b) / norm >= threshold
            || box_bound(dtw.cost, a, &boxes[j]).max(box_bound(dtw.cost, b, &boxes[i])) / norm
                >= threshold
        {
            return None;
        }
        let d = dtw.with_max_distance(threshold * norm).normalised(a, b);
        (d < threshold).then_some((i, j, d))
    };
    let mut linked = super::cluster::Forest::new(series.len());
    let mut out: Vec<(usize, usize, f64)> = Vec::new();
    // Candidates of each segment: the longer ones within the duration ratio (sorted by
    // length, a window), and every still stretch after it; matched in parallel, each only
    // if it is not yet linked to the segment.
    let stills: Vec<usize> = order.iter().copied().filter(|&i| still(i)).collect();
    let mut stills_seen = 0;
    for (k, &i) in order.iter().enumerate() {
        let root = linked.root(i);
        let window = order[k + 1..]
            .iter()
            .take_while(|&&j| len(j) / len(i) <= max_ratio)
            .filter(|&&j| !(still(i) && still(j)));
        let mut candidates: Vec<usize> = window.copied().collect();
        if still(i) {
            stills_seen += 1;
            candidates.extend(&stills[stills_seen..]);
        }
        let found: Vec<(usize, usize, f64)> = candidates
            .par_iter()
            .filter(|&&j| linked.root(j) != root)
            .filter_map(|&j| close(i, j))
            .collect();
        for &(a, b, _) in &found {
            linked.join(a, b);
        }
        out.extend(found);
    }
    out
}

/// LB_Kim: the local costs of the first and the last cells, which every path contains.
fn lower_bound(cost: DtwCost, a: &[DVec3], b: &[DVec3]) -> f64 {
    let (Some(a0), Some(b0), Some(a1), Some(b1)) = (a.first(), b.first(), a.last(), b.last())
    else {
        return 0.0;
    };
    let one_cell = a.len() == 1 && b.len() == 1;
    match cost {
        DtwCost::Euclidean => a0.distance(*b0) + if one_cell { 0.0 } else { a1.distance(*b1) },
        DtwCost::SquaredSqrt => (a0.distance_squared(*b0)
            + if one_cell {
                0.0
            } else {
                a1.distance_squared(*b1)
            })
        .sqrt(),
    }
}

/// The corners (least, greatest) of the box around `s`.
fn bounding_box(s: &[DVec3]) -> [DVec3; 2] {
    s.iter()
        .fold([DVec3::INFINITY, DVec3::NEG_INFINITY], |[lo, hi], p| {
            [lo.min(*p), hi.max(*p)]
        })
}

/// A bound on the DP cost of matching `a` with a series inside `b_box`: every point of `a`
/// lies on the warping path at least once, matched to a point of the box or farther. One
/// pass over `a`, where DP matching is a pass over every pair of points; two different
/// movements of a hand are usually in different places, and this drops them.
fn box_bound(cost: DtwCost, a: &[DVec3], b_box: &[DVec3; 2]) -> f64 {
    let gap = |p: &DVec3| (b_box[0] - *p).max(*p - b_box[1]).max(DVec3::ZERO);
    match cost {
        DtwCost::Euclidean => a.iter().map(|p| gap(p).length()).sum(),
        DtwCost::SquaredSqrt => a
            .iter()
            .map(|p| gap(p).length_squared())
            .sum::<f64>()
            .sqrt(),
    }
}

/// Single-linkage clusters from the close pairs, numbered by first appearance; medoids
/// and distances to them as the all-pairs method computes them (a pair outside the
/// duration ratio, unless both are still, counts as infinitely far).
pub fn linkage(
    dtw: &Dtw,
    series: &[&[DVec3]],
    max_ratio: f64,
    exempt: &[bool],
    threshold: f64,
    order: &[f64],
) -> (Clusters, Vec<f64>) {
    let n = series.len();
    let pairs = close_pairs(dtw, series, max_ratio, exempt, threshold);
    let label = super::cluster::components(n, pairs.iter().map(|&(i, j, _)| (i, j)), order);
    let known: HashMap<(usize, usize), f64> = pairs.iter().map(|&(i, j, d)| ((i, j), d)).collect();
    let len = |i: usize| series[i].len().max(1) as f64;
    let still = |i: usize| exempt.get(i).copied().unwrap_or(false);
    // The all-pairs matrix's entry, computed only where a cluster needs it.
    let entry = |i: usize, j: usize| -> f64 {
        if i == j {
            return 0.0;
        }
        let (a, b) = (i.min(j), i.max(j));
        if let Some(d) = known.get(&(a, b)) {
            return *d;
        }
        if len(a).max(len(b)) / len(a).min(len(b)) > max_ratio && !(still(a) && still(b)) {
            return f64::INFINITY;
        }
        dtw.normalised(series[a], series[b])
    };
    let k = label.iter().max().map_or(0, |m| m + 1);
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); k];
    for i in 0..n {
        members[label[i]].push(i);
    }
    // The medoid of each cluster; a cluster of more than MEDOID_POOL members (a long
    // capture's common movement) takes it among that many spread evenly over its members,
    // since the sums grow with the square of the members. The labels never depend on it.
    let medoid: Vec<usize> = members
        .iter()
        .map(|all| {
            let pool: Vec<usize> = if all.len() <= MEDOID_POOL {
                all.clone()
            } else {
                (0..MEDOID_POOL)
                    .map(|k| all[k * all.len() / MEDOID_POOL])
                    .collect()
            };
            let sums: Vec<f64> = pool
                .par_iter()
                .map(|&a| pool.iter().map(|&m| entry(a, m)).sum::<f64>())
                .collect();
            let best = (0..pool.len())
                .min_by(|&x, &y| sums[x].total_cmp(&sums[y]).then(pool[x].cmp(&pool[y])))
                .expect("clusters are not empty");
            pool[best]
        })
        .collect();
    let centre: Vec<f64> = (0..n)
        .into_par_iter()
        .map(|a| {
            let m = medoid[label[a]];
            let d = entry(a, m);
            if d.is_finite() {
                d
            } else {
                dtw.normalised(series[a], series[m])
            }
        })
        .collect();
    (Clusters { label, medoid }, centre)
}

/// One labelling group's segments as `analyze` builds them: resampled shapes, whether each
/// is still, and its start frame.
#[derive(Debug, Clone, Default)]
pub struct ShapeGroup {
    pub shapes: Vec<Vec<DVec3>>,
    pub still: Vec<bool>,
    pub starts: Vec<f64>,
}

/// The hands' and the feet's segments of `motion` (in that order), for checking the
/// linkage against the all-pairs method outside `analyze`.
pub fn segment_groups(
    model: &crate::humanoid::Model,
    motion: &crate::humanoid::Motion,
    p: &super::params::AnalysisParams,
) -> Result<[ShapeGroup; 2], super::AnalysisError> {
    use super::{frames, segment};
    let rate = motion.frame_rate as f64;
    let body = frames::to_body_frames(&frames::from_motion(model, motion)?);
    let (cuts, smooth) = segment::effector_cuts(&body, [true; 4], rate, p);
    let mut groups: [ShapeGroup; 2] = Default::default();
    for c in cuts {
        let g = &mut groups[usize::from(!frames::EFFECTORS[c.effector].is_hand())];
        g.shapes.push(super::segment_shape(
            &smooth[c.effector],
            c.start,
            c.end,
            rate,
            p,
        ));
        g.still.push(c.still);
        g.starts.push(c.start as f64);
    }
    Ok(groups)
}
