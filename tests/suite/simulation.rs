//! The physics check (rapier3d): it must be able to say "fell" and "stood", and say the
//! one that is true. A humanoid standing on one leg with its centre of mass between its feet
//! cannot stand; moved by the balance filter over its standing foot, it can.

use odori::humanoid::{Model, Motion, Pose};
use odori::simulation::{simulate, simulate_pressed, SimParams};
use odori::synthesis::balance::{balance, BalanceParams};
use odori::synthesis::feet::Side;

/// Standing on the right leg (knee a little bent, foot flat), the left foot lifted 15 cm,
/// held for `seconds`: the waist is where it is at rest, between the feet.
fn one_leg(model: &Model, seconds: f32) -> Motion {
    let mut pose = Pose::rest();
    for (j, v) in [
        ("left_hip_pitch", -0.6f32),
        ("left_knee_pitch", 1.2),
        ("left_ankle_pitch", -0.6),
        ("right_hip_pitch", -0.15),
        ("right_knee_pitch", 0.3),
        ("right_ankle_pitch", -0.15),
    ] {
        pose.angles[model.joint_index(j).unwrap()] = v;
    }
    // The bent right leg is shorter by (thigh + shank)(1 − cos 0.15).
    pose.root_position.z -= 0.805 * (1.0 - 0.15f32.cos());
    let rate = 100.0;
    Motion {
        name: "one leg".into(),
        frame_rate: rate,
        frames: vec![pose; (seconds * rate) as usize],
    }
}

use crate::common;
use common::{real, real_whole};

#[test]
fn an_unbalanced_stand_falls_and_the_balanced_one_stands() {
    let model = Model::builtin().unwrap();
    let input = one_leg(&model, 2.5);
    let p = SimParams::default();
    let (_, raw) = simulate(&model, &input, &p, &|_, _| {}).unwrap();
    let (balanced, report) =
        balance(&model, &input, &BalanceParams::default(), &|_, _| {}).unwrap();
    let (out, fixed, pressed) = simulate_pressed(&model, &balanced, &p, &|_, _| {}).unwrap();
    println!(
        "input: ZMP inside {:.0}% (worst {:.0} mm out); simulated: {:?}",
        100.0 * report.before.zmp_inside_fraction,
        1000.0 * report.before.worst_outside_m,
        raw.fall
    );
    println!(
        "balanced: ZMP inside {:.0}%, waist moved {:.0} mm; simulated: fell {}, tracking {:.2}° RMS, slip {:.1} mm, waist {:.1} mm from the motion's",
        100.0 * report.after.zmp_inside_fraction,
        1000.0 * report.after.waist_shift_max_m,
        fixed.fell,
        fixed.tracking_rms_deg,
        1000.0 * fixed.foot_slip_max_m,
        1000.0 * fixed.waist_drift_m
    );
    // The input's ZMP is outside its one foot: it topples, early, and says when and why.
    assert_eq!(report.before.zmp_inside_fraction, 0.0);
    let fall = raw.fall.expect("the unbalanced stand falls");
    assert!(fall.time_s > 0.1 && fall.time_s < 2.0, "{fall:?}");
    assert!(!fall.reason.is_empty());
    // Balanced, it stands the whole time, on its foot, with its joints where they were sent.
    assert!(report.after.zmp_inside_fraction > 0.99);
    assert!(!fixed.fell, "{:?}", fixed.fall);
    assert_eq!(fixed.simulated_frames, balanced.len());
    assert_eq!(out.len(), balanced.len());
    assert!(fixed.foot_slip_max_m < 0.01, "{}", fixed.foot_slip_max_m);
    assert!(fixed.tracking_rms_deg < 1.0, "{}", fixed.tracking_rms_deg);
    assert!(fixed.waist_drift_m < 0.03, "{}", fixed.waist_drift_m);
    // The floor pushes the right foot alone, inside its sole, and the contact test says
    // so: the lifted left foot carries nothing.
    let c = fixed.pressure.as_ref().unwrap();
    assert_eq!(c.frames, balanced.len(), "{c:?}");
    assert!(
        pressed
            .frames
            .iter()
            .all(|p| p.left == 0.0 && p.right > 0.9),
        "{c:?}"
    );
    assert_eq!(c.centre_rule.agree, 2 * c.frames, "{c:?}");
    assert_eq!(c.cop_inside_bearing_polygon, c.frames, "{c:?}");
    assert!(c.zmp_error_p95_mm < 5.0, "{c:?}");
}

