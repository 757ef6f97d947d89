use anyhow::Context;
use odori::humanoid::body_file::{to_body, BODY_NAME};
use odori::humanoid::gltf_gen::{self, BIN_NAME, GLTF_NAME};
use odori::humanoid::Model;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ModelArgs {
    /// Folder to write humanoid31.gltf, humanoid31.bin and humanoid31.body (Choreonoid) into.
    #[arg(long, default_value = "models")]
    pub out: PathBuf,
}

pub fn run(a: ModelArgs) -> anyhow::Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create", a.out.display()))?;
    let (json, bin) = gltf_gen::generate();
    odori::output::write_atomic(&a.out.join(BIN_NAME), &bin)?;
    odori::output::write_atomic(&a.out.join(GLTF_NAME), json.as_bytes())?;
    let model = Model::from_gltf(
        json.as_bytes(),
        &bin,
        std::path::Path::new("models").join(GLTF_NAME).as_path(),
    )?;
    let body = to_body(&model);
    odori::output::write_atomic(&a.out.join(BODY_NAME), body.as_bytes())?;
    println!(
        "wrote {} ({} bytes), {} ({} bytes) and {} ({} bytes)",
        a.out.join(GLTF_NAME).display(),
        json.len(),
        a.out.join(BIN_NAME).display(),
        bin.len(),
        a.out.join(BODY_NAME).display(),
        body.len()
    );
    Ok(())
}
