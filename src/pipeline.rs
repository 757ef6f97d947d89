//! From a file on disk to a humanoid motion: whichever the file is — a capture (BVH of any
//! skeleton, C3D, marker CSV), a BVH written by odori on the humanoid's own skeleton, or a
//! motion CSV — the answer is a [`Motion`], with the retargeting report when there was
//! retargeting to do. This is the one entry point the commands share.

use crate::humanoid::export;
use crate::humanoid::retarget::{retarget, RetargetReport};
use crate::humanoid::{HumanoidError, Model, Motion};
use crate::mocap::mapping::{self, MappingFile};
use crate::mocap::{self, Capture, MocapError};
use std::path::Path;

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    #[error(transparent)]
    Mocap(#[from] MocapError),
    #[error(transparent)]
    Humanoid(#[from] HumanoidError),
}

/// A half-open frame range `A..B` (`0..2` is frames 0 and 1); `A..` runs to the end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRange(pub usize, pub Option<usize>);

impl std::str::FromStr for FrameRange {
    type Err = String;
    fn from_str(s: &str) -> Result<FrameRange, String> {
        let (a, b) = s
            .split_once("..")
            .ok_or(format!("{s:?}: expected A..B, e.g. 0..30"))?;
        let p = |v: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|e| format!("{s:?}: {v:?}: {e}"))
        };
        let a = if a.is_empty() { 0 } else { p(a)? };
        let b = if b.is_empty() { None } else { Some(p(b)?) };
        if b.is_some_and(|b| b <= a) {
            return Err(format!(
                "{s:?}: the range is empty (A..B is half-open: B must exceed A)"
            ));
        }
        Ok(FrameRange(a, b))
    }
}

/// A frame range that reaches past the motion.
#[derive(Debug, Clone, thiserror::Error)]
#[error("frames {start}..{end} are outside the motion, which has {len} frames (0..{len})")]
pub struct OutsideMotion {
    pub start: usize,
    pub end: usize,
    pub len: usize,
}

impl FrameRange {
    /// The concrete range over a motion of `len` frames.
    pub fn resolve(self, len: usize) -> Result<std::ops::Range<usize>, OutsideMotion> {
        let end = self.1.unwrap_or(len);
        if end > len || self.0 >= len {
            return Err(OutsideMotion {
                start: self.0,
                end,
                len,
            });
        }
        Ok(self.0..end)
    }
}

/// A motion ready for the humanoid, and how it was obtained.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub motion: Motion,
    pub capture: Option<Capture>,
    pub report: Option<RetargetReport>,
    /// The capture's landmarks that were retargeted, frame for frame with `motion` (none
    /// for a humanoid motion read as it is).
    pub track: Option<mapping::LandmarkTrack>,
    /// Frames cut from the marker take's start and end, in which no marker was measured
    /// (see [`mocap::markers::cut_unmeasured_ends`]); `capture` and `motion` begin after
    /// them.
    pub cut_ends: (usize, usize),
    /// Frames cut next, at the ends of what is left, in which a marker the motion is made
    /// of is held by gap filling (see [`mocap::markers::cut_held_ends`]); `capture` and
    /// `motion` begin after these too.
    pub held_ends: mocap::markers::HeldEnds,
}

/// Which end effectors (in the analysis order: left hand, right hand, left foot, right
/// foot) the capture recorded: those retargeting had a wrist or ankle for. A humanoid
/// motion (no retargeting) has them all.
pub fn recorded_effectors(loaded: &Loaded) -> [bool; 4] {
    let Some(report) = &loaded.report else {
        return [true; 4];
    };
    crate::analysis::frames::EFFECTORS.map(|e| report.per_effector.contains_key(e.name()))
}

/// The capture's own waist, wrist and ankle points, frame for frame with the motion and
/// scaled to the humanoid's size (the retargeting scale): what the analysis segments and
/// labels by default (`--body auto`; BENCHMARKS.md, "Which body"). `None` for a humanoid
/// motion read as it is, or a capture without hip landmarks.
pub fn own_points(loaded: &Loaded) -> Option<crate::analysis::frames::BodyPoints> {
    let (track, report) = (loaded.track.as_ref()?, loaded.report.as_ref()?);
    Some(crate::analysis::frames::from_track(track)?.scaled(report.scale as f64))
}

/// What the reader does with a marker take's frames that have no measured marker at its
/// start and end, and then with those in which a marker the motion is made of is held (see
/// [`mocap::markers::cut_unmeasured_ends`], [`mocap::markers::cut_held_ends`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnmeasuredEnds {
    /// Cut them: the motion is what was measured (every command does).
    Cut,
    /// Keep them, gap filling's still copies: the motion's frames are the file's, one for
    /// one (as odori read every take before 2026-12-21).
    Kept,
}

/// Reads any supported file as a humanoid motion.
pub fn load_motion(
    model: &Model,
    path: &Path,
    mapping: Option<&MappingFile>,
) -> Result<Loaded, PipelineError> {
    load_motion_with(model, path, mapping, UnmeasuredEnds::Cut)
}

