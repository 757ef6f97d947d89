//! The analysis engine (SPEC §2): a motion becomes labelled minimum segments per end
//! effector, frequent label sequences with their hierarchy and ambiguities, primitives
//! associated across effectors, and a library of their averaged trajectories. One file per
//! step; no GPU, no window, no file I/O beyond what the caller passes in.

pub mod apriori;
pub mod associate;
pub mod average;
pub mod cluster;
pub mod dtw;
pub mod frames;
pub mod library;
pub mod params;
pub mod plot;
pub mod repeats;
pub mod repeats_body;
pub mod segment;
pub mod smooth;
pub mod sparse;
pub mod synthetic;
pub mod synthetic_body;

use crate::humanoid::{HumanoidError, Model, Motion};
use frames::EFFECTORS;
use glam::DVec3;
use library::{
    Average, EffectorAnalysis, LabelInfo, Library, Member, Primitive, Segment, Sequence, Source,
    Span,
};
use params::AnalysisParams;
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AnalysisError {
    #[error("parameter {name} = {value}: {why}")]
    BadParameter {
        name: &'static str,
        value: f64,
        why: &'static str,
    },
    #[error("the motion has {frames} frames: at least {needed} are needed to analyse it")]
    TooShort { frames: usize, needed: usize },
    #[error("{file}: {what}")]
    Library { file: PathBuf, what: String },
    #[error("decision {id}: {why}")]
    BadDecision { id: String, why: String },
    #[error("the capture's points have {capture} frames but the motion {motion}")]
    BodyMismatch { capture: usize, motion: usize },
    #[error("the capture has no hip landmarks, so its own points cannot be analysed (analyse the humanoid instead)")]
    NoWaist,
    #[error(transparent)]
    Humanoid(#[from] HumanoidError),
}

/// A registered sequence: its effector, labels and frame intervals.
type Registered = (usize, Vec<String>, Vec<(usize, usize)>);

/// One minimum segment of one effector, before labelling.
struct RawSegment {
    effector: usize,
    start: usize,
    end: usize,
    /// Body-frame trajectory resampled for DTW.
    shape: Vec<DVec3>,
    /// Peak speed under `rest_speed`: a still stretch.
    still: bool,
}

/// Linear resampling of a trajectory from `from` to `to` frames/s (only ever down).
pub fn resample(x: &[DVec3], from: f64, to: f64) -> Vec<DVec3> {
    if to >= from || x.len() < 2 {
        return x.to_vec();
    }
    let n = ((x.len() - 1) as f64 * to / from).round().max(1.0) as usize + 1;
    (0..n)
        .map(|k| {
            let t = k as f64 * (x.len() - 1) as f64 / (n - 1) as f64;
            let i = (t.floor() as usize).min(x.len() - 2);
            x[i].lerp(x[i + 1], t - i as f64)
        })
        .collect()
}

/// Analyses a humanoid motion. `source` names the file and `bytes` are its contents (for
/// the library's hash).
pub fn analyze(
    model: &Model,
    motion: &Motion,
    source: &str,
    bytes: &[u8],
    params: AnalysisParams,
) -> Result<Library, AnalysisError> {
    analyze_recorded(model, motion, source, bytes, params, [true; 4])
}

/// As [`analyze`], for a capture that recorded only the end effectors marked true in
/// `recorded` (in [`frames::EFFECTORS`] order); the others get no segments and are marked
/// not recorded in the library.
pub fn analyze_recorded(
    model: &Model,
    motion: &Motion,
    source: &str,
    bytes: &[u8],
    params: AnalysisParams,
    recorded: [bool; 4],
) -> Result<Library, AnalysisError> {
    analyze_body(model, motion, None, source, bytes, params, recorded)
}

/// As [`analyze_recorded`], with the segments and labels found on `capture` — the
/// performer's own points, frame for frame with `motion` ([`frames::from_track`]) — where
/// given; primitives are still averaged on the humanoid, which is what synthesis replays.
/// The library's `params.body` says which body was analysed.
pub fn analyze_body(
    model: &Model,
    motion: &Motion,
    capture: Option<&frames::BodyPoints>,
    source: &str,
    bytes: &[u8],
    mut params: AnalysisParams,
    recorded: [bool; 4],
) -> Result<Library, AnalysisError> {
    params.body = match capture {
        Some(_) => params::Body::Capture,
        None => params::Body::Humanoid,
    };
    let p = params.check()?;
    let rate = motion.frame_rate as f64;
    let needed = ((2.0 * p.min_segment_s * rate).ceil() as usize).max(4);
    if motion.len() < needed {
        return Err(AnalysisError::TooShort {
            frames: motion.len(),
            needed,
        });
    }
    let pts = frames::from_motion(model, motion)?;
    let body = frames::to_body_frames(&pts);
    let own;
    let label_body = match capture {
        Some(c) if c.len() != motion.len() => {
            return Err(AnalysisError::BodyMismatch {
                capture: c.len(),
                motion: motion.len(),
            })
        }
        Some(c) => {
            own = frames::to_body_frames(c);
            &own
        }
        None => &body,
    };
    // Steps 3: smoothing, speed, cuts.
    let mut raw: Vec<RawSegment> = Vec::new();
    for (k, traj) in label_body.iter().enumerate() {
        if !recorded[k] {
            continue;
        }
        let sm = smooth::gaussian(traj, p.sigma_s, rate);
        let v = smooth::speed(&sm, rate);
        let cuts = segment::cut_points(&v, rate, &p);
        for (a, b) in segment::segments(&cuts) {
            let still = v[a..b].iter().all(|&s| s < p.rest_speed);
            raw.push(RawSegment {
                effector: k,
                start: a,
                end: b,
                shape: resample(&sm[a..b], rate, p.dtw_rate_hz),
                still,
            });
        }
    }
    // Steps 4–5: DTW distances and labels, hands together and feet together.
    let dtw = dtw::Dtw::new(p.dtw_cost);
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
            &dtw,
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
    // Step 6: frequent label sequences per effector.
    let mut effectors = BTreeMap::new();
    // Registered patterns across effectors, for association: (effector, labels, intervals).
    let mut registered: Vec<Registered> = Vec::new();
    let mut numbered = 0;
    for (k, e) in EFFECTORS.iter().enumerate() {
        let segs: Vec<usize> = (0..raw.len()).filter(|&i| raw[i].effector == k).collect();
        let names: Vec<&String> = segs.iter().map(|&i| &label_of[i]).collect();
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
                registered.push((k, s.labels.clone(), moving));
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
                        label: label_of[i].clone(),
                        distance: centre_dist[i],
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
    // Step 7: association across effectors, then primitives and their averages.
    let total = motion.len();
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
            if registered[i].0 == registered[j].0 {
                continue;
            }
            let (a, b) = (&registered[i].2, &registered[j].2);
            let together = a
                .iter()
                .filter(|x| b.iter().any(|y| x.0 < y.1 && y.0 < x.1))
                .count();
            let lift = match p.association_measure {
                params::AssociationMeasure::Frames => associate::lift(a, b, total),
                params::AssociationMeasure::Segments => associate::lift_segments(
                    &moving_segments[registered[i].0],
                    a,
                    &moving_segments[registered[j].0],
                    b,
                ),
            };
            if together >= p.min_support && lift >= p.association_threshold {
                pairs.push((i, j, lift));
            } else if associate::phase_locked(a, b, total, p.association_threshold) {
                // Ranked with the weakest lifts: phase-locking says "together", not how
                // strongly.
                pairs.push((i, j, p.association_threshold));
            }
        }
    }
    let effector_of: Vec<usize> = registered.iter().map(|r| r.0).collect();
    let groups = associate::exclusive_groups(&effector_of, &pairs);
    let mut prims: Vec<(Vec<usize>, associate::Intervals)> = Vec::new();
    for g in groups {
        let all: Vec<(usize, usize)> = g.iter().flat_map(|&i| registered[i].2.clone()).collect();
        // Occurrences: stretches where members overlap; for an associated group, only those
        // where at least two effectors take part (the association itself).
        let effectors_in = |w: &(usize, usize)| {
            let mut e: Vec<usize> = g
                .iter()
                .filter(|&&i| registered[i].2.iter().any(|o| o.0 < w.1 && w.0 < o.1))
                .map(|&i| registered[i].0)
                .collect();
            e.sort();
            e.dedup();
            e.len()
        };
        let mut windows: Vec<(usize, usize)> = associate::merge_overlapping(&all)
            .into_iter()
            .filter(|w| g.len() == 1 || effectors_in(w) >= 2)
            .collect();
        let fewest = g.iter().map(|&i| registered[i].2.len()).min().unwrap_or(0);
        if windows.len() < fewest {
            // Phase-locked cycles (both feet of a gait) overlap end to end, so merging runs
            // them into one long window: one cycle of the first member is one occurrence.
            windows = registered[g[0]].2.clone();
            windows.sort_unstable();
        }
        if windows.len() >= p.min_support {
            prims.push((g, windows));
        }
    }
    prims.sort_by_key(|(_, w)| w[0].0);
    let mut primitives = Vec::new();
    for (n, (g, windows)) in prims.into_iter().enumerate() {
        let key_effector = registered[g[0]].0;
        let average = average_windows(
            motion,
            &body,
            &dtw,
            key_effector,
            &windows,
            p.sigma_s * rate,
        )?;
        primitives.push(Primitive {
            name: format!("P{n}"),
            members: g
                .iter()
                .map(|&i| Member {
                    effector: EFFECTORS[registered[i].0].name().into(),
                    labels: registered[i].1.clone(),
                })
                .collect(),
            occurrences: windows
                .iter()
                .map(|&(a, b)| Span::new(a, b, rate))
                .collect(),
            average,
        });
    }
    use sha2::Digest;
    let hash = sha2::Sha256::digest(bytes);
    Ok(Library {
        format: library::FORMAT.into(),
        version: library::VERSION,
        source: Source {
            file: source.into(),
            sha256: hash.iter().map(|b| format!("{b:02x}")).collect(),
            frames: motion.len(),
            frame_rate: rate,
        },
        params: p,
        effectors,
        labels,
        primitives,
    })
}

