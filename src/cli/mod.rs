//! Subcommands of the `odori` binary.

mod analyze;
mod archive;
mod args;
mod balance;
mod bench;
mod convert;
mod export;
mod info;
mod model;
mod play;
mod progress;
mod render;
mod search;
mod simulate;
mod stream;
mod synth;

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
    /// Export a motion as stereo video (.mkv/.mp4 through ffmpeg) or a PNG folder.
    Export(export::ExportArgs),
    /// Play motions in a window or fullscreen, in stereo, for a theatre.
    Play(play::PlayArgs),
    /// Describe a capture file: format, frames, rate, joints or markers, gaps, conversions.
    Info(info::InfoArgs),
    /// Convert a capture to a humanoid motion (.bvh on the humanoid's skeleton, or .csv).
    Convert(convert::ConvertArgs),
    /// Find the motion primitives of a capture and write them as a library.
    Analyze(analyze::AnalyzeArgs),
    /// Compose a new dance from a library's primitives (SPEC §3).
    Synth(synth::SynthArgs),
    /// Move the waist so the ZMP stays inside the support polygon (SPEC §4).
    Balance(balance::BalanceArgs),
    /// Play a motion on the humanoid in a physics simulation and report whether it falls.
    Simulate(simulate::SimulateArgs),
    /// Send a capture as a live stream (Xsens MVN, VMC, NatNet) for rehearsal without a suit.
    Stream(stream::StreamArgs),
    /// Keep many captures in an archive (SQLite) for search by example.
    Archive(archive::ArchiveArgs),
    /// Find where a movement occurs across the archive.
    Search(search::SearchArgs),
    /// Write the humanoid's glTF model (models/humanoid31.gltf + .bin) from its design table.
    Model(model::ModelArgs),
    /// Check that this machine renders fast enough for a show (`render`).
    Bench(bench::BenchArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Render(a)) => render::run(a),
        Some(Command::Model(a)) => model::run(a),
        Some(Command::Info(a)) => info::run(a),
        Some(Command::Play(a)) => play::run(a),
        Some(Command::Export(a)) => export::run(a),
        Some(Command::Analyze(a)) => analyze::run(a),
        Some(Command::Convert(a)) => convert::run(a),
        Some(Command::Synth(a)) => synth::run(a),
        Some(Command::Archive(a)) => archive::run(a),
        Some(Command::Search(a)) => search::run(a),
        Some(Command::Balance(a)) => balance::run(a),
        Some(Command::Simulate(a)) => simulate::run(a),
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::Stream(a)) => stream::run(a),
        None => {
            use clap::CommandFactory;
            Cli::command().print_help()?;
            println!();
            Ok(())
        }
    }
}

