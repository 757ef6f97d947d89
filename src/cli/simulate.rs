use odori::humanoid::Model;
use odori::simulation::track::{track_from, Resume, TrackParams};
use odori::simulation::{simulate_pressed, SimParams, SimulationError};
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
    /// Write where the floor pushed the robot (CSV): per frame, the vertical force and each
    /// foot's share (body weights) and the centre of pressure, as a force plate would
    /// measure them, beside the ZMP odori computes from the simulated links.
    #[arg(long, value_name = "CSV")]
    pub pressure: Option<PathBuf>,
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
    /// Search offsets to the legs' and trunk's targets that keep this simulated robot on
    /// its feet (sampled window by window against the physics), write the corrected
    /// motion here (.bvh, .csv, .seq or .glb), and simulate that instead of the input.
    #[arg(long, value_name = "MOTION")]
    pub track: Option<PathBuf>,
    /// Start the robot in this frame instead of finding the first whose planted soles fit
    /// the floor (with --floor: how a tracked motion is replayed from where its search
    /// started; `--track` prints both).
    #[arg(long, requires = "floor")]
    pub start_frame: Option<usize>,
    /// The floor's height (metres, in the motion's frame), with --start-frame.
    #[arg(long, requires = "start_frame", allow_negative_numbers = true)]
    pub floor: Option<f32>,
    /// Samples simulated per 0.1 s window of the search (with --track).
    #[arg(long, default_value_t = 48)]
    pub track_samples: usize,
    /// Windows each sample is played on past its own before it is judged (with --track;
    /// 0: judged where its window ends).
    #[arg(long, default_value_t = 1)]
    pub track_lookahead: usize,
    /// Times the search goes back and samples again where every sample of a window fell,
    /// for each place it gets stuck (with --track; 0: it stops at the first).
    #[arg(long, default_value_t = 6)]
    pub track_backtracks: usize,
    /// How far (metres) the robot's centre of mass may stray across the floor from the
    /// motion's before the search weighs it as much as 3 cm off its own feet (with
    /// --track): smaller holds the robot nearer the dancer's spot.
    #[arg(long, default_value_t = 0.3, requires = "track")]
    pub track_spot: f64,
    /// An earlier search's output (--track) for the same motion: keep its offsets up to
    /// --track-resume-at and search on from there, instead of from the start.
    #[arg(long, value_name = "TRACKED", requires_all = ["track", "track_resume_at"])]
    pub track_resume: Option<PathBuf>,
    /// Seconds into the motion where the search goes on from --track-resume's offsets.
    #[arg(long, value_name = "SECONDS", requires = "track_resume")]
    pub track_resume_at: Option<f64>,
}