#[test]
fn joints_follow_their_targets_and_the_rest_pose_stands() {
    // Arms swinging while standing: every joint tracked within a degree or two, nothing
    // falls, the feet stay.
    let model = Model::builtin().unwrap();
    let (elbow, shoulder) = (
        model.joint_index("left_elbow_pitch").unwrap(),
        model.joint_index("right_shoulder_pitch").unwrap(),
    );
    let frames = (0..200)
        .map(|k| {
            let t = k as f32 / 100.0;
            let mut p = Pose::rest();
            p.angles[elbow] = -0.8 * (t * 2.0).sin().abs();
            p.angles[shoulder] = -0.5 * (t * 1.5).sin();
            p
        })
        .collect();
    let m = Motion {
        name: "arms".into(),
        frame_rate: 100.0,
        frames,
    };
    let (sim, r, pressed) =
        simulate_pressed(&model, &m, &SimParams::default(), &|_, _| {}).unwrap();
    println!(
        "arms: tracking {:.2}° RMS, {:.2}° at most ({}), slip {:.2} mm",
        r.tracking_rms_deg,
        r.tracking_max_deg,
        r.tracking_worst_joint,
        1000.0 * r.foot_slip_max_m
    );
    assert!(!r.fell);
    assert!(
        r.tracking_rms_deg < 0.5 && r.tracking_max_deg < 3.0,
        "{r:?}"
    );
    assert!(r.foot_slip_max_m < 0.005);
    // The recorded motion is the robot's own: its elbow bends as asked.
    let last = sim.frames.last().unwrap();
    assert!((last.angles[elbow] - m.frames.last().unwrap().angles[elbow]).abs() < 0.05);
    // Where the floor pushed, read off the contact solver: a body standing with its arms
    // swinging slowly carries its weight on both feet (the arms' accelerations are under 1 %
    // of g), and odori's ZMP of what it did is where the push is.
    let c = r.pressure.as_ref().unwrap();
    println!("arms: where the floor pushed: {c:?}");
    for (f, p) in pressed.frames.iter().enumerate() {
        assert!((p.load - 1.0).abs() < 0.02, "frame {f}: {p:?}");
        assert!(
            p.left > 0.3 && p.right > 0.3 && p.other < 1e-3,
            "frame {f}: {p:?}"
        );
    }
    assert_eq!(c.frames, m.frames.len());
    assert!(c.zmp_error_p95_mm < 2.0, "{c:?}");
    for rule in [&c.centre_rule, &c.rolling_rule] {
        assert_eq!(rule.agree, 2 * c.frames, "{c:?}");
        assert_eq!(rule.cop_inside, rule.supported, "{c:?}");
    }
    assert_eq!(c.cop_inside_bearing_polygon, c.bearing_supported);
}

#[test]
fn a_motion_with_no_frames_is_refused() {
    let model = Model::builtin().unwrap();
    let m = Motion {
        name: "empty".into(),
        frame_rate: 100.0,
        frames: vec![],
    };
    let e = simulate(&model, &m, &SimParams::default(), &|_, _| {}).unwrap_err();
    assert!(e.to_string().contains("no frames"), "{e}");
}

