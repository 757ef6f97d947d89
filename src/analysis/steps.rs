//! SPEC §2 as named steps, each from the plain rows of the one before: minimum segments
//! (§2.3), labels (§2.4–2.5), frequent sequences (§2.6), association (§2.7) and the
//! primitives' averages. [`super::analyze_body`] runs them in order; each can be read, and
//! changed, on its own.

use super::library::{
    self, Average, EffectorAnalysis, LabelInfo, Member, Primitive, Segment, Sequence, Span,
};
use super::params::{self, AnalysisParams};
use super::{apriori, associate, average, dtw, segment, sparse};
use super::{relative_yaws, segment_shape, AnalysisError};
use crate::analysis::frames::EFFECTORS;
use crate::humanoid::Motion;
use glam::DVec3;
use std::collections::BTreeMap;

/// One minimum segment of one effector, before labelling.
pub(super) struct RawSegment {
    pub effector: usize,
    pub start: usize,
    pub end: usize,
    /// Body-frame trajectory resampled for DTW.
    pub shape: Vec<DVec3>,
    /// Peak speed under `rest_speed`: a still stretch.
    pub still: bool,
}

/// The labels of the segments, in the order of [`RawSegment`]s.
pub(super) struct Labelled {
    pub label_of: Vec<String>,
    /// Each segment's distance to its label's centre.
    pub centre_dist: Vec<f64>,
    pub labels: Vec<LabelInfo>,
}

/// A registered sequence of one effector, with the frame intervals where it moves.
pub(super) struct Registered {
    pub effector: usize,
    pub labels: Vec<String>,
    pub moving: Vec<(usize, usize)>,
}

/// A group of associated registered sequences and its occurrences (frame windows).
pub(super) type Group = (Vec<usize>, associate::Intervals);

/// §2.3: smoothing, speed, and the cuts at speed minima, per recorded effector
/// ([`segment::effector_cuts`]).
pub(super) fn minimum_segments(
    label_body: &[Vec<DVec3>; 4],
    recorded: [bool; 4],
    rate: f64,
    p: &AnalysisParams,
) -> Vec<RawSegment> {
    let (cuts, smooth) = segment::effector_cuts(label_body, recorded, rate, p);
    cuts.into_iter()
        .map(|c| RawSegment {
            effector: c.effector,
            start: c.start,
            end: c.end,
            shape: segment_shape(&smooth[c.effector], c.start, c.end, rate, p),
            still: c.still,
        })
        .collect()
}

/// §2.4–2.5: DTW distances and labels, hands together and feet together.
pub(super) fn label_segments(raw: &[RawSegment], dtw: &dtw::Dtw, p: &AnalysisParams) -> Labelled {
    let mut label_of = vec![String::new(); raw.len()];
    let mut centre_dist = vec![0.0; raw.len()];
    let mut labels: Vec<LabelInfo> = Vec::new();
    for (hands, prefix) in [(true, "H"), (false, "F")] {
        let idx: Vec<usize> = (0..raw.len())
            .filter(|&i| EFFECTORS[raw[i].effector].is_hand() == hands)
            .collect();
        let series: Vec<&[DVec3]> = idx.iter().map(|&i| raw[i].shape.as_slice()).collect();
        let still: Vec<bool> = idx.iter().map(|&i| raw[i].still).collect();
        let times: Vec<f64> = idx.iter().map(|&i| raw[i].start as f64).collect();
        // Only the close pairs are matched (exactly the all-pairs result, see `sparse`);
        // single linkage chains members to the centre through others, so a member's
        // distance to it may be computed there for the first time.
        let (c, centre) = sparse::linkage(
            dtw,
            &series,
            p.max_duration_ratio,
            &still,
            p.label_threshold,
            &times,
        );
        for (a, &i) in idx.iter().enumerate() {
            label_of[i] = format!("{prefix}{}", c.label[a]);
            centre_dist[i] = centre[a];
        }
        for (k, &m) in c.medoid.iter().enumerate() {
            let seg = idx[m];
            let within = raw
                .iter()
                .filter(|r| r.effector == raw[seg].effector && r.start < raw[seg].start)
                .count();
            labels.push(LabelInfo {
                name: format!("{prefix}{k}"),
                count: c.label.iter().filter(|&&l| l == k).count(),
                centre_effector: EFFECTORS[raw[seg].effector].name().into(),
                centre_segment: within,
            });
        }
    }
    Labelled {
        label_of,
        centre_dist,
        labels,
    }
}