/// Loads any motion file for the humanoid, with an optional landmark mapping file.
pub fn load(
    model: &odori::humanoid::Model,
    path: &std::path::Path,
    mapping: Option<&std::path::Path>,
) -> anyhow::Result<odori::pipeline::Loaded> {
    let bytes = std::fs::read(path).map_err(|source| odori::mocap::MocapError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    load_bytes(model, &bytes, path, mapping)
}

/// As [`load`], from the file's bytes already read (for a caller that needs them too).
pub fn load_bytes(
    model: &odori::humanoid::Model,
    bytes: &[u8],
    path: &std::path::Path,
    mapping: Option<&std::path::Path>,
) -> anyhow::Result<odori::pipeline::Loaded> {
    let mapping = mapping
        .map(odori::mocap::mapping::MappingFile::read)
        .transpose()?;
    let loaded = odori::pipeline::load_motion_bytes(model, bytes, path, mapping.as_ref())?;
    let (held, kept) = (&loaded.held_ends, loaded.motion.frames.len());
    if let Some(line) = cut_line(loaded.cut_ends, kept + held.leading + held.trailing) {
        eprintln!("odori: {}: {line}", path.display());
    }
    if let Some(line) = held_line(held, kept, "cut, the take is its") {
        eprintln!("odori: {}: {line}", path.display());
    }
    if let Some(r) = &loaded.report {
        eprintln!(
            "odori: {}: retargeted with the {} mapping, scale {:.3}, toe lines levelled by {:+.1}° / {:+.1}° (left / right)",
            path.display(),
            r.preset,
            r.scale,
            r.toe_pitch_deg[0],
            r.toe_pitch_deg[1]
        );
    }
    Ok(loaded)
}

/// A take's first `lead` and last `trail` of `n` frames, named ("frames 0–3 (the first
/// 4) and frames …"); none when both are 0.
pub fn ends_named(lead: usize, trail: usize, n: usize) -> Option<String> {
    let mut parts = Vec::new();
    if lead > 0 {
        parts.push(format!("frames 0–{} (the first {lead})", lead - 1));
    }
    if trail > 0 {
        parts.push(format!("frames {}–{} (the last {trail})", n - trail, n - 1));
    }
    (!parts.is_empty()).then(|| parts.join(" and "))
}

/// What the reader says of the frames it cut at a marker take's ends where a marker the
/// motion is made of is held (`kept` frames are left between them), and what becomes of
/// them (`then`).
pub fn held_line(
    held: &odori::mocap::markers::HeldEnds,
    kept: usize,
    then: &str,
) -> Option<String> {
    let (lead, trail) = (held.leading, held.trailing);
    let n = lead + kept + trail;
    let named = |what: &str, markers: &[String]| {
        (!markers.is_empty()).then(|| format!("{what} {}", markers.join(", ")))
    };
    let which: Vec<String> = [
        named("before the first sample of", &held.leading_markers),
        named("after the last sample of", &held.trailing_markers),
    ]
    .into_iter()
    .flatten()
    .collect();
    ends_named(lead, trail, n).map(|ends| {
        format!(
            "{ends} of {n} come {}, which gap filling holds still there while the body moves on: {then} {kept} frames with every marker the motion is made of measured before and after",
            which.join(" and ")
        )
    })
}

/// What the reader says of the frames it cut at a marker take's ends (`kept` frames are
/// left between them).
pub fn cut_line((lead, trail): (usize, usize), kept: usize) -> Option<String> {
    let n = lead + kept + trail;
    ends_named(lead, trail, n).map(|ends| {
        format!(
            "{ends} of {n} have no measured marker, only gap filling's still copy of the nearest measured frame: cut, the take is its {kept} measured frames"
        )
    })
}

/// Prints the end-effector residual summary of a retargeting.
pub fn print_residuals(r: &odori::humanoid::retarget::RetargetReport) {
    for (name, s) in &r.per_effector {
        eprintln!(
            "odori:   {name:<10} residual median {:5.1} mm, 95th percentile {:5.1} mm, max {:5.1} mm",
            s.median_m * 1e3,
            s.p95_m * 1e3,
            s.max_m * 1e3
        );
    }
    // The largest few; the report (`--report`) lists them all.
    const SHOWN: usize = 5;
    let mut jumps: Vec<_> = r.joint_jumps.iter().collect();
    jumps.sort_by(|a, b| b.jump_deg.total_cmp(&a.jump_deg));
    for c in jumps.iter().take(SHOWN) {
        eprintln!(
            "odori:   frame {}: {} jumped {:.0}° in one frame, spread over frames {}–{}",
            c.frame,
            c.joints.join(", "),
            c.jump_deg,
            c.spread.0,
            c.spread.1
        );
    }
    if jumps.len() > SHOWN {
        eprintln!(
            "odori:   and {} smaller joint jumps spread (the report's joint_jumps lists them)",
            jumps.len() - SHOWN
        );
    }
}

/// A stereo rig refused by the library (which names the quantity), said with the flag it
/// came from.
pub fn rig_error(e: odori::stereo::StereoError) -> anyhow::Error {
    let flag = match &e {
        odori::stereo::StereoError::BadParameter { name, .. } => match *name {
            "screen width" => Some("--screen-width"),
            "screen height" => Some("--screen-height"),
            "screen distance" => Some("--screen-distance"),
            "eye separation" => Some("--eye-sep"),
            _ => None,
        },
        _ => None,
    };
    match flag {
        Some(f) => anyhow::anyhow!("{f}: {e}"),
        None => e.into(),
    }
}

pub use progress::progress;
