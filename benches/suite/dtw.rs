//! `dtw`: odori's DTW against dtaidistance on the same real segments, in one
//! run — values checked to 1e-9 relative, times compared — and `analysis`: a
//! minute of capture end to end, and accuracy on synthetic captures.

use anyhow::{bail, Context};
use glam::DVec3;
use odori::analysis::dtw::{distance_matrix, Dtw};
use odori::analysis::params::{AnalysisParams, DtwCost};
use odori::analysis::{self, frames, segment, smooth, synthetic};
use odori::humanoid::Model;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// The minimum segments of every effector of every real file, body frame, full rate.
fn real_segments(model: &Model) -> anyhow::Result<Vec<Vec<DVec3>>> {
    let p = AnalysisParams::default();
    let mut out = Vec::new();
    for path in super::capture_files() {
        let m = odori::pipeline::load_motion(model, &path, None)?.motion;
        let rate = m.frame_rate as f64;
        let body = frames::to_body_frames(&frames::from_motion(model, &m)?);
        for traj in &body {
            let sm = smooth::gaussian(traj, p.sigma_s, rate);
            let cuts = segment::cut_points(&smooth::speed(&sm, rate), rate, &p);
            for (a, b) in segment::segments(&cuts) {
                // Long still stretches are not what matching is about; keep movements.
                if b - a <= 240 {
                    out.push(sm[a..b].to_vec());
                }
            }
        }
    }
    Ok(out)
}