/// As [`load_motion`], choosing what becomes of a marker take's unmeasured ends.
pub fn load_motion_with(
    model: &Model,
    path: &Path,
    mapping: Option<&MappingFile>,
    ends: UnmeasuredEnds,
) -> Result<Loaded, PipelineError> {
    let bytes = std::fs::read(path).map_err(|source| MocapError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    load_motion_bytes_with(model, &bytes, path, mapping, ends)
}

/// As [`load_motion`], from bytes already in memory.
pub fn load_motion_bytes(
    model: &Model,
    bytes: &[u8],
    path: &Path,
    mapping: Option<&MappingFile>,
) -> Result<Loaded, PipelineError> {
    load_motion_bytes_with(model, bytes, path, mapping, UnmeasuredEnds::Cut)
}

/// As [`load_motion_with`], from bytes already in memory.
pub fn load_motion_bytes_with(
    model: &Model,
    bytes: &[u8],
    path: &Path,
    mapping: Option<&MappingFile>,
    ends: UnmeasuredEnds,
) -> Result<Loaded, PipelineError> {
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    if is_csv {
        if let Ok(text) = std::str::from_utf8(bytes) {
            if export::is_motion_csv(text) {
                let motion = export::from_csv(model, text, path)?;
                return Ok(Loaded {
                    motion,
                    capture: None,
                    report: None,
                    track: None,
                    cut_ends: (0, 0),
                    held_ends: Default::default(),
                });
            }
        }
    }
    let mut capture = mocap::load_bytes(bytes, path)?;
    let (cut_ends, held_ends) = match &mut capture {
        Capture::Markers(clip) if ends == UnmeasuredEnds::Cut => {
            let cut = mocap::markers::cut_unmeasured_ends(clip);
            // A take the landmarks cannot be found in gets the retargeting's own message.
            let held = match mapping::used_markers(clip, mapping) {
                Ok(used) => mocap::markers::cut_held_ends(clip, &used),
                Err(_) => Default::default(),
            };
            (cut, held)
        }
        _ => ((0, 0), Default::default()),
    };
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let track = match &capture {
        Capture::Skeleton(clip) => {
            if mapping.is_none() {
                let own = export::from_skeleton_clip(model, clip)
                    .or_else(|| crate::humanoid::gltf_anim::from_gltf_clip(model, clip));
                if let Some(mut motion) = own {
                    motion.name = name;
                    return Ok(Loaded {
                        motion,
                        capture: Some(capture),
                        report: None,
                        track: None,
                        cut_ends: (0, 0),
                        held_ends: Default::default(),
                    });
                }
            }
            mapping::skeleton_landmarks(clip, mapping)?
        }
        Capture::Markers(clip) => mapping::marker_landmarks(clip, mapping)?,
    };
    let (motion, report) = retarget(model, &track, &name)?;
    Ok(Loaded {
        motion,
        capture: Some(capture),
        report: Some(report),
        track: Some(track),
        cut_ends,
        held_ends,
    })
}

static DEFAULT_DANCE: &[u8] = include_bytes!("../tests/data/cmu_05_02_pirouette.bvh");

/// The built-in default motion: CMU subject 05, trial 02 (a dance with a pirouette),
/// retargeted onto the humanoid.
pub fn default_dance(model: &Model) -> Result<Motion, PipelineError> {
    let loaded = load_motion_bytes(
        model,
        DEFAULT_DANCE,
        Path::new("cmu_05_02_pirouette.bvh"),
        None,
    )?;
    let mut m = loaded.motion;
    m.name = "CMU 05_02 (built-in dance)".into();
    Ok(m)
}

/// The file formats a humanoid motion can be written as, by extension.
pub const MOTION_OUTPUTS: &str =
    ".bvh, .csv, .seq (Choreonoid body motion) or .glb (glTF animation)";

/// The output's extension (lower case) when odori can write a motion there: check before
/// long work, so a typo fails at once.
pub fn check_motion_output(path: &Path) -> Result<String, WriteError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ["bvh", "csv", "seq", "glb"].contains(&ext.as_str()) {
        Ok(ext)
    } else {
        Err(WriteError::Extension {
            file: path.to_path_buf(),
        })
    }
}

/// Writes a humanoid motion by the output's extension: `.bvh` (the humanoid's skeleton),
/// `.csv` (root pose + angles), `.seq` (Choreonoid, with the ZMP, and the humanoid's
/// `humanoid31.body` beside it) or `.glb` (the model with a glTF animation). Written to a
/// temporary name, then renamed.
pub fn write_motion(model: &Model, motion: &Motion, path: &Path) -> Result<(), WriteError> {
    let ext = check_motion_output(path)?;
    let bytes = match ext.as_str() {
        "bvh" => crate::mocap::bvh::write(&export::to_skeleton_clip(model, motion)).into_bytes(),
        "csv" => export::to_csv(model, motion).into_bytes(),
        "seq" => {
            let track = crate::synthesis::zmp::zmp_smoothed(
                model,
                motion,
                crate::synthesis::balance::ZMP_SMOOTHING_S,
            )?;
            let zmp: Vec<[f64; 3]> = track.frames.iter().map(|f| f.zmp.to_array()).collect();
            // The robot the motion is for, beside it, so Choreonoid loads the two together.
            let body = path.with_file_name(crate::humanoid::body_file::BODY_NAME);
            crate::output::write_atomic(
                &body,
                crate::humanoid::body_file::to_body(model).as_bytes(),
            )?;
            crate::humanoid::choreonoid::to_seq(motion, Some(&zmp)).into_bytes()
        }
        _ => crate::humanoid::gltf_anim::to_glb(model, motion)?,
    };
    crate::output::write_atomic(path, &bytes)?;
    Ok(())
}

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    #[error("{}: the output must end in {MOTION_OUTPUTS}", file.display())]
    Extension { file: std::path::PathBuf },
    #[error(transparent)]
    Humanoid(#[from] HumanoidError),
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
}
