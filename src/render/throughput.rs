//! How many stereo pairs per second the offscreen renderer holds: the figure that says
//! whether a theatre machine can keep up with its projector (a 120 Hz frame-sequential
//! show needs 60 pairs a second), measured on the built-in dance on the default stage.

use super::headless::{Headless, HeadlessError};
use super::scene::humanoid_scene;
use super::Scene;
use crate::humanoid::{Model, Motion};
use crate::stereo::{ImagePlan, StagePlacement, StereoRig};
use std::time::Instant;

/// One measurement.
#[derive(Debug, Clone, Copy)]
pub struct Throughput {
    pub pairs_per_s: f64,
    /// Triangles drawn for one pair.
    pub triangles: u64,
}

/// The scenes of the first `n` frames of `motion` (wrapping around) on the stage behind
/// the rig's screen.
pub fn scenes(
    model: &Model,
    motion: &Motion,
    rig: &StereoRig,
    n: usize,
) -> Result<Vec<Scene>, HeadlessError> {
    let placement = StagePlacement::behind_screen(rig.screen_height);
    (0..n)
        .map(|i| {
            let links = model.fk(&motion.frames[i % motion.len().max(1)])?;
            Ok(humanoid_scene(model, &links, &placement))
        })
        .collect()
}

/// Renders `scenes` as `plan` and times all but the first three (the warm-up).
pub fn measure(
    gpu: &mut Headless,
    scenes: &[Scene],
    plan: &ImagePlan,
    rig: &StereoRig,
) -> Result<Throughput, HeadlessError> {
    let mut t0 = Instant::now();
    for (i, scene) in scenes.iter().enumerate() {
        if i == 3 {
            t0 = Instant::now();
        }
        std::hint::black_box(gpu.render(plan, scene, rig)?);
    }
    let timed = scenes.len().saturating_sub(3).max(1);
    Ok(Throughput {
        pairs_per_s: timed as f64 / t0.elapsed().as_secs_f64(),
        triangles: gpu.renderer.last_triangles,
    })
}
