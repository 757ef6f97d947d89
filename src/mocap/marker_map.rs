//! Marker labels to body landmarks, across the sets of `marker_sets`. Each landmark has
//! alternatives in order of anatomical fidelity (a joint centre between a lateral and a
//! medial marker before a lone lateral one); the first whose markers are all present is
//! used. Hip joint centres are not on the skin: they are estimated from the pelvis markers
//! by Bell's regression (Bell, Pedersen & Brand 1990: posterior 19 %, inferior 30 %,
//! lateral 36 % of the inter-ASIS width), with a sacrum marker standing in for the PSIS
//! midpoint, and front/back waist markers (CMU, OptiTrack, Qualisys animation) for ASIS and
//! PSIS — an approximation whose residual the retargeting reports.

use super::clip::MarkerClip;
use super::error::MocapError;
use super::mapping::{Landmark, LandmarkTrack, MappingFile, REQUIRED};
use super::marker_sets::{recognise, Labels};
use glam::Vec3;
use std::collections::BTreeMap;

use Landmark as L;

/// Alternatives for a landmark; `{s}` is the side letter, each alternative is averaged.
struct Rule {
    left: Landmark,
    right: Landmark,
    alternatives: &'static [&'static [&'static str]],
}

const fn sided(
    left: Landmark,
    right: Landmark,
    alternatives: &'static [&'static [&'static str]],
) -> Rule {
    Rule {
        left,
        right,
        alternatives,
    }
}

const fn central(l: Landmark, alternatives: &'static [&'static [&'static str]]) -> Rule {
    Rule {
        left: l,
        right: l,
        alternatives,
    }
}

const RULES: [Rule; 11] = [
    // Joint centres a model already computed (the Conventional Gait Model's `LHJC`, `LKJC`…)
    // are the landmarks themselves.
    sided(L::LeftHip, L::RightHip, &[&["{s}HJC"]]),
    sided(
        L::LeftKnee,
        L::RightKnee,
        &[
            &["{s}KJC"],
            &["{s}LEK", "{s}MEK"],
            &["{s}KNE", "{s}KNM"],
            &["{s}FLE", "{s}FME"],
            &["{s}KneeOut", "{s}KneeIn"],
            &["{s}KNEELAT", "{s}KNEEMED"],
            &["{s}KNE"],
            &["{s}FLE"],
            &["{s}KneeOut"],
        ],
    ),
    sided(
        L::LeftAnkle,
        L::RightAnkle,
        &[
            &["{s}AJC"],
            &["{s}LM", "{s}MM"],
            &["{s}ANK", "{s}MED"],
            &["{s}FAL", "{s}TAM"],
            &["{s}AnkleOut", "{s}AnkleIn"],
            &["{s}ANKLELAT", "{s}ANKLEMED"],
            &["{s}ANK"],
            &["{s}FAL"],
            &["{s}AnkleOut"],
        ],
    ),
    sided(
        L::LeftToe,
        L::RightToe,
        &[
            &["{s}MT2"],
            &["{s}TOE"],
            &["{s}.TO"],
            &["{s}FM2"],
            &["{s}Forefoot2"],
            &["{s}ToeIn", "{s}ToeOut"],
            &["{s}ForefootIn", "{s}ForefootOut"],
            &["{s}ToeTip"],
        ],
    ),
    central(
        L::Neck,
        &[
            &["C7", "CLAV"],
            &["C7", "JN"],
            &["CV7", "SJN"],
            &["BackTop", "Chest"],
            &["SpineTop", "Chest"],
            &["SpineThoracic2", "Chest"],
            &["C7"],
            &["CV7"],
        ],
    ),
    central(
        L::Spine,
        &[
            &["T10", "XIPH"],
            &["T10", "STRN"],
            &["TV10", "SXS"],
            &["TV7", "SXS"],
            &["BackLeft", "BackRight"],
            &["BackL", "BackR"],
            &["SpineThoracic12"],
            &["T10"],
        ],
    ),
    central(
        L::Head,
        &[
            &["LFHD", "RFHD", "LBHD", "RBHD"],
            &["LAH", "RAH", "LPH", "RPH"],
            &["HeadL", "HeadR", "HeadFront", "HeadTop"],
            &["HeadL", "HeadR", "HeadFront"],
            &["HeadTop", "HeadFront", "HeadSide"],
            &["THEA", "FHEA", "RHEA"],
        ],
    ),
    sided(
        L::LeftShoulder,
        L::RightShoulder,
        &[
            &["{s}SJC"],
            &["{s}SHO"],
            &["{s}CAJ"],
            &["{s}SAE"],
            &["{s}ShoulderTop"],
        ],
    ),
    sided(
        L::LeftElbow,
        L::RightElbow,
        &[
            &["{s}EJC"],
            &["{s}HLE", "{s}HME"],
            &["{s}ElbowOut", "{s}ElbowIn"],
            &["{s}ELB"],
            &["{s}HLE"],
            &["{s}ElbowOut"],
        ],
    ),
    sided(
        L::LeftWrist,
        L::RightWrist,
        &[
            &["{s}WJC"],
            &["{s}WRA", "{s}WRB"],
            &["{s}USP", "{s}RSP"],
            &["{s}WristOut", "{s}WristIn"],
            &["{s}WRI"],
        ],
    ),
    sided(
        L::LeftHandTip,
        L::RightHandTip,
        &[&["{s}FIN"], &["{s}HM2"], &["{s}Hand2"], &["{s}HandOut"]],
    ),
];

/// Pelvis alternatives: four markers (left and right ASIS, left and right PSIS) or three
/// (ASIS pair and a sacrum marker at the PSIS midpoint).
const PELVIS: [&[&str]; 10] = [
    &["LASI", "RASI", "LPSI", "RPSI"],
    &["LASIS", "RASIS", "LPSIS", "RPSIS"],
    &["LIAS", "RIAS", "LIPS", "RIPS"],
    &["LASI", "RASI", "SACR"],
    &["LASI", "RASI", "VSAC"],
    &["LASIS", "RASIS", "SACRUM"],
    &["LASI", "RASI", "SACRUM"],
    &["WaistLFront", "WaistRFront", "WaistBack"],
    &["LFWT", "RFWT", "LBWT", "RBWT"],
    &["WaistLFront", "WaistRFront", "WaistLBack", "WaistRBack"],
];

fn side(name: &str, s: &str) -> String {
    name.replace("{s}", s)
}

/// Which markers make each landmark: (landmark, markers averaged, a lone lateral marker),
/// and the pelvis markers the hips are regressed from where no rule gives them.
struct Resolved {
    rules: Vec<(Landmark, Vec<usize>, bool)>,
    /// Bell's regression's markers, when the hips come from it.
    bell: Option<Vec<usize>>,
    sources: BTreeMap<Landmark, String>,
    preset: String,
}

fn resolve(clip: &MarkerClip, file: Option<&MappingFile>) -> Result<Resolved, MocapError> {
    let usable: Vec<bool> = (0..clip.labels.len())
        .map(|i| !clip.never_seen.contains(&i) && clip.kinds[i] == super::PointKind::Marker)
        .collect();
    let names = Labels::new(&clip.labels, &usable);
    let label = |i: usize| clip.labels[i].clone();
    let mut sources = BTreeMap::new();
    let mut rules: Vec<(Landmark, Vec<usize>, bool)> = Vec::new();
    if let Some(f) = file {
        for (lm, wanted) in &f.landmarks {
            let mut ms = Vec::new();
            for n in wanted.names() {
                let i = clip
                    .marker(&n)
                    .filter(|&i| usable[i])
                    .or_else(|| names.find(&n))
                    .ok_or_else(|| MocapError::Mapping {
                        file: clip.source.clone(),
                        what: format!(
                            "the mapping file names marker {n:?} for {}, which the file lacks",
                            lm.name()
                        ),
                    })?;
                ms.push(i);
            }
            sources.insert(*lm, wanted.names().join("+"));
            rules.push((*lm, ms, false));
        }
    } else {
        for r in &RULES {
            for (s, lm) in [("L", r.left), ("R", r.right)] {
                if rules.iter().any(|x| x.0 == lm) {
                    continue;
                }
                for alt in r.alternatives {
                    let ms: Option<Vec<usize>> =
                        alt.iter().map(|n| names.find(&side(n, s))).collect();
                    if let Some(ms) = ms {
                        // A lone lateral marker, not a joint centre.
                        let lone = ms.len() == 1
                            && !alt[0].ends_with("JC")
                            && matches!(
                                lm,
                                L::LeftKnee | L::RightKnee | L::LeftAnkle | L::RightAnkle
                            );
                        let used: Vec<String> = ms.iter().map(|&i| label(i)).collect();
                        sources.insert(lm, used.join("+"));
                        rules.push((lm, ms, lone));
                        break;
                    }
                }
            }
        }
    }
    let pelvis = PELVIS.iter().find_map(|set| {
        set.iter()
            .map(|n| names.find(n))
            .collect::<Option<Vec<usize>>>()
    });
    let has_hips =
        rules.iter().any(|r| r.0 == L::LeftHip) && rules.iter().any(|r| r.0 == L::RightHip);
    let known = recognise(&names);
    if pelvis.is_none() && !has_hips {
        return Err(MocapError::Mapping {
            file: clip.source.clone(),
            what: format!(
                "no pelvis markers (an ASIS pair with a PSIS pair or a sacrum marker: LASI, RASI with LPSI, RPSI \
                 or SACR; or front and back waist markers: LFWT, RFWT, LBWT, RBWT or WaistLFront… WaistRBack) \
                 and no mapping for left_hip/right_hip; marker set: {}; markers in the file: {}; \
                 write a mapping file, e.g. [landmarks] left_hip = \"MARKER\" … (see README), and pass it with --mapping",
                known.describe(),
                clip.labels.join(", ")
            ),
        });
    }
    if let (Some(p), false) = (&pelvis, has_hips) {
        let used: Vec<String> = p.iter().map(|&i| label(i)).collect();
        let how = format!("Bell regression from {}", used.join(", "));
        sources.insert(L::LeftHip, how.clone());
        sources.insert(L::RightHip, how);
    }
    let have: Vec<Landmark> = rules
        .iter()
        .map(|r| r.0)
        .chain(pelvis.iter().flat_map(|_| [L::LeftHip, L::RightHip]))
        .collect();
    let missing: Vec<String> = REQUIRED
        .iter()
        .filter(|l| !have.contains(l))
        .map(|l| l.name())
        .collect();
    if !missing.is_empty() {
        return Err(MocapError::Mapping {
            file: clip.source.clone(),
            what: format!(
                "could not find markers for {}; marker set: {}; pass a mapping file with --mapping",
                missing.join(", "),
                known.describe()
            ),
        });
    }
    let preset = if file.is_some() {
        "mapping file".to_string()
    } else if known.recognised {
        known.set.to_string()
    } else {
        format!("markers (nearest set: {})", known.set)
    };
    Ok(Resolved {
        rules,
        bell: pelvis.filter(|_| !has_hips),
        sources,
        preset,
    })
}

/// The markers the landmarks are made of (indices into the clip): what a marker take's
/// motion is measured by, and so where gap filling's holds matter (see
/// [`super::markers::held_ends`]).
pub fn used_markers(
    clip: &MarkerClip,
    file: Option<&MappingFile>,
) -> Result<Vec<usize>, MocapError> {
    let r = resolve(clip, file)?;
    let mut used: Vec<usize> = r
        .rules
        .iter()
        .flat_map(|x| x.1.iter().copied())
        .chain(r.bell.into_iter().flatten())
        .collect();
    used.sort_unstable();
    used.dedup();
    Ok(used)
}

/// Maps markers onto landmarks. A lone lateral knee or ankle marker is moved 5 cm / 3.5 cm
/// medially toward the other side.
pub fn marker_landmarks(
    clip: &MarkerClip,
    file: Option<&MappingFile>,
) -> Result<LandmarkTrack, MocapError> {
    let Resolved {
        rules,
        bell,
        sources,
        preset,
    } = resolve(clip, file)?;
    let mut frames = Vec::with_capacity(clip.frames.len());
    for row in &clip.frames {
        let mut m = BTreeMap::new();
        if let Some(p) = &bell {
            let (l, r) = if p.len() == 4 {
                bell_hips(row[p[0]], row[p[1]], row[p[2]], row[p[3]])
            } else {
                bell_hips(row[p[0]], row[p[1]], row[p[2]], row[p[2]])
            };
            m.insert(L::LeftHip, l);
            m.insert(L::RightHip, r);
        }
        for (lm, ms, _) in &rules {
            let mean = ms.iter().map(|&i| row[i]).sum::<Vec3>() / ms.len() as f32;
            m.insert(*lm, mean);
        }
        // Lone lateral markers: move toward the body's midline.
        for (lm, _, lone) in &rules {
            if !*lone {
                continue;
            }
            let (mid_l, mid_r) = (m[&L::LeftHip], m[&L::RightHip]);
            let medial = match lm {
                L::LeftKnee | L::LeftAnkle => (mid_r - mid_l).normalize_or_zero(),
                _ => (mid_l - mid_r).normalize_or_zero(),
            };
            let d = if matches!(lm, L::LeftKnee | L::RightKnee) {
                0.05
            } else {
                0.035
            };
            if let Some(p) = m.get_mut(lm) {
                *p += medial * d;
            }
        }
        frames.push(m);
    }
    Ok(LandmarkTrack {
        frame_rate: clip.frame_rate,
        frames,
        preset,
        sources,
    })
}

/// Hip joint centres from the pelvis markers (Bell, Pedersen & Brand 1990).
pub fn bell_hips(lasi: Vec3, rasi: Vec3, lpsi: Vec3, rpsi: Vec3) -> (Vec3, Vec3) {
    let mid_asis = 0.5 * (lasi + rasi);
    let mid_psis = 0.5 * (lpsi + rpsi);
    let y = (lasi - rasi).normalize_or(Vec3::Y); // to the left
    let fwd = (mid_asis - mid_psis).reject_from(y).normalize_or(Vec3::X);
    let up = fwd.cross(y);
    let w = (lasi - rasi).length();
    let base = mid_asis - 0.19 * w * fwd - 0.30 * w * up;
    (base + 0.36 * w * y, base - 0.36 * w * y)
}
