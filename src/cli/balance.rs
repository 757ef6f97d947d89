use odori::humanoid::Model;
use odori::simulation::choose::balance_by_physics;
use odori::simulation::SimParams;
use odori::synthesis::balance::{balance, BalanceParams, BalanceReport, BalanceStats};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct BalanceArgs {
    #[command(flatten)]
    pub input: super::args::MotionIn,
    /// Output: .bvh, .csv, .seq (Choreonoid, with the ZMP) or .glb (glTF animation).
    #[arg(long)]
    pub out: PathBuf,
    /// Write the before/after figures (JSON) here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write the frame table (CSV) here: per frame, the feet on the floor, the ZMP and how
    /// far outside the support polygon it is before and after (mm, negative inside), and
    /// the time to the nearest foot landing or lifting off. With --physics: of what is
    /// handed over (before and after alike when that is the input).
    #[arg(long, value_name = "CSV")]
    pub frames: Option<PathBuf>,
    /// How far inside the support polygon the ZMP must stay, metres.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.01)]
    pub margin: f64,
    /// A foot slower than this (m/s) and within --contact-height of the floor is on it. On a
    /// treadmill the belt carries the standing foot back at walking speed: raise this above
    /// it.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.6)]
    pub contact_speed: f32,
    /// A foot whose lowest sole corner is within this of the floor (metres), and slower than
    /// --contact-speed, is on it. A capture whose still feet stand higher (the output's
    /// "still feet" line says how often) needs more; but a foot that passes this close in
    /// a hop's flight or a slide then counts as support too. The default filter keeps the
    /// feet where the capture put them (a foot 5 cm up stays up); --leg-tasks puts every
    /// support on the floor.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.03)]
    pub contact_height: f32,
    /// Count a foot rolling over a corner as on the floor: a heel strike, a push-off over
    /// the toes, where the lowest sole corner is within --contact-height and slower than
    /// --contact-speed but the sole centre swings faster. Not with --leg-tasks, whose
    /// supports are flat phases. Off by default (the proofs of --physics were searched from
    /// the sole centre's rule).
    #[arg(long)]
    pub rolling_contacts: bool,
    /// Lay planted feet flat that stand on the ball or the toes (relevé, pointe) or are
    /// tilted a few degrees, as a flat-footed robot must stand; the support polygon is then
    /// the flat sole's, and the worst frame is held to the input's worst on the sole
    /// corners that touch.
    #[arg(long)]
    pub flat_feet: bool,
    /// Re-plan the feet as a robot performs them (leg tasks): each support one flat, still
    /// pose on the floor, each swing carried from one support to the next; the legs are
    /// solved for those feet (it lays the feet flat itself: not with --flat-feet).
    #[arg(long, conflicts_with = "flat_feet")]
    pub leg_tasks: bool,
    /// Where a pass throws some frame's ZMP further out than the input's worst, retry with
    /// a shorter step only around that frame (tapered over 0.3 s), not over the whole
    /// motion, and keep the pose of a frame whose step is spent: a walk with one bad heel
    /// strike, or a take that starts mid-stride, keeps its other strides' correction. Where
    /// the margin leaves frames outside, also aim at four times it (besides twice and half),
    /// and run every aim twice: once placing a planted leg the solver misses again from a
    /// bent knee (a straight knee is where it misses), once as without local steps.
    /// And a still foot that hovers 3–6 cm over the floor for a quarter second or more,
    /// where the dancer's ZMP leans on it, is set down flat on the floor first (its leg
    /// solved, the waist lowered where the leg cannot reach), and then counts as support.
    /// Last, each frame still outside is tried alone: the waist bumped towards its polygon
    /// over ±0.12–0.48 s, kept where the whole motion then has no fewer frames inside, less
    /// excursion in all, and its worst frame no further out. With --physics: every filter
    /// the simulation judges runs with local steps.
    #[arg(long)]
    pub local_steps: bool,
    /// Let the physics simulation judge: run every filter (the default, --flat-feet,
    /// --leg-tasks), play each result and the input on the simulated robot (as `odori
    /// simulate` does), and write the one that stays up longest; the input itself where no
    /// filter does better.
    #[arg(long, conflicts_with_all = ["flat_feet", "leg_tasks"])]
    pub physics: bool,
    /// The capture was walked on a treadmill: `auto` finds the belt's velocity from the
    /// standing feet, or give it as VX,VY (m/s); the motion is carried along it, the walk
    /// the belt's frame sees (an inertial frame: the same physics, on a floor that stands).
    #[arg(long, value_name = "auto|VX,VY")]
    pub belt: Option<super::args::Belt>,
}

