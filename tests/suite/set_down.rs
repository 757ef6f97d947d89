//! A still foot the capture holds just above its floor, with the dancer's ZMP leaning on
//! it, is set down on the floor before the balance filter (with local steps).

use crate::common;
use odori::humanoid::Model;
use odori::synthesis::balance::{balance, BalanceParams};
use odori::synthesis::feet::{Feet, Side};

fn local_steps() -> BalanceParams {
    BalanceParams {
        local_steps: true,
        ..BalanceParams::default()
    }
}

#[test]
fn a_still_foot_hovering_where_the_zmp_leans_on_it_is_set_down_and_then_supports() {
    let m = Model::builtin().unwrap();
    let feet = Feet::new(&m).unwrap();
    // 45 mm up, still for 0.4 s, the ZMP between the feet: outside the right sole in every
    // frame, inside once the left sole counts.
    let held = common::left_foot_held_up(&m, 0.045, 40);
    let (out, r) = balance(&m, &held, &local_steps(), &|_, _| {}).unwrap();
    let d = r.set_down;
    assert_eq!((d.spans, d.frames), ([1, 0], [40, 0]), "{d:?}");
    assert!((d.max_lowered_m - 0.045).abs() < 0.005, "{d:?}");
    assert_eq!(d.missed_frames, 0, "{d:?}");
    assert_eq!(r.before.zmp_inside_fraction, 0.0, "{:?}", r.before.outside);
    assert_eq!(r.after.supported_frames, 40);
    assert_eq!(r.after.zmp_inside_fraction, 1.0, "{:?}", r.after.outside);
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
    // The robot's left sole is on the floor (the whole span: at the motion's ends there is
    // no way in or out to blend), the right where it was.
    for pose in &out.frames {
        let t = m.fk(pose).unwrap();
        let (l, rt) = (feet.lowest(&t, Side::Left), feet.lowest(&t, Side::Right));
        assert!(l.abs() < 0.003 && rt.abs() < 0.003, "{l} {rt}");
    }
    // Without local steps (the filter `--physics` judges and the proofs were searched
    // from) nothing is set down, and the frames stay outside.
    let (_, r) = balance(&m, &held, &BalanceParams::default(), &|_, _| {}).unwrap();
    assert!(!r.set_down.any());
    assert!(r.after.zmp_inside_fraction < 0.5, "{:?}", r.after.outside);
}

#[test]
fn a_foot_held_higher_or_too_briefly_is_a_pose_and_stays_up() {
    let m = Model::builtin().unwrap();
    // 8 cm up: over the 6 cm a capture's floor is taken to miss by.
    let high = common::left_foot_held_up(&m, 0.08, 40);
    let (_, r) = balance(&m, &high, &local_steps(), &|_, _| {}).unwrap();
    assert!(!r.set_down.any(), "{:?}", r.set_down);
    // 45 mm up for 0.2 s: under the quarter second a foot must stand to be standing.
    let brief = common::left_foot_held_up(&m, 0.045, 20);
    let (_, r) = balance(&m, &brief, &local_steps(), &|_, _| {}).unwrap();
    assert!(!r.set_down.any(), "{:?}", r.set_down);
}

#[test]
fn the_held_out_walk_ends_on_both_feet_once_its_hovering_left_foot_is_set_down() {
    // CMU 131_01 (held out of all tuning) stands its last second with the feet 0.86 m
    // apart, the ZMP between them and the left sole flat 33–53 mm up: the contact test
    // calls it in the air, and the filter alone drags the waist its full 0.2 m to the right
    // sole and leaves the frames out. Its last 2.5 s.
    let m = Model::builtin().unwrap();
    let mut walk = common::real(&m, "tests/data/cmu_131_01_walk.bvh");
    let keep = walk.len() - 300;
    walk.frames.drain(..keep);
    let (out, r) = balance(&m, &walk, &local_steps(), &|_, _| {}).unwrap();
    let d = r.set_down;
    println!(
        "{d:?}; inside {:.4} -> {:.4}",
        r.before.zmp_inside_fraction, r.after.zmp_inside_fraction
    );
    assert!(d.spans[0] >= 1 && d.spans[1] == 0, "{d:?}");
    assert!((0.03..0.06).contains(&d.max_lowered_m), "{d:?}");
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
    // Where the left foot stood still above the floor, the robot's is on it and counts.
    let feet = Feet::new(&m).unwrap();
    let (mut span, mut down, mut inside, mut was_inside) = (0, 0, 0, 0);
    let t = m.fk_all(&walk.frames).unwrap();
    for f in 1..walk.len() - 1 {
        let z = feet.lowest(&t[f], Side::Left);
        let moved =
            feet.sole_centre(&t[f + 1], Side::Left) - feet.sole_centre(&t[f - 1], Side::Left);
        let still = moved.length() * walk.frame_rate / 2.0 < 0.1;
        if !(still && r.before.per_frame[f].outside_m.is_some() && (0.033..0.06).contains(&z)) {
            continue;
        }
        span += 1;
        let low = feet.lowest(&m.fk(&out.frames[f]).unwrap(), Side::Left);
        down += usize::from(low < 0.03);
        inside += usize::from(r.after.per_frame[f].outside_m.is_some_and(|o| o <= 0.0));
        was_inside += usize::from(r.before.per_frame[f].outside_m.is_some_and(|o| o <= 0.0));
    }
    println!("{span} frames hovering: {down} set down, inside {was_inside} -> {inside}");
    // Measured: 104 such frames, all set down and all inside after (none before). Before
    // the foot's stillness was judged over 0.1 s and it was lowered over the frames it
    // stands just under the contact height, 84 were set down (the span cut in two by the
    // jitter, the foot raised and lowered again in between) and 64 inside.
    assert!(span > 60, "{span}");
    assert!(down * 20 > span * 19, "{down} of {span}");
    assert!(
        inside * 10 > span * 9 && was_inside * 10 < span,
        "{was_inside} -> {inside} of {span}"
    );
}