#[test]
fn a_real_standing_trial_stands_upright_in_the_simulation() {
    // NexGen's Plug-in Gait standing trial (tests/data/c3d, recorded Y up, the TOE marker on
    // the forefoot): read as Z up it lay on its back and "stood" lying; upright with its
    // feet heel-up by 34°, it rocked onto its heels and fell backwards at 0.8 s.
    let model = Model::builtin().unwrap();
    let input = real(&model, "tests/data/c3d/nexgen_pig_fullbody.c3d");
    let (balanced, _) = balance(&model, &input, &BalanceParams::default(), &|_, _| {}).unwrap();
    let (out, r) = simulate(&model, &balanced, &SimParams::default(), &|_, _| {}).unwrap();
    println!(
        "NexGen standing: fell {:?}; tracking {:.2}° RMS; slip {:.1} mm; waist {:.1} mm from the motion's",
        r.fall,
        r.tracking_rms_deg,
        1000.0 * r.foot_slip_max_m,
        1000.0 * r.waist_drift_m
    );
    assert!(!r.fell, "{:?}", r.fall);
    let lowest = out
        .frames
        .iter()
        .map(|p| p.root_position.z)
        .fold(f32::INFINITY, f32::min);
    assert!(lowest > 0.8, "the waist came down to {lowest:.2} m");
    assert!(r.waist_drift_m < 0.05, "{} m", r.waist_drift_m);
    // Standing still, it settles without leaning; the report says so.
    assert!(
        r.settle.lean_deg < 1.5 && r.settle.moved_m < 0.015,
        "{:?}",
        r.settle
    );
}

#[test]
fn the_robot_starts_from_a_pose_its_soles_fit_the_floor_in() {
    // CMU 01_01's first frames after its T-pose have the right sole 5° off level and 1 cm
    // lower than the left. Settled in that pose the robot stood on two sole edges, tilted,
    // and fell at 1.5 s while the performer stands still (the hop comes at 2.6 s); from the
    // first frame whose planted soles fit one floor it stands.
    let model = Model::builtin().unwrap();
    let mut input = real(&model, "tests/data/01_01.bvh");
    input.frames.truncate(190); // 1.58 s at 120 frames/s: before the hop's crouch
    let p = BalanceParams {
        flat_feet: true,
        ..BalanceParams::default()
    };
    let (flat, _) = balance(&model, &input, &p, &|_, _| {}).unwrap();
    let (_, r) = simulate(&model, &flat, &SimParams::default(), &|_, _| {}).unwrap();
    println!(
        "01_01 standing before its hop: started at frame {}; fell {:?}; waist {:.1} mm from the motion's",
        r.start_frame,
        r.fall,
        1000.0 * r.waist_drift_m
    );
    assert!(!r.fell, "{:?}", r.fall);
    assert!(r.start_frame <= 120, "started {} frames in", r.start_frame);
    assert!(r.waist_drift_m < 0.05, "{} m", r.waist_drift_m);
}

#[test]
fn the_robot_starts_on_the_floor_its_planted_soles_stand_on() {
    // test_mocapbank's robot soles dip 12 cm below its standing feet while it kneels (a
    // rigid sole where a human's toes bend), and the simulation took the 10th percentile of
    // the lowest sole corners for the floor: the robot, standing at the start, was dropped
    // 11 cm onto it (the waist 132 mm below the motion's after settling). The floor is now
    // where the planted soles are at the start; the 26 mm left is the robot settling onto
    // soles the motion tilts 5–7°.
    let model = Model::builtin().unwrap();
    let input = real(&model, "tests/data/test_mocapbank.bvh");
    let (out, r) = simulate(&model, &input, &SimParams::default(), &|_, _| {}).unwrap();
    println!("the floor at {:+.1} mm", 1000.0 * r.floor_m);
    assert!(r.floor_m.abs() < 0.03, "{} m", r.floor_m);
    for f in r.start_frame..r.start_frame + 3 {
        let dz = out.frames[f].root_position.z - input.frames[f].root_position.z;
        println!(
            "frame {f}: the simulated waist {:+.1} mm from the motion's",
            1000.0 * dz
        );
        assert!(dz.abs() < 0.04, "frame {f}: {dz} m");
    }
}