fn describe(report: &BalanceReport) {
    show("before", &report.before);
    show("after ", &report.after);
    if !report.other_supports.is_empty() {
        let parts: Vec<String> = report
            .other_supports
            .iter()
            .map(|(k, n)| format!("{k} in {n} frames"))
            .collect();
        eprintln!(
            "  also on the floor: {} (part of those frames' support polygons)",
            parts.join(", ")
        );
    }
    if let Some(t) = &report.leg_tasks {
        eprintln!(
            "  leg tasks: {} + {} supports (left + right) on one floor at {:+.1} mm, {} + {} kept as captured (a toe behind a kneel); waist up {:.1} mm and down {:.1} mm at most; a planted foot off its flat pose in {} frames, by {:.1} mm at most",
            t.supports[0],
            t.supports[1],
            1000.0 * t.floor_m,
            t.kept_as_captured[0],
            t.kept_as_captured[1],
            1000.0 * t.waist_rise_max_m,
            1000.0 * t.waist_drop_max_m,
            t.planted_missed_frames,
            1000.0 * t.planted_miss_max_m
        );
    }
    if let Some(plan) = &report.leg_task_plan {
        eprintln!(
            "  the leg-task plan before any pass: ZMP inside in {:.2}%, worst {:.1} mm outside (a pass is kept within {:.1} mm)",
            100.0 * plan.zmp_inside_fraction,
            1000.0 * plan.worst_outside_m,
            1000.0 * plan.limit_m
        );
    }
    if report.flat_support.any() {
        eprintln!(
            "  feet laid flat for the robot in {} (left) and {} (right) frames, up to {:.0}° of tilt taken out",
            report.flat_support.frames[0],
            report.flat_support.frames[1],
            report.flat_support.max_tilt_deg
        );
    }
    let down = &report.set_down;
    if down.still_feet_set_down() {
        eprintln!(
            "  still feet set down on the floor where the ZMP leans on them: {} + {} spans (left + right), {} + {} frames moved; a foot lowered {:.1} mm",
            down.spans[0],
            down.spans[1],
            down.frames[0],
            down.frames[1],
            1000.0 * down.max_lowered_m,
        );
    }
    if down.unreached_spans.iter().any(|&n| n > 0) {
        eprintln!(
            "  still feet left up where their legs cannot set them down: {} + {} spans (left + right)",
            down.unreached_spans[0], down.unreached_spans[1],
        );
    }
    if down.landing_frames.iter().any(|&n| n > 0) {
        eprintln!(
            "  feet put down sooner or lifted later where the ZMP leans on them: {} + {} landings and {} + {} lift-offs (left + right), held on the floor {} + {} frames more, {} + {} frames moved",
            down.landed_sooner[0],
            down.landed_sooner[1],
            down.lifted_later[0],
            down.lifted_later[1],
            down.held_frames[0],
            down.held_frames[1],
            down.landing_frames[0],
            down.landing_frames[1],
        );
    }
    if down.any() {
        eprintln!(
            "  for the feet moved, the waist came down {:.1} mm at most; a leg missed its foot by over 2 mm in {} frames",
            1000.0 * down.waist_lowered_max_m,
            down.missed_frames
        );
    }
    let polish = &report.polish;
    if polish.bumps > 0 {
        eprintln!(
            "  frames the passes left outside tried alone: {} waist bumps of up to {:.1} mm, {} → {} supported frames inside",
            polish.bumps,
            1000.0 * polish.max_bump_m,
            polish.inside_before,
            polish.inside_after,
        );
    }
    if report.thrown_out.frames > 0 {
        eprintln!(
            "  {} frames the input had inside are outside after, up to {:.1} mm",
            report.thrown_out.frames,
            1000.0 * report.thrown_out.worst_m
        );
    }
    let still = &report.still_feet;
    if still.above_fraction() > 0.05 {
        eprintln!(
            "  still feet: {} of {} foot-frames of a still foot near the floor ({:.1}%) stand above the contact height, up to {:.0} mm, and are called in the air; where they stand, the capture's floor is not where its feet are (--contact-height)",
            still.above_contact_height,
            still.foot_frames,
            100.0 * still.above_fraction(),
            1000.0 * still.highest_m
        );
    }
    if report.returned_input {
        eprintln!(
            "  no pass kept every frame within the input's worst excursion: the motion is returned unchanged"
        );
    }
}

