use anyhow::{bail, Context};
use odori::humanoid::Model;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ConvertArgs {
    /// Input: a capture (BVH, C3D, marker CSV) or a humanoid motion (odori BVH, motion CSV).
    pub input: PathBuf,
    /// Output: .bvh (the humanoid's own skeleton: 6 root channels, then one per joint),
    /// .csv (time, root pose, the 31 angles in radians), .seq (Choreonoid body motion with
    /// the ZMP) or .glb (the model with a glTF animation).
    pub output: PathBuf,
    /// Write the retargeting residuals per frame (JSON) here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// TOML file mapping the capture's joints or markers to body landmarks.
    #[arg(long)]
    pub mapping: Option<PathBuf>,
}

pub fn run(a: ConvertArgs) -> anyhow::Result<()> {
    odori::pipeline::check_motion_output(&a.output)?;
    let model = Model::builtin()?;
    let loaded = super::load(&model, &a.input, a.mapping.as_deref())?;
    odori::pipeline::write_motion(&model, &loaded.motion, &a.output)?;
    eprintln!(
        "odori: wrote {} frames to {}",
        loaded.motion.len(),
        a.output.display()
    );
    if let Some(r) = &loaded.report {
        super::print_residuals(r);
    }
    if let Some(path) = &a.report {
        let Some(r) = &loaded.report else {
            bail!("{}: no retargeting happened (the input is already a humanoid motion), so there is no report", a.input.display());
        };
        let json = serde_json::to_string_pretty(r).context("report to JSON")?;
        odori::output::write_atomic(path, json.as_bytes())?;
        eprintln!("odori: wrote the residual report to {}", path.display());
    }
    Ok(())
}
