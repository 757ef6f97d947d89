//! What the archive keeps of a capture for search: each end effector's trajectory in its
//! limb's body-centred frame (SPEC §2.1, so the right limbs are mirror images of the left
//! and a mirrored performance is a match), smoothed like the analysis and resampled to
//! [`SEARCH_RATE`] — the rate at which the analysis compares shapes, 4× fewer samples than
//! a 120 Hz capture for the same answer.

use super::ArchiveError;
use crate::analysis::frames::{from_motion, to_body_frames};
use crate::analysis::library::Library;
use crate::analysis::params::AnalysisParams;
use crate::humanoid::{Model, Motion};
use glam::DVec3;

/// Samples per second of the stored trajectories (at most; slower captures keep their rate).
pub const SEARCH_RATE: f64 = 30.0;

/// One effector's search trajectory and its real sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub rate: f64,
    pub points: Vec<DVec3>,
}

/// A capture ready to be stored.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub name: String,
    pub path: String,
    pub sha256: String,
    pub format: String,
    pub frames: usize,
    pub frame_rate: f64,
    pub library: Option<Library>,
    /// Indexed like [`EFFECTORS`](crate::analysis::frames::EFFECTORS).
    pub trajectories: Vec<Trajectory>,
}

/// A body-frame trajectory sampled at `rate` as search compares it: smoothed with σ =
/// `sigma_s` seconds, resampled down to [`SEARCH_RATE`], with its real sample rate.
pub fn search_trajectory(points: &[DVec3], rate: f64, sigma_s: f64) -> Trajectory {
    let sm = crate::analysis::smooth::gaussian(points, sigma_s, rate);
    let points = crate::analysis::resample(&sm, rate, SEARCH_RATE);
    let real = if points.len() > 1 && sm.len() > 1 {
        (points.len() - 1) as f64 * rate / (sm.len() - 1) as f64
    } else {
        rate
    };
    Trajectory { rate: real, points }
}

/// The four search trajectories of a motion.
pub fn trajectories(model: &Model, motion: &Motion) -> Result<Vec<Trajectory>, ArchiveError> {
    let sigma = AnalysisParams::default().sigma_s;
    let rate = motion.frame_rate as f64;
    let body = to_body_frames(&from_motion(model, motion)?);
    Ok(body
        .iter()
        .map(|t| search_trajectory(t, rate, sigma))
        .collect())
}

/// The SHA-256 of a file's bytes, hex: a capture's identity in the archive.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Prepares a capture: hash, analysis (segments, labels, primitives) and trajectories.
pub fn prepare(
    model: &Model,
    motion: &Motion,
    name: &str,
    path: &str,
    format: &str,
    bytes: &[u8],
) -> Result<Prepared, ArchiveError> {
    prepare_recorded(model, motion, None, name, path, format, bytes, [true; 4])
}

/// As [`prepare`], for a capture that recorded only some end effectors (see
/// [`crate::analysis::analyze_recorded`]), segmented and labelled on its own points where
/// given (see [`crate::pipeline::own_points`]).
#[allow(clippy::too_many_arguments)]
pub fn prepare_recorded(
    model: &Model,
    motion: &Motion,
    own: Option<&crate::analysis::frames::BodyPoints>,
    name: &str,
    path: &str,
    format: &str,
    bytes: &[u8],
    recorded: [bool; 4],
) -> Result<Prepared, ArchiveError> {
    let sha256 = sha256_hex(bytes);
    let library = crate::analysis::analyze_body(
        model,
        motion,
        own,
        name,
        bytes,
        AnalysisParams::default(),
        recorded,
    )?;
    Ok(Prepared {
        name: name.into(),
        path: path.into(),
        sha256,
        format: format.into(),
        frames: motion.len(),
        frame_rate: motion.frame_rate as f64,
        library: Some(library),
        trajectories: trajectories(model, motion)?,
    })
}

/// The query: effector `effector` of `motion` over frames `[a, b)`, as the archive stores
/// it (the whole trajectory is computed and then cut, so a snippet of an archived capture
/// is sample for sample what the archive holds).
pub fn query_trajectory(
    model: &Model,
    motion: &Motion,
    effector: crate::analysis::frames::Effector,
    frames: std::ops::Range<usize>,
) -> Result<Trajectory, ArchiveError> {
    let all = trajectories(model, motion)?.swap_remove(effector.index());
    let per_frame = all.rate / motion.frame_rate as f64;
    let a = (frames.start as f64 * per_frame).round() as usize;
    let b = ((frames.end as f64 * per_frame).round() as usize).min(all.points.len());
    if a >= b {
        return Err(ArchiveError::Query {
            what: format!(
                "frames {}..{} of {} are empty at {:.0} Hz",
                frames.start,
                frames.end,
                effector.name(),
                all.rate
            ),
        });
    }
    // Rounded as the archive stores them (f32), so a snippet matches its source exactly.
    Ok(Trajectory {
        rate: all.rate,
        points: all.points[a..b]
            .iter()
            .map(|p| p.as_vec3().as_dvec3())
            .collect(),
    })
}