fn show(what: &str, s: &BalanceStats) {
    eprintln!(
        "  {what}: ZMP inside the support polygon in {:.2}% of {} supported frames (of {}), worst {:.1} mm outside; joints changed by {:.2}° RMS, {:.2}° at most; waist moved {:.1} mm at most",
        100.0 * s.zmp_inside_fraction,
        s.supported_frames,
        s.frames,
        1000.0 * s.worst_outside_m,
        s.rms_change_deg,
        s.max_change_deg,
        1000.0 * s.waist_shift_max_m
    );
    eprintln!(
        "          on the sole corners that touch the floor (a raised heel or toe bears nothing): inside in {:.2}%, worst {:.1} mm outside",
        100.0 * s.zmp_inside_touching_fraction,
        1000.0 * s.worst_outside_touching_m
    );
    if s.unsupported_loaded > 0 {
        eprintln!(
            "          {} frames with no foot on the floor by the contact test still carry over {:.0}% of the body's weight (a foot pivoting, sliding or on its toes bears it); they are not counted above",
            s.unsupported_loaded,
            100.0 * odori::synthesis::frames::LIGHT_LOAD
        );
    }
    let o = &s.outside;
    if o.frames > 0 {
        eprintln!(
            "          of the {} frames outside: {} within {:.1} s of a foot landing or lifting off (as are {:.0}% of all supported frames), {} in mid-stance within {:.0} mm, {} in mid-stance further out",
            o.frames,
            o.near_contact_change,
            odori::synthesis::frames::NEAR_CHANGE_S,
            100.0 * o.supported_near_contact_change as f64 / s.supported_frames.max(1) as f64,
            o.mid_stance_just_out,
            1000.0 * odori::synthesis::frames::JUST_OUT_M,
            o.mid_stance_far
        );
        if o.over_a_foot_called_in_the_air + o.waist_at_its_limit > 0 {
            eprintln!(
                "          of those, {} have the ZMP over a foot on or near the floor that the contact test calls in the air (moving on it, or still just above it); {} have the waist moved as far as the filter lets it",
                o.over_a_foot_called_in_the_air, o.waist_at_its_limit
            );
        }
        if o.light_load > 0 {
            eprintln!(
                "          of those, {} carry under {:.0}% of the body's weight (pushing off into the air or landing from it: a small moment moves the ZMP far)",
                o.light_load,
                100.0 * odori::synthesis::frames::LIGHT_LOAD
            );
        }
    }
}

pub fn run(a: BalanceArgs) -> anyhow::Result<()> {
    if !(a.margin.is_finite() && (0.0..0.05).contains(&a.margin)) {
        anyhow::bail!("--margin {}: must be between 0 and 0.05 m", a.margin);
    }
    odori::pipeline::check_motion_output(&a.out)?;
    let model = Model::builtin()?;
    let mut loaded = a.input.load(&model)?;
    loaded.motion = super::args::Belt::apply(a.belt, &model, loaded.motion)?;
    if !(a.contact_speed.is_finite() && a.contact_speed > 0.0) {
        anyhow::bail!(
            "--contact-speed {}: must be a positive speed in m/s",
            a.contact_speed
        );
    }
    if !(a.contact_height.is_finite() && a.contact_height > 0.0 && a.contact_height <= 0.2) {
        anyhow::bail!(
            "--contact-height {}: must be more than 0 and at most 0.2 m",
            a.contact_height
        );
    }
    let p = BalanceParams {
        margin: a.margin,
        contact_speed: a.contact_speed,
        contact_height: a.contact_height,
        rolling_contacts: a.rolling_contacts,
        flat_feet: a.flat_feet,
        leg_tasks: a.leg_tasks,
        local_steps: a.local_steps,
        ..BalanceParams::default()
    };
    if a.rolling_contacts && a.leg_tasks {
        eprintln!(
            "odori: --rolling-contacts: leg tasks judge contacts by the sole centre (their \
             supports are flat phases; a rolling foot is in a swing)"
        );
    }
    if a.physics {
        return by_physics(&a, &model, &loaded.motion, &p);
    }
    let bar = super::progress(p.iterations as u64, "passes");
    let (motion, report) = balance(&model, &loaded.motion, &p, &|i, _| {
        bar.set_position(i as u64)
    })?;
    bar.finish_and_clear();
    odori::pipeline::write_motion(&model, &motion, &a.out)?;
    eprintln!(
        "odori: balanced {} ({} frames) in {:.2} s, {} passes; wrote {}",
        report.motion,
        motion.len(),
        report.seconds,
        report.passes,
        a.out.display()
    );
    describe(&report);
    if let Some(path) = &a.report {
        odori::output::write_atomic(path, serde_json::to_string_pretty(&report)?.as_bytes())?;
        eprintln!("odori: wrote the report to {}", path.display());
    }
    if let Some(path) = &a.frames {
        let (b, a) = (&report.before.per_frame, &report.after.per_frame);
        write_frames(path, b, a, &report.contacts, motion.frame_rate)?;
    }
    Ok(())
}

