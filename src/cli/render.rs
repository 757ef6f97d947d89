use super::args::{MotionOrDance, StereoArgs};
use anyhow::{bail, Context};
use odori::humanoid::Model;
use odori::output::Size;
use odori::pipeline::FrameRange;
use odori::render::sequence::{self, BalanceMarks, Show};
use odori::render::{stage_for, Headless, Scene};
use odori::stereo::{Layout, StagePlacement, StereoRig};
use std::path::PathBuf;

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
    #[command(flatten)]
    pub input: MotionOrDance,
    /// Size of ONE eye's image, WxH pixels.
    #[arg(long, default_value = "960x540")]
    pub size: Size,
    /// Motion frames to render, half-open A..B (default: all; one for a .png output).
    #[arg(long)]
    pub frames: Option<FrameRange>,
    /// A .png file for a single image, otherwise a folder for 000000.png, 000001.png, …
    #[arg(long, default_value = "odori-out")]
    pub out: PathBuf,
    #[command(flatten)]
    pub stereo: StereoArgs,
    /// What to draw.
    #[arg(long, value_enum, default_value = "motion")]
    pub scene: SceneKind,
    /// Marks drawn on the floor.
    #[arg(long, value_enum, default_value = "none")]
    pub overlay: Overlay,
    /// A second motion drawn 1 m to the dancer's left, frame for frame, in paler colours:
    /// e.g. what `odori simulate --out SIM.bvh` made of this one, to see where the robot
    /// parts from the input.
    #[arg(long)]
    pub beside: Option<PathBuf>,
    /// Depth of the stage centre relative to the screen, metres (negative: behind it).
    #[arg(long, default_value_t = -1.5, allow_negative_numbers = true)]
    pub stage_depth: f32,
}

pub fn run(a: RenderArgs) -> anyhow::Result<()> {
    let session = a.stereo.session()?;
    let rig = a.stereo.rig(session.as_ref())?;
    let layout = a.stereo.layout(session.as_ref(), Layout::Sbs);
    if !a.stage_depth.is_finite() || a.stage_depth >= rig.viewer_distance {
        bail!(
            "--stage-depth {} must be a number closer than the viewer",
            a.stage_depth
        );
    }
    let Size(w, h) = a.size;
    let plans = layout.plan(w, h, a.stereo.swap(session.as_ref()))?;
    warn_aspect(&rig, w, h);

    let model = Model::builtin()?;
    if a.input.motion.is_some() && a.scene == SceneKind::Calibration {
        bail!("--scene calibration takes no motion");
    }
    let motion = a.input.load(&model)?;
    let beside = match &a.beside {
        Some(p) if a.scene == SceneKind::Motion => Some(super::load(&model, p, None)?.motion),
        Some(_) => bail!("--beside goes with a motion, not --scene calibration"),
        None => None,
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
            layout
        );
    }
    if !single {
        std::fs::create_dir_all(&a.out)
            .with_context(|| format!("{}: cannot create the output folder", a.out.display()))?;
    }

    let mut gpu = Headless::new(&model)?;
    let show = match a.scene {
        SceneKind::Calibration => Show::Calibration,
        SceneKind::Motion => Show::Motion {
            model: &model,
            motion: &motion,
            placement: StagePlacement {
                depth: a.stage_depth,
                ..stage_for(&motion, &rig)
            },
            balance: match a.overlay {
                Overlay::Balance => Some(BalanceMarks::of(&model, &motion)?),
                Overlay::None => None,
            },
            beside: beside.as_ref(),
        },
    };
    report_parallax(&show.scene(&gpu, frames.start)?, &rig, w);
    let numbered: Vec<(usize, usize)> = frames.enumerate().collect();
    let bar = super::progress(total as u64, "images");
    let index = sequence::render_frames(&mut gpu, &show, &numbered, &plans, &rig, |i, image| {
        let path = if single {
            a.out.clone()
        } else {
            a.out.join(odori::output::sequence_name(i))
        };
        odori::output::write_png(&path, &image)?;
        bar.inc(1);
        anyhow::Ok(true)
    })?;
    bar.finish_and_clear();
    let what = match a.scene {
        SceneKind::Calibration => "the calibration scene",
        SceneKind::Motion => motion.name.as_str(),
    };
    eprintln!(
        "odori: wrote {index} image(s) of {what} ({} layout, {}x{} per eye) to {} on {}",
        layout,
        w,
        h,
        a.out.display(),
        gpu.ctx.adapter_name()
    );
    Ok(())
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
