//! SPEC §2.7: across end effectors. A registered sequence A of one effector and B of
//! another are associated when they happen together more than chance would have them:
//! `p(A∩B) / (p(A) p(B)) ≥ threshold`, where p(N) is the fraction of the clip's frames
//! covered by N's occurrences (every effector's segments tile the same frames, so frames
//! are the common measure of "frequency among that effector's segments") and p(A∩B) the
//! fraction covered by both. The occurrences count only where they move (their still
//! segments cut off, see `analysis::analyze`): a rest is no event.
//!
//! The threshold's default, 3, is measured on synthetic captures with known multi-effector
//! primitives and chance meetings (`synthetic_body`; BENCHMARKS.md): the true pairs' lifts
//! were 3.1–9.0, the chance pairs' at most 2.5.
//!
//! Known limit: the measure can never exceed 1 / max(p(A), p(B)), so a periodic pattern
//! that covers most of the capture (the steps of a gait) meets everything as often as
//! chance says and is never associated; telling phase-locked repetition from chance needs
//! a measure of its own (a first try, by start offsets, let chance pairs through).
//!
//! Associated groups are the dance's motion primitives; a registered sequence associated
//! with nothing is a primitive of its own.

/// Frame intervals `[start, end)` of a pattern's occurrences.
pub type Intervals = Vec<(usize, usize)>;

/// Fraction of `total` frames covered by the union of intervals.
pub fn coverage(iv: &[(usize, usize)], total: usize) -> f64 {
    covered(iv).iter().map(|(a, b)| b - a).sum::<usize>() as f64 / total.max(1) as f64
}

/// The union of intervals, sorted and merged.
pub fn covered(iv: &[(usize, usize)]) -> Intervals {
    let mut v = iv.to_vec();
    v.sort();
    let mut out: Intervals = Vec::new();
    for (a, b) in v {
        match out.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        }
    }
    out
}

/// Frames covered by both interval sets.
pub fn intersection(x: &[(usize, usize)], y: &[(usize, usize)]) -> Intervals {
    let (x, y) = (covered(x), covered(y));
    let mut out = Vec::new();
    let (mut i, mut j) = (0, 0);
    while i < x.len() && j < y.len() {
        let a = x[i].0.max(y[j].0);
        let b = x[i].1.min(y[j].1);
        if a < b {
            out.push((a, b));
        }
        if x[i].1 < y[j].1 {
            i += 1;
        } else {
            j += 1;
        }
    }
    out
}

/// The association measure `p(A∩B) / (p(A) p(B))` over `total` frames.
pub fn lift(a: &[(usize, usize)], b: &[(usize, usize)], total: usize) -> f64 {
    let (pa, pb) = (coverage(a, total), coverage(b, total));
    if pa == 0.0 || pb == 0.0 {
        return 0.0;
    }
    coverage(&intersection(a, b), total) / (pa * pb)
}

/// Groups of associated items (connected components of the pairs whose lift passes).
pub fn groups(n: usize, associated: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for &(a, b) in associated {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    let mut out: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for i in 0..n {
        let r = find(&mut parent, i);
        out.entry(r).or_default().push(i);
    }
    out.into_values().collect()
}

/// Intervals merged only where they overlap (touching ones stay apart): the occurrences of
/// a group of sequences, each back-to-back repetition its own occurrence.
pub fn merge_overlapping(iv: &[(usize, usize)]) -> Intervals {
    let mut v = iv.to_vec();
    v.sort();
    let mut out: Intervals = Vec::new();
    for (a, b) in v {
        match out.last_mut() {
            Some(last) if a < last.1 => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        }
    }
    out
}

/// Groups from associated pairs, strongest first, never putting two sequences of the same
/// effector in one group: a primitive is at most one label sequence per end effector.
/// `pairs` are (a, b, lift); `effector[i]` is item i's effector.
pub fn exclusive_groups(effector: &[usize], pairs: &[(usize, usize, f64)]) -> Vec<Vec<usize>> {
    let n = effector.len();
    let mut group: Vec<usize> = (0..n).collect();
    let mut members: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
    let mut sorted = pairs.to_vec();
    sorted.sort_by(|x, y| y.2.total_cmp(&x.2).then((x.0, x.1).cmp(&(y.0, y.1))));
    for (a, b, _) in sorted {
        let (ga, gb) = (group[a], group[b]);
        if ga == gb {
            continue;
        }
        let clash = members[ga]
            .iter()
            .any(|&i| members[gb].iter().any(|&j| effector[i] == effector[j]));
        if clash {
            continue;
        }
        let moved = std::mem::take(&mut members[gb]);
        for &j in &moved {
            group[j] = ga;
        }
        members[ga].extend(moved);
    }
    members
        .into_iter()
        .filter(|m| !m.is_empty())
        .map(|mut m| {
            m.sort();
            m
        })
        .collect()
}
