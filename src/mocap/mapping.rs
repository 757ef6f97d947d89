//! Which point of a capture is which body landmark. Skeletons name their joints in a handful
//! of conventions (CMU/cgspeed, the Daz-style cgspeed export, MotionBuilder/Mixamo, odori's
//! own humanoid, generic "LeftHip/LeftKnee" files) and marker files follow Vicon Plug-in Gait
//! or related sets; a preset per convention, detected automatically, overridable by a TOML
//! file. The retargeter only ever sees landmarks, so every source drives the humanoid the
//! same way.

use super::clip::SkeletonClip;
use super::error::MocapError;
pub use super::marker_map::{bell_hips, marker_landmarks, used_markers};
use glam::Vec3;
use std::collections::BTreeMap;

/// Body landmarks, the common language between captures and the humanoid.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Landmark {
    LeftHip,
    RightHip,
    Spine,
    Neck,
    Head,
    LeftShoulder,
    LeftElbow,
    LeftWrist,
    LeftHandTip,
    RightShoulder,
    RightElbow,
    RightWrist,
    RightHandTip,
    LeftKnee,
    LeftAnkle,
    LeftToe,
    RightKnee,
    RightAnkle,
    RightToe,
}

pub const ALL_LANDMARKS: [Landmark; 19] = [
    Landmark::LeftHip,
    Landmark::RightHip,
    Landmark::Spine,
    Landmark::Neck,
    Landmark::Head,
    Landmark::LeftShoulder,
    Landmark::LeftElbow,
    Landmark::LeftWrist,
    Landmark::LeftHandTip,
    Landmark::RightShoulder,
    Landmark::RightElbow,
    Landmark::RightWrist,
    Landmark::RightHandTip,
    Landmark::LeftKnee,
    Landmark::LeftAnkle,
    Landmark::LeftToe,
    Landmark::RightKnee,
    Landmark::RightAnkle,
    Landmark::RightToe,
];

impl Landmark {
    /// Where the landmark sits on odori's humanoid: the link and the point in that link.
    /// The humanoid's own BVH puts an End Site at each point off its link's origin, which
    /// is how a BVH odori wrote is read back ([`HUMANOID_PRESET`]): one table for both.
    pub fn on_humanoid(self) -> (&'static str, Vec3) {
        let o = Vec3::ZERO;
        match self {
            L::LeftHip => ("left_hip_yaw", o),
            L::RightHip => ("right_hip_yaw", o),
            L::Spine => ("chest_yaw", o),
            L::Neck => ("neck_yaw", o),
            L::Head => ("neck_pitch", Vec3::new(0.0, 0.0, 0.1)),
            L::LeftShoulder => ("left_shoulder_pitch", o),
            L::RightShoulder => ("right_shoulder_pitch", o),
            L::LeftElbow => ("left_elbow_pitch", o),
            L::RightElbow => ("right_elbow_pitch", o),
            L::LeftWrist => ("left_wrist_yaw", o),
            L::RightWrist => ("right_wrist_yaw", o),
            L::LeftHandTip => ("left_wrist_roll", Vec3::new(0.0, 0.0, -0.1)),
            L::RightHandTip => ("right_wrist_roll", Vec3::new(0.0, 0.0, -0.1)),
            L::LeftKnee => ("left_knee_pitch", o),
            L::RightKnee => ("right_knee_pitch", o),
            L::LeftAnkle => ("left_ankle_pitch", o),
            L::RightAnkle => ("right_ankle_pitch", o),
            L::LeftToe => ("left_ankle_roll", Vec3::new(0.14, 0.0, -0.04)),
            L::RightToe => ("right_ankle_roll", Vec3::new(0.14, 0.0, -0.04)),
        }
    }

