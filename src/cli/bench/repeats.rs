//! `odori bench repeats`: the repeats benchmark (`odori::analysis::repeats`) on every real
//! capture of the repository — the three BVH files the defaults were looked at on, and
//! C3D files from other labs that were kept out of it — one table row per file.

use odori::analysis::params::AnalysisParams;
use odori::analysis::repeats::{self, Scores};
use odori::humanoid::{Model, Motion};
use std::path::{Path, PathBuf};

/// (file under tests/data, kept out of tuning).
pub const FILES: [(&str, bool); 8] = [
    ("cmu_05_02_pirouette.bvh", false),
    ("01_01.bvh", false),
    ("test_mocapbank.bvh", false),
    ("c3d/cmu_85_02.c3d", true),
    ("c3d/nexgen_pig_fullbody.c3d", true),
    ("c3d/mac_evart.c3d", true),
    ("c3d/mac_walk1.c3d", true),
    ("treadmill_events.c3d", true),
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
    snippets: &[(String, Motion, [bool; 4])],
    k: usize,
    params: &AnalysisParams,
) -> anyhow::Result<Scores> {
    let (_, snippet, recorded) = &snippets[k];
    let distractors: Vec<Motion> = snippets
        .iter()
        .enumerate()
        .filter(|(j, s)| *j != k && !FILES.iter().any(|f| f.0 == s.0 && f.1))
        .map(|(_, s)| s.1.clone())
        .collect();
    Ok(repeats::measure(
        model,
        snippet,
        *recorded,
        &distractors,
        params,
    )?)
}

/// The busiest snippet of every file, with which effectors it recorded.
pub fn snippets(model: &Model) -> anyhow::Result<Vec<(String, Motion, [bool; 4])>> {
    FILES
        .iter()
        .map(|(f, _)| {
            let loaded = odori::pipeline::load_motion(model, &path(f), None)?;
            let rec = odori::pipeline::recorded_effectors(&loaded);
            let s = repeats::busiest_window(model, &loaded.motion, repeats::SNIPPET_S)?;
            Ok((f.to_string(), s, rec))
        })
        .collect()
}

pub fn run() -> anyhow::Result<()> {
    let model = Model::builtin()?;
    let snips = snippets(&model)?;
    let params = AnalysisParams::default();
    let params: AnalysisParams = match std::env::var("ODORI_PARAMS") {
        Ok(json) => {
            let mut v = serde_json::to_value(&params)?;
            let patch: serde_json::Value = serde_json::from_str(&json)?;
            for (k, x) in patch.as_object().into_iter().flatten() {
                v[k] = x.clone();
            }
            serde_json::from_value(v)?
        }
        Err(_) => params,
    };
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
            snips[k].0,
            if FILES[k].1 { "yes" } else { "no" },
            snips[k]
                .1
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
    Ok(())
}