/// The left foot 5 cm up, then down at 1 m/s (a centimetre a frame at 100 frames/s) onto
/// the floor at frame 18, standing there to frame 40 (`lift`: and up again from frame 30 at
/// the same speed).
fn landing(lift: bool) -> Vec<f32> {
    (0..40)
        .map(|f| match f {
            0..=13 => 0.05,
            14..=17 => 0.05 - 0.01 * (f - 13) as f32,
            30.. if lift => (0.01 * (f - 29) as f32).min(0.05),
            _ => 0.0,
        })
        .collect()
}

#[test]
fn a_foot_landing_where_the_zmp_already_leans_on_it_is_put_down_sooner() {
    let m = Model::builtin().unwrap();
    let feet = Feet::new(&m).unwrap();
    let heights = landing(false);
    let input = common::left_foot_at(&m, &heights);
    // The contact test has the left foot land at frame 18 (moving at 1 m/s until then);
    // the ZMP stays between the feet, outside the right sole, in every frame.
    let p = local_steps();
    let c = odori::synthesis::balance::filter_contacts(&m, &input, &p).unwrap();
    assert_eq!(c.iter().position(|c| c.left), Some(18));
    let (out, r) = balance(&m, &input, &p, &|_, _| {}).unwrap();
    let d = r.set_down;
    // At most 0.034 s sooner: three frames at 100 frames/s, 15–17 (the foot 30, 20 and 10
    // mm up in the input, the ZMP leaning on it); nothing set down, nothing lifted later.
    assert_eq!(d.spans, [0, 0], "{d:?}");
    assert_eq!(
        (d.landed_sooner, d.held_frames, d.lifted_later),
        ([1, 0], [3, 0], [0, 0]),
        "{d:?}"
    );
    assert_eq!(d.missed_frames, 0, "{d:?}");
    let t = m.fk_all(&out.frames).unwrap();
    for (f, t) in t.iter().enumerate() {
        let low = feet.lowest(t, Side::Left);
        if (15..18).contains(&f) {
            assert!(low.abs() < 0.003, "frame {f}: {low}");
        } else if f < 10 {
            // The way in, played faster from the motion's first frame: still 5 cm up.
            assert!((low - 0.05).abs() < 0.006, "frame {f}: {low}");
        }
    }
    // The robot's contact test now has the foot down sooner, and those frames inside.
    let on = |f: usize| r.contacts[f].left;
    assert!(on(16) && on(17) && !on(12), "{:?}", &r.contacts[10..20]);
    for f in 16..18 {
        let (a, b) = (
            r.before.per_frame[f].outside_m,
            r.after.per_frame[f].outside_m,
        );
        assert!(
            a.unwrap() > 0.0 && b.unwrap() <= 0.0,
            "frame {f}: {a:?} -> {b:?}"
        );
    }
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
    // Without local steps the foot lands when it did.
    let (_, r) = balance(&m, &input, &BalanceParams::default(), &|_, _| {}).unwrap();
    assert!(!r.set_down.any(), "{:?}", r.set_down);
}