    /// The landmark on the other side of the body (itself for the spine, neck and head):
    /// what a mirrored capture has here.
    pub fn mirrored(self) -> Landmark {
        use Landmark as L;
        match self {
            L::LeftHip => L::RightHip,
            L::RightHip => L::LeftHip,
            L::LeftShoulder => L::RightShoulder,
            L::RightShoulder => L::LeftShoulder,
            L::LeftElbow => L::RightElbow,
            L::RightElbow => L::LeftElbow,
            L::LeftWrist => L::RightWrist,
            L::RightWrist => L::LeftWrist,
            L::LeftHandTip => L::RightHandTip,
            L::RightHandTip => L::LeftHandTip,
            L::LeftKnee => L::RightKnee,
            L::RightKnee => L::LeftKnee,
            L::LeftAnkle => L::RightAnkle,
            L::RightAnkle => L::LeftAnkle,
            L::LeftToe => L::RightToe,
            L::RightToe => L::LeftToe,
            other => other,
        }
    }

    pub fn name(self) -> String {
        serde_json::to_value(self)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default()
    }
}

/// Landmarks every mapping must provide: without the waist points nothing can be placed.
pub const REQUIRED: [Landmark; 6] = [
    Landmark::LeftHip,
    Landmark::RightHip,
    Landmark::LeftKnee,
    Landmark::RightKnee,
    Landmark::LeftAnkle,
    Landmark::RightAnkle,
];

/// Landmark positions per frame (metres, odori axes); `None` where the source lacks one.
#[derive(Debug, Clone, PartialEq)]
pub struct LandmarkTrack {
    pub frame_rate: f64,
    pub frames: Vec<BTreeMap<Landmark, Vec3>>,
    /// Name of the preset (or "mapping file") used.
    pub preset: String,
    /// Which source point(s) each landmark came from.
    pub sources: BTreeMap<Landmark, String>,
}

/// Where a skeleton landmark comes from: a joint's position, or its End Site (`name:end`).
struct SkelPreset {
    name: &'static str,
    entries: Entries,
}

/// The name of the preset for odori's own humanoid skeleton.
pub const HUMANOID_PRESET: &str = "odori humanoid";

