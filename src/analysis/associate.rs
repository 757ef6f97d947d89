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
//! The measure can never exceed 1 / max(p(A), p(B)), so a periodic pattern that covers
//! most of the capture (the steps of a gait) meets everything as often as chance says.
//! Where the lift cannot reach the threshold for that reason, [`phase_locked`] decides:
//! two periodic patterns are associated when each starts at a steady phase of the other's
//! cycles (a Rayleigh test against uniform phases). Measured on synthetic captures with
//! both feet stepping in turn and a hand waving on its own clock: precision and recall
//! 1.0, where without the Rayleigh test the hand's rhythm joins the feet (precision 0).
//!
//! Between the two, patterns too common for the lift and too irregular for the phase test
//! (a hop of both feet that fills half the capture: the lift's ceiling is 1.7) are
//! associated when their occurrences start or end together beyond chance
//! ([`synchronous`]); on the real hops this gives both feet and both arms, which nothing
//! else did on the capture's points, and the synthetic figures do not move.
//!
//! p(N) is measured in frames; SPEC §2.7's "frequency among the effector's segments"
//! ([`lift_segments`]) recovers the same truth at its best threshold (1.5) and cannot work
//! with the phase test's ceiling, so frames are the default (BENCHMARKS.md).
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

/// Seconds within which two occurrences start (or end) together for [`synchronous`].
pub const TOGETHER_S: f64 = 0.1;
/// Largest chance probability [`together_p`] accepts.
pub const TOGETHER_P: f64 = 0.01;
/// Most time shifts [`together_p`] tries: enough to resolve [`TOGETHER_P`] tenfold, and an
/// hour's capture costs no more than a minute's.
pub const MOST_SHIFTS: usize = 1000;

/// Chance probability that `b`'s occurrences start or end together with `a`'s this often
/// (a start within `tol` frames of a start of `a`, or an end within `tol` of an end): the
/// share of time shifts of `b` as a whole (every `tol` frames round the capture, at most
/// [`MOST_SHIFTS`] of them, none within two `tol` of no shift) under which as many or more
/// of its occurrences meet `a`'s. A shift keeps each pattern's own rhythm, so two patterns
/// repeating at their own steady rates, which meet in runs by their beat alone, are judged
/// against what their rhythms give by chance; a binomial count that took the occurrences
/// for independent let a hand waving on its own clock join a gait's steps.
pub fn together_p(a: &[(usize, usize)], b: &[(usize, usize)], total: usize, tol: usize) -> f64 {
    if a.is_empty() || b.is_empty() || total == 0 {
        return 1.0;
    }
    let tol = tol.max(1);
    let mut near_start = vec![false; total];
    let mut near_end = vec![false; total];
    for &(s, e) in a {
        for (near, f) in [(&mut near_start, s), (&mut near_end, e)] {
            for d in f.saturating_sub(tol)..=f + tol {
                near[d % total] = true;
            }
        }
    }
    let meets = |shift: usize| {
        b.iter()
            .filter(|&&(s, e)| near_start[(s + shift) % total] || near_end[(e + shift) % total])
            .count()
    };
    let k = meets(0);
    if k == 0 {
        return 1.0;
    }
    let skip = 2 * tol;
    let step = tol.max(total / MOST_SHIFTS);
    let shifts: Vec<usize> = (1..total / step)
        .map(|i| i * step)
        .filter(|&s| s > skip && total - s > skip)
        .collect();
    if shifts.is_empty() {
        return 1.0;
    }
    let as_many = shifts.iter().filter(|&&s| meets(s) >= k).count();
    (1 + as_many) as f64 / (1 + shifts.len()) as f64
}

