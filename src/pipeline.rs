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

/// A motion ready for the humanoid, and how it was obtained.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub motion: Motion,
    pub capture: Option<Capture>,
    pub report: Option<RetargetReport>,
}

/// Reads any supported file as a humanoid motion.
pub fn load_motion(
    model: &Model,
    path: &Path,
    mapping: Option<&MappingFile>,
) -> Result<Loaded, PipelineError> {
    let bytes = std::fs::read(path).map_err(|source| MocapError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    load_motion_bytes(model, &bytes, path, mapping)
}

/// As [`load_motion`], from bytes already in memory.
pub fn load_motion_bytes(
    model: &Model,
    bytes: &[u8],
    path: &Path,
    mapping: Option<&MappingFile>,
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
                });
            }
        }
    }
    let capture = mocap::load_bytes(bytes, path)?;
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let track = match &capture {
        Capture::Skeleton(clip) => {
            if mapping.is_none() {
                if let Some(mut motion) = export::from_skeleton_clip(model, clip) {
                    motion.name = name;
                    return Ok(Loaded {
                        motion,
                        capture: Some(capture),
                        report: None,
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
