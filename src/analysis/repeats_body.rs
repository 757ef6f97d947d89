//! Which body to analyse (SPEC §2.1, issue 11): the retargeted humanoid's palms and soles,
//! or the performer's own wrists and ankles? Both are run on the same repeats capture,
//! built from the capture's landmarks (mirrored through the sagittal plane, left and right
//! landmarks exchanged) and retargeted once, so the two differ only in the points that are
//! segmented and labelled.

use super::library::Library;
use super::params::AnalysisParams;
use super::repeats::{lay_out, retime, score, Blend, Scores};
use super::{frames, AnalysisError};
use crate::humanoid::{retarget, Model};
use crate::mocap::mapping::{Landmark, LandmarkTrack};
use glam::Vec3;
use std::collections::BTreeMap;

/// One frame of a capture's landmarks.
pub type Marks = BTreeMap<Landmark, Vec3>;

impl Blend for Marks {
    fn blend(&self, other: &Self, w: f32) -> Self {
        self.iter()
            .map(|(k, a)| (*k, other.get(k).map_or(*a, |b| a.lerp(*b, w))))
            .collect()
    }
    fn anchor(&self) -> Vec3 {
        match (self.get(&Landmark::LeftHip), self.get(&Landmark::RightHip)) {
            (Some(l), Some(r)) => 0.5 * (*l + *r),
            _ => self.values().next().copied().unwrap_or(Vec3::ZERO),
        }
    }
    fn shift(&mut self, d: Vec3) {
        self.values_mut().for_each(|p| *p += d);
    }
}

/// A frame mirrored through y = 0.
pub fn mirror(m: &Marks) -> Marks {
    m.iter()
        .map(|(k, p)| (k.mirrored(), *p * Vec3::new(1.0, -1.0, 1.0)))
        .collect()
}

/// Whether every frame has both hips, wrists and ankles: what the comparison needs.
pub fn complete(t: &LandmarkTrack) -> bool {
    use Landmark as L;
    let need = [
        L::LeftHip,
        L::RightHip,
        L::LeftWrist,
        L::RightWrist,
        L::LeftAnkle,
        L::RightAnkle,
    ];
    t.frames
        .iter()
        .all(|f| need.iter().all(|l| f.contains_key(l)))
}

/// The repeats benchmark on the humanoid and on the capture's own points, in that order.
/// `snippet` and `distractors` are landmark tracks ([`complete`] ones).
pub fn measure_bodies(
    model: &Model,
    snippet: &LandmarkTrack,
    distractors: &[LandmarkTrack],
    params: &AnalysisParams,
) -> Result<(Scores, Scores), AnalysisError> {
    let rate = snippet.frame_rate;
    let fade = (super::repeats::FADE_S as f64 * rate).round() as usize;
    let mirrored: Vec<Marks> = snippet.frames.iter().map(mirror).collect();
    let others: Vec<Vec<Marks>> = distractors
        .iter()
        .map(|d| {
            let n = ((d.frames.len().max(1) - 1) as f64 * rate / d.frame_rate) as usize + 1;
            let step = (d.frame_rate / rate) as f32;
            retime(&d.frames, n, |k| k as f32 * step)
        })
        .collect();
    let (frames, pieces) = lay_out(&snippet.frames, &mirrored, &others, fade);
    let track = LandmarkTrack {
        frame_rate: rate,
        frames,
        preset: snippet.preset.clone(),
        sources: snippet.sources.clone(),
    };
    let (motion, report) = retarget::retarget(model, &track, "repeats")?;
    let cap = super::repeats::RepeatsCapture {
        motion,
        pieces,
        fade,
    };
    let run = |points: Option<&frames::BodyPoints>| -> Result<Library, AnalysisError> {
        super::analyze_body(
            model,
            &cap.motion,
            points,
            "repeats",
            &[],
            params.clone(),
            [true; 4],
        )
    };
    let own = frames::from_track(&track)
        .ok_or(AnalysisError::NoWaist)?
        .scaled(report.scale as f64);
    Ok((score(&run(None)?, &cap), score(&run(Some(&own))?, &cap)))
}
