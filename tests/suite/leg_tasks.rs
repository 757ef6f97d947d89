//! Leg tasks (`odori balance --leg-tasks`): a robot stands each support on one flat, still
//! sole and steps between them. Checked on real captures: what the robot is handed (every
//! support flat and still on one floor, the ZMP inside the soles), what it leaves alone (a
//! standing trial's legs), and what the physics says of it.

use odori::humanoid::Model;
use odori::simulation::{simulate, SimParams};
use odori::synthesis::balance::{balance, filter_contacts, BalanceParams};
use odori::synthesis::feet::{Feet, Side};

use crate::common;
use common::{real, real_whole};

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

#[test]
fn a_foot_in_the_air_stays_above_the_floor_the_supports_stand_on() {
    // CMU 05_02 (the pirouette): its supports stand on a floor 17 mm above z = 0, and the
    // plan kept a foot in the air above z = 0, not above that floor. The free foot closing
    // in after the turns swept up to 17 mm under the floor for 0.1 s, where the search on
    // the physics got stuck (every sample fell at 3.13 s).
    let model = Model::builtin().unwrap();
    let input = real(&model, "tests/data/cmu_05_02_pirouette.bvh");
    let feet = Feet::new(&model).unwrap();
    let touching = filter_contacts(&model, &input, &leg_tasks()).unwrap();
    let mut targets: Vec<[glam::Affine3A; 2]> = input
        .frames
        .iter()
        .map(|x| {
            let t = model.fk(x).unwrap();
            [feet.pose(&t, Side::Left), feet.pose(&t, Side::Right)]
        })
        .collect();
    let (_, tasks) =
        odori::synthesis::legtask::plan(&feet, &mut targets, &touching, input.frame_rate);
    let floor = tasks.floor_m as f32;
    let (mut swinging, mut worst) = (0, f32::INFINITY);
    for (f, pair) in targets.iter().enumerate() {
        for side in [Side::Left, Side::Right] {
            if touching[f].on(side) {
                continue;
            }
            swinging += 1;
            let i = side.index();
            let low = feet.corners[i]
                .iter()
                .map(|&c| pair[i].transform_point3(c).z)
                .fold(f32::INFINITY, f32::min);
            worst = worst.min(low - floor);
        }
    }
    println!(
        "floor {:+.1} mm; {swinging} feet in the air, the lowest {:+.1} mm from it",
        1000.0 * floor,
        1000.0 * worst
    );
    assert!(floor > 0.01, "the floor this test is about: {floor} m");
    assert!(swinging > 100);
    assert!(worst > -1e-4, "{worst} m");
}

#[test]
fn a_planted_foot_its_leg_cannot_lay_flat_stands_on_its_edge_not_in_the_floor() {
    // CMU 05_02 (the pirouette): closing in behind after the turns, the right foot's ankle
    // is at its limit and the leg cannot lay the foot flat on the floor. It was left tilted
    // where the leg put it, its lowest corner up to 57 mm under the floor (the robot is
    // thrown by the floor there). It is now lifted towards standing on that corner, as far
    // as the leg reaches: 27 mm at the deepest. Only the deepest: 92 of 477 planted feet
    // are still more than 5 mm under (91 before), where the leg cannot lift a foot kept at
    // its tilt; tilting it further onto its toes is not tried.
    let model = Model::builtin().unwrap();
    let input = real(&model, "tests/data/cmu_05_02_pirouette.bvh");
    let p = leg_tasks();
    let (out, report) = balance(&model, &input, &p, &|_, _| {}).unwrap();
    let floor = report.leg_tasks.as_ref().unwrap().floor_m as f32;
    let planted = filter_contacts(&model, &input, &p).unwrap();
    let feet = Feet::new(&model).unwrap();
    let (mut standing, mut under, mut deepest) = (0, 0, 0.0f32);
    for (pose, c) in out.frames.iter().zip(&planted) {
        let t = model.fk(pose).unwrap();
        for side in [Side::Left, Side::Right] {
            if c.on(side) {
                standing += 1;
                let depth = floor - feet.lowest(&t, side);
                under += usize::from(depth > 0.005);
                deepest = deepest.max(depth);
            }
        }
    }
    println!(
        "{standing} planted feet; {under} more than 5 mm under the floor, the deepest {:.1} mm",
        1000.0 * deepest
    );
    assert!(standing > 300);
    assert!(deepest < 0.03, "{deepest} m");
}

