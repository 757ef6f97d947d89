//! SPEC §2.6: frequent label sequences within one effector's label sequence, found
//! apriori-style (a sequence of k+1 labels can only be frequent if its k-label prefix is),
//! counted as non-overlapping occurrences, then registered by the paper's rules:
//! - a frequent sequence inside no other frequent sequence is its own higher-level label
//!   (level 0);
//! - one whose occurrences all lie inside occurrences of one and the same longer sequence
//!   adds nothing and is dropped;
//! - one found inside several different longer sequences is registered one level below
//!   the lowest of them (a hierarchy);
//! - two same-length top-level sequences whose occurrences overlap (`A B C` and `B C A` in a
//!   repeated `A B C A B C…`) are an ambiguity: where the repeated unit starts is for the
//!   user to decide; until then the more frequent one is kept.

use serde::{Deserialize, Serialize};

/// A frequent contiguous label sequence of one effector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pattern {
    pub labels: Vec<usize>,
    /// Start indices (in segments) of its non-overlapping occurrences.
    pub occurrences: Vec<usize>,
    /// 0 for top-level; larger is lower in the hierarchy.
    pub level: usize,
    /// Why it was kept (`maximal`, `shared by N`) — or dropped (`always inside …`).
    pub rule: String,
    pub registered: bool,
}

impl Pattern {
    pub fn support(&self) -> usize {
        self.occurrences.len()
    }
}

/// Two same-length patterns that overlap: the cut is ambiguous. Until the user decides,
/// the one with more occurrences (then the earlier) is kept and the other unregistered.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ambiguity {
    pub a: Vec<usize>,
    pub b: Vec<usize>,
    /// Segment index where one occurrence of `a` and one of `b` overlap.
    pub at_segment: usize,
    /// The labels of the pattern kept by default (`a` or `b`).
    pub kept: Vec<usize>,
}

/// Non-overlapping occurrences of `pat` in `seq`, scanning left to right.
pub fn occurrences(seq: &[usize], pat: &[usize]) -> Vec<usize> {
    let mut out = Vec::new();
    let mut i = 0;
    while i + pat.len() <= seq.len() {
        if &seq[i..i + pat.len()] == pat {
            out.push(i);
            i += pat.len();
        } else {
            i += 1;
        }
    }
    out
}

/// How a rule writes a label sequence: the library's label names (`F0 F5 F2`), not the
/// effector's own numbering.
pub type Namer<'a> = &'a dyn Fn(&[usize]) -> String;

/// Frequent sequences of length ≥ 2 (up to `max_len`) with at least `min_support`
/// non-overlapping occurrences, with the registration rules applied; rules write
/// sequences as their ids (see [`frequent_named`]).
pub fn frequent(
    seq: &[usize],
    min_support: usize,
    max_len: usize,
) -> (Vec<Pattern>, Vec<Ambiguity>) {
    frequent_named(seq, min_support, max_len, &|l| format!("{l:?}"))
}

/// As [`frequent`], the rules writing sequences with `name`.
pub fn frequent_named(
    seq: &[usize],
    min_support: usize,
    max_len: usize,
    name: Namer<'_>,
) -> (Vec<Pattern>, Vec<Ambiguity>) {
    // Level-wise growth.
    let labels: std::collections::BTreeSet<usize> = seq.iter().copied().collect();
    let mut level: Vec<Vec<usize>> = labels
        .iter()
        .map(|&l| vec![l])
        .filter(|p| occurrences(seq, p).len() >= min_support)
        .collect();
    let mut all: Vec<Pattern> = Vec::new();
    for _ in 2..=max_len {
        let mut next = Vec::new();
        for p in &level {
            for &l in &labels {
                let mut c = p.clone();
                c.push(l);
                let occ = occurrences(seq, &c);
                if occ.len() >= min_support {
                    next.push(c.clone());
                    all.push(Pattern {
                        labels: c,
                        occurrences: occ,
                        level: 0,
                        rule: String::new(),
                        registered: false,
                    });
                }
            }
        }
        if next.is_empty() {
            break;
        }
        level = next;
    }
    register(&mut all, name);
    let mut amb = ambiguities(&mut all, name);
    amb.extend(repetitions(&mut all, name));
    // Two rotations of a longer stretch that both turn out to repeat a shorter unit: the
    // unit is what is registered, and which rotation to keep is no longer a question.
    amb.retain(|a| all.iter().any(|p| p.labels == a.kept && p.registered));
    (all, amb)
}

