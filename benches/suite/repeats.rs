//! `repeats`: the repeats benchmark (`odori::analysis::repeats`) on every real
//! capture of the repository — the three BVH files the defaults were looked at on, and
//! C3D files from other labs that were kept out of it — one table row per file.

use odori::analysis::params::AnalysisParams;
use odori::analysis::repeats::{self, Scores};
use odori::analysis::repeats_body;
use odori::humanoid::{Model, Motion};
use odori::mocap::mapping::LandmarkTrack;
use std::path::{Path, PathBuf};

/// (file under tests/data, kept out of tuning).
pub const FILES: [(&str, bool); 11] = [
    ("cmu_05_02_pirouette.bvh", false),
    ("01_01.bvh", false),
    ("test_mocapbank.bvh", false),
    ("c3d/cmu_85_02.c3d", true),
    ("c3d/nexgen_pig_fullbody.c3d", true),
    ("c3d/mac_evart.c3d", true),
    ("c3d/mac_walk1.c3d", true),
    ("treadmill_events.c3d", true),
    ("cmu_131_01_walk.bvh", true),
    ("c3d/cmu_135_02_first20s.c3d", true),
    ("c3d/cmu_85_12_first15s.c3d", true),
];

fn path(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(file)
}

/// One file's scores under `params`, with the snippet's distractors taken from the other
/// tuning files.
pub fn file_scores(
    model: &Model,
    snippets: &[Snippet],
    k: usize,
    params: &AnalysisParams,
) -> anyhow::Result<Scores> {
    let distractors: Vec<Motion> = distractors(snippets, k).map(|s| s.motion.clone()).collect();
    let s = &snippets[k];
    Ok(repeats::measure(
        model,
        &s.motion,
        s.recorded,
        &distractors,
        params,
    )?)
}

/// The distractors for file `k`: the other tuning files' snippets.
fn distractors(snippets: &[Snippet], k: usize) -> impl Iterator<Item = &Snippet> {
    snippets
        .iter()
        .enumerate()
        .filter(move |(j, s)| *j != k && !FILES.iter().any(|f| f.0 == s.file && f.1))
        .map(|(_, s)| s)
}

/// A file's busiest snippet: on the humanoid, with which effectors it recorded, and as the
/// capture's landmarks over the same frames.
pub struct Snippet {
    pub file: String,
    pub motion: Motion,
    pub recorded: [bool; 4],
    pub track: Option<LandmarkTrack>,
}

/// The busiest snippet of every file.
pub fn snippets(model: &Model) -> anyhow::Result<Vec<Snippet>> {
    FILES
        .iter()
        .map(|(f, _)| {
            let loaded = odori::pipeline::load_motion(model, &path(f), None)?;
            let recorded = odori::pipeline::recorded_effectors(&loaded);
            let r = repeats::busiest_range(model, &loaded.motion, repeats::SNIPPET_S)?;
            let motion = repeats::busiest_window(model, &loaded.motion, repeats::SNIPPET_S)?;
            let track = loaded.track.map(|t| LandmarkTrack {
                frames: t.frames[r].to_vec(),
                ..t
            });
            Ok(Snippet {
                file: f.to_string(),
                motion,
                recorded,
                track,
            })
        })
        .collect()
}

pub fn run() -> anyhow::Result<()> {
    let model = Model::builtin()?;
    let snips = snippets(&model)?;
    let params = crate::analysis_params()?;
    let pct = |x: Option<repeats::Agreement>| {
        x.map_or("—".into(), |a| {
            format!(
                "{:.0} / {:.0} / {:.0}",
                100.0 * a.inside,
                100.0 * a.frames,
                100.0 * a.inside_share
            )
        })
    };
    println!("Frame-level label agreement, % inside / % all frames / % of frames inside (see odori::analysis::repeats)");
    println!();
    println!("| file | held out | snippet | same | mirrored | stretched | different |");
    println!("|---|---|---|---|---|---|---|");
    for k in 0..snips.len() {
        let s = file_scores(&model, &snips, k, &params)?;
        println!(
            "| {} | {} | {} | {} | {} | {} | {} |",
            snips[k].file,
            if FILES[k].1 { "yes" } else { "no" },
            snips[k]
                .motion
                .name
                .rsplit_once(" [")
                .map_or("", |x| x.1)
                .trim_end_matches(']'),
            pct(s.same),
            pct(s.mirrored),
            pct(s.stretched),
            pct(s.different)
        );
    }
    println!();
    println!("Which body is segmented and labelled: the humanoid's palms and soles, or the capture's own wrists and ankles (same repeats capture, built on the landmarks and retargeted once; inside agreement %)");
    println!();
    println!("| file | humanoid same / mirrored / stretched / different | capture same / mirrored / stretched / different |");
    println!("|---|---|---|");
    let inside = |s: &Scores| {
        [s.same, s.mirrored, s.stretched, s.different]
            .map(|a| a.map_or("—".into(), |a| format!("{:.0}", 100.0 * a.inside)))
            .join(" / ")
    };
    for (k, s) in snips.iter().enumerate() {
        let Some(track) = s.track.as_ref().filter(|t| repeats_body::complete(t)) else {
            println!(
                "| {} | (no wrists, hips or ankles in every frame: not compared) | |",
                s.file
            );
            continue;
        };
        let others: Vec<LandmarkTrack> = distractors(&snips, k)
            .filter_map(|d| d.track.clone().filter(repeats_body::complete))
            .collect();
        let (h, c) = repeats_body::measure_bodies(&model, track, &others, &params)?;
        println!("| {} | {} | {} |", s.file, inside(&h), inside(&c));
    }
    Ok(())
}
