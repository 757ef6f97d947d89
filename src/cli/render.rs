use anyhow::{bail, Context};
use indicatif::{ProgressBar, ProgressStyle};
use odori::humanoid::{Model, Motion};
use odori::render::scene::{balance_overlay, calibration_scene, humanoid_scene, MeshLibrary};
use odori::render::{GpuContext, Offscreen, Renderer, Scene};
use odori::stereo::{Layout, StagePlacement, StereoRig};
use std::path::PathBuf;
use std::str::FromStr;

/// An image size `WxH` in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size(pub u32, pub u32);

impl FromStr for Size {
    type Err = String;
    fn from_str(s: &str) -> Result<Size, String> {
        let (w, h) = s
            .split_once(['x', 'X'])
            .ok_or(format!("{s:?}: expected WxH, e.g. 960x540"))?;
        let p = |v: &str| {
            v.trim()
                .parse::<u32>()
                .map_err(|e| format!("{s:?}: {v:?}: {e}"))
        };
        Ok(Size(p(w)?, p(h)?))
    }
}

/// A half-open frame range `A..B` (`0..2` is frames 0 and 1); `A..` runs to the end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRange(pub usize, pub Option<usize>);

impl FromStr for FrameRange {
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

impl FrameRange {
    /// The concrete range over a motion of `len` frames, or a message saying why not.
    pub fn resolve(self, len: usize) -> anyhow::Result<std::ops::Range<usize>> {
        let end = self.1.unwrap_or(len);
        if end > len || self.0 >= len {
            bail!(
                "frames {}..{} are outside the motion, which has {len} frames (0..{len})",
                self.0,
                end
            );
        }
        Ok(self.0..end)
    }
}

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum SceneKind {
    /// The humanoid performing the motion on the stage.
    Motion,
    /// Three unlit spheres at known screen positions, to check the stereo geometry.
    Calibration,
}

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Overlay {
    None,
    /// On the floor: the centre of mass's projection (green), the ZMP (red) and the
    /// support polygon (yellow).
    Balance,
}

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    /// Motion to play (BVH, C3D, marker or motion CSV); without one, the built-in dance
    /// (CMU 05_02).
    pub motion: Option<PathBuf>,
    /// TOML file mapping the capture's joints or markers to body landmarks (see README).
    #[arg(long)]
    pub mapping: Option<PathBuf>,
    /// Stereo layout: mono, sbs, sbs-half, tb, tb-half, frame-seq, anaglyph.
    #[arg(long, default_value = "sbs")]
    pub layout: Layout,
    /// Size of ONE eye's image, WxH pixels.
    #[arg(long, default_value = "960x540")]
    pub size: Size,
    /// Motion frames to render, half-open A..B (default: all; one for a .png output).
    #[arg(long)]
    pub frames: Option<FrameRange>,
    /// A .png file for a single image, otherwise a folder for 000000.png, 000001.png, …
    #[arg(long, default_value = "odori-out")]
    pub out: PathBuf,
    /// Physical width of the projection screen, metres.
    #[arg(long, allow_negative_numbers = true, default_value_t = 3.2)]
    pub screen_width: f32,
    /// Physical height of the projection screen, metres.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1.8)]
    pub screen_height: f32,
    /// Distance from the viewer's eyes to the screen, metres.
    #[arg(long, allow_negative_numbers = true, default_value_t = 4.0)]
    pub screen_distance: f32,
    /// Separation of the two eye cameras, metres.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.065)]
    pub eye_sep: f32,
    /// Show each eye the other's image (for a projector or glasses that are the wrong
    /// way round).
    #[arg(long)]
    pub swap_eyes: bool,
    /// What to draw.
    #[arg(long, value_enum, default_value = "motion")]
    pub scene: SceneKind,
    /// Marks drawn on the floor.
    #[arg(long, value_enum, default_value = "none")]
    pub overlay: Overlay,
    /// Depth of the stage centre relative to the screen, metres (negative: behind it).
    #[arg(long, default_value_t = -1.5, allow_negative_numbers = true)]
    pub stage_depth: f32,
}

