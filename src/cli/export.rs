use super::args::{MotionOrDance, StereoArgs};
use anyhow::{bail, Context};
use odori::humanoid::Model;
use odori::output::video::{Container, Stereo, VideoWriter};
use odori::output::RgbaImage;
use odori::output::Size;
use odori::pipeline::FrameRange;
use odori::render::sequence::{self, Show};
use odori::render::{stage_for, Headless};
use odori::stereo::Layout;
use std::path::{Path, PathBuf};
use std::sync::mpsc::sync_channel;

#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    #[command(flatten)]
    pub input: MotionOrDance,
    /// `.mkv` or `.mp4` (through ffmpeg), or a folder for a PNG sequence.
    #[arg(long)]
    pub out: PathBuf,
    /// Size of ONE eye's image, WxH pixels.
    #[arg(long, default_value = "960x540")]
    pub size: Size,
    /// Motion frames to export, half-open A..B (default: all). Images are numbered by their
    /// place in the whole export, so parts exported on several machines join up.
    #[arg(long)]
    pub frames: Option<FrameRange>,
    /// Frames per second of the video (default: the motion's); frames are the nearest ones.
    #[arg(long)]
    pub fps: Option<f64>,
    /// The theatre (frame-seq exports two video frames per motion frame, at twice the
    /// rate).
    #[command(flatten)]
    pub stereo: StereoArgs,
}

enum Sink {
    Video(VideoWriter),
    Folder(PathBuf),
}

pub fn run(a: ExportArgs) -> anyhow::Result<()> {
    let container = Container::from_path(&a.out);
    if container.is_none() && a.out.extension().is_some() {
        bail!(
            "{}: export to .mkv or .mp4, or give a folder (no extension) for PNG images",
            a.out.display()
        );
    }
    let model = Model::builtin()?;
    let motion = a.input.load(&model)?;
    let range = a
        .frames
        .unwrap_or(FrameRange(0, None))
        .resolve(motion.len())?;
    let rate = motion.frame_rate as f64;
    // A BVH's frame time in text (0.00833333) makes 120.0004 frames/s: players want 120.
    let fps = a
        .fps
        .unwrap_or(if (rate - rate.round()).abs() < 1e-3 * rate {
            rate.round()
        } else {
            rate
        });
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        bail!("--fps {fps}: must be in (0, 1000]");
    }
    // Output frame k shows the motion at k / fps: the motion frames of this part.
    let first = (range.start as f64 * fps / rate).ceil() as usize;
    let last = (range.end as f64 * fps / rate).ceil() as usize;
    let frames: Vec<(usize, usize)> = (first..last)
        .map(|k| {
            (
                k,
                ((k as f64 * rate / fps).round() as usize).min(motion.len() - 1),
            )
        })
        .collect();
    let session = a.stereo.session()?;
    let rig = a.stereo.rig(session.as_ref())?;
    let layout = a.stereo.layout(session.as_ref(), Layout::Sbs);
    let Size(w, h) = a.size;
    let plans = layout.plan(w, h, a.stereo.swap(session.as_ref()))?;
    let per_frame = plans.len();
    let sink = match container {
        Some(_) => Sink::Video(VideoWriter::start(
            &a.out,
            plans[0].width,
            plans[0].height,
            fps * per_frame as f64,
            Stereo::of(layout),
        )?),
        None => {
            std::fs::create_dir_all(&a.out)
                .with_context(|| format!("{}: cannot create the folder", a.out.display()))?;
            Sink::Folder(a.out.clone())
        }
    };
    // A PNG export resumes: images already there (written whole, then renamed) stay.
    let name = |k: usize, p: usize| odori::output::sequence_name(k * per_frame + p);
    let todo: Vec<(usize, usize)> = match &sink {
        Sink::Folder(dir) => frames
            .iter()
            .copied()
            .filter(|&(k, _)| (0..per_frame).any(|p| !dir.join(name(k, p)).exists()))
            .collect(),
        Sink::Video(_) => frames.clone(),
    };
    if todo.len() < frames.len() {
        eprintln!(
            "odori: {} of {} frames are already in {}; exporting the other {}",
            frames.len() - todo.len(),
            frames.len(),
            a.out.display(),
            todo.len()
        );
    }
    let mut gpu = Headless::new(&model)?;
    let placement = stage_for(&motion, &rig);
    let bar = super::progress((todo.len() * per_frame) as u64, "images");
    // Rendering and encoding overlap: a writer thread takes finished images, with a few
    // in flight, while the next ones render.
    let (tx, rx) = sync_channel::<(usize, RgbaImage)>(4);
    let writer = std::thread::spawn(move || -> anyhow::Result<Option<PathBuf>> {
        match sink {
            Sink::Video(mut v) => {
                for (_, img) in rx {
                    v.write(&img)?;
                }
                Ok(Some(v.finish()?))
            }
            Sink::Folder(dir) => {
                for (i, img) in rx {
                    odori::output::write_png(&dir.join(odori::output::sequence_name(i)), &img)?;
                }
                Ok(None)
            }
        }
    });
    let show = Show::Motion {
        model: &model,
        motion: &motion,
        placement,
        balance: None,
        beside: None,
    };
    let result = sequence::render_frames(&mut gpu, &show, &todo, &plans, &rig, |i, img| {
        // A closed channel means the writer stopped: its error says why.
        let open = tx.send((i, img)).is_ok();
        bar.inc(u64::from(open));
        anyhow::Ok(open)
    });
    drop(tx);
    let written = writer
        .join()
        .map_err(|_| anyhow::anyhow!("the writer thread panicked"))?;
    bar.finish_and_clear();
    let sent = result?;
    let written = written?;
    eprintln!(
        "odori: exported {sent} images ({} layout, {}x{} each, {:.2} frames/s) of {} to {} on {}",
        layout,
        plans[0].width,
        plans[0].height,
        fps * per_frame as f64,
        motion.name,
        written.as_deref().unwrap_or(Path::new(&a.out)).display(),
        gpu.ctx.adapter_name()
    );
    Ok(())
}
