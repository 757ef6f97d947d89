use anyhow::Context;
use odori::humanoid::gltf_gen::{self, BIN_NAME, GLTF_NAME};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ModelArgs {
    /// Folder to write humanoid31.gltf and humanoid31.bin into.
    #[arg(long, default_value = "models")]
    pub out: PathBuf,
}

pub fn run(a: ModelArgs) -> anyhow::Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create", a.out.display()))?;
    let (json, bin) = gltf_gen::generate();
    odori::output::write_atomic(&a.out.join(BIN_NAME), &bin)?;
    odori::output::write_atomic(&a.out.join(GLTF_NAME), json.as_bytes())?;
    println!(
        "wrote {} ({} bytes) and {} ({} bytes)",
        a.out.join(GLTF_NAME).display(),
        json.len(),
        a.out.join(BIN_NAME).display(),
        bin.len()
    );
    Ok(())
}