/// §2.6: frequent label sequences per effector, the user's decisions applied; and the
/// registered ones, for association.
pub(super) fn frequent_sequences(
    raw: &[RawSegment],
    labelled: &Labelled,
    recorded: [bool; 4],
    rate: f64,
    p: &AnalysisParams,
) -> Result<(BTreeMap<String, EffectorAnalysis>, Vec<Registered>), AnalysisError> {
    let mut effectors = BTreeMap::new();
    // Registered patterns across effectors, for association: (effector, labels, intervals).
    let mut registered: Vec<Registered> = Vec::new();
    let mut numbered = 0;
    // Ambiguities are numbered in the order `--explain` and the library list the effectors
    // (by name), so A1, A2… read down the page.
    let mut by_name: Vec<usize> = (0..EFFECTORS.len()).collect();
    by_name.sort_by_key(|&k| EFFECTORS[k].name());
    for k in by_name {
        let e = &EFFECTORS[k];
        let segs: Vec<usize> = (0..raw.len()).filter(|&i| raw[i].effector == k).collect();
        let names: Vec<&String> = segs.iter().map(|&i| &labelled.label_of[i]).collect();
        let mut ids: BTreeMap<&String, usize> = BTreeMap::new();
        for n in &names {
            let next = ids.len();
            ids.entry(n).or_insert(next);
        }
        let back: BTreeMap<usize, &String> = ids.iter().map(|(n, i)| (*i, *n)).collect();
        let seq: Vec<usize> = names.iter().map(|n| ids[n]).collect();
        let name = |l: &[usize]| {
            l.iter()
                .map(|i| back[i].as_str())
                .collect::<Vec<_>>()
                .join(" ")
        };
        let (mut patterns, mut ambiguities) =
            apriori::frequent_named(&seq, p.min_support, p.max_sequence, &name);
        let ids: Vec<String> = (numbered + 1..=numbered + ambiguities.len())
            .map(|n| format!("A{n}"))
            .collect();
        numbered += ambiguities.len();
        apriori::apply_decisions(&mut patterns, &mut ambiguities, &ids, &p.decisions, &name);
        let span_of = |start: usize, len: usize| {
            Span::new(raw[segs[start]].start, raw[segs[start + len - 1]].end, rate)
        };
        let to_names = |l: &[usize]| l.iter().map(|i| back[i].to_string()).collect::<Vec<_>>();
        let sequences: Vec<Sequence> = patterns
            .iter()
            .map(|pt| Sequence {
                labels: to_names(&pt.labels),
                support: pt.support(),
                level: pt.level,
                registered: pt.registered,
                rule: pt.rule.clone(),
                occurrences: pt
                    .occurrences
                    .iter()
                    .map(|&o| span_of(o, pt.labels.len()))
                    .collect(),
            })
            .collect();
        // For association, an occurrence is where it moves: its still segments (a rest
        // before a stroke, which a pattern often begins or ends with) are no event, and a
        // long rest would otherwise make every pattern cover most of the capture — so
        // much that no two could ever meet more often than chance.
        for (pt, s) in patterns.iter().zip(&sequences) {
            if !s.registered {
                continue;
            }
            let moving: Vec<(usize, usize)> = pt
                .occurrences
                .iter()
                .filter_map(|&o| {
                    let m: Vec<&RawSegment> = segs[o..o + pt.labels.len()]
                        .iter()
                        .map(|&i| &raw[i])
                        .filter(|r| !r.still)
                        .collect();
                    Some((m.first()?.start, m.last()?.end))
                })
                .collect();
            if moving.len() >= p.min_support {
                registered.push(Registered {
                    effector: k,
                    labels: s.labels.clone(),
                    moving,
                });
            }
        }
        effectors.insert(
            e.name().to_string(),
            EffectorAnalysis {
                recorded: recorded[k],
                segments: segs
                    .iter()
                    .map(|&i| Segment {
                        span: Span::new(raw[i].start, raw[i].end, rate),
                        label: labelled.label_of[i].clone(),
                        distance: labelled.centre_dist[i],
                    })
                    .collect(),
                sequences,
                ambiguities: ambiguities
                    .iter()
                    .zip(ids)
                    .map(|(a, id)| library::Ambiguity {
                        decided: p.decisions.contains_key(&id),
                        id,
                        a: to_names(&a.a),
                        b: to_names(&a.b),
                        at: span_of(a.at_segment, 1),
                        kept: to_names(&a.kept),
                    })
                    .collect(),
            },
        );
    }
    if let Some(id) = p.decisions.keys().find(|id| {
        id[1..]
            .parse::<usize>()
            .map_or(true, |n| n == 0 || n > numbered)
    }) {
        return Err(AnalysisError::BadDecision {
            id: id.clone(),
            why: match numbered {
                0 => "this analysis found no ambiguity".into(),
                n => format!("this analysis has ambiguities A1–A{n}"),
            },
        });
    }
    // Association reads them in the effectors' own order (its ties, and so the primitives'
    // numbering, follow it).
    registered.sort_by_key(|r| r.effector);
    Ok((effectors, registered))
}

