//! `odori bench`: throughput measurements whose figures go into BENCHMARKS.md.

mod floor;

use anyhow::bail;
use odori::humanoid::{dance, Model};
use odori::render::scene::{humanoid_scene, MeshLibrary};
use odori::render::{GpuContext, Offscreen, Renderer};
use odori::stereo::{Layout, StagePlacement, StereoRig};
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// What to measure: `render` (stereo pairs per second).
    pub what: String,
    /// Stereo pairs to time per size (after a warm-up of 3).
    #[arg(long, default_value_t = 60)]
    pub frames: usize,
    /// Eye image sizes to measure.
    #[arg(long, value_delimiter = ',', default_value = "960x540,1920x1080")]
    pub sizes: Vec<super::render::Size>,
}

pub fn run(a: BenchArgs) -> anyhow::Result<()> {
    match a.what.as_str() {
        "render" => render(&a),
        other => bail!("unknown benchmark {other:?} (known: render)"),
    }
}

fn render(a: &BenchArgs) -> anyhow::Result<()> {
    let ctx = GpuContext::headless()?;
    let model = Model::builtin()?;
    let library = MeshLibrary::for_model(&model);
    let mut renderer = Renderer::new(&ctx, &library.meshes, wgpu::TextureFormat::Rgba8UnormSrgb);
    let motion = dance::default_dance(&model)?;
    let rig = StereoRig::default();
    let placement = StagePlacement::behind_screen(rig.screen_height);
    println!("adapter: {}", ctx.adapter_name());
    println!("| eye size | odori pairs/s | floor pairs/s | odori / floor | triangles per pair |");
    println!("|---|---|---|---|---|");
    for &super::render::Size(w, h) in &a.sizes {
        let plan = Layout::Sbs.plan(w, h, false)?.remove(0);
        let mut offscreen = Offscreen::default();
        let scenes: Vec<_> = (0..a.frames + 3)
            .map(|i| {
                let pose = &motion.frames[i % motion.len()];
                model
                    .fk(pose)
                    .map(|l| humanoid_scene(&model, &l, &placement))
            })
            .collect::<Result<_, _>>()?;
        let mut t0 = Instant::now();
        for (i, scene) in scenes.iter().enumerate() {
            if i == 3 {
                t0 = Instant::now();
            }
            std::hint::black_box(offscreen.render(&ctx, &mut renderer, &plan, scene, &rig)?);
        }
        let odori = a.frames as f64 / t0.elapsed().as_secs_f64();
        let triangles = renderer.last_triangles;
        let floor = floor::pairs_per_second(&ctx, &library, &scenes[0], &rig, &plan, a.frames)?;
        println!(
            "| {w}×{h} | {odori:.1} | {floor:.1} | {:.2} | {triangles} |",
            odori / floor
        );
    }
    Ok(())
}