fn contains(hay: &[usize], needle: &[usize]) -> Option<usize> {
    (0..=hay.len().saturating_sub(needle.len()))
        .find(|&i| hay.len() >= needle.len() && &hay[i..i + needle.len()] == needle)
}

fn register(all: &mut [Pattern], name: Namer<'_>) {
    // Longest first, so a pattern's super-sequences are classified before it.
    let mut order: Vec<usize> = (0..all.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(all[i].labels.len()));
    let all_labels: Vec<Vec<usize>> = all.iter().map(|p| p.labels.clone()).collect();
    for &i in &order {
        let me = all[i].clone();
        // Longer frequent patterns containing this one, and which of my occurrences each covers.
        let mut supers: Vec<(usize, usize)> = Vec::new(); // (index, occurrences covered)
        for (j, other) in all.iter().enumerate() {
            if other.labels.len() <= me.labels.len() {
                continue;
            }
            let Some(off) = contains(&other.labels, &me.labels) else {
                continue;
            };
            let covered = me
                .occurrences
                .iter()
                .filter(|&&o| other.occurrences.iter().any(|&s| s + off == o))
                .count();
            if covered > 0 {
                supers.push((j, covered));
            }
        }
        let p = &mut all[i];
        if supers.is_empty() {
            p.registered = true;
            p.level = 0;
            p.rule = "maximal: part of no longer frequent sequence".into();
            continue;
        }
        if let Some(&(j, _)) = supers
            .iter()
            .find(|&&(_, covered)| covered == p.occurrences.len())
        {
            p.registered = false;
            p.rule = format!(
                "always inside the same longer sequence {}",
                name(&all_labels[j])
            );
            continue;
        }
        // Distinct containers: those not containing another container.
        let minimal = supers
            .iter()
            .filter(|&&(j, _)| {
                !supers.iter().any(|&(k, _)| {
                    k != j
                        && all_labels[k].len() < all_labels[j].len()
                        && contains(&all_labels[j], &all_labels[k]).is_some()
                })
            })
            .count();
        let p = &mut all[i];
        p.registered = true;
        p.level = usize::MAX; // set below from the containers' levels
        p.rule = if minimal >= 2 {
            format!("shared by {minimal} longer sequences")
        } else {
            "also occurs outside its longer sequence".into()
        };
        let lowest = supers
            .iter()
            .map(|&(j, _)| all[j].level)
            .filter(|&l| l != usize::MAX)
            .max()
            .unwrap_or(0);
        all[i].level = lowest + 1;
    }
}

fn ambiguities(all: &mut [Pattern], name: Namer<'_>) -> Vec<Ambiguity> {
    // Only competing top-level sequences: shorter ones are settled by the hierarchy. Greedy,
    // in order of preference (more occurrences, then earlier): a sequence overlapping one
    // already kept, of the same length, is the ambiguous alternative.
    let mut order: Vec<usize> = (0..all.len())
        .filter(|&i| all[i].registered && all[i].level == 0)
        .collect();
    order.sort_by_key(|&i| {
        (
            std::cmp::Reverse(all[i].support()),
            all[i].occurrences[0],
            all[i].labels.clone(),
        )
    });
    let mut kept: Vec<usize> = Vec::new();
    let mut out = Vec::new();
    for i in order {
        let len = all[i].labels.len();
        let clash = kept.iter().find_map(|&k| {
            if all[k].labels.len() != len {
                return None;
            }
            all[i].occurrences.iter().find_map(|&oa| {
                all[k]
                    .occurrences
                    .iter()
                    .find(|&&ob| oa != ob && oa < ob + len && ob < oa + len)
                    .map(|&ob| (k, oa.max(ob)))
            })
        });
        match clash {
            Some((k, at)) => {
                out.push(Ambiguity {
                    a: all[k].labels.clone(),
                    b: all[i].labels.clone(),
                    at_segment: at,
                    kept: all[k].labels.clone(),
                });
                let winner = name(&all[k].labels);
                all[i].registered = false;
                all[i].rule = format!("ambiguous with {winner}, which occurs more often or earlier (the user may choose)");
            }
            None => kept.push(i),
        }
    }
    out
}