pub fn run(a: SimulateArgs) -> anyhow::Result<()> {
    if !(a.step_hz.is_finite() && (100.0..=20000.0).contains(&a.step_hz)) {
        anyhow::bail!("--step-hz {}: must be between 100 and 20000", a.step_hz);
    }
    if a.track_lookahead > 10 {
        anyhow::bail!(
            "--track-lookahead {}: at most 10 windows",
            a.track_lookahead
        );
    }
    if a.track_backtracks > 20 {
        anyhow::bail!(
            "--track-backtracks {}: at most 20 tries",
            a.track_backtracks
        );
    }
    if !(a.track_spot.is_finite() && (0.01..=10.0).contains(&a.track_spot)) {
        anyhow::bail!(
            "--track-spot {}: must be between 0.01 and 10 m",
            a.track_spot
        );
    }
    if let Some(t) = a.track_resume_at {
        if !(t.is_finite() && t >= 0.0) {
            anyhow::bail!("--track-resume-at {t}: must be a time in seconds, 0 or more");
        }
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
    if let Some(z) = a.floor {
        if !(z.is_finite() && z.abs() < 10.0) {
            anyhow::bail!("--floor {z}: must be a height within 10 m");
        }
    }
    let mut p = SimParams {
        step_hz: a.step_hz,
        friction: a.friction,
        start: a.start_frame.zip(a.floor),
        ..SimParams::default()
    };
    let mut tracked_report = None;
    if let Some(out) = &a.track {
        odori::pipeline::check_motion_output(out)?;
        let tp = TrackParams {
            samples: a.track_samples.max(1),
            lookahead: a.track_lookahead,
            backtracks: a.track_backtracks,
            spot_m: a.track_spot,
            ..TrackParams::default()
        };
        let earlier = match &a.track_resume {
            Some(path) => Some(super::load(&model, path, None)?.motion),
            None => None,
        };
        let resume = earlier
            .as_ref()
            .zip(a.track_resume_at)
            .map(|(m, at_s)| Resume { tracked: m, at_s });
        let bar = super::progress(loaded.motion.len() as u64, "frames searched");
        let (tracked, t) = track_from(&model, &loaded.motion, &p, &tp, resume, &|i, _| {
            bar.set_position(i as u64)
        })
        .map_err(|e| match (&a.track_resume, &e) {
            (Some(path), SimulationError::NotTracked(_) | SimulationError::ResumeFell { .. }) => {
                anyhow::anyhow!("{}: {e}", path.display())
            }
            _ => e.into(),
        })?;
        if let Some(s) = t.resumed_at_s {
            eprintln!("odori: went on from the earlier search's offsets at {s:.2} s");
        }
        bar.finish_and_clear();
        eprintln!(
            "odori: searched {} windows of {:.2} s ({} samples each, went back {} times{}) in {:.0} s: {}; legs and trunk changed by {:.2}° RMS, {:.1}° at most",
            t.windows,
            tp.window_s,
            tp.samples,
            t.backtracked,
            match t.went_back_to_s {
                Some(s) => format!(", as far as {s:.2} s"),
                None => String::new(),
            },
            t.seconds,
            match t.stuck_at_s {
                Some(s) => format!("every sample fell at {s:.2} s, the rest carries the last offsets"),
                None => "reached the end".into(),
            },
            t.rms_change_deg,
            t.max_change_deg
        );
        if t.kept_earlier {
            eprintln!(
                "odori: the tracked motion stood {:.2} s, the earlier search's file {:.2} s: the earlier file is kept",
                t.tracked_stood_s,
                t.earlier_stood_s.unwrap_or_default()
            );
        } else if t.kept_input {
            eprintln!(
                "odori: the tracked motion stood {:.2} s, the input {:.2} s: the input is kept",
                t.tracked_stood_s, t.input_stood_s
            );
        } else {
            eprintln!(
                "odori: replayed from scratch the tracked motion stands {:.2} s, the input {:.2} s",
                t.tracked_stood_s, t.input_stood_s
            );
        }
        odori::pipeline::write_motion(&model, &tracked, out)?;
        eprintln!(
            "odori: wrote the tracked motion to {}; replay it from where the search started with `odori simulate {} --start-frame {} --floor {}`",
            out.display(),
            out.display(),
            t.start_frame,
            t.floor_m as f32
        );
        p.start = Some((t.start_frame, t.floor_m as f32));
        loaded.motion = tracked;
        tracked_report = Some(t);
    }
    let bar = super::progress(loaded.motion.len() as u64, "frames");
    let (sim, report, pressed) = simulate_pressed(&model, &loaded.motion, &p, &|i, _| {
        bar.set_position(i as u64)
    })?;
    bar.finish_and_clear();
    if report.start_frame > 0 {
        eprintln!(
            "odori: the robot starts standing at frame {} ({:.2} s in), {}",
            report.start_frame,
            report.start_frame as f64 / loaded.motion.frame_rate as f64,
            if p.start.is_some() {
                "where the search started (--start-frame)"
            } else {
                "the first whose planted soles fit the floor"
            }
        );
    }
    if report.floor_m.abs() > 0.005 {
        eprintln!(
            "odori: the floor is at {:+.0} mm, {}",
            1000.0 * report.floor_m,
            if p.start.is_some() {
                "as given (--floor)"
            } else {
                "under the planted soles at the start"
            }
        );
    }
    if report.settle.lean_deg > 2.0 || report.settle.moved_m > 0.02 {
        eprintln!(
            "odori: settling {:.1} s in the start pose the robot leaned {:.1}° and its waist moved {:.0} mm: a frame of a moving performer, not a pose a robot stands still in",
            p.settle_s,
            report.settle.lean_deg,
            1000.0 * report.settle.moved_m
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
        "  {:.0} physics steps/s, {:.1} s to simulate; {}joints tracked to {:.2}° RMS, {:.1}° at most ({}); feet slipped {:.1} mm at most while planted; waist {:.0} mm from the motion's {}; turned {:.0}° where the motion turns {:.0}°; the waist went {:.2} m on the floor where the motion's goes {:.2} m, at most {:.2} m from it ({:.2} s in)",
        report.step_hz,
        report.seconds,
        if report.fell { "up to the fall: " } else { "" },
        report.tracking_rms_deg,
        report.tracking_max_deg,
        report.tracking_worst_joint,
        1000.0 * report.foot_slip_max_m,
        1000.0 * report.waist_drift_m,
        if report.fell { "when it fell" } else { "at the end" },
        report.turn.robot_deg,
        report.turn.motion_deg,
        report.travel.robot_path_m,
        report.travel.motion_path_m,
        report.travel.furthest_m,
        report.travel.furthest_at_s
    );
    if let Some(c) = report.pressure.as_ref().filter(|c| c.frames > 0) {
        let pct = |k: usize, of: usize| 100.0 * k as f64 / of.max(1) as f64;
        eprintln!(
            "  where the floor pushed ({} frames carrying over half the weight, on the feet alone): odori's ZMP of the simulated links is {:.1} mm from the centre of pressure (median; 95th percentile {:.1} mm), smoothed as the balance filter judges it {:.1} mm ({:.1} mm); the centre of pressure is on the feet that bear weight in {:.2}%",
            c.frames,
            c.zmp_error_median_mm,
            c.zmp_error_p95_mm,
            c.smoothed_zmp_error_median_mm,
            c.smoothed_zmp_error_p95_mm,
            pct(c.cop_inside_bearing_polygon, c.bearing_supported),
        );
        for (name, r) in [
            ("contact test", &c.centre_rule),
            ("with --rolling-contacts", &c.rolling_rule),
        ] {
            eprintln!(
                "  {name}: agrees with the feet that bear weight in {:.1}% of foot-frames ({} bearing called in the air, {} unloaded called on the floor); the centre of pressure is inside its support polygon in {:.2}% of its {} supported frames",
                pct(r.agree, 2 * c.frames),
                r.bearing_called_in_the_air,
                r.called_on_the_floor_unloaded,
                pct(r.cop_inside, r.supported),
                r.supported,
            );
        }
    }
    if let Some(path) = &a.pressure {
        write_pressure(&sim, &pressed, path)?;
        eprintln!("odori: wrote where the floor pushed to {}", path.display());
    }
    if let Some(out) = &a.out {
        odori::pipeline::write_motion(&model, &sim, out)?;
        eprintln!("odori: wrote the simulated motion to {}", out.display());
    }
    if let Some(path) = &a.report {
        // With --track the report holds the search's findings beside the simulation's.
        let json = match &tracked_report {
            Some(t) => serde_json::to_string_pretty(
                &serde_json::json!({ "track": t, "simulation": &report }),
            )?,
            None => serde_json::to_string_pretty(&report)?,
        };
        odori::output::write_atomic(path, json.as_bytes())?;
        eprintln!("odori: wrote the report to {}", path.display());
    }
    Ok(())
}

/// The per-frame table of `--pressure`.
fn write_pressure(
    sim: &odori::humanoid::Motion,
    pressed: &odori::simulation::Pressed,
    path: &std::path::Path,
) -> anyhow::Result<()> {
    use std::fmt::Write;
    let mut t = String::from(
        "frame,time_s,load,left_foot,right_foot,other_links,cop_x_m,cop_y_m,zmp_x_m,zmp_y_m,smoothed_zmp_x_m,smoothed_zmp_y_m,left_on_floor,right_on_floor,left_rolling,right_rolling,cop_outside_test_mm,cop_outside_bearing_mm,judged\n",
    );
    // Metres to 0.1 mm, millimetres to 0.01 mm; empty where there is none.
    let metres = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.4}"));
    let mm = |x: Option<f64>| x.map_or(String::new(), |v| format!("{:.2}", v * 1e3));
    for row in &pressed.checked {
        let f = row.frame;
        let Some(p) = pressed.frames.get(f) else {
            break;
        };
        let _ = writeln!(
            t,
            "{f},{:.4},{:.3},{:.3},{:.3},{:.3},{},{},{:.4},{:.4},{:.4},{:.4},{},{},{},{},{},{},{}",
            f as f64 / sim.frame_rate as f64,
            p.load,
            p.left,
            p.right,
            p.other,
            metres(p.cop.map(|c| c.x)),
            metres(p.cop.map(|c| c.y)),
            row.zmp.x,
            row.zmp.y,
            row.smoothed_zmp.x,
            row.smoothed_zmp.y,
            u8::from(row.test.left),
            u8::from(row.test.right),
            u8::from(row.rolling.left),
            u8::from(row.rolling.right),
            mm(row.outside_test),
            mm(row.outside_bearing),
            u8::from(row.judged),
        );
    }
    odori::output::write_atomic(path, t.as_bytes())?;
    Ok(())
}
