//! Leg tasks (`odori balance --leg-tasks`): a robot stands each support on one flat, still
//! sole and steps between them. Checked on real captures: what the robot is handed (every
//! support flat and still on one floor, the ZMP inside the soles), what it leaves alone (a
//! standing trial's legs), and what the physics says of it.

use odori::humanoid::{Model, Motion};
use odori::simulation::{simulate, SimParams};
use odori::synthesis::balance::{balance, filter_contacts, BalanceParams};
use odori::synthesis::feet::{Feet, Side};

fn real(model: &Model, path: &str) -> Motion {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    odori::pipeline::load_motion(model, &path, None)
        .unwrap()
        .motion
}

fn leg_tasks() -> BalanceParams {
    BalanceParams {
        leg_tasks: true,
        ..BalanceParams::default()
    }
}

fn tilt_deg(foot: &glam::Affine3A) -> f32 {
    let up = foot.transform_vector3(glam::Vec3::Z);
    up.z.clamp(-1.0, 1.0).acos().to_degrees()
}

#[test]
fn every_support_of_a_real_hop_is_one_flat_still_sole_on_one_floor() {
    // CMU 01_01's C3D (5 s, a crouch, a hop, a landing): the capture's feet roll over heel
    // and toes and slide; handed to the robot, each support is one pose.
    let model = Model::builtin().unwrap();
    let input = real(&model, "tests/data/c3d/cmu_01_01_first5s.c3d");
    let p = leg_tasks();
    let (out, report) = balance(&model, &input, &p, &|_, _| {}).unwrap();
    let planted = filter_contacts(&model, &input, &p).unwrap();
    let feet = Feet::new(&model).unwrap();
    let t: Vec<_> = out.frames.iter().map(|x| model.fk(x).unwrap()).collect();
    let (mut supports, mut travel, mut tilt) = (0, 0.0f32, 0.0f32);
    let (mut low, mut high) = (f32::INFINITY, f32::NEG_INFINITY);
    for side in [Side::Left, Side::Right] {
        let mut f = 0;
        while f < input.len() {
            if !planted[f].on(side) {
                f += 1;
                continue;
            }
            let end = (f..input.len())
                .find(|&g| !planted[g].on(side))
                .unwrap_or(input.len());
            let at = feet.sole_centre(&t[f], side).truncate();
            for pose in &t[f..end] {
                travel = travel.max((feet.sole_centre(pose, side).truncate() - at).length());
                tilt = tilt.max(tilt_deg(&feet.pose(pose, side)));
                low = low.min(feet.lowest(pose, side));
                high = high.max(feet.lowest(pose, side));
            }
            supports += 1;
            f = end;
        }
    }
    println!(
        "{supports} supports: travel ≤ {:.2} mm, tilt ≤ {:.2}°, floor {:.1}..{:.1} mm; ZMP inside {:.2}% → {:.2}% (touching {:.2}% → {:.2}%), worst {:.1} → {:.1} mm; joints {:.2}° RMS",
        1000.0 * travel,
        tilt,
        1000.0 * low,
        1000.0 * high,
        100.0 * report.before.zmp_inside_fraction,
        100.0 * report.after.zmp_inside_fraction,
        100.0 * report.before.zmp_inside_touching_fraction,
        100.0 * report.after.zmp_inside_touching_fraction,
        1000.0 * report.before.worst_outside_m,
        1000.0 * report.after.worst_outside_m,
        report.after.rms_change_deg
    );
    assert!(supports >= 6, "{supports}");
    // The report says what the plan did: the same supports, all stood flat, and the waist
    // up in the crouch before the hop, where the ankles reach their limit.
    let tasks = report.leg_tasks.as_ref().expect("a leg-task report");
    println!("{tasks:?}");
    assert_eq!(tasks.supports[0] + tasks.supports[1], supports);
    assert_eq!(tasks.kept_as_captured, [0, 0]);
    assert_eq!(tasks.planted_missed_frames, 0);
    assert!(tasks.waist_rise_max_m > 0.02, "{}", tasks.waist_rise_max_m);
    assert!((tasks.floor_m - low as f64).abs() < 0.003);
    assert!(travel < 0.002, "a support travelled {travel} m");
    assert!(tilt < 1.0, "a support tilted {tilt}°");
    assert!(high - low < 0.003, "supports between {low} and {high} m");
    assert!(!report.returned_input);
    assert!(report.flat_support.any());
    assert!(report.after.zmp_inside_fraction >= 0.99);
    assert!(report.after.worst_outside_m <= report.before.worst_outside_m);
    // Flat soles: what touches is the whole sole.
    assert!(report.after.zmp_inside_touching_fraction >= 0.99);
}

#[test]
fn a_standing_trial_keeps_its_legs_under_leg_tasks() {
    // NexGen's standing trial already stands on flat, still feet. Its straight knees
    // stay straight: with the balance filter's 99 % reach the waist came down 7 mm and the
    // knees bent by 11° (3.38° RMS over the body).
    let model = Model::builtin().unwrap();
    let input = real(&model, "tests/data/c3d/nexgen_pig_fullbody.c3d");
    let (_, report) = balance(&model, &input, &leg_tasks(), &|_, _| {}).unwrap();
    println!(
        "NexGen under leg tasks: joints {:.2}° RMS, {:.2}° at most; inside {:.2}%",
        report.after.rms_change_deg,
        report.after.max_change_deg,
        100.0 * report.after.zmp_inside_fraction
    );
    assert!(report.after.rms_change_deg < 1.0);
    assert!(report.after.max_change_deg < 3.0);
    assert!(report.after.zmp_inside_fraction >= 0.99);
}

#[test]
fn a_held_out_dance_on_leg_tasks_dances_through_its_kneel() {
    // test_mocapbank (held out): as captured the robot falls at 0.6 s, laid flat
    // (`--flat-feet`) at 4.3 s going into its kneel. On leg tasks it kneels, stays down
    // for six seconds and is getting up again before it falls.
    let model = Model::builtin().unwrap();
    let input = real(&model, "tests/data/test_mocapbank.bvh");
    let (tasks, b) = balance(&model, &input, &leg_tasks(), &|_, _| {}).unwrap();
    let (_, r) = simulate(&model, &tasks, &SimParams::default(), &|_, _| {}).unwrap();
    println!(
        "test_mocapbank on leg tasks: touching {:.2}% → {:.2}%, worst {:.1} mm (the input's on what touches {:.1}); simulated: {:?}",
        100.0 * b.before.zmp_inside_touching_fraction,
        100.0 * b.after.zmp_inside_touching_fraction,
        1000.0 * b.after.worst_outside_m,
        1000.0 * b.before.worst_outside_touching_m,
        r.fall
    );
    assert!(!b.returned_input);
    // The toe behind the kneel stays the capture's: the report says so.
    let tasks = b.leg_tasks.as_ref().expect("a leg-task report");
    assert!(tasks.kept_as_captured[1] >= 1, "{tasks:?}");
    assert!(b.after.zmp_inside_touching_fraction > 0.95);
    assert!(b.after.worst_outside_m <= b.before.worst_outside_touching_m);
    let fell_at = r.fall.as_ref().map_or(f64::INFINITY, |f| f.time_s);
    assert!(fell_at > 10.0, "fell at {fell_at} s");
}