/// The waist's heading over frames `[a, b)` relative to frame `a`, unwrapped: a turn past
/// half a circle goes on counting (a pirouette's 540° is 540°), where wrapping each frame
/// into ±180° would jump by a whole turn mid-primitive and average two occurrences' ±179°
/// into a flip.
pub(crate) fn relative_yaws(motion: &Motion, a: usize, b: usize) -> Vec<f64> {
    let heading = |f: usize| crate::humanoid::heading::of(motion.frames[f].root_orientation) as f64;
    let yaw0 = heading(a);
    let mut last = 0.0f64;
    (a..b)
        .map(|f| {
            let raw = heading(f) - yaw0;
            let turns = ((last - raw) / std::f64::consts::TAU).round();
            last = raw + turns * std::f64::consts::TAU;
            last
        })
        .collect()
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
    let mut effectors: BTreeMap<String, Vec<[f64; 3]>> = BTreeMap::new();
    for (k, e) in EFFECTORS.iter().enumerate() {
        let base = dof + 9 + 3 * k;
        effectors.insert(
            e.name().into(),
            values
                .iter()
                .map(|r| [r[base], r[base + 1], r[base + 2]])
                .collect(),
        );
    }
    Ok(Average {
        frame_rate: rate,
        effectors,
        angles: values.iter().map(|r| r[..dof].to_vec()).collect(),
        root: values
            .iter()
            .map(|r| [r[dof], r[dof + 1], r[dof + 2], r[dof + 3]])
            .collect(),
        root_height: values.iter().map(|r| r[dof + 4]).collect(),
        root_tilt: values
            .iter()
            .map(|r| {
                let q = glam::DQuat::from_xyzw(r[dof + 5], r[dof + 6], r[dof + 7], r[dof + 8]);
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

#[cfg(test)]
mod yaw_tests {
    use super::relative_yaws;
    use crate::humanoid::{Motion, Pose};

    #[test]
    fn a_720_degree_spin_is_counted_not_wrapped() {
        // Two full turns in 2 s at 120 frames/s, starting from a heading of 170°.
        let frames = (0..240)
            .map(|k| {
                let mut p = Pose::rest();
                let yaw = 170f32.to_radians() + std::f32::consts::TAU * 2.0 * k as f32 / 240.0;
                p.root_orientation = glam::Quat::from_rotation_z(yaw);
                p
            })
            .collect();
        let m = Motion {
            name: "spin".into(),
            frame_rate: 120.0,
            frames,
        };
        let y = relative_yaws(&m, 0, 240);
        let step = std::f64::consts::TAU * 2.0 / 240.0;
        for w in y.windows(2) {
            assert!(
                (w[1] - w[0] - step).abs() < 1e-3,
                "a jump: {} → {}",
                w[0],
                w[1]
            );
        }
        assert!((y[239] - 239.0 * step).abs() < 1e-3, "{}", y[239]);
    }
}