fn python() -> anyhow::Result<std::path::PathBuf> {
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-venv");
    let py = venv.join("bin/python");
    let ok = |py: &Path| {
        Command::new(py)
            .args(["-c", "import dtaidistance, numpy"])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if !ok(&py) {
        eprintln!(
            "odori: installing dtaidistance and numpy into {} …",
            venv.display()
        );
        let st = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .status()
            .context("python3 -m venv")?;
        if !st.success() {
            bail!("python3 -m venv failed: install python3-venv");
        }
        let st = Command::new(venv.join("bin/pip"))
            .args(["install", "-q", "dtaidistance==2.5.1", "numpy"])
            .status()?;
        if !st.success() || !ok(&py) {
            bail!("could not install dtaidistance from PyPI");
        }
    }
    Ok(py)
}

pub fn run() -> anyhow::Result<()> {
    let model = Model::builtin()?;
    let segs = real_segments(&model)?;
    let cells: f64 = {
        let lens: Vec<f64> = segs.iter().map(|s| s.len() as f64).collect();
        let mut c = 0.0;
        for i in 0..lens.len() {
            for j in i + 1..lens.len() {
                c += lens[i] * lens[j];
            }
        }
        c
    };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-dtw");
    std::fs::create_dir_all(&dir)?;
    let input = dir.join("segments.json");
    let json: Vec<Vec<[f64; 3]>> = segs
        .iter()
        .map(|s| s.iter().map(|p| p.to_array()).collect())
        .collect();
    std::fs::write(&input, serde_json::to_vec(&json)?)?;
    let series: Vec<&[DVec3]> = segs.iter().map(|s| s.as_slice()).collect();
    let dtw = Dtw::new(DtwCost::SquaredSqrt);
    // Raw distances (dtaidistance does not normalise).
    let raw = |m: Vec<Vec<f64>>| -> Vec<f64> {
        let n = series.len();
        (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .map(|(i, j)| m[i][j] * (series[i].len() + series[j].len()) as f64)
            .collect()
    };
    let mut ours = Vec::new();
    let par = super::time_it(|| {
        ours = raw(distance_matrix(&dtw, &series));
        Ok(())
    })?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let single = pool.install(|| {
        super::time_it(|| {
            std::hint::black_box(distance_matrix(&dtw, &series));
            Ok(())
        })
    })?;
    let py = python()?;
    let output = dir.join("peer.json");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/dtw_peer.py");
    let st = Command::new(&py)
        .arg(&script)
        .arg(&input)
        .arg(&output)
        .status()?;
    if !st.success() {
        bail!("{} failed", script.display());
    }
    let peer: serde_json::Value = serde_json::from_slice(&std::fs::read(&output)?)?;
    let theirs: Vec<f64> = serde_json::from_value(peer["upper"].clone())?;
    if theirs.len() != ours.len() {
        bail!(
            "dtaidistance returned {} distances, odori {}",
            theirs.len(),
            ours.len()
        );
    }
    let worst = ours
        .iter()
        .zip(&theirs)
        .map(|(a, b)| ((a - b) / b.abs().max(1e-300)).abs())
        .fold(0.0, f64::max);
    let tp = peer["parallel_seconds"].as_f64().unwrap_or(f64::NAN);
    let ts = peer["single_seconds"].as_f64().unwrap_or(f64::NAN);
    println!(
        "{} real segments ({} pairs, {:.3e} DTW cells), squared cost with final square root",
        segs.len(),
        ours.len(),
        cells
    );
    println!(
        "largest relative difference odori vs dtaidistance: {worst:.2e} ({})",
        if worst <= 1e-9 {
            "agree to 1e-9"
        } else {
            "DISAGREE"
        }
    );
    println!("| threads | odori s | dtaidistance s | dtaidistance / odori |");
    println!("|---|---|---|---|");
    println!(
        "| all ({}) | {par:.3} | {tp:.3} | {:.2} |",
        rayon::current_num_threads(),
        tp / par
    );
    println!("| 1 | {single:.3} | {ts:.3} | {:.2} |", ts / single);
    if worst > 1e-9 {
        bail!("the distances disagree beyond 1e-9 relative");
    }
    Ok(())
}

pub fn analysis() -> anyhow::Result<()> {
    let model = Model::builtin()?;
    // A minute of 120 frames/s capture: the hops clip (23 s) looped to 60 s, from the file.
    let path = super::capture_files()
        .into_iter()
        .find(|p| p.ends_with("01_01.bvh"))
        .expect("01_01.bvh");
    let bytes = std::fs::read(&path)?;
    let t0 = Instant::now();
    let mut m = odori::pipeline::load_motion_bytes(&model, &bytes, &path, None)?.motion;
    let one = m.frames.clone();
    while m.frames.len() < 7200 {
        m.frames.extend_from_slice(&one);
    }
    m.frames.truncate(7200);
    let t_load = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let lib = analysis::analyze(&model, &m, "01_01 ×2.6", &bytes, crate::analysis_params()?)?;
    let t_an = t1.elapsed().as_secs_f64();
    println!(
        "60 s of 120 fps capture (01_01 looped): load + retarget {:.3} s (whole 23 s file), analysis {t_an:.3} s, {} segments, {} labels, {} primitives",
        t_load,
        lib.effectors.values().map(|e| e.segments.len()).sum::<usize>(),
        lib.labels.len(),
        lib.primitives.len()
    );
    // A performance and a day of rehearsal: the same clip looped to 10 and 60 minutes.
    println!("| capture | frames | segments | labels | analysis s | peak memory MB | labels equal all-pairs |");
    println!("|---|---|---|---|---|---|---|");
    for minutes in [1usize, 10, 60] {
        let n = minutes * 60 * 120;
        let mut long = m.clone();
        long.frames.clear();
        while long.frames.len() < n {
            long.frames.extend_from_slice(&one);
        }
        long.frames.truncate(n);
        let t = Instant::now();
        let lib = analysis::analyze(
            &model,
            &long,
            "01_01 looped",
            &bytes,
            crate::analysis_params()?,
        )?;
        let secs = t.elapsed().as_secs_f64();
        let peak = peak_memory_mb().map_or("?".into(), |m| format!("{m:.0}"));
        // The all-pairs matrix of an hour is 3.4 GB and minutes of matching: checked up to
        // 10 minutes unless ODORI_ALL_PAIRS_MINUTES says more.
        let upto: usize = std::env::var("ODORI_ALL_PAIRS_MINUTES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(10);
        let same = if minutes <= upto {
            if labels_equal_all_pairs(&model, &long)? {
                "yes"
            } else {
                "NO"
            }
        } else {
            "not run"
        };
        println!(
            "| {minutes} min (01_01 looped) | {n} | {} | {} | {secs:.2} | {peak} | {same} |",
            lib.effectors
                .values()
                .map(|e| e.segments.len())
                .sum::<usize>(),
            lib.labels.len(),
        );
    }
    println!("| joint-angle noise σ | ARI (mean of 5 seeds) | boundary F1 ±50 ms |");
    println!("|---|---|---|");
    for noise in [0.0f32, 0.005, synthetic::DEFAULT_NOISE, 0.02, 0.04, 0.08] {
        let (mut a, mut f) = (0.0, 0.0);
        for seed in 1..=5 {
            let s = synthetic::generate(&model, 20, 120.0, noise, seed)?;
            let lib = analysis::analyze(
                &model,
                &s.motion,
                "synthetic",
                b"",
                crate::analysis_params()?,
            )?;
            let (ari, f1) = synthetic::score(&lib, &s.strokes);
            a += ari / 5.0;
            f += f1 / 5.0;
        }
        println!(
            "| {noise} rad ({:.1}°){} | {a:.3} | {f:.3} |",
            noise.to_degrees(),
            if noise == synthetic::DEFAULT_NOISE {
                " default"
            } else {
                ""
            }
        );
    }
    Ok(())
}

/// The process's peak resident memory so far (Linux `VmHWM`), MB.
fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// Whether the pruned linkage `analyze` uses gives the same labels as the all-pairs
/// distance matrix on `motion`'s segments (hands and feet apart, as `analyze` groups them).
fn labels_equal_all_pairs(model: &Model, motion: &odori::humanoid::Motion) -> anyhow::Result<bool> {
    use odori::analysis::{cluster, dtw, sparse};
    let p = crate::analysis_params()?;
    let groups = sparse::segment_groups(model, motion, &p)?;
    let d = dtw::Dtw::new(p.dtw_cost);
    for g in &groups {
        let (still, times) = (&g.still, &g.starts);
        let series: Vec<&[DVec3]> = g.shapes.iter().map(|s| s.as_slice()).collect();
        let full = dtw::distance_matrix_within(&d, &series, p.max_duration_ratio, still);
        let brute = cluster::single_linkage(&full, p.label_threshold, times);
        let (pruned, _) = sparse::linkage(
            &d,
            &series,
            p.max_duration_ratio,
            still,
            p.label_threshold,
            times,
        );
        if brute.label != pruned.label {
            return Ok(false);
        }
    }
    Ok(true)
}
