use anyhow::Context;
use odori::analysis::library::Library;
use odori::humanoid::Model;
use odori::synthesis::{compose, parse_sequence, ArmBlend, JoinParams};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct SynthArgs {
    /// The primitive library `odori analyze --out` wrote.
    #[arg(long)]
    pub library: PathBuf,
    /// Primitive names in order, as `odori analyze --explain` shows them: "P2 P0 P2 P1".
    #[arg(long)]
    pub sequence: String,
    /// Output: .bvh, .csv, .seq (Choreonoid) or .glb (glTF animation).
    #[arg(long)]
    pub out: PathBuf,
    /// Play the sequence this many times.
    #[arg(long = "loop", default_value_t = 1, allow_negative_numbers = true)]
    pub loops: usize,
    /// How the arms cross a join.
    #[arg(long, value_enum, default_value_t = ArmBlend::MinJerk)]
    pub arms: ArmBlend,
    /// Write where each primitive and join landed (JSON) here.
    #[arg(long)]
    pub report: Option<PathBuf>,
}

pub fn run(a: SynthArgs) -> anyhow::Result<()> {
    if a.loops == 0 {
        anyhow::bail!("--loop 0: the sequence must be played at least once");
    }
    odori::pipeline::check_motion_output(&a.out)?;
    let model = Model::builtin()?;
    let text = std::fs::read_to_string(&a.library)
        .with_context(|| format!("{}: cannot read", a.library.display()))?;
    let library = Library::from_json(&text, &a.library)?;
    let names = parse_sequence(&a.sequence);
    let params = JoinParams {
        arms: a.arms,
        ..JoinParams::default()
    };
    let c = compose(
        &model,
        &library,
        &a.library.display().to_string(),
        &names,
        a.loops,
        &params,
    )?;
    odori::pipeline::write_motion(&model, &c.motion, &a.out)?;
    eprintln!(
        "odori: wrote {} ({} frames, {:.2} s: {} primitives, {} joins) to {}",
        c.motion.name,
        c.motion.len(),
        c.motion.duration(),
        c.pieces.len(),
        c.joins.len(),
        a.out.display()
    );
    for j in &c.joins {
        eprintln!(
            "  join at {:.2}–{:.2} s: {} foot supports, {} frames, feet within {:.2} mm of plan",
            j.start as f32 / c.motion.frame_rate,
            j.end as f32 / c.motion.frame_rate,
            j.report.support.name(),
            j.report.frames,
            j.report.foot_error_m * 1000.0
        );
    }
    if let Some(path) = &a.report {
        let json = serde_json::to_string_pretty(&serde_json::json!({
            "sequence": names, "loops": a.loops, "frames": c.motion.len(),
            "frame_rate": c.motion.frame_rate, "pieces": c.pieces, "joins": c.joins,
        }))?;
        odori::output::write_atomic(path, json.as_bytes())?;
    }
    Ok(())
}
