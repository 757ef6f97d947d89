use odori::humanoid::Model;
use odori::simulation::{simulate, SimParams};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub input: super::args::MotionIn,
    /// Write the findings (JSON) here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write what the simulated robot did: .bvh, .csv, .seq or .glb.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Physics steps per second.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1000.0)]
    pub step_hz: f64,
    /// Friction coefficient of the feet on the floor.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1.0)]
    pub friction: f32,
    /// The capture was walked on a treadmill: `auto` finds the belt's velocity from the
    /// standing feet, or give it as VX,VY (m/s); the motion is carried along it, the walk
    /// the belt's frame sees (an inertial frame: the same physics, on a floor that stands).
    #[arg(long, value_name = "auto|VX,VY")]
    pub belt: Option<super::args::Belt>,
}

pub fn run(a: SimulateArgs) -> anyhow::Result<()> {
    if !(a.step_hz.is_finite() && (100.0..=20000.0).contains(&a.step_hz)) {
        anyhow::bail!("--step-hz {}: must be between 100 and 20000", a.step_hz);
    }
    if !(a.friction.is_finite() && a.friction > 0.0) {
        anyhow::bail!("--friction {}: must be a positive number", a.friction);
    }
    if let Some(out) = &a.out {
        odori::pipeline::check_motion_output(out)?;
    }
    let model = Model::builtin()?;
    let mut loaded = a.input.load(&model)?;
    loaded.motion = super::args::Belt::apply(a.belt, &model, loaded.motion)?;
    let p = SimParams {
        step_hz: a.step_hz,
        friction: a.friction,
        ..SimParams::default()
    };
    let bar = super::progress(loaded.motion.len() as u64, "frames");
    let (sim, report) = simulate(&model, &loaded.motion, &p, &|i, _| {
        bar.set_position(i as u64)
    })?;
    bar.finish_and_clear();
    if report.start_frame > 0 {
        eprintln!(
            "odori: the robot starts standing at frame {} ({:.2} s in), the first whose planted soles fit the floor",
            report.start_frame,
            report.start_frame as f64 / loaded.motion.frame_rate as f64
        );
    }
    if report.floor_m.abs() > 0.005 {
        eprintln!(
            "odori: the floor is at {:+.0} mm, under the planted soles at the start",
            1000.0 * report.floor_m
        );
    }
    match &report.fall {
        Some(f) => eprintln!(
            "odori: {} FELL at {:.2} s (frame {}): {}",
            report.motion, f.time_s, f.frame, f.reason
        ),
        None => eprintln!(
            "odori: {} stood through all {:.2} s ({} frames)",
            report.motion, report.duration_s, report.frames
        ),
    }
    eprintln!(
        "  {:.0} physics steps/s, {:.1} s to simulate; {}joints tracked to {:.2}° RMS, {:.1}° at most ({}); feet slipped {:.1} mm at most while planted; waist {:.0} mm from the motion's {}",
        report.step_hz,
        report.seconds,
        if report.fell { "up to the fall: " } else { "" },
        report.tracking_rms_deg,
        report.tracking_max_deg,
        report.tracking_worst_joint,
        1000.0 * report.foot_slip_max_m,
        1000.0 * report.waist_drift_m,
        if report.fell { "when it fell" } else { "at the end" }
    );
    if let Some(out) = &a.out {
        odori::pipeline::write_motion(&model, &sim, out)?;
        eprintln!("odori: wrote the simulated motion to {}", out.display());
    }
    if let Some(path) = &a.report {
        odori::output::write_atomic(path, serde_json::to_string_pretty(&report)?.as_bytes())?;
        eprintln!("odori: wrote the report to {}", path.display());
    }
    Ok(())
}
