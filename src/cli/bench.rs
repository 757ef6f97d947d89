//! `odori bench render`: whether this machine's GPU keeps up with a show. The comparative
//! benchmarks (against dtaidistance, ffmpeg alone, a minimal wgpu program) need the source
//! tree and live in `cargo bench --bench suite`.

use anyhow::bail;
use odori::humanoid::{dance, Model};
use odori::output::Size;
use odori::render::{throughput, Headless};
use odori::stereo::{Layout, StereoRig};

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// What to measure: `render` (stereo pairs per second against the refresh rate).
    pub what: String,
    /// Stereo pairs to time per size (after a warm-up of 3).
    #[arg(long, default_value_t = 60)]
    pub frames: usize,
    /// Eye image sizes to measure.
    #[arg(long, value_delimiter = ',', default_value = "960x540,1920x1080")]
    pub sizes: Vec<Size>,
    /// The projector's refresh rate, Hz: frame-sequential stereo shows one eye per refresh,
    /// so it needs half as many stereo pairs per second.
    #[arg(long, default_value_t = 120.0)]
    pub refresh: f64,
}

const MOVED: [&str; 8] = [
    "parse",
    "retarget",
    "dtw",
    "analysis",
    "synthesis",
    "repeats",
    "archive",
    "export",
];

pub fn run(a: BenchArgs) -> anyhow::Result<()> {
    if MOVED.contains(&a.what.as_str()) {
        bail!(
            "bench {}: a benchmark against peer tools and the test captures; run it from a \
             source checkout with `cargo bench --bench suite -- {}`",
            a.what,
            a.what
        );
    }
    if a.what != "render" {
        bail!("unknown benchmark {:?} (known: render)", a.what);
    }
    if a.frames == 0 || !(a.refresh.is_finite() && a.refresh > 0.0) {
        bail!("--frames and --refresh must be positive");
    }
    let model = Model::builtin()?;
    let mut gpu = Headless::new(&model)?;
    let motion = dance::procedural_dance(&model)?;
    let rig = StereoRig::default();
    let needed = a.refresh / 2.0;
    println!("adapter: {}", gpu.ctx.adapter_name());
    println!(
        "| eye size | pairs/s | ms per pair | frame-sequential at {} Hz ({needed:.0} pairs/s) |",
        a.refresh
    );
    println!("|---|---|---|---|");
    for &Size(w, h) in &a.sizes {
        let plan = Layout::Sbs.plan(w, h, false)?.remove(0);
        let scenes = throughput::scenes(&model, &motion, &rig, a.frames + 3)?;
        let t = throughput::measure(&mut gpu, &scenes, &plan, &rig)?;
        let verdict = if t.pairs_per_s >= needed {
            "holds"
        } else {
            "too slow"
        };
        println!(
            "| {w}×{h} | {:.1} | {:.2} | {verdict} |",
            t.pairs_per_s,
            1000.0 / t.pairs_per_s
        );
    }
    Ok(())
}