fn write_frames(
    path: &std::path::Path,
    before: &[odori::synthesis::frames::FrameZmp],
    after: &[odori::synthesis::frames::FrameZmp],
    contacts: &[odori::synthesis::Contact],
    rate: f32,
) -> anyhow::Result<()> {
    let table = odori::synthesis::frames::frames_csv(before, after, contacts, rate as f64);
    odori::output::write_atomic(path, table.as_bytes())?;
    eprintln!("odori: wrote the frame table to {}", path.display());
    Ok(())
}

/// `--physics`: every filter, each result and the input on the simulated robot.
fn by_physics(
    a: &BalanceArgs,
    model: &Model,
    input: &odori::humanoid::Motion,
    p: &BalanceParams,
) -> anyhow::Result<()> {
    let spinner = indicatif::ProgressBar::new_spinner();
    spinner.enable_steady_tick(std::time::Duration::from_millis(200));
    let judged = balance_by_physics(model, input, p, &SimParams::default(), &|what| {
        spinner.set_message(what.to_string())
    })?;
    spinner.finish_and_clear();
    odori::pipeline::write_motion(model, &judged.motion, &a.out)?;
    eprintln!("odori: each filter's result and the input, played on the simulated robot:");
    for (i, t) in judged.trials.iter().enumerate() {
        let verdict = match t.fell_at_s {
            Some(s) => format!("fell at {s:.2} s"),
            None => format!("stood all {:.2} s", t.stood_s),
        };
        eprintln!(
            "  {} {:<9} {verdict:<18} ZMP inside {:6.2}%, joints changed {:.2}° RMS",
            if i == judged.chosen { "*" } else { " " },
            t.filter,
            100.0 * t.zmp_inside_fraction,
            t.rms_change_deg
        );
    }
    let chosen = &judged.trials[judged.chosen];
    eprintln!(
        "odori: wrote {} ({}) to {}",
        input.name,
        if judged.report.is_some() {
            format!("the {} filter's result", chosen.filter)
        } else {
            "unchanged: no filter kept the robot up longer".to_string()
        },
        a.out.display()
    );
    if let Some(r) = &judged.report {
        describe(r);
    }
    if let Some(path) = &a.frames {
        match &judged.report {
            Some(r) => write_frames(
                path,
                &r.before.per_frame,
                &r.after.per_frame,
                &r.contacts,
                input.frame_rate,
            )?,
            None => {
                let (s, contacts) = odori::synthesis::stats::unfiltered(model, input, p)?;
                let f = &s.per_frame;
                write_frames(path, f, f, &contacts, input.frame_rate)?;
            }
        }
    }
    if let Some(path) = &a.report {
        let json = serde_json::json!({
            "physics": {
                "chosen": chosen.filter,
                "tie_s": odori::simulation::choose::TIE_S,
                "trials": judged.trials,
            },
            "balance": judged.report,
        });
        odori::output::write_atomic(path, serde_json::to_string_pretty(&json)?.as_bytes())?;
        eprintln!("odori: wrote the report to {}", path.display());
    }
    Ok(())
}