#[test]
fn a_held_out_dance_laid_flat_for_the_robot_moves_for_seconds_before_it_falls() {
    // test_mocapbank (held out, 30 frames/s) stands on soles its retargeting tilts 5–7°:
    // the robot settles on two sole edges and falls at 0.6 s. `--flat-feet` lays them flat,
    // but the filter held its worst frame to the input's worst on whole soles (56 mm, a
    // kneeling frame) and so gave the tilted input back. Held to the input's worst on the
    // corners that touch, its answer is kept, and the robot dances into the kneel.
    let model = Model::builtin().unwrap();
    let input = real(&model, "tests/data/test_mocapbank.bvh");
    let p = BalanceParams {
        flat_feet: true,
        ..BalanceParams::default()
    };
    let (flat, b) = balance(&model, &input, &p, &|_, _| {}).unwrap();
    println!(
        "test_mocapbank laid flat: returned input {}; touching {:.2}% → {:.2}%; worst {:.0} mm (the input's on what touches {:.0} mm)",
        b.returned_input,
        100.0 * b.before.zmp_inside_touching_fraction,
        100.0 * b.after.zmp_inside_touching_fraction,
        1000.0 * b.after.worst_outside_m,
        1000.0 * b.before.worst_outside_touching_m
    );
    assert!(!b.returned_input);
    assert!(b.after.zmp_inside_touching_fraction > 0.9);
    // Both soles laid flat on one floor: laid flat about its own lowest edge, the right sole
    // stood 2–3.5 cm lower than the left, and the robot stood tilted on two edges (what is
    // left is a sole level in the capture, not laid flat, or one halfway through its blend).
    let feet = odori::synthesis::feet::Feet::new(&model).unwrap();
    let planted = odori::synthesis::balance::filter_contacts(&model, &flat, &p).unwrap();
    let (mut both, mut apart) = (0, 0.0f32);
    for (pose, c) in flat.frames.iter().zip(&planted) {
        let t = model.fk(pose).unwrap();
        let level = |s: Side| {
            let up = feet.pose(&t, s).transform_vector3(glam::Vec3::Z);
            up.z > 0.5f32.to_radians().cos()
        };
        if c.left && c.right && level(Side::Left) && level(Side::Right) {
            both += 1;
            apart = apart.max((feet.lowest(&t, Side::Left) - feet.lowest(&t, Side::Right)).abs());
        }
    }
    println!(
        "{both} frames on two level soles, at most {:.1} mm apart in height",
        1000.0 * apart
    );
    assert!(both > 50);
    assert!(apart < 0.01, "{apart} m");
    assert!(b.after.worst_outside_m <= b.before.worst_outside_touching_m + 1e-9);
    let (_, r) = simulate(&model, &flat, &SimParams::default(), &|_, _| {}).unwrap();
    let (_, r0) = simulate(&model, &input, &SimParams::default(), &|_, _| {}).unwrap();
    println!(
        "simulated: as captured {:?}; laid flat {:?}",
        r0.fall, r.fall
    );
    let t = |r: &odori::simulation::SimReport| r.fall.as_ref().map_or(f64::INFINITY, |f| f.time_s);
    assert!(t(&r0) < 1.0, "{:?}", r0.fall);
    assert!(t(&r) > 3.5, "{:?}", r.fall);
}

#[test]
fn a_walk_cut_mid_stride_starts_walking() {
    // The Motion Analysis walk starts mid-stride at 1.3 m/s. The robot was settled in its
    // first pose and let go from rest: standing on one leg with none of the walk's
    // momentum, it was 0.2 m behind the motion within 0.15 s. It now starts moving as the
    // motion does (waist and joints at the motion's velocities, no settling).
    let model = Model::builtin().unwrap();
    let input = real(&model, "tests/data/c3d/mac_walk1.c3d");
    let (out, r) = simulate(&model, &input, &SimParams::default(), &|_, _| {}).unwrap();
    let n = input.len();
    let ahead = (0.15 * input.frame_rate).round() as usize;
    let mut worst = 0.0f32;
    for f in r.start_frame..(r.start_frame + ahead).min(out.len()) {
        let wanted = input.frames[(f + 1).min(n - 1)].root_position;
        worst = worst.max((out.frames[f].root_position - wanted).truncate().length());
    }
    let start = r.start_frame;
    let speed = (input.frames[start + 1].root_position - input.frames[start].root_position)
        .truncate()
        .length()
        * input.frame_rate;
    println!(
        "mac_walk1 starts at frame {start} at {speed:.2} m/s; the simulated waist within {:.1} mm of the motion's over the first 0.15 s",
        1000.0 * worst
    );
    assert!(speed > 0.5, "{speed} m/s");
    assert!(worst < 0.05, "{worst} m");
}

