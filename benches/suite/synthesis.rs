//! `synthesis`: composing a dance and balancing it, timed per minute of motion,
//! with the balance figures the issue asks for, on the real files and a composed dance.

use odori::humanoid::{Model, Motion};
use odori::synthesis::balance::{balance, BalanceParams};
use odori::synthesis::{compose, parse_sequence, JoinParams};
use std::time::Instant;

fn row(model: &Model, name: &str, m: &Motion, p: &BalanceParams) -> anyhow::Result<()> {
    let t = Instant::now();
    let (_, r) = balance(model, m, p, &|_, _| {})?;
    let s = t.elapsed().as_secs_f64();
    println!(
        "| {name} | {} | {:.1} | {:.2} | {:.2} | {:.2}% → {:.2}% | {:.1} → {:.1} | {:.2} | {:.1} | {:.1} |",
        m.len(),
        m.duration(),
        s,
        s * 60.0 / m.duration() as f64,
        100.0 * r.before.zmp_inside_fraction,
        100.0 * r.after.zmp_inside_fraction,
        1000.0 * r.before.worst_outside_m,
        1000.0 * r.after.worst_outside_m,
        r.after.rms_change_deg,
        r.after.max_change_deg,
        1000.0 * r.after.waist_shift_max_m,
    );
    Ok(())
}

pub fn run() -> anyhow::Result<()> {
    let model = Model::builtin()?;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let load = |f: &str| odori::pipeline::load_motion(&model, &dir.join(f), None).map(|l| l.motion);
    let hops = load("01_01.bvh")?;
    let bytes = std::fs::read(dir.join("01_01.bvh"))?;
    let library = odori::analysis::analyze(
        &model,
        &hops,
        "01_01.bvh",
        &bytes,
        odori::analysis::params::AnalysisParams::default(),
    )?;
    let seq = parse_sequence("P6 P10 P8 P6 P11 P10");
    let t = Instant::now();
    let c = compose(&model, &library, "01_01", &seq, 4, &JoinParams::default())?;
    let s = t.elapsed().as_secs_f64();
    println!(
        "compose: {} ×4 = {} frames ({:.1} s of dance, {} joins) in {:.3} s ({:.3} s per minute of dance)\n",
        seq.join(" "),
        c.motion.len(),
        c.motion.duration(),
        c.joins.len(),
        s,
        s * 60.0 / c.motion.duration() as f64
    );
    println!("| motion | frames | seconds | filter s | s per minute | ZMP inside before → after | worst outside mm | RMS change ° | max change ° | waist shift max mm |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let p = BalanceParams::default();
    row(&model, "CMU 01_01 hops", &hops, &p)?;
    let treadmill = BalanceParams {
        contact_speed: 1.6,
        ..p
    };
    row(
        &model,
        "Vicon treadmill gait (--contact-speed 1.6)",
        &load("treadmill_events.c3d")?,
        &treadmill,
    )?;
    row(&model, "composed P6 P10 P8 P6 P11 P10 ×4", &c.motion, &p)?;
    // The six-join dance of `tests/suite/synthesis.rs`, once.
    let six = parse_sequence("P6 P10 P11 P6 P10 P11 P6");
    let c6 = compose(&model, &library, "01_01", &six, 1, &JoinParams::default())?;
    row(&model, "composed P6 P10 P11 P6 P10 P11 P6", &c6.motion, &p)?;
    row(
        &model,
        "CMU 05_02 pirouette",
        &load("cmu_05_02_pirouette.bvh")?,
        &p,
    )?;
    Ok(())
}
