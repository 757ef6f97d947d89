//! `archive`: search by example against archive size. The archives are built
//! from the real files' search trajectories, varied so the data is not trivially
//! repetitive — each 10-minute "session" strings together copies of the four captures,
//! each time-warped (a rate between 0.8× and 1.25× that drifts by ±10 %), half of them
//! mirrored (left and right limbs exchanged), all with 3 mm of noise — and stored through
//! the same code `odori archive add` uses (without the analysis, which search does not
//! read). The query is 5 s of CMU 01_01's left hand.

use glam::DVec3;
use odori::analysis::frames::EFFECTORS;
use odori::archive::search::search;
use odori::archive::{query_trajectory, Archive, Prepared, Query, SearchParams, Trajectory};
use odori::humanoid::Model;
use std::time::Instant;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.next().max(1e-12), self.next());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// A varied copy of four effector series (same length each).
fn variant(src: &[Vec<DVec3>], rng: &mut Rng) -> Vec<Vec<DVec3>> {
    let base = 0.8 + 0.45 * rng.next();
    let phase = rng.next() * 6.0;
    let mirror = rng.next() < 0.5;
    let n = src[0].len();
    let mut t = 0.0f64;
    let mut times = Vec::new();
    while t < (n - 1) as f64 {
        times.push(t);
        t += base * (1.0 + 0.1 * (phase + times.len() as f64 / 40.0).sin());
    }
    let order = if mirror { [1, 0, 3, 2] } else { [0, 1, 2, 3] };
    order
        .iter()
        .map(|&k| {
            times
                .iter()
                .map(|&t| {
                    let i = (t.floor() as usize).min(n - 2);
                    let p = src[k][i].lerp(src[k][i + 1], t - i as f64);
                    p + DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.003
                })
                .collect()
        })
        .collect()
}

fn build(dir: &std::path::Path, hours: f64, sources: &[Vec<Vec<DVec3>>]) -> anyhow::Result<f64> {
    let _ = std::fs::remove_dir_all(dir);
    let mut archive = Archive::init(dir)?;
    let session = 600.0 * odori::archive::SEARCH_RATE;
    let sessions = (hours * 6.0).round() as usize;
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let t0 = Instant::now();
    for s in 0..sessions {
        let mut series: Vec<Vec<DVec3>> = vec![Vec::new(); 4];
        while (series[0].len() as f64) < session {
            let src = &sources[(rng.next() * sources.len() as f64) as usize % sources.len()];
            for (acc, v) in series.iter_mut().zip(variant(src, &mut rng)) {
                acc.extend(v);
            }
        }
        let p = Prepared {
            name: format!("session {s:04}"),
            path: format!("bench:{s}"),
            sha256: format!("bench-{hours}-{s}"),
            format: "bench".into(),
            frames: series[0].len(),
            frame_rate: odori::archive::SEARCH_RATE,
            library: None,
            trajectories: series
                .into_iter()
                .map(|points| Trajectory {
                    rate: odori::archive::SEARCH_RATE,
                    points,
                })
                .collect(),
        };
        archive.add(&p)?;
    }
    Ok(t0.elapsed().as_secs_f64())
}

pub fn run(sizes: &[f64]) -> anyhow::Result<()> {
    let model = Model::builtin()?;
    let files = super::capture_files();
    let mut sources = Vec::new();
    for f in &files {
        let m = odori::pipeline::load_motion(&model, f, None)?.motion;
        let t = odori::archive::trajectories(&model, &m)?;
        sources.push(t.into_iter().map(|t| t.points).collect::<Vec<_>>());
    }
    let hops = odori::pipeline::load_motion(&model, &files[1], None)?.motion;
    let q = query_trajectory(
        &model,
        &hops,
        odori::analysis::frames::Effector::LeftHand,
        240..840,
    )?;
    let query = Query {
        effector: odori::analysis::frames::Effector::LeftHand,
        points: q.points,
        rate: q.rate,
    };
    println!(
        "query: 01_01.bvh frames 240..840 ({}, {} samples at {:.0} Hz)",
        EFFECTORS[0].name(),
        query.points.len(),
        query.rate
    );
    println!("| archive | hand samples | build s | load s | query s | windows | DTW cells pruned | brute force s |");
    println!("|---|---|---|---|---|---|---|---|");
    for (i, &hours) in sizes.iter().enumerate() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("target/bench-archive")
            .join(format!("{hours}h"));
        let built = build(&dir, hours, &sources)?;
        let t0 = Instant::now();
        let archive = Archive::open(&dir)?;
        let stored = archive.trajectories(true)?;
        let load = t0.elapsed().as_secs_f64();
        let samples: usize = stored.iter().map(|s| s.points.len()).sum();
        let (_, stats) = search(&query, &stored, &SearchParams::default())?;
        let brute = if i == 0 {
            let p = SearchParams {
                brute_force: true,
                ..SearchParams::default()
            };
            format!("{:.2}", search(&query, &stored, &p)?.1.seconds)
        } else {
            "—".into()
        };
        println!(
            "| {hours} h | {samples} | {built:.1} | {load:.2} | {:.2} | {} | {:.1}% | {brute} |",
            stats.seconds,
            stats.windows,
            100.0 * stats.pruned_fraction()
        );
        drop(stored);
        drop(archive);
        let _ = std::fs::remove_dir_all(&dir);
    }
    Ok(())
}