#[test]
fn a_foot_lifting_off_is_held_down_while_the_zmp_leans_on_it_and_not_where_it_does_not() {
    let m = Model::builtin().unwrap();
    let input = common::left_foot_at(&m, &landing(true));
    let (_, r) = balance(&m, &input, &local_steps(), &|_, _| {}).unwrap();
    let d = r.set_down;
    // Landed three frames sooner, and lifted three later (frames 30–32, under 5 cm).
    assert_eq!(
        (d.landed_sooner, d.lifted_later, d.held_frames),
        ([1, 0], [1, 0], [6, 0]),
        "{d:?}"
    );
    // With the waist over the right foot the ZMP is inside the right sole: it leans on
    // no other foot, and nothing is moved.
    let mut over_right = input.clone();
    let feet = Feet::new(&m).unwrap();
    for pose in &mut over_right.frames {
        let t = m.fk(pose).unwrap();
        let soles = [feet.pose(&t, Side::Left), feet.pose(&t, Side::Right)];
        for _ in 0..3 {
            let t = m.fk(pose).unwrap();
            let off = feet.sole_centre(&t, Side::Right) - m.centre_of_mass(&t);
            pose.root_position += glam::Vec3::new(off.x, off.y, 0.0);
            for side in [Side::Left, Side::Right] {
                let target = soles[side.index()];
                feet.place_or_retry(&m, pose, side, target, None, 0.001, 0.3)
                    .unwrap();
            }
        }
    }
    let (_, r) = balance(&m, &over_right, &local_steps(), &|_, _| {}).unwrap();
    assert!(!r.set_down.any(), "{:?}", r.set_down);
}

#[test]
fn a_landing_put_down_sooner_leaves_a_set_down_foot_before_it_down() {
    // The left foot hovers 45 mm up for 0.3 s with the ZMP leaning on it (set down), then
    // comes down at 0.9 m/s and lands: put down sooner too. The landing's way in, played
    // faster over a quarter second, would reach back into the set-down frames; it starts
    // after them. Failed before: frames 9–26 were put back 43–44 mm up, where the set-down has
    // them 6–42 mm up.
    let m = Model::builtin().unwrap();
    let feet = Feet::new(&m).unwrap();
    let heights: Vec<f32> = (0..60)
        .map(|f| match f {
            0..=29 => 0.045,
            30..=34 => 0.045 - 0.009 * (f - 29) as f32,
            _ => 0.0,
        })
        .collect();
    let input = common::left_foot_at(&m, &heights);
    let (out, r) = balance(&m, &input, &local_steps(), &|_, _| {}).unwrap();
    let d = r.set_down;
    assert_eq!((d.spans, d.landed_sooner), ([1, 0], [1, 0]), "{d:?}");
    let low = |f: usize| feet.lowest(&m.fk(&out.frames[f]).unwrap(), Side::Left);
    for f in 0..=10 {
        assert!(low(f) < 0.012, "frame {f}: {}", low(f));
    }
}

#[test]
fn a_still_foot_that_jitters_a_millimetre_a_frame_is_still_and_set_down() {
    // 45 mm up for 0.6 s, shaken ±1.5 mm along the floor in a four-frame cycle: 0.15 m/s
    // frame to frame, over the 0.1 m/s a still foot is held to, and 0.03 m/s over 0.1 s.
    // A capture's still foot jitters so (CMU 131_01's left sole, standing 33–53 mm up:
    // 0.02–0.14 m/s frame to frame). Failed before: judged frame to frame, no frame was
    // still and nothing was set down.
    let m = Model::builtin().unwrap();
    let moves: Vec<glam::Vec3> = (0..60)
        .map(|f| glam::Vec3::new(if f % 4 < 2 { 0.0015 } else { -0.0015 }, 0.0, 0.045))
        .collect();
    let input = common::left_foot_moved(&m, &moves);
    let (_, r) = balance(&m, &input, &local_steps(), &|_, _| {}).unwrap();
    let d = r.set_down;
    assert_eq!(d.spans, [1, 0], "{d:?}");
    assert_eq!(r.before.zmp_inside_fraction, 0.0, "{:?}", r.before.outside);
    assert_eq!(r.after.zmp_inside_fraction, 1.0, "{:?}", r.after.outside);
}

#[test]
fn a_still_foot_is_lowered_and_raised_where_it_stands_or_hovers_slowly_beside_its_span() {
    // The left sole stands still 26 mm up (on the floor by the contact test's 30 mm), rises
    // slowly to 45 mm and is held there, then slides 30 mm at 0.15 m/s while coming down
    // to 31 mm, and stands 25 mm up: the ZMP between the feet throughout. Only 28–97 are
    // still over the contact height. Failed before: lowered from the span's first frame and
    // raised to its last, the foot was off the floor at 28–30 and 88–112.
    let m = Model::builtin().unwrap();
    let feet = Feet::new(&m).unwrap();
    let moves: Vec<glam::Vec3> = (0..150)
        .map(|f| match f {
            0..=19 => glam::Vec3::Z * 0.026,
            20..=57 => glam::Vec3::Z * (0.026 + 0.0005 * (f - 19) as f32),
            58..=97 => glam::Vec3::Z * 0.045,
            98..=117 => {
                let k = (f - 97) as f32;
                glam::Vec3::new(0.0015 * k, 0.0, 0.045 - 0.0007 * k)
            }
            _ => glam::Vec3::new(0.03, 0.0, 0.025),
        })
        .collect();
    let input = common::left_foot_moved(&m, &moves);
    let (out, r) = balance(&m, &input, &local_steps(), &|_, _| {}).unwrap();
    let d = r.set_down;
    assert_eq!(d.spans, [1, 0], "{d:?}");
    let low = |f: usize| feet.lowest(&m.fk(&out.frames[f]).unwrap(), Side::Left);
    let off: Vec<usize> = (0..150).filter(|&f| low(f) >= 0.03).collect();
    assert!(off.is_empty(), "off the floor: {off:?}");
    let outside: Vec<usize> = (0..150)
        .filter(|&f| r.after.per_frame[f].outside_m.is_none_or(|o| o > 0.0))
        .collect();
    assert!(outside.is_empty(), "outside or unsupported: {outside:?}");
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
}