/// The association of patterns too common for [`lift`] to reach `threshold` (its ceiling,
/// 1 / the larger coverage, is under it) and not periodic enough for [`phase_locked`]: the
/// hops of both feet, which fill half the capture. They are associated when each one's
/// occurrences start or end together with the other's (within [`TOGETHER_S`]) beyond
/// chance ([`together_p`] < [`TOGETHER_P`] both ways).
pub fn synchronous(
    a: &[(usize, usize)],
    b: &[(usize, usize)],
    total: usize,
    threshold: f64,
    rate: f64,
) -> bool {
    let ceiling = 1.0 / coverage(a, total).max(coverage(b, total)).max(1e-9);
    let tol = (TOGETHER_S * rate).round() as usize;
    ceiling < threshold
        && together_p(a, b, total, tol) < TOGETHER_P
        && together_p(b, a, total, tol) < TOGETHER_P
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

/// Fewest cycles for [`phase_locked`] to judge.
pub const MIN_CYCLES: usize = 6;
/// Largest chance probability (Rayleigh test) [`phase_locked`] accepts.
pub const PHASE_P: f64 = 1e-3;

/// Phases of `b`'s starts in `a`'s cycles: for each occurrence of `a` but the last, where
/// the first occurrence of `b` starting in `[start, next start)` starts, as an angle of that
/// cycle (0..2π).
fn phases(a: &[(usize, usize)], b: &[(usize, usize)]) -> Vec<f64> {
    let mut starts: Vec<usize> = b.iter().map(|x| x.0).collect();
    starts.sort_unstable();
    a.windows(2)
        .filter_map(|w| {
            let (s, next) = (w[0].0, w[1].0);
            let i = starts.partition_point(|&t| t < s);
            let t = *starts.get(i)?;
            (t < next && next > s)
                .then(|| std::f64::consts::TAU * (t - s) as f64 / (next - s) as f64)
        })
        .collect()
}

/// Chance probability of phases this concentrated if they were uniform (the Rayleigh
/// test, Zar's approximation).
pub fn rayleigh_p(phases: &[f64]) -> f64 {
    let n = phases.len() as f64;
    if n == 0.0 {
        return 1.0;
    }
    let (c, s) = phases
        .iter()
        .fold((0.0, 0.0), |(c, s), t| (c + t.cos(), s + t.sin()));
    let r = (c * c + s * s).sqrt();
    let p = ((1.0 + 4.0 * n + 4.0 * (n * n - r * r)).sqrt() - (1.0 + 2.0 * n)).exp();
    p.clamp(0.0, 1.0)
}

/// The association of periodic patterns, which [`lift`] cannot see: a pattern repeated
/// through most of the capture (a gait's steps) covers so many frames that its lift can
/// never reach `threshold` (it is at most 1 / coverage). Two patterns are phase-locked when
/// each starts at a steady phase of the other's cycles: at least [`MIN_CYCLES`] cycles of
/// each, most of them holding a start of the other, and the phases concentrated beyond
/// chance (Rayleigh p < [`PHASE_P`]) both ways. Judged only where the lift cannot decide.
pub fn phase_locked(
    a: &[(usize, usize)],
    b: &[(usize, usize)],
    total: usize,
    threshold: f64,
) -> bool {
    let (mut a, mut b) = (a.to_vec(), b.to_vec());
    a.sort_unstable();
    b.sort_unstable();
    let ceiling = 1.0 / coverage(&a, total).max(coverage(&b, total)).max(1e-9);
    if ceiling >= threshold || a.len() <= MIN_CYCLES || b.len() <= MIN_CYCLES {
        return false;
    }
    let locked = |x: &[(usize, usize)], y: &[(usize, usize)]| {
        let ph = phases(x, y);
        ph.len() >= MIN_CYCLES && 2 * ph.len() >= x.len() - 1 && rayleigh_p(&ph) < PHASE_P
    };
    locked(&a, &b) && locked(&b, &a)
}

/// SPEC §2.7 read literally: p(N) as the fraction of its effector's (moving) segments that
/// lie in N's occurrences, and p(A∩B) as the mean of the two effectors' fractions of
/// segments in their own pattern's occurrences that meet the other's. `seg_a` and `seg_b`
/// are the effectors' segments. Kept to compare with [`lift`] (BENCHMARKS.md,
/// "Association"); [`AssociationMeasure`](super::params::AssociationMeasure) chooses.
pub fn lift_segments(
    seg_a: &[(usize, usize)],
    a: &[(usize, usize)],
    seg_b: &[(usize, usize)],
    b: &[(usize, usize)],
) -> f64 {
    let inside =
        |s: &(usize, usize), iv: &[(usize, usize)]| iv.iter().any(|o| s.0 >= o.0 && s.1 <= o.1);
    let meets =
        |s: &(usize, usize), iv: &[(usize, usize)]| iv.iter().any(|o| s.0 < o.1 && o.0 < s.1);
    let frac =
        |segs: &[(usize, usize)], own: &[(usize, usize)], other: Option<&[(usize, usize)]>| {
            let n = segs
                .iter()
                .filter(|s| inside(s, own) && other.is_none_or(|o| meets(s, o)))
                .count();
            n as f64 / segs.len().max(1) as f64
        };
    let (pa, pb) = (frac(seg_a, a, None), frac(seg_b, b, None));
    if pa == 0.0 || pb == 0.0 {
        return 0.0;
    }
    let pab = 0.5 * (frac(seg_a, a, Some(b)) + frac(seg_b, b, Some(a)));
    pab / (pa * pb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn occurrences_that_end_together_are_synchronous_and_others_are_not() {
        // Eight hops at irregular moments over 1000 frames, each 60 frames; the other foot
        // lands with every one but starts at another moment each time.
        let at = [10, 130, 220, 400, 470, 610, 800, 900];
        let a: Vec<(usize, usize)> = at.iter().map(|&t| (t, t + 60)).collect();
        let b: Vec<(usize, usize)> = at
            .iter()
            .enumerate()
            .map(|(i, &t)| (t + 10 + 3 * i, t + 61))
            .collect();
        assert!(together_p(&a, &b, 1000, 5) < TOGETHER_P);
        // Landing 25 frames later each time: never together.
        let c: Vec<(usize, usize)> = at.iter().map(|&t| (t + 25, t + 85)).collect();
        assert!(together_p(&a, &c, 1000, 5) > 0.2);
        // The lift's ceiling decides whether this rule is asked at all: `a` covers 48 % of
        // the frames, so the lift can reach 2.08 — a threshold of 2 it decides by itself.
        assert!(synchronous(&a, &b, 1000, 3.0, 50.0));
        assert!(!synchronous(&a, &b, 1000, 2.0, 50.0));
        assert!(!synchronous(&a, &c, 1000, 3.0, 50.0));
        // Two rhythms of their own (steps every 50 frames, a wave every 70) meet in runs
        // by their beat, but no more than their shifted selves do.
        let steps: Vec<(usize, usize)> = (0..40).map(|i| (50 * i, 50 * i + 30)).collect();
        let wave: Vec<(usize, usize)> = (0..28).map(|i| (70 * i + 3, 70 * i + 40)).collect();
        assert!(together_p(&steps, &wave, 2000, 5) > TOGETHER_P);
        assert!(together_p(&wave, &steps, 2000, 5) > TOGETHER_P);
    }

    #[test]
    fn tiny_or_empty_captures_are_never_synchronous_and_never_panic() {
        assert_eq!(together_p(&[], &[(0, 3)], 10, 2), 1.0);
        assert_eq!(together_p(&[(0, 3)], &[(0, 3)], 0, 2), 1.0);
        // Occurrences reaching the last frame, a tolerance longer than the capture.
        let a = [(0, 5), (5, 10)];
        assert!(together_p(&a, &a, 10, 40) >= TOGETHER_P);
        assert!(!synchronous(&a, &a, 10, 3.0, 1000.0));
    }
}
