use anyhow::bail;
use odori::archive::{prepare_recorded, Archive, ArchiveError};
use odori::humanoid::Model;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ArchiveArgs {
    #[command(subcommand)]
    pub command: ArchiveCommand,
}

#[derive(clap::Subcommand, Debug)]
pub enum ArchiveCommand {
    /// Create an empty archive in DIR.
    Init { dir: PathBuf },
    /// Analyse captures and store them (one transaction per file).
    Add {
        dir: PathBuf,
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// TOML file mapping the captures' joints or markers to body landmarks.
        #[arg(long)]
        mapping: Option<PathBuf>,
    },
    /// List the captures.
    List {
        dir: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Remove a capture (by the name `list` shows).
    Remove { dir: PathBuf, name: String },
}

pub fn run(a: ArchiveArgs) -> anyhow::Result<()> {
    match a.command {
        ArchiveCommand::Init { dir } => {
            Archive::init(&dir)?;
            eprintln!("odori: created an empty archive in {}", dir.display());
            Ok(())
        }
        ArchiveCommand::Add {
            dir,
            files,
            mapping,
        } => add(&dir, &files, mapping.as_deref()),
        ArchiveCommand::List { dir, json } => {
            let archive = Archive::open(&dir)?;
            let list = archive.list()?;
            if json {
                println!("{}", serde_json::to_string_pretty(&list)?);
                return Ok(());
            }
            if list.is_empty() {
                println!(
                    "(empty: add captures with `odori archive add {} FILES…`)",
                    dir.display()
                );
            }
            println!(
                "{:<32} {:>8} {:>7} {:>9} {:>9} {:>10}  sha256",
                "name", "frames", "fps", "seconds", "segments", "primitives"
            );
            for c in &list {
                println!(
                    "{:<32} {:>8} {:>7.1} {:>9.2} {:>9} {:>10}  {}",
                    c.name,
                    c.frames,
                    c.frame_rate,
                    c.duration_s(),
                    c.segments,
                    c.primitives,
                    &c.sha256[..12]
                );
            }
            Ok(())
        }
        ArchiveCommand::Remove { dir, name } => {
            let mut archive = Archive::open(&dir)?;
            archive.remove(&name)?;
            eprintln!("odori: removed {name}");
            Ok(())
        }
    }
}

fn add(
    dir: &std::path::Path,
    files: &[PathBuf],
    mapping: Option<&std::path::Path>,
) -> anyhow::Result<()> {
    let mut archive = Archive::open(dir)?;
    let model = Model::builtin()?;
    let (mut added, mut failed, mut skipped) = (0, 0, 0);
    for file in files {
        let result = (|| -> anyhow::Result<String> {
            let bytes = std::fs::read(file).map_err(|source| odori::mocap::MocapError::Io {
                file: file.clone(),
                source,
            })?;
            let name = file.file_name().map_or_else(
                || file.display().to_string(),
                |n| n.to_string_lossy().into_owned(),
            );
            if let Some(existing) = archive.find_sha(&odori::archive::sha256_hex(&bytes))? {
                return Err(ArchiveError::Duplicate { name, existing }.into());
            }
            let loaded = super::load_bytes(&model, &bytes, file, mapping)?;
            let path = std::fs::canonicalize(file).unwrap_or_else(|_| file.clone());
            let format = file
                .extension()
                .map_or("?".into(), |e| e.to_string_lossy().to_ascii_lowercase());
            let p = prepare_recorded(
                &model,
                &loaded.motion,
                odori::pipeline::own_points(&loaded).as_ref(),
                &name,
                &path.display().to_string(),
                &format,
                &bytes,
                odori::pipeline::recorded_effectors(&loaded),
            )?;
            Ok(archive.add(&p)?)
        })();
        match result {
            Ok(name) => {
                added += 1;
                eprintln!("odori: added {} as {name}", file.display());
            }
            Err(e)
                if matches!(
                    e.downcast_ref::<ArchiveError>(),
                    Some(ArchiveError::Duplicate { .. })
                ) =>
            {
                skipped += 1;
                eprintln!("odori: skipped {}: {e}", file.display());
            }
            Err(e) => {
                failed += 1;
                eprintln!("odori: could not add {}: {e:#}", file.display());
            }
        }
    }
    eprintln!("odori: {added} added, {skipped} already there, {failed} failed");
    if failed > 0 {
        bail!(
            "{failed} of {} files could not be added (the others were)",
            files.len()
        );
    }
    Ok(())
}