pub fn run(a: RenderArgs) -> anyhow::Result<()> {
    let rig = StereoRig {
        screen_width: a.screen_width,
        screen_height: a.screen_height,
        viewer_distance: a.screen_distance,
        eye_separation: a.eye_sep,
        ..StereoRig::default()
    }
    .check()
    .map_err(super::rig_error)?;
    if !a.stage_depth.is_finite() || a.stage_depth >= rig.viewer_distance {
        bail!(
            "--stage-depth {} must be a number closer than the viewer",
            a.stage_depth
        );
    }
    let Size(w, h) = a.size;
    let plans = a.layout.plan(w, h, a.swap_eyes)?;
    warn_aspect(&rig, w, h);

    let model = Model::builtin()?;
    let motion = match (&a.motion, a.scene) {
        (Some(_), SceneKind::Calibration) => bail!("--scene calibration takes no motion"),
        (Some(p), _) => super::load(&model, p, a.mapping.as_deref())?.motion,
        (None, _) => odori::pipeline::default_dance(&model)?,
    };
    let single = a
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    let frames = match (a.scene, a.frames) {
        (SceneKind::Calibration, _) => 0..1,
        (_, Some(r)) => r.resolve(motion.len())?,
        (_, None) if single => 0..1,
        (_, None) => 0..motion.len(),
    };
    let total = frames.len() * plans.len();
    if single && total != 1 {
        bail!(
            "--out {} is a single .png but {} images would be written ({} frames × {} per \
             frame in layout {}); give a folder instead",
            a.out.display(),
            total,
            frames.len(),
            plans.len(),
            a.layout
        );
    }
    if !single {
        std::fs::create_dir_all(&a.out)
            .with_context(|| format!("{}: cannot create the output folder", a.out.display()))?;
    }

    let (ctx, library, mut renderer) = headless_renderer(&model)?;
    let mut offscreen = Offscreen::default();
    let placement = StagePlacement {
        depth: a.stage_depth,
        ..stage_for(&motion, &rig)
    };
    let balance = if a.overlay == Overlay::Balance && a.scene == SceneKind::Motion {
        let p = odori::synthesis::balance::BalanceParams::default();
        let track = odori::synthesis::zmp::zmp_smoothed(&model, &motion, p.zmp_smoothing_s)?;
        let contacts = odori::synthesis::balance::filter_contacts(&model, &motion, &p)?;
        let polygons = odori::synthesis::balance::support_polygons(&model, &motion, &contacts)?;
        Some((track, polygons))
    } else {
        None
    };
    let bar = progress(total as u64);
    let mut checked_budget = false;
    let mut index = 0usize;
    for f in frames {
        let scene: Scene = match a.scene {
            SceneKind::Calibration => calibration_scene(library.sphere),
            SceneKind::Motion => {
                let links = model.fk(&motion.frames[f])?;
                let mut scene = humanoid_scene(&model, &links, &placement);
                if let Some((track, polygons)) = &balance {
                    let z = track.frames[f];
                    let poly: Vec<glam::Vec2> = polygons[f]
                        .iter()
                        .flat_map(|p| p.vertices.iter().map(|v| v.as_vec2()))
                        .collect();
                    scene.objects.extend(balance_overlay(
                        library.sphere,
                        z.com.as_vec3(),
                        z.zmp.as_vec3(),
                        &poly,
                    ));
                }
                scene
            }
        };
        if !checked_budget {
            report_parallax(&scene, &rig, w);
            checked_budget = true;
        }
        for plan in &plans {
            let image = offscreen.render(&ctx, &mut renderer, plan, &scene, &rig)?;
            let path = if single {
                a.out.clone()
            } else {
                a.out.join(odori::output::sequence_name(index))
            };
            odori::output::write_png(&path, &image)?;
            index += 1;
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    let what = match a.scene {
        SceneKind::Calibration => "the calibration scene",
        SceneKind::Motion => motion.name.as_str(),
    };
    eprintln!(
        "odori: wrote {index} image(s) of {what} ({} layout, {}x{} per eye) to {} on {}",
        a.layout,
        w,
        h,
        a.out.display(),
        ctx.adapter_name()
    );
    Ok(())
}

/// The GPU, the meshes and a renderer for offscreen images (RGBA, sRGB).
pub fn headless_renderer(model: &Model) -> anyhow::Result<(GpuContext, MeshLibrary, Renderer)> {
    let ctx = GpuContext::headless()?;
    let library = MeshLibrary::for_model(model);
    let renderer = Renderer::new(&ctx, &library.meshes, wgpu::TextureFormat::Rgba8UnormSrgb);
    Ok((ctx, library, renderer))
}

/// The stage for a motion behind the rig's screen: centred under its mean waist position
/// and turned so the dancer faces the audience on average.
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

/// The motion's mean facing direction (radians about the vertical, 0 = +x): the stage is
/// turned so that the dancer faces the audience on average, whatever the capture's axes.
fn mean_heading(m: &Motion) -> f32 {
    let f: glam::Vec3 = m
        .frames
        .iter()
        .map(|p| (p.root_orientation * glam::Vec3::X).with_z(0.0))
        .sum();
    if f.length() < 1e-6 {
        0.0
    } else {
        odori::humanoid::heading::of_direction(f)
    }
}

fn warn_aspect(rig: &StereoRig, w: u32, h: u32) {
    let image = w as f32 / h as f32;
    let screen = rig.screen_width / rig.screen_height;
    if (image / screen - 1.0).abs() > 0.01 {
        eprintln!(
            "odori: warning: the eye image's aspect {image:.3} differs from the screen's \
             {screen:.3}: pixels will not be square on that screen"
        );
    }
}

fn report_parallax(scene: &Scene, rig: &StereoRig, w: u32) {
    let p = scene.parallax(rig);
    let px = |m: f32| m * w as f32 / rig.screen_width;
    eprintln!(
        "odori: on-screen parallax {:+.1} .. {:+.1} mm ({:+.1} .. {:+.1} px per eye image)",
        1000.0 * p.min,
        1000.0 * p.max,
        px(p.min),
        px(p.max)
    );
    if p.diverges {
        eprintln!(
            "odori: warning: positive parallax {:.1} mm exceeds the viewer's eye separation \
             {:.1} mm on this screen: the eyes would diverge; reduce --eye-sep or bring the \
             stage closer (--stage-depth)",
            1000.0 * p.max,
            1000.0 * rig.viewer_ipd
        );
    }
}

fn progress(n: u64) -> ProgressBar {
    if n <= 3 {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(n);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} images, {per_sec}, eta {eta}")
            .expect("valid template"),
    );
    bar
}

/// Renders `frames` of `motion` as a side-by-side stereo PNG sequence into `dir` (the
/// default screen and stage), for short clips such as search matches. Returns the images.
pub fn render_clip(
    ctx: &GpuContext,
    renderer: &mut Renderer,
    model: &Model,
    motion: &Motion,
    frames: impl Iterator<Item = usize>,
    size: Size,
    dir: &std::path::Path,
) -> anyhow::Result<usize> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the output folder", dir.display()))?;
    let rig = StereoRig::default().check()?;
    let plan = Layout::Sbs.plan(size.0, size.1, false)?.remove(0);
    let placement = stage_for(motion, &rig);
    let mut offscreen = Offscreen::default();
    let mut n = 0;
    for f in frames.filter(|&f| f < motion.len()) {
        let links = model.fk(&motion.frames[f])?;
        let scene = humanoid_scene(model, &links, &placement);
        let image = offscreen.render(ctx, renderer, &plan, &scene, &rig)?;
        odori::output::write_png(&dir.join(odori::output::sequence_name(n)), &image)?;
        n += 1;
    }
    Ok(n)
}
