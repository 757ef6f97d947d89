//! The benchmarks whose figures go into BENCHMARKS.md, run from a source checkout with
//! `cargo bench --bench suite -- WHAT`: they read the repository's test captures, install
//! peer tools (dtaidistance) into `target/`, and compare odori with them, which is why they
//! live here and not in the shipped binary (whose `odori bench render` only checks that a
//! theatre machine keeps up).

mod archive;
mod dtw;
mod export;
mod floor;
mod repeats;
mod synthesis;

use anyhow::bail;
use clap::Parser;
use odori::humanoid::{dance, Model};
use odori::output::Size;
use odori::render::scene::humanoid_scene;
use odori::render::{throughput, Headless};
use odori::stereo::{Layout, StagePlacement, StereoRig};
use std::time::Instant;

#[derive(clap::Parser, Debug)]
#[command(name = "cargo bench --bench suite --")]
pub struct BenchArgs {
    /// What to measure: `render` (stereo pairs per second), `parse` (capture files, MB/s)
    /// `retarget` (frames per second onto the humanoid), `dtw`, `analysis`, `repeats` (label agreement of repeated real snippets) or `synthesis`
    /// (composing and balancing, per minute of motion) `archive` (search against size) or `export` (video export against ffmpeg alone).
    pub what: String,
    /// Stereo pairs to time per size (after a warm-up of 3).
    #[arg(long, default_value_t = 60)]
    pub frames: usize,
    /// Archive sizes (hours of capture) for `archive`.
    #[arg(long, value_delimiter = ',', default_value = "1,10,100")]
    pub hours: Vec<f64>,
    /// Eye image sizes to measure.
    #[arg(long, value_delimiter = ',', default_value = "960x540,1920x1080")]
    pub sizes: Vec<Size>,
    /// Passed by `cargo bench` to every bench target; ignored.
    #[arg(long, hide = true)]
    pub bench: bool,
}

fn main() -> anyhow::Result<()> {
    let a = BenchArgs::parse();
    match a.what.as_str() {
        "render" => render(&a),
        "parse" => parse(),
        "retarget" => retarget(),
        "dtw" => dtw::run(),
        "analysis" => dtw::analysis(),
        "synthesis" => synthesis::run(),
        "repeats" => repeats::run(),
        "archive" => archive::run(&a.hours),
        "export" => export::run(a.frames, &a.sizes),
        other => {
            bail!("unknown benchmark {other:?} (known: render, parse, retarget, dtw, analysis, synthesis, repeats, archive, export)")
        }
    }
}

/// What the render benchmarks draw: the procedural dance on the default stage, with an
/// offscreen renderer.
pub(crate) struct Stage {
    pub gpu: Headless,
    pub model: Model,
    pub motion: odori::humanoid::Motion,
    pub rig: StereoRig,
    pub placement: StagePlacement,
}

impl Stage {
    pub fn new() -> anyhow::Result<Stage> {
        let model = Model::builtin()?;
        let gpu = Headless::new(&model)?;
        let motion = dance::procedural_dance(&model)?;
        let rig = StereoRig::default();
        Ok(Stage {
            gpu,
            motion,
            placement: StagePlacement::behind_screen(rig.screen_height),
            rig,
            model,
        })
    }

    /// The scene of frame `i` (wrapping around the dance).
    pub fn scene(&self, i: usize) -> anyhow::Result<odori::render::Scene> {
        let pose = &self.motion.frames[i % self.motion.len()];
        let links = self.model.fk(pose)?;
        Ok(humanoid_scene(&self.model, &links, &self.placement))
    }
}