#[test]
fn a_walk_is_not_started_with_a_foot_in_the_floor() {
    // The Motion Analysis EVaRT walk (held out): the first frame whose planted sole lay
    // flat was frame 50, the right foot planted, the left heel landing 25 mm below it. The
    // floor was the planted sole's, so the robot started with its left heel in the floor,
    // was thrown up and over (the waist tilted 13.6° off the motion's within 0.1 s and
    // rose 38 mm) and fell at 1.18 s; the search could not save it (stuck at 1.85 s). A foot below
    // the planted ones now counts against a start frame.
    let model = Model::builtin().unwrap();
    // The take as read before its unmeasured end was cut (all 243 frames): this scenario
    // was built on that retargeting; the cut take's figures are in BENCHMARKS.md.
    let mut input = real_whole(&model, "tests/data/c3d/mac_evart.c3d");
    input.frames.truncate((1.5 * input.frame_rate) as usize);
    let p = SimParams {
        after_fall_s: 0.0,
        ..SimParams::default()
    };
    let (out, r) = simulate(&model, &input, &p, &|_, _| {}).unwrap();
    let s = r.start_frame;
    let feet = odori::synthesis::feet::Feet::new(&model).unwrap();
    let t = model.fk(&input.frames[s]).unwrap();
    let low = |side| feet.lowest(&t, side) - r.floor_m as f32;
    println!(
        "started at frame {s}: the lowest sole corners {:+.1} mm (left), {:+.1} mm (right) from the floor",
        1000.0 * low(Side::Left),
        1000.0 * low(Side::Right)
    );
    assert!(low(Side::Left) > -0.002 && low(Side::Right) > -0.002);
    let mut worst = 0.0f32;
    for f in s..s + (0.1 * input.frame_rate).round() as usize {
        let up = |q: glam::Quat| q * glam::Vec3::Z;
        let want = up(input.frames[f + 1].root_orientation);
        let tilt = up(out.frames[f].root_orientation).angle_between(want);
        worst = worst.max(tilt.to_degrees());
    }
    println!("the waist tilted within {worst:.1}° of the motion's over the first 0.1 s");
    assert!(worst < 4.0, "{worst}°");
}

/// `balance --physics` hands over what the robot does best with, and what it says it
/// judged is what it hands over. On the first 3 s of CMU 01_01 as a C3D the robot falls at
/// 1.75 s as captured and at 1.42 s after the default filter, while leg tasks carry it to
/// 2.36 s (BENCHMARKS, "Joint jumps at the retargeting"): the default filter alone would
/// have made it worse.
#[test]
fn the_physics_judge_hands_over_the_motion_the_robot_stands_longest_with() {
    use odori::simulation::choose::{balance_by_physics, TIE_S};
    let model = Model::builtin().unwrap();
    let mut input = real(&model, "tests/data/c3d/cmu_01_01_first5s.c3d");
    input.frames.truncate((3.0 * input.frame_rate) as usize);
    let p = SimParams::default();
    let judged =
        balance_by_physics(&model, &input, &BalanceParams::default(), &p, &|_| {}).unwrap();
    for t in &judged.trials {
        println!("{t:?}");
    }
    let chosen = &judged.trials[judged.chosen];
    let input_trial = &judged.trials[0];
    assert_eq!(input_trial.filter, "input");
    assert!(
        chosen.filter != "input" && judged.report.is_some(),
        "a filter must win here: {:?}",
        judged.trials
    );
    assert!(chosen.stood_s > input_trial.stood_s + TIE_S, "{chosen:?}");
    for t in &judged.trials {
        assert!(chosen.stood_s >= t.stood_s - TIE_S, "{t:?} stood longer");
    }
    // Played again, the motion handed over does what the judge saw.
    let (_, again) = simulate(&model, &judged.motion, &p, &|_, _| {}).unwrap();
    let stood = again.fall.as_ref().map_or(again.duration_s, |f| f.time_s);
    assert!(
        (stood - chosen.stood_s).abs() < 1e-9,
        "{stood} vs {chosen:?}"
    );
}