/// §2.7: registered sequences of different effectors that occur together more often than
/// chance (or phase-locked), grouped, with the windows where they occur.
pub(super) fn associate_patterns(
    raw: &[RawSegment],
    registered: &[Registered],
    total: usize,
    rate: f64,
    p: &AnalysisParams,
) -> Vec<Group> {
    let moving_segments: Vec<Vec<(usize, usize)>> = (0..EFFECTORS.len())
        .map(|k| {
            raw.iter()
                .filter(|r| r.effector == k && !r.still)
                .map(|r| (r.start, r.end))
                .collect()
        })
        .collect();
    let mut pairs = Vec::new();
    for i in 0..registered.len() {
        for j in i + 1..registered.len() {
            if registered[i].effector == registered[j].effector {
                continue;
            }
            let (a, b) = (&registered[i].moving, &registered[j].moving);
            let together = a
                .iter()
                .filter(|x| b.iter().any(|y| x.0 < y.1 && y.0 < x.1))
                .count();
            let lift = match p.association_measure {
                params::AssociationMeasure::Frames => associate::lift(a, b, total),
                params::AssociationMeasure::Segments => associate::lift_segments(
                    &moving_segments[registered[i].effector],
                    a,
                    &moving_segments[registered[j].effector],
                    b,
                ),
            };
            if together >= p.min_support && lift >= p.association_threshold {
                pairs.push((i, j, lift));
            } else if together >= p.min_support
                && associate::synchronous(a, b, total, p.association_threshold, rate)
            {
                // As phase-locking below: "together", ranked with the weakest lifts.
                pairs.push((i, j, p.association_threshold));
            } else if associate::phase_locked(a, b, total, p.association_threshold) {
                // Ranked with the weakest lifts: phase-locking says "together", not how
                // strongly.
                pairs.push((i, j, p.association_threshold));
            }
        }
    }
    let effector_of: Vec<usize> = registered.iter().map(|r| r.effector).collect();
    let groups = associate::exclusive_groups(&effector_of, &pairs);
    let mut prims: Vec<(Vec<usize>, associate::Intervals)> = Vec::new();
    for g in groups {
        let all: Vec<(usize, usize)> = g
            .iter()
            .flat_map(|&i| registered[i].moving.clone())
            .collect();
        // Occurrences: stretches where members overlap; for an associated group, only those
        // where at least two effectors take part (the association itself).
        let effectors_in = |w: &(usize, usize)| {
            let mut e: Vec<usize> = g
                .iter()
                .filter(|&&i| registered[i].moving.iter().any(|o| o.0 < w.1 && w.0 < o.1))
                .map(|&i| registered[i].effector)
                .collect();
            e.sort();
            e.dedup();
            e.len()
        };
        let mut windows: Vec<(usize, usize)> = associate::merge_overlapping(&all)
            .into_iter()
            .filter(|w| g.len() == 1 || effectors_in(w) >= 2)
            .collect();
        let fewest = g
            .iter()
            .map(|&i| registered[i].moving.len())
            .min()
            .unwrap_or(0);
        if windows.len() < fewest {
            // Phase-locked cycles (both feet of a gait) overlap end to end, so merging runs
            // them into one long window: one cycle of the first member is one occurrence.
            windows = registered[g[0]].moving.clone();
            windows.sort_unstable();
        }
        if windows.len() >= p.min_support {
            prims.push((g, windows));
        }
    }
    prims
}

/// The primitives in time order, each averaged over its occurrences.
pub(super) fn primitives(
    motion: &Motion,
    body: &[Vec<DVec3>; 4],
    dtw: &dtw::Dtw,
    registered: &[Registered],
    mut prims: Vec<Group>,
    p: &AnalysisParams,
) -> Result<Vec<Primitive>, AnalysisError> {
    let rate = motion.frame_rate as f64;
    prims.sort_by_key(|(_, w)| w[0].0);
    let mut primitives = Vec::new();
    for (n, (g, windows)) in prims.into_iter().enumerate() {
        let key_effector = registered[g[0]].effector;
        let average = average_windows(motion, body, dtw, key_effector, &windows, p.sigma_s * rate)?;
        primitives.push(Primitive {
            name: format!("P{n}"),
            members: g
                .iter()
                .map(|&i| Member {
                    effector: EFFECTORS[registered[i].effector].name().into(),
                    labels: registered[i].labels.clone(),
                })
                .collect(),
            occurrences: windows
                .iter()
                .map(|&(a, b)| Span::new(a, b, rate))
                .collect(),
            average,
        });
    }
    Ok(primitives)
}