fn render(a: &BenchArgs) -> anyhow::Result<()> {
    let mut stage = Stage::new()?;
    println!("adapter: {}", stage.gpu.ctx.adapter_name());
    println!("| eye size | odori pairs/s | floor pairs/s | odori / floor | triangles per pair |");
    println!("|---|---|---|---|---|");
    for &Size(w, h) in &a.sizes {
        let plan = Layout::Sbs.plan(w, h, false)?.remove(0);
        let scenes = throughput::scenes(&stage.model, &stage.motion, &stage.rig, a.frames + 3)?;
        let t = throughput::measure(&mut stage.gpu, &scenes, &plan, &stage.rig)?;
        let floor = floor::pairs_per_second(
            &stage.gpu.ctx,
            &stage.gpu.library,
            &scenes[0],
            &stage.rig,
            &plan,
            a.frames,
        )?;
        println!(
            "| {w}×{h} | {:.1} | {floor:.1} | {:.2} | {} |",
            t.pairs_per_s,
            t.pairs_per_s / floor,
            t.triangles
        );
    }
    Ok(())
}

/// The real capture files shipped for the tests.
pub(crate) fn capture_files() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    [
        "cmu_05_02_pirouette.bvh",
        "01_01.bvh",
        "test_mocapbank.bvh",
        "treadmill_events.c3d",
    ]
    .iter()
    .map(|f| dir.join(f))
    .collect()
}

/// Runs `f` repeatedly for at least a second (after one warm-up) and returns seconds per run.
/// The analysis parameters: the defaults, with any given in `ODORI_PARAMS` (JSON, by name:
/// `{"tempo":false}`) put over them.
pub(crate) fn analysis_params() -> anyhow::Result<odori::analysis::params::AnalysisParams> {
    let params = odori::analysis::params::AnalysisParams::default();
    Ok(match std::env::var("ODORI_PARAMS") {
        Ok(json) => {
            let mut v = serde_json::to_value(&params)?;
            let patch: serde_json::Value = serde_json::from_str(&json)?;
            for (k, x) in patch.as_object().into_iter().flatten() {
                v[k] = x.clone();
            }
            serde_json::from_value(v)?
        }
        Err(_) => params,
    })
}

pub(crate) fn time_it(mut f: impl FnMut() -> anyhow::Result<()>) -> anyhow::Result<f64> {
    f()?;
    let t0 = Instant::now();
    let mut n = 0u32;
    while t0.elapsed().as_secs_f64() < 1.0 {
        f()?;
        n += 1;
    }
    Ok(t0.elapsed().as_secs_f64() / n as f64)
}

fn parse() -> anyhow::Result<()> {
    println!("| file | size | parse MB/s | frames/s parsed |");
    println!("|---|---|---|---|");
    for path in capture_files() {
        let bytes = std::fs::read(&path)?;
        let mut frames = 0;
        let s = time_it(|| {
            let cap = odori::mocap::load_bytes(&bytes, &path)?;
            frames = cap.frames();
            std::hint::black_box(&cap);
            Ok(())
        })?;
        println!(
            "| {} | {:.2} MB | {:.1} | {:.0} |",
            path.file_name().unwrap_or_default().to_string_lossy(),
            bytes.len() as f64 / 1e6,
            bytes.len() as f64 / 1e6 / s,
            frames as f64 / s
        );
    }
    Ok(())
}

fn retarget() -> anyhow::Result<()> {
    let model = Model::builtin()?;
    println!("| file | input | frames | retarget frames/s (landmarks + IK) |");
    println!("|---|---|---|---|");
    for path in capture_files() {
        let cap = odori::mocap::load(&path)?;
        let (kind, track) = match &cap {
            odori::mocap::Capture::Skeleton(c) => (
                "skeleton",
                odori::mocap::mapping::skeleton_landmarks(c, None)?,
            ),
            odori::mocap::Capture::Markers(m) => {
                ("markers", odori::mocap::mapping::marker_landmarks(m, None)?)
            }
        };
        let s = time_it(|| {
            std::hint::black_box(odori::humanoid::retarget::retarget(
                &model, &track, "bench",
            )?);
            Ok(())
        })?;
        println!(
            "| {} | {kind} | {} | {:.0} |",
            path.file_name().unwrap_or_default().to_string_lossy(),
            track.frames.len(),
            track.frames.len() as f64 / s
        );
    }
    Ok(())
}