/// A preset's joint names per landmark, in order of preference.
enum Entries {
    Table(&'static [(Landmark, &'static [&'static str])]),
    /// odori's humanoid, from [`Landmark::on_humanoid`]: the link's joint, or its End Site
    /// where the point is off the link's origin.
    Humanoid,
}

impl Entries {
    fn names(&self) -> Vec<(Landmark, Vec<String>)> {
        match self {
            Entries::Table(t) => t
                .iter()
                .map(|(lm, names)| (*lm, names.iter().map(|n| n.to_string()).collect()))
                .collect(),
            Entries::Humanoid => ALL_LANDMARKS
                .iter()
                .map(|&lm| match lm.on_humanoid() {
                    (link, p) if p == Vec3::ZERO => (lm, vec![link.to_string()]),
                    (link, _) => (lm, vec![format!("{link}:end")]),
                })
                .collect(),
        }
    }
}

use Landmark as L;

const SKELETON_PRESETS: [SkelPreset; 5] = [
    SkelPreset {
        name: HUMANOID_PRESET,
        entries: Entries::Humanoid,
    },
    SkelPreset {
        name: "CMU / cgspeed",
        entries: Entries::Table(&[
            (L::LeftHip, &["LeftUpLeg"]),
            (L::RightHip, &["RightUpLeg"]),
            (L::Spine, &["Spine"]),
            (L::Neck, &["Neck"]),
            (L::Head, &["Head"]),
            (L::LeftShoulder, &["LeftArm"]),
            (L::RightShoulder, &["RightArm"]),
            (L::LeftElbow, &["LeftForeArm"]),
            (L::RightElbow, &["RightForeArm"]),
            (L::LeftWrist, &["LeftHand"]),
            (L::RightWrist, &["RightHand"]),
            (L::LeftHandTip, &["LeftFingerBase", "LeftHand:end"]),
            (L::RightHandTip, &["RightFingerBase", "RightHand:end"]),
            (L::LeftKnee, &["LeftLeg"]),
            (L::RightKnee, &["RightLeg"]),
            (L::LeftAnkle, &["LeftFoot"]),
            (L::RightAnkle, &["RightFoot"]),
            (L::LeftToe, &["LeftToeBase"]),
            (L::RightToe, &["RightToeBase"]),
        ]),
    },
    SkelPreset {
        name: "cgspeed Daz-style (hip, abdomen, lThigh…)",
        entries: Entries::Table(&[
            (L::LeftHip, &["lThigh"]),
            (L::RightHip, &["rThigh"]),
            (L::Spine, &["abdomen"]),
            (L::Neck, &["neck"]),
            (L::Head, &["head"]),
            (L::LeftShoulder, &["lShldr"]),
            (L::RightShoulder, &["rShldr"]),
            (L::LeftElbow, &["lForeArm"]),
            (L::RightElbow, &["rForeArm"]),
            (L::LeftWrist, &["lHand"]),
            (L::RightWrist, &["rHand"]),
            (L::LeftHandTip, &["lMid1", "lHand:end"]),
            (L::RightHandTip, &["rMid1", "rHand:end"]),
            (L::LeftKnee, &["lShin"]),
            (L::RightKnee, &["rShin"]),
            (L::LeftAnkle, &["lFoot"]),
            (L::RightAnkle, &["rFoot"]),
            (L::LeftToe, &["lFoot:end", "lToe"]),
            (L::RightToe, &["rFoot:end", "rToe"]),
        ]),
    },
    SkelPreset {
        name: "MotionBuilder / Mixamo",
        entries: Entries::Table(&[
            (L::LeftHip, &["LeftUpLeg"]),
            (L::RightHip, &["RightUpLeg"]),
            (L::Spine, &["Spine"]),
            (L::Neck, &["Neck"]),
            (L::Head, &["Head"]),
            (L::LeftShoulder, &["LeftArm"]),
            (L::RightShoulder, &["RightArm"]),
            (L::LeftElbow, &["LeftForeArm"]),
            (L::RightElbow, &["RightForeArm"]),
            (L::LeftWrist, &["LeftHand"]),
            (L::RightWrist, &["RightHand"]),
            (L::LeftHandTip, &["LeftHandMiddle1", "LeftHand:end"]),
            (L::RightHandTip, &["RightHandMiddle1", "RightHand:end"]),
            (L::LeftKnee, &["LeftLeg"]),
            (L::RightKnee, &["RightLeg"]),
            (L::LeftAnkle, &["LeftFoot"]),
            (L::RightAnkle, &["RightFoot"]),
            (L::LeftToe, &["LeftToeBase", "LeftToe_End"]),
            (L::RightToe, &["RightToeBase", "RightToe_End"]),
        ]),
    },
    SkelPreset {
        name: "generic (LeftHip, LeftKnee, LeftAnkle…)",
        entries: Entries::Table(&[
            (L::LeftHip, &["LeftHip"]),
            (L::RightHip, &["RightHip"]),
            (L::Spine, &["Chest", "Spine"]),
            (L::Neck, &["Neck"]),
            (L::Head, &["Head"]),
            (L::LeftShoulder, &["LeftShoulder"]),
            (L::RightShoulder, &["RightShoulder"]),
            (L::LeftElbow, &["LeftElbow"]),
            (L::RightElbow, &["RightElbow"]),
            (L::LeftWrist, &["LeftWrist"]),
            (L::RightWrist, &["RightWrist"]),
            (L::LeftHandTip, &["LeftWrist:end"]),
            (L::RightHandTip, &["RightWrist:end"]),
            (L::LeftKnee, &["LeftKnee"]),
            (L::RightKnee, &["RightKnee"]),
            (L::LeftAnkle, &["LeftAnkle"]),
            (L::RightAnkle, &["RightAnkle"]),
            (L::LeftToe, &["LeftToe", "LeftAnkle:end"]),
            (L::RightToe, &["RightToe", "RightAnkle:end"]),
        ]),
    },
];

/// A user's mapping file: `[landmarks]` with `left_hip = "JointName"` (or `"Joint:end"`)
/// for skeletons, or `left_hip = ["MARKER", "MARKER"]` (the mean of those markers) for
/// marker files.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MappingFile {
    pub landmarks: BTreeMap<Landmark, OneOrMany>,
}

#[derive(Debug, Clone, serde::Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    One(String),
    Many(Vec<String>),
}

impl OneOrMany {
    pub(crate) fn names(&self) -> Vec<String> {
        match self {
            OneOrMany::One(s) => vec![s.clone()],
            OneOrMany::Many(v) => v.clone(),
        }
    }
}

