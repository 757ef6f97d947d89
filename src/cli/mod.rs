//! Subcommands of the `odori` binary.

mod bench;
mod model;
mod render;

use clap::{Parser, Subcommand};

/// odori: dance motion capture → motion primitives → stereo replay on a 31-DOF humanoid.
#[derive(Parser, Debug)]
#[command(name = "odori", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a motion (or the calibration scene) on the humanoid as stereo PNG images.
    Render(render::RenderArgs),
    /// Write the humanoid's glTF model (models/humanoid31.gltf + .bin) from its design table.
    Model(model::ModelArgs),
    /// Measure the program's speed.
    Bench(bench::BenchArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Render(a)) => render::run(a),
        Some(Command::Model(a)) => model::run(a),
        Some(Command::Bench(a)) => bench::run(a),
        None => {
            use clap::CommandFactory;
            Cli::command().print_help()?;
            println!();
            Ok(())
        }
    }
}