#[test]
fn a_still_foot_dipping_under_the_contact_height_and_back_is_set_down_throughout() {
    // The left sole stands still 34 mm up, dips to 27 mm (on the floor by the contact
    // test's 30 mm) for 0.3 s and rises to 33 mm for the motion's last 0.15 s, too short a
    // hover to be set down alone: the pirouette's left sole ends so, 27–34 mm up. Failed
    // before: the first hover was set down and the last left in the air, its frames outside.
    let m = Model::builtin().unwrap();
    let feet = Feet::new(&m).unwrap();
    let heights: Vec<f32> = (0..94)
        .map(|f| match f {
            0..=39 => 0.034,
            40..=46 => 0.034 - 0.001 * (f - 39) as f32,
            47..=75 => 0.027,
            76..=81 => 0.027 + 0.001 * (f - 75) as f32,
            _ => 0.033,
        })
        .collect();
    let input = common::left_foot_at(&m, &heights);
    let (out, r) = balance(&m, &input, &local_steps(), &|_, _| {}).unwrap();
    assert_eq!(r.set_down.spans, [1, 0], "{:?}", r.set_down);
    let low = |f: usize| feet.lowest(&m.fk(&out.frames[f]).unwrap(), Side::Left);
    let off: Vec<usize> = (0..94).filter(|&f| low(f) >= 0.03).collect();
    assert!(off.is_empty(), "off the floor: {off:?}");
    assert_eq!(r.after.zmp_inside_fraction, 1.0, "{:?}", r.after.outside);
    assert_eq!(r.after.supported_frames, 94);
}

#[test]
fn a_still_foot_its_leg_cannot_set_down_is_left_where_the_capture_has_it() {
    // test_mocapbank (held out) hovers its right foot 29–40 mm up for a second in its
    // kneel (frames 156–191 at 30 frames/s), the ZMP leaning on it; laid flat on the floor
    // there it is past what the knee and ankle can take. Failed before: the leg, solved for
    // it, left the sole 90–103 mm into the floor (60–118 mm off its target), and the
    // filter counted it as support.
    let m = Model::builtin().unwrap();
    let feet = Feet::new(&m).unwrap();
    let input = common::real(&m, "tests/data/test_mocapbank.bvh");
    let (out, r) = balance(&m, &input, &local_steps(), &|_, _| {}).unwrap();
    let d = r.set_down;
    assert_eq!((d.spans, d.unreached_spans), ([0, 0], [0, 1]), "{d:?}");
    let (a, b) = (
        m.fk_all(&input.frames).unwrap(),
        m.fk_all(&out.frames).unwrap(),
    );
    for f in 0..input.len() {
        let (was, now) = (
            feet.lowest(&a[f], Side::Right),
            feet.lowest(&b[f], Side::Right),
        );
        assert!(now >= was.min(0.0) - 0.015, "frame {f}: {was} -> {now}");
    }
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
}

#[test]
fn a_still_foot_given_up_is_reported_where_nothing_else_is_moved() {
    // test_mocapbank's kneel alone (frames 140–184 at 30 frames/s): its right foot's span
    // is given up (see above) and no landing is put down sooner, so nothing is moved.
    // Before, the set-down then reported nothing, as if no still foot had been found.
    let m = Model::builtin().unwrap();
    let mut kneel = common::real(&m, "tests/data/test_mocapbank.bvh");
    kneel.frames.truncate(185);
    kneel.frames.drain(..140);
    let (out, r) = balance(&m, &kneel, &local_steps(), &|_, _| {}).unwrap();
    let d = r.set_down;
    assert!(!d.any(), "{d:?}");
    assert_eq!((d.spans, d.unreached_spans), ([0, 0], [0, 1]), "{d:?}");
    assert_eq!(out.len(), kneel.len());
}