/// `balance --physics --local-steps`: the judge runs its filters with local steps. On
/// mac_walk1 the one-step judge hands the capture back (no filter kept it up longer); with
/// local steps the walk laid flat stands longer than the capture, and is handed over.
#[test]
fn the_physics_judge_runs_its_filters_with_local_steps_when_asked() {
    use odori::simulation::choose::balance_by_physics;
    let model = Model::builtin().unwrap();
    let input = real(&model, "tests/data/c3d/mac_walk1.c3d");
    let local = BalanceParams {
        local_steps: true,
        ..BalanceParams::default()
    };
    let p = SimParams::default();
    let judged = balance_by_physics(&model, &input, &local, &p, &|_| {}).unwrap();
    for t in &judged.trials {
        println!("{t:?}");
    }
    let (_, one) = balance(&model, &input, &BalanceParams::default(), &|_, _| {}).unwrap();
    let (_, own) = balance(&model, &input, &local, &|_, _| {}).unwrap();
    let default = judged.trials.iter().find(|t| t.filter == "default");
    let default = default.expect("the default filter is judged");
    assert_eq!(default.zmp_inside_fraction, own.after.zmp_inside_fraction);
    assert!(default.zmp_inside_fraction > one.after.zmp_inside_fraction + 0.2);
    let r = judged
        .report
        .as_ref()
        .expect("a filter wins with local steps");
    assert!(r.local_steps);
    // A filter with local steps is handed over, not the capture: its leg tasks stand within
    // the judge's tie of the capture (1.63 s against 1.65 s) with the ZMP inside more often.
    // (Its flat feet stood 1.72 s while the filter stopped at 40 passes; let run to 123,
    // they keep 98.7 % of the ZMP inside instead of 96.7 %, and stand 1.32 s.)
    assert_ne!(judged.chosen, 0, "{:?}", judged.trials);
    let best = judged.trials.iter().map(|t| t.stood_s).fold(0.0, f64::max);
    assert!(judged.trials[judged.chosen].stood_s >= best - odori::simulation::choose::TIE_S);
}

/// What the report says of the feet, the joints and the waist is the robot's up to its
/// fall. The second simulated after it (for `--out`) is a body going down, whose feet slide
/// and whose joints are torn from their targets: counted in, mac_walk1's "feet slipped
/// while planted" read 560 mm and its tracking 38.9° at most.
#[test]
fn slip_tracking_and_drift_are_the_robots_up_to_its_fall() {
    let model = Model::builtin().unwrap();
    let motion = real(&model, "tests/data/c3d/mac_walk1.c3d");
    let (sim, r) = simulate(&model, &motion, &SimParams::default(), &|_, _| {}).unwrap();
    let fall = r.fall.as_ref().expect("the captured walk falls");
    println!(
        "fell at {:.2} s; slip {:.1} mm, tracking {:.2}° RMS / {:.1}° max, waist {:.0} mm",
        fall.time_s,
        r.foot_slip_max_m * 1e3,
        r.tracking_rms_deg,
        r.tracking_max_deg,
        r.waist_drift_m * 1e3
    );
    // The figures measured again here on the frames up to the fall (the frame the robot
    // stood in when it was judged fallen included) must be the report's.
    let up_to = fall.frame;
    let mut worst = 0.0f64;
    for (a, b) in sim.frames[r.start_frame..=up_to]
        .iter()
        .zip(&motion.frames[r.start_frame + 1..=up_to + 1])
    {
        for (x, y) in a.angles.iter().zip(&b.angles) {
            worst = worst.max(((x - y) as f64).to_degrees().abs());
        }
    }
    assert!(
        (worst - r.tracking_max_deg).abs() < 1e-6,
        "tracking max {worst} up to the fall, report {}",
        r.tracking_max_deg
    );
    let drift = (sim.frames[up_to].root_position - motion.frames[up_to + 1].root_position)
        .truncate()
        .length() as f64;
    assert!(
        (drift - r.waist_drift_m).abs() < 1e-6,
        "{drift} vs {}",
        r.waist_drift_m
    );
    assert!(
        r.foot_slip_max_m < 0.3,
        "slip {} m before a fall",
        r.foot_slip_max_m
    );
}