#[test]
fn leg_tasks_leave_no_frame_further_out_on_what_touches_than_the_input() {
    // The filter holds its worst frame to the input's (on what the input's soles touch):
    // it did so on the flat soles it plans, but a foot whose leg cannot lay it flat (an
    // ankle at its limit) still stands on an edge, and on the corners that really touch the
    // pirouette's leg tasks were kept 417 mm out against the input's 413 mm, mac_walk1's
    // 424 mm against 410 mm.
    let model = Model::builtin().unwrap();
    for file in [
        "tests/data/c3d/mac_walk1.c3d",
        "tests/data/cmu_05_02_pirouette.bvh",
    ] {
        let input = real(&model, file);
        let (_, report) = balance(&model, &input, &leg_tasks(), &|_, _| {}).unwrap();
        let (b, a) = (&report.before, &report.after);
        let limit = b.worst_outside_touching_m.max(b.worst_outside_m) + 1e-6;
        println!(
            "{file}: worst on what touches {:.1} -> {:.1} mm, on the soles planned {:.1} -> {:.1} mm, inside (touching) {:.2} -> {:.2} %, input returned: {}",
            1000.0 * b.worst_outside_touching_m,
            1000.0 * a.worst_outside_touching_m,
            1000.0 * b.worst_outside_m,
            1000.0 * a.worst_outside_m,
            100.0 * b.zmp_inside_touching_fraction,
            100.0 * a.zmp_inside_touching_fraction,
            report.returned_input
        );
        assert!(a.worst_outside_touching_m <= limit, "{file}");
        assert!(a.worst_outside_m <= limit, "{file}");
    }
}

#[test]
fn a_held_out_walks_planted_feet_reach_their_flat_targets() {
    // Motion Analysis' EVaRT walk (held out). Near the end of a leg's reach the undamped
    // solver's step landed a planted foot at the other end of a joint's range and left it
    // there: a planted foot 1.39 m from its flat target, which threw the plan's ZMP metres
    // out. Where it misses, the careful solver tries from the same start.
    let model = Model::builtin().unwrap();
    // The take as read before its unmeasured end was cut (all 243 frames): this scenario
    // was built on that retargeting; the cut take's figures are in BENCHMARKS.md.
    let input = real_whole(&model, "tests/data/c3d/mac_evart.c3d");
    let p = leg_tasks();
    let touching = filter_contacts(&model, &input, &p).unwrap();
    let feet = Feet::new(&model).unwrap();
    let mut targets = feet.poses(&model, &input).unwrap();
    let (_, tasks) =
        odori::synthesis::legtask::plan(&feet, &mut targets, &touching, input.frame_rate);
    let (extra, _) =
        odori::synthesis::kneel::other_supports(&model, &input, p.contact_speed).unwrap();
    let kneeling: Vec<bool> = extra.iter().map(|x| !x.is_empty()).collect();
    let (_, missed) = odori::synthesis::legtask::solve_legs(
        &model,
        &feet,
        &input,
        &targets,
        &touching,
        &kneeling,
        tasks.floor_m as f32,
    )
    .unwrap();
    let worst = missed.iter().copied().fold(0.0f32, f32::max);
    let far = missed.iter().filter(|&&e| e > 0.1).count();
    println!(
        "EVaRT's plan: planted feet miss by {:.1} mm at most; {far} frames past 0.1 m",
        1000.0 * worst
    );
    assert_eq!(far, 0, "a planted foot {worst} m from its target");
}

#[test]
fn the_plans_of_held_out_walks_are_within_what_a_pass_is_held_to() {
    // The plan (the legs solved for the flat supports, before any pass) is where every
    // pass starts: where its own worst frame is past the input's, no pass is kept and the
    // input comes back. EVaRT's plan was 1.97 m out (its limit 0.66 m) for a planted foot
    // its leg solver threw off its target; CMU 131_01's 3.65 m (0.68 m) for a waist the
    // plan lifted 0.2 m at a push-off and dropped again within 0.2 s.
    let model = Model::builtin().unwrap();
    for file in [
        "tests/data/c3d/mac_evart.c3d",
        "tests/data/cmu_131_01_walk.bvh",
    ] {
        let input = real(&model, file);
        let (_, report) = balance(&model, &input, &leg_tasks(), &|_, _| {}).unwrap();
        let plan = report.leg_task_plan.expect("the plan's figures");
        println!(
            "{file}: plan {:.2}% inside, worst {:.1} mm (limit {:.1}); after {:.2}%, input returned: {}",
            100.0 * plan.zmp_inside_fraction,
            1000.0 * plan.worst_outside_m,
            1000.0 * plan.limit_m,
            100.0 * report.after.zmp_inside_fraction,
            report.returned_input
        );
        assert!(plan.worst_outside_m <= plan.limit_m, "{file}: {plan:?}");
        assert!(!report.returned_input, "{file}");
    }
}