/// Where each quantity sits in a row of the average: the joint angles, then the waist (its
/// displacement in the start's heading frame, its relative yaw), its height, its lean (a
/// quaternion), then each effector's body-frame point.
struct Row {
    dof: usize,
}

impl Row {
    fn root(&self, r: &[f64]) -> [f64; 4] {
        [
            r[self.dof],
            r[self.dof + 1],
            r[self.dof + 2],
            r[self.dof + 3],
        ]
    }

    fn height(&self, r: &[f64]) -> f64 {
        r[self.dof + 4]
    }

    fn tilt(&self, r: &[f64]) -> glam::DQuat {
        let t = self.dof + 5;
        glam::DQuat::from_xyzw(r[t], r[t + 1], r[t + 2], r[t + 3])
    }

    fn effector(&self, r: &[f64], k: usize) -> [f64; 3] {
        let e = self.dof + 9 + 3 * k;
        [r[e], r[e + 1], r[e + 2]]
    }
}

/// Averages a primitive's occurrences (frame windows), aligned on one member effector.
fn average_windows(
    motion: &Motion,
    body: &[Vec<DVec3>; 4],
    dtw: &dtw::Dtw,
    key_effector: usize,
    windows: &[(usize, usize)],
    warp_sigma: f64,
) -> Result<Average, AnalysisError> {
    let rate = motion.frame_rate as f64;
    let ws: Vec<average::Window> = windows
        .iter()
        .map(|&(a, b)| {
            let start = &motion.frames[a];
            let yaw0 = crate::humanoid::heading::of(start.root_orientation) as f64;
            let yaws = relative_yaws(motion, a, b);
            let values = (a..b)
                .map(|f| {
                    let pose = &motion.frames[f];
                    let d = (pose.root_position - start.root_position).as_dvec3();
                    let (c, s) = (yaw0.cos(), yaw0.sin());
                    let heading_now = crate::humanoid::heading::of(pose.root_orientation);
                    let yaw = yaws[f - a];
                    // The lean, sign-fixed (w ≥ 0) so component means stay meaningful.
                    let mut tilt =
                        glam::Quat::from_rotation_z(-heading_now) * pose.root_orientation;
                    if tilt.w < 0.0 {
                        tilt = -tilt;
                    }
                    let mut row: Vec<f64> = pose.angles.iter().map(|&x| x as f64).collect();
                    row.extend_from_slice(&[
                        c * d.x + s * d.y,
                        -s * d.x + c * d.y,
                        d.z,
                        yaw,
                        pose.root_position.z as f64,
                        tilt.x as f64,
                        tilt.y as f64,
                        tilt.z as f64,
                        tilt.w as f64,
                    ]);
                    for e in body {
                        row.extend_from_slice(&e[f].to_array());
                    }
                    row
                })
                .collect();
            average::Window {
                key: body[key_effector][a..b].to_vec(),
                values,
            }
        })
        .collect();
    let (_, _, values) =
        average::dtw_average(dtw, &ws, warp_sigma).ok_or(AnalysisError::TooShort {
            frames: 0,
            needed: 1,
        })?;
    let dof = motion.frames[0].angles.len();
    let row = Row { dof };
    let mut effectors: BTreeMap<String, Vec<[f64; 3]>> = BTreeMap::new();
    for (k, e) in EFFECTORS.iter().enumerate() {
        let points = values.iter().map(|r| row.effector(r, k)).collect();
        effectors.insert(e.name().into(), points);
    }
    Ok(Average {
        frame_rate: rate,
        effectors,
        angles: values.iter().map(|r| r[..dof].to_vec()).collect(),
        root: values.iter().map(|r| row.root(r)).collect(),
        root_height: values.iter().map(|r| row.height(r)).collect(),
        root_tilt: values
            .iter()
            .map(|r| {
                let q = row.tilt(r);
                let q = if q.length() > 1e-9 {
                    q.normalize()
                } else {
                    glam::DQuat::IDENTITY
                };
                [q.x, q.y, q.z, q.w]
            })
            .collect(),
    })
}