/// Whether `s` is a stretch of `u` repeated (`u u u…`), starting anywhere in `u`.
fn inside_repetition(s: &[usize], u: &[usize]) -> bool {
    let reps = s.len() / u.len() + 2;
    let long: Vec<usize> = u.iter().copied().cycle().take(reps * u.len()).collect();
    contains(&long, s).is_some()
}

/// A periodic movement makes every multiple and rotation of its period frequent. Only the
/// period is kept: a registered sequence that is a stretch of a shorter registered one
/// repeated is unregistered ("repeats …"), and of two rotations of the same period (`A B`,
/// `B A`) the more frequent is kept and the pair reported as an ambiguity.
fn repetitions(all: &mut [Pattern], name: Namer<'_>) -> Vec<Ambiguity> {
    let mut out = Vec::new();
    let mut order: Vec<usize> = (0..all.len()).collect();
    // Shorter first; among equals the more frequent, then the earlier.
    order.sort_by_key(|&i| {
        (
            all[i].labels.len(),
            std::cmp::Reverse(all[i].support()),
            all[i].occurrences[0],
        )
    });
    for (k, &i) in order.iter().enumerate() {
        if !all[i].registered {
            continue;
        }
        for &j in &order[..k] {
            if !all[j].registered || !inside_repetition(&all[i].labels, &all[j].labels) {
                continue;
            }
            let unit = all[j].labels.clone();
            if all[i].labels.len() == unit.len() {
                out.push(Ambiguity {
                    a: unit.clone(),
                    b: all[i].labels.clone(),
                    at_segment: all[i].occurrences[0],
                    kept: unit.clone(),
                });
            }
            all[i].registered = false;
            all[i].rule = format!("repeats {}", name(&unit));
            break;
        }
    }
    out
}

/// Keeps alternative `choice` of an ambiguity (1: `a`, what was kept anyway; 2: `b`,
/// registered in `a`'s place at the top level) and drops the other; `why` goes into both
/// rules the library shows.
fn decide(patterns: &mut [Pattern], amb: &mut Ambiguity, choice: u8, why: &str, name: Namer<'_>) {
    let (keep, drop) = if choice == 2 {
        (amb.b.clone(), amb.a.clone())
    } else {
        (amb.a.clone(), amb.b.clone())
    };
    for p in patterns.iter_mut() {
        if p.labels == keep {
            p.registered = true;
            p.level = 0;
            p.rule = format!("kept over {}: {why}", name(&drop));
        } else if p.labels == drop {
            p.registered = false;
            p.rule = format!("{} kept instead: {why}", name(&keep));
        }
    }
    amb.kept = keep;
}

/// The user's cuts (`decisions` by ambiguity id; `ids[i]` names `ambiguities[i]`). An
/// undecided ambiguity whose default the user dropped elsewhere keeps its other
/// alternative: the default is the more frequent of what still stands.
pub fn apply_decisions(
    patterns: &mut [Pattern],
    ambiguities: &mut [Ambiguity],
    ids: &[String],
    decisions: &std::collections::BTreeMap<String, u8>,
    name: Namer<'_>,
) {
    let mut dropped: Vec<(Vec<usize>, String)> = Vec::new();
    for (a, id) in ambiguities.iter_mut().zip(ids) {
        if let Some(&choice) = decisions.get(id) {
            let other = if choice == 2 { &a.a } else { &a.b };
            dropped.push((other.clone(), format!("{id}={choice}")));
            decide(
                patterns,
                a,
                choice,
                &format!("the user's decision {id}={choice}"),
                name,
            );
        }
    }
    for (a, id) in ambiguities.iter_mut().zip(ids) {
        if decisions.contains_key(id) {
            continue;
        }
        if let Some((_, by)) = dropped.iter().find(|(l, _)| *l == a.kept) {
            let other = if a.kept == a.a { 2 } else { 1 };
            decide(
                patterns,
                a,
                other,
                &format!("{by} dropped the default of {id}"),
                name,
            );
        }
    }
}
