use anyhow::{bail, Context};
use odori::analysis::frames::{Effector, EFFECTORS};
use odori::archive::search::search;
use odori::archive::{query_trajectory, Archive, Query, SearchParams};
use odori::humanoid::Model;
use odori::output::Size;
use odori::pipeline::FrameRange;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct SearchArgs {
    /// The archive folder.
    pub dir: PathBuf,
    /// The capture (any file odori reads) the query is cut from.
    #[arg(long)]
    pub query: Option<PathBuf>,
    /// The query's frames in that file, half-open A..B.
    #[arg(long)]
    pub frames: Option<FrameRange>,
    /// Or: a primitive of a library as the query (with --library).
    #[arg(long, conflicts_with_all = ["query", "frames"], requires = "library")]
    pub primitive: Option<String>,
    #[arg(long, requires = "primitive")]
    pub library: Option<PathBuf>,
    /// left_hand, right_hand, left_foot or right_foot (default: the one that moves most).
    #[arg(long)]
    pub effector: Option<Effector>,
    /// How many matches.
    #[arg(long, default_value_t = 10, allow_negative_numbers = true)]
    pub top: usize,
    /// Print the matches as JSON.
    #[arg(long)]
    pub json: bool,
    /// Compute every window in full (slow; for checking).
    #[arg(long)]
    pub brute_force: bool,
    /// Write a side-by-side stereo clip (PNG sequence) of each match under this folder.
    #[arg(long)]
    pub render: Option<PathBuf>,
    /// Eye image size of the clips.
    #[arg(long, default_value = "480x270")]
    pub render_size: Size,
    /// Draw the matches on the captures' timelines (PNG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

fn path_length(p: &[glam::DVec3]) -> f64 {
    p.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}

fn build_query(a: &SearchArgs, model: &Model) -> anyhow::Result<(Query, String)> {
    if let Some(name) = &a.primitive {
        let Some(lib_path) = a.library.as_ref() else {
            anyhow::bail!("--primitive {name} needs --library LIBRARY.json, the library it is in");
        };
        let text = std::fs::read_to_string(lib_path)
            .with_context(|| format!("{}: cannot read", lib_path.display()))?;
        let lib = odori::analysis::library::Library::from_json(&text, lib_path)?;
        let p = lib
            .primitives
            .iter()
            .find(|p| p.name.eq_ignore_ascii_case(name))
            .with_context(|| {
                format!(
                    "no primitive {name} in {} (it has: {})",
                    lib_path.display(),
                    lib.primitives
                        .iter()
                        .map(|p| p.name.as_str())
                        .collect::<Vec<_>>()
                        .join(" ")
                )
            })?;
        let members: Vec<Effector> = p
            .members
            .iter()
            .filter_map(|m| m.effector.parse().ok())
            .collect();
        let effector = match a.effector {
            Some(e) => e,
            None => *members.first().context("the primitive has no members")?,
        };
        let pts: Vec<glam::DVec3> = p
            .average
            .effectors
            .get(effector.name())
            .context("the primitive's average lacks that effector")?
            .iter()
            .map(|v| glam::DVec3::from_array(*v))
            .collect();
        // As the archive stores trajectories (smoothed, 30 Hz, rounded to f32).
        let t = odori::archive::search_trajectory(&pts, p.average.frame_rate, lib.params.sigma_s);
        let points = t.points.iter().map(|v| v.as_vec3().as_dvec3()).collect();
        let label = format!(
            "primitive {} ({effector}) of {}",
            p.name,
            lib_path.display()
        );
        return Ok((
            Query {
                effector,
                points,
                rate: t.rate,
            },
            label,
        ));
    }
    let Some(file) = &a.query else {
        bail!("give the query: --query FILE --frames A..B, or --primitive NAME --library L.json");
    };
    let Some(range) = a.frames else {
        bail!(
            "--query needs --frames A..B (the stretch of {} to look for)",
            file.display()
        );
    };
    let motion = super::load(model, file, None)?.motion;
    let frames = range
        .resolve(motion.len())
        .with_context(|| format!("{}: --frames", file.display()))?;
    let effector = match a.effector {
        Some(e) => e,
        None => {
            // The one that moves most over the frames.
            let mut best = (EFFECTORS[0], f64::NEG_INFINITY);
            for e in EFFECTORS {
                let t = query_trajectory(model, &motion, e, frames.clone())?;
                let moved = path_length(&t.points);
                if moved > best.1 {
                    best = (e, moved);
                }
            }
            best.0
        }
    };
    let t = query_trajectory(model, &motion, effector, frames.clone())?;
    let label = format!(
        "{} frames {}..{} ({})",
        file.file_name()
            .map_or("?".into(), |n| n.to_string_lossy().into_owned()),
        frames.start,
        frames.end,
        effector
    );
    Ok((
        Query {
            effector,
            points: t.points,
            rate: t.rate,
        },
        label,
    ))
}

pub fn run(a: SearchArgs) -> anyhow::Result<()> {
    if a.top == 0 {
        anyhow::bail!("--top 0: ask for at least one match");
    }
    let archive = Archive::open(&a.dir)?;
    let captures = archive.list()?;
    if captures.is_empty() {
        return Err(odori::archive::ArchiveError::Empty.into());
    }
    let model = Model::builtin()?;
    let (query, label) = build_query(&a, &model)?;
    let stored = archive.trajectories(query.effector.is_hand())?;
    let p = SearchParams {
        top: a.top,
        brute_force: a.brute_force,
        ..SearchParams::default()
    };
    let (matches, stats) = search(&query, &stored, &p)?;
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(
                &serde_json::json!({ "query": label, "matches": matches, "stats": stats })
            )?
        );
    } else {
        println!(
            "query: {label}, {:.2} s",
            query.points.len() as f64 / query.rate
        );
        println!(
            "{:>3}  {:<32} {:<11} {:>9} {:>9} {:>9}  mirrored",
            "#", "capture", "effector", "start s", "end s", "distance"
        );
        for (i, m) in matches.iter().enumerate() {
            println!(
                "{:>3}  {:<32} {:<11} {:>9.2} {:>9.2} {:>9.4}  {}",
                i + 1,
                m.capture,
                m.effector,
                m.start_s,
                m.end_s,
                m.distance,
                if m.mirrored { "yes" } else { "" }
            );
        }
    }
    eprintln!(
        "odori: searched {} trajectories ({} windows) in {:.3} s; {:.1}% of the DTW cells pruned",
        stats.trajectories,
        stats.windows,
        stats.seconds,
        100.0 * stats.pruned_fraction()
    );
    if let Some(path) = &a.plot {
        odori::archive::plot::matches_timeline(&label, &matches, &captures).save(path)?;
        eprintln!(
            "odori: wrote the timeline of the matches to {}",
            path.display()
        );
    }
    if let Some(dir) = &a.render {
        let mut gpu = odori::render::Headless::new(&model)?;
        let mut loaded: std::collections::HashMap<String, odori::humanoid::Motion> =
            Default::default();
        for (i, m) in matches.iter().enumerate() {
            let info = captures
                .iter()
                .find(|c| c.name == m.capture)
                .expect("listed");
            if !loaded.contains_key(&info.path) {
                let motion = super::load(&model, std::path::Path::new(&info.path), None)
                    .with_context(|| {
                        format!(
                            "match {}: the capture {} was stored from {}, which cannot be read now",
                            i + 1,
                            m.capture,
                            info.path
                        )
                    })?
                    .motion;
                loaded.insert(info.path.clone(), motion);
            }
            let motion = &loaded[&info.path];
            let rate = motion.frame_rate as f64;
            let (f0, f1) = (
                (m.start_s * rate).round() as usize,
                (m.end_s * rate).round() as usize,
            );
            let step = (rate / 30.0).round().max(1.0) as usize;
            let sub = dir.join(format!(
                "{:02}-{}-{}-{:.2}s{}",
                i + 1,
                m.capture.replace(['/', ' '], "_"),
                m.effector,
                m.start_s,
                if m.mirrored { "-mirrored" } else { "" }
            ));
            let size = (a.render_size.0, a.render_size.1);
            let n = gpu.write_clip(&model, motion, (f0..f1).step_by(step), size, &sub)?;
            eprintln!(
                "odori: match {}: {n} stereo images in {}",
                i + 1,
                sub.display()
            );
        }
    }
    Ok(())
}
