//! Rendering without a window, for every command and benchmark that writes images: the GPU,
//! the humanoid's meshes, a renderer and an offscreen target as one bundle, and where the
//! stage goes for a motion. Commands used to assemble these themselves, each slightly
//! differently; now a PNG, a video, a search clip and a benchmark see the same stage.

use super::scene::{humanoid_scene, MeshLibrary};
use super::{GpuContext, Offscreen, RenderError, Renderer, RgbaImage, Scene};
use crate::humanoid::{HumanoidError, Model, Motion};
use crate::output::{self, OutputError};
use crate::stereo::{ImagePlan, Layout, StagePlacement, StereoError, StereoRig};
use std::path::Path;

/// What can fail while writing rendered images.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HeadlessError {
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Humanoid(#[from] HumanoidError),
    #[error(transparent)]
    Stereo(#[from] StereoError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Synthesis(#[from] crate::synthesis::SynthesisError),
    #[error("{}: cannot create the folder: {source}", path.display())]
    Folder {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
}

/// The GPU, the meshes, a renderer for RGBA (sRGB) images and its offscreen target.
pub struct Headless {
    pub ctx: GpuContext,
    pub library: MeshLibrary,
    pub renderer: Renderer,
    pub offscreen: Offscreen,
}

impl Headless {
    /// Opens the GPU (lavapipe where there is none; an error, never a skip, without any).
    pub fn new(model: &Model) -> Result<Headless, RenderError> {
        let ctx = GpuContext::headless()?;
        let library = MeshLibrary::for_model(model);
        let renderer = Renderer::new(&ctx, &library.meshes, wgpu::TextureFormat::Rgba8UnormSrgb);
        Ok(Headless {
            ctx,
            library,
            renderer,
            offscreen: Offscreen::default(),
        })
    }

    /// One image of `scene` laid out as `plan`.
    pub fn render(
        &mut self,
        plan: &ImagePlan,
        scene: &Scene,
        rig: &StereoRig,
    ) -> Result<RgbaImage, RenderError> {
        self.offscreen
            .render(&self.ctx, &mut self.renderer, plan, scene, rig)
    }

    /// Renders `frames` of `motion` as a side-by-side stereo PNG sequence into `dir` (the
    /// default screen and stage), for short clips such as search matches. Returns how many
    /// images were written.
    pub fn write_clip(
        &mut self,
        model: &Model,
        motion: &Motion,
        frames: impl Iterator<Item = usize>,
        (width, height): (u32, u32),
        dir: &Path,
    ) -> Result<usize, HeadlessError> {
        std::fs::create_dir_all(dir).map_err(|source| HeadlessError::Folder {
            path: dir.to_path_buf(),
            source,
        })?;
        let rig = StereoRig::default().check()?;
        let plan = Layout::Sbs.plan(width, height, false)?.remove(0);
        let placement = stage_for(motion, &rig);
        let mut n = 0;
        for f in frames.filter(|&f| f < motion.len()) {
            let links = model.fk(&motion.frames[f])?;
            let scene = humanoid_scene(model, &links, &placement);
            let image = self.render(&plan, &scene, &rig)?;
            output::write_png(&dir.join(output::sequence_name(n)), &image)?;
            n += 1;
        }
        Ok(n)
    }
}

/// The stage for a motion behind the rig's screen: centred under its mean waist position
/// and turned so the dancer faces the audience on average, whatever the capture's axes.
pub fn stage_for(m: &Motion, rig: &StereoRig) -> StagePlacement {
    StagePlacement {
        centre: mean_floor_point(m),
        yaw: -mean_heading(m),
        ..StagePlacement::behind_screen(rig.screen_height)
    }
}

/// The floor point under the motion's mean waist position: where the stage is centred.
fn mean_floor_point(m: &Motion) -> glam::Vec3 {
    if m.is_empty() {
        return glam::Vec3::ZERO;
    }
    let s: glam::Vec3 = m.frames.iter().map(|p| p.root_position).sum();
    let c = s / m.len() as f32;
    glam::Vec3::new(c.x, c.y, 0.0)
}

/// The motion's mean facing direction (radians about the vertical, 0 = +x).
fn mean_heading(m: &Motion) -> f32 {
    let f: glam::Vec3 = m
        .frames
        .iter()
        .map(|p| (p.root_orientation * glam::Vec3::X).with_z(0.0))
        .sum();
    if f.length() < 1e-6 {
        0.0
    } else {
        crate::humanoid::heading::of_direction(f)
    }
}
