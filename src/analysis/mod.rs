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
mod steps;
pub mod synthetic;
pub mod synthetic_body;
pub mod tempo;

use crate::humanoid::{HumanoidError, Model, Motion};
use glam::DVec3;
use library::{Library, Source};
use params::AnalysisParams;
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

/// A segment's shape for DP matching: frames `[a, b)` of the smoothed trajectory, sampled
/// at `dtw_rate_hz`, or finer where its path is long, so that samples lie at most
/// `dtw_spacing_m` apart on average — finer than the capture too where it needs (points
/// on the chords between frames), or a 30 frames/s capture's fast strokes would be matched
/// at a coarser spacing than the same strokes captured at 120.
pub(crate) fn segment_shape(
    sm: &[DVec3],
    a: usize,
    b: usize,
    rate: f64,
    p: &AnalysisParams,
) -> Vec<DVec3> {
    let x = &sm[a..b];
    let path: f64 = x.windows(2).map(|w| w[0].distance(w[1])).sum();
    let seconds = x.len().saturating_sub(1).max(1) as f64 / rate;
    let spaced = path / p.dtw_spacing_m / seconds;
    if spaced > p.dtw_rate_hz {
        interpolate(x, rate, spaced)
    } else {
        resample(x, rate, p.dtw_rate_hz)
    }
}

/// Linear resampling of a trajectory from `from` to `to` frames/s (only ever down).
pub fn resample(x: &[DVec3], from: f64, to: f64) -> Vec<DVec3> {
    if to >= from {
        return x.to_vec();
    }
    interpolate(x, from, to)
}

/// Linear resampling from `from` to `to` frames/s, up or down.
fn interpolate(x: &[DVec3], from: f64, to: f64) -> Vec<DVec3> {
    if x.len() < 2 {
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
///
/// ```
/// use odori::analysis::{analyze, params::AnalysisParams};
/// let model = odori::humanoid::Model::builtin()?;
/// let path = std::path::Path::new("tests/data/01_01.bvh");
/// let motion = odori::pipeline::load_motion(&model, path, None)?.motion;
/// let library = analyze(&model, &motion, "01_01.bvh", b"", AnalysisParams::default())?;
/// // Two feet hopping over and over: the same labels come back, and primitives form.
/// assert!(library.labels.iter().any(|l| l.count >= 5));
/// assert!(!library.primitives.is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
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
    let raw = steps::minimum_segments(label_body, recorded, rate, &p);
    let dtw = dtw::Dtw::new(p.dtw_cost);
    let labelled = steps::label_segments(&raw, &dtw, &p);
    let (effectors, registered) = steps::frequent_sequences(&raw, &labelled, recorded, rate, &p)?;
    let groups = steps::associate_patterns(
        &raw,
        &registered,
        motion.len(),
        motion.frame_rate as f64,
        &p,
    );
    let primitives = steps::primitives(motion, &body, &dtw, &registered, groups, &p)?;
    let labels = labelled.labels;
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

#[cfg(test)]
mod shape_tests {
    use super::{params::AnalysisParams, resample, segment_shape};
    use glam::DVec3;

    /// A fast stroke (half a circle of 0.4 m radius, minimum jerk) lasting `seconds`, at
    /// 120 frames/s.
    fn stroke(seconds: f64) -> Vec<DVec3> {
        let n = (seconds * 120.0).round() as usize + 1;
        (0..n)
            .map(|k| {
                let t = k as f64 / (n - 1) as f64;
                let s =
                    std::f64::consts::PI * (10.0 * t.powi(3) - 15.0 * t.powi(4) + 6.0 * t.powi(5));
                DVec3::new(0.4 * s.cos(), 0.4 * s.sin(), 0.0)
            })
            .collect()
    }

    #[test]
    fn a_fast_stroke_played_slower_is_still_the_same_shape() {
        // 1.26 m in 0.25 s (peaks near 9 m/s, a hand in CMU 85_02 reaches 8), and the same
        // stroke ×1.25 as long. Sampled at 30 Hz alone the two samplings fall up to 16 cm
        // apart along the path: DP matching finds them most of a label threshold apart,
        // enough to push a pair that differs a little for real over it.
        let p = AnalysisParams::default();
        let dtw = super::dtw::Dtw::new(p.dtw_cost);
        let (a, b) = (stroke(0.25), stroke(0.3125));
        let timed = dtw.normalised(
            &resample(&a, 120.0, p.dtw_rate_hz),
            &resample(&b, 120.0, p.dtw_rate_hz),
        );
        let spaced = dtw.normalised(
            &segment_shape(&a, 0, a.len(), 120.0, &p),
            &segment_shape(&b, 0, b.len(), 120.0, &p),
        );
        assert!(
            timed > p.label_threshold / 2.0,
            "sampled in time only: {timed}"
        );
        assert!(
            spaced < timed / 4.0,
            "sampled by path: {spaced}, in time: {timed}"
        );
    }

    #[test]
    fn a_slow_capture_is_sampled_as_finely_as_a_fast_one() {
        // The stroke captured at 30 frames/s gets as many samples as at 120, twice the 8
        // that 30 Hz alone would give.
        let p = AnalysisParams::default();
        let a = stroke(0.25);
        let low: Vec<DVec3> = a.iter().step_by(4).copied().collect();
        let fine = segment_shape(&a, 0, a.len(), 120.0, &p).len();
        let coarse = segment_shape(&low, 0, low.len(), 30.0, &p).len();
        assert!(
            fine > 2 * 8 && coarse.abs_diff(fine) <= 2,
            "{fine} and {coarse} samples"
        );
    }
}