impl MappingFile {
    /// Reads a TOML mapping file; errors name the file and line.
    pub fn read(path: &std::path::Path) -> Result<MappingFile, MocapError> {
        let text = std::fs::read_to_string(path).map_err(|source| MocapError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        toml::from_str(&text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start].matches('\n').count() + 1)
                .unwrap_or(1);
            MocapError::parse(path, super::Location::Line(line), e.message().to_string())
        })
    }
}

fn strip_prefix(name: &str) -> &str {
    name.rsplit_once(':').map_or(name, |(_, n)| n)
}

/// Finds a joint (or `joint:end` End Site) by name, ignoring case and namespace prefixes
/// such as `mixamorig:`.
fn find_skel(clip: &SkeletonClip, want: &str) -> Option<(usize, bool)> {
    let (name, end) = match want.strip_suffix(":end") {
        Some(n) => (n, true),
        None => (want, false),
    };
    let j = clip
        .joints
        .iter()
        .position(|j| strip_prefix(&j.name).eq_ignore_ascii_case(name))?;
    if end && clip.joints[j].end_site.is_none() {
        return None;
    }
    Some((j, end))
}

/// A landmark taken from a joint (or its End Site when the flag is set), with the name used.
type Chosen = (Landmark, usize, bool, String);

/// Maps a skeleton onto landmarks with the best-matching preset, or with `file`.
pub fn skeleton_landmarks(
    clip: &SkeletonClip,
    file: Option<&MappingFile>,
) -> Result<LandmarkTrack, MocapError> {
    let mut chosen: Vec<Chosen> = Vec::new();
    let preset_name;
    if let Some(f) = file {
        preset_name = "mapping file".to_string();
        for (lm, names) in &f.landmarks {
            let n = names.names();
            let want = n.first().cloned().unwrap_or_default();
            let (j, end) = find_skel(clip, &want).ok_or_else(|| MocapError::Mapping {
                file: clip.source.clone(),
                what: format!(
                    "the mapping file names {want:?} for {} but the skeleton has no such joint",
                    lm.name()
                ),
            })?;
            chosen.push((*lm, j, end, want));
        }
    } else {
        let mut best: Option<(&SkelPreset, Vec<Chosen>)> = None;
        for p in &SKELETON_PRESETS {
            let found: Vec<_> = p
                .entries
                .names()
                .into_iter()
                .filter_map(|(lm, names)| {
                    names
                        .iter()
                        .find_map(|n| find_skel(clip, n).map(|(j, e)| (lm, j, e, n.clone())))
                })
                .collect();
            if best.as_ref().is_none_or(|(_, b)| found.len() > b.len()) {
                best = Some((p, found));
            }
        }
        let (p, found) = best.expect("presets exist");
        preset_name = p.name.to_string();
        chosen = found;
    }
    let have: Vec<Landmark> = chosen.iter().map(|c| c.0).collect();
    let missing: Vec<String> = REQUIRED
        .iter()
        .filter(|l| !have.contains(l))
        .map(|l| l.name())
        .collect();
    if !missing.is_empty() {
        let joints: Vec<&str> = clip.joints.iter().map(|j| j.name.as_str()).collect();
        return Err(MocapError::Mapping {
            file: clip.source.clone(),
            what: format!(
                "unknown skeleton: could not find {} (best preset: {preset_name}); joints in the file: {}; \
                 write a mapping file (see README) and pass it with --mapping",
                missing.join(", "),
                joints.join(", ")
            ),
        });
    }
    let mut frames = Vec::with_capacity(clip.frames.len());
    for f in 0..clip.frames.len() {
        let (pos, ends) = clip.positions(f);
        let mut m = BTreeMap::new();
        for (lm, j, end, _) in &chosen {
            let p = if *end { ends[*j] } else { Some(pos[*j]) };
            if let Some(p) = p {
                m.insert(*lm, p);
            }
        }
        frames.push(m);
    }
    Ok(LandmarkTrack {
        frame_rate: clip.frame_rate(),
        frames,
        preset: preset_name,
        sources: chosen.into_iter().map(|(lm, _, _, n)| (lm, n)).collect(),
    })
}
