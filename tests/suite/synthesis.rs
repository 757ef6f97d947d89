//! Composing dances from a real library (CMU 01_01, hops and arm swings), the balance
//! filter on a real clip and on a composed dance, and the exports for other tools.

use glam::Vec3;
use odori::analysis::library::Library;
use odori::humanoid::{Model, Motion};
use odori::synthesis::balance::{balance, BalanceParams};
use odori::synthesis::clip::primitive_motion;
use odori::synthesis::{compose, ArmBlend, Composition, Feet, JoinParams, Side, SynthesisError};
use std::path::Path;
use std::sync::OnceLock;

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn model() -> &'static Model {
    static M: OnceLock<Model> = OnceLock::new();
    M.get_or_init(|| Model::builtin().unwrap())
}

/// The library of the hops capture, analysed once for all tests.
fn hops() -> &'static Library {
    static L: OnceLock<Library> = OnceLock::new();
    L.get_or_init(|| {
        let path = data("01_01.bvh");
        let bytes = std::fs::read(&path).unwrap();
        let m = odori::pipeline::load_motion(model(), &path, None)
            .unwrap()
            .motion;
        let p = odori::analysis::params::AnalysisParams::default();
        odori::analysis::analyze(model(), &m, "01_01.bvh", &bytes, p).unwrap()
    })
}

fn names(s: &str) -> Vec<String> {
    odori::synthesis::parse_sequence(s)
}

fn dance(seq: &str, arms: ArmBlend) -> Composition {
    let p = JoinParams {
        arms,
        ..JoinParams::default()
    };
    compose(model(), hops(), "01_01.json", &names(seq), 1, &p).unwrap()
}

fn sole(m: &Model, pose: &odori::humanoid::Pose, side: Side) -> Vec3 {
    let feet = Feet::new(m).unwrap();
    feet.sole_centre(&m.fk(pose).unwrap(), side)
}

#[test]
fn at_every_join_the_support_foot_stays_within_a_millimetre() {
    for arms in [ArmBlend::MinJerk, ArmBlend::MinAngleChange] {
        let c = dance("P6 P10 P8 P6 P11 P10", arms);
        assert_eq!(c.joins.len(), 5);
        for j in &c.joins {
            // From the first primitive's last frame to the second's first, inclusive:
            // horizontally it stays put; vertically it goes no further than from its height
            // at one end to its height at the other (each primitive keeps its own floor).
            let side = j.report.support;
            let anchor = sole(model(), &c.motion.frames[j.start - 1], side);
            let end = sole(model(), &c.motion.frames[j.end], side);
            let (lo, hi) = (anchor.z.min(end.z), anchor.z.max(end.z));
            let (mut worst, mut outside) = (0.0f32, 0.0f32);
            for f in j.start..=j.end {
                let p = sole(model(), &c.motion.frames[f], side);
                worst = worst.max((p - anchor).truncate().length());
                outside = outside.max(lo - p.z).max(p.z - hi);
            }
            println!(
                "{arms:?} join {}..{} ({side:?}): support foot moved {:.4} mm horizontally, \
                 {:.4} mm outside its two heights ({:.1} mm apart)",
                j.start,
                j.end,
                worst * 1000.0,
                outside * 1000.0,
                (hi - lo) * 1000.0
            );
            assert!(worst < 0.001, "support foot moved {worst} m");
            assert!(
                outside < 0.001,
                "support foot went {outside} m past its heights"
            );
        }
    }
}

/// Per-frame change of each quantity (joint angles, then the root position), first and
/// second differences.
fn steps(m: &Motion, range: std::ops::Range<usize>) -> (f32, f32) {
    let value = |f: usize| -> Vec<f32> {
        let p = &m.frames[f];
        p.angles
            .iter()
            .copied()
            .chain(p.root_position.to_array())
            .collect()
    };
    let (mut d1, mut d2) = (0.0f32, 0.0f32);
    for f in range.start.max(1)..range.end.min(m.len()) {
        let (a, b) = (value(f - 1), value(f));
        d1 = d1.max(
            a.iter()
                .zip(&b)
                .map(|(x, y)| (y - x).abs())
                .fold(0.0, f32::max),
        );
        if f >= 2 {
            let z = value(f - 2);
            d2 = d2.max(
                z.iter()
                    .zip(&a)
                    .zip(&b)
                    .map(|((z, a), b)| (b - 2.0 * a + z).abs())
                    .fold(0.0, f32::max),
            );
        }
    }
    (d1, d2)
}

#[test]
fn joins_jump_no_more_than_the_dance_itself() {
    let c = dance("P6 P10 P8 P6 P11 P10", ArmBlend::MinJerk);
    // The motion's own largest frame-to-frame change, inside the primitives.
    let (mut own1, mut own2) = (0.0f32, 0.0f32);
    for p in &c.pieces {
        let (a, b) = steps(&c.motion, p.start..p.end);
        own1 = own1.max(a);
        own2 = own2.max(b);
    }
    for j in &c.joins {
        // The seam: the join's frames and the steps into and out of it.
        let (a, b) = steps(&c.motion, j.start - 2..j.end + 2);
        println!(
            "join {}..{}: step {a:.4} (own {own1:.4}), second difference {b:.4} (own {own2:.4})",
            j.start, j.end
        );
        assert!(a <= own1, "position jump {a} > {own1}");
        assert!(b <= own2, "velocity jump {b} > {own2}");
    }
}

fn check_on_the_floor(label: &str, c: &Composition) {
    // Every piece at the height its primitive was captured at: no vertical drift, however
    // many joins came before it.
    let mut drift = 0.0f32;
    for p in &c.pieces {
        let own = hops().primitives.iter().find(|x| x.name == p.name).unwrap();
        let own = primitive_motion(own, "01_01.json").unwrap();
        assert_eq!(own.len(), p.end - p.start);
        for (a, b) in own.frames.iter().zip(&c.motion.frames[p.start..p.end]) {
            drift = drift.max((a.root_position.z - b.root_position.z).abs());
        }
    }
    // Across every join the support sole stays where it was, horizontally.
    let mut slip = 0.0f32;
    for j in &c.joins {
        let side = j.report.support;
        let a = sole(model(), &c.motion.frames[j.start - 1], side);
        let b = sole(model(), &c.motion.frames[j.end], side);
        slip = slip.max((b - a).truncate().length());
    }
    println!(
        "{label}: {} joins, vertical drift {:.4} mm, support slip {:.4} mm",
        c.joins.len(),
        drift * 1000.0,
        slip * 1000.0
    );
    assert!(
        drift < 0.001,
        "{label}: the pieces drifted {drift} m vertically"
    );
    assert!(slip < 0.001, "{label}: a support foot slipped {slip} m");
}

#[test]
fn fifty_joins_and_twenty_loops_stay_on_the_floor() {
    let p = JoinParams::default();
    let long = compose(
        model(),
        hops(),
        "01_01.json",
        &names("P6 P10 P8 P6 P11 P10"),
        9,
        &p,
    )
    .unwrap();
    assert!(long.joins.len() >= 50);
    check_on_the_floor("P6 P10 P8 P6 P11 P10 ×9", &long);
    let looped = compose(model(), hops(), "01_01.json", &names("P0 P6"), 20, &p).unwrap();
    assert_eq!(looped.joins.len(), 39);
    check_on_the_floor("P0 P6 --loop 20", &looped);
}

/// The waist's angular velocity between frames f and f+1 (rad/s, world axes).
fn waist_omega(m: &Motion, f: usize) -> Vec3 {
    odori::synthesis::minjerk::angular_velocity(
        m.frames[f].root_orientation,
        m.frames[f + 1].root_orientation,
        1.0 / m.frame_rate as f64,
    )
}

/// The largest change of the waist's angular velocity from one frame to the next.
fn omega_jump(m: &Motion, range: std::ops::Range<usize>) -> f32 {
    (range.start.max(1)..range.end.min(m.len() - 1))
        .map(|f| (waist_omega(m, f) - waist_omega(m, f - 1)).length())
        .fold(0.0, f32::max)
}

#[test]
fn a_join_between_two_turns_keeps_turning() {
    // Two pieces of one steady turn about the vertical, 1.5 rad/s, with a gap between
    // them: the join must carry the turn in and out at the pieces' own rate, changing it
    // only gradually in between (it may have to slow: the join lasts as long as the legs
    // need, not as long as the gap). A rest-to-rest slerp stops the turn at both seams, a
    // jump of the whole 1.5 rad/s in one frame.
    let (rate, w) = (120.0f32, 1.5f32);
    let turn = |t: f32| {
        let mut p = odori::humanoid::Pose::rest();
        p.root_orientation = glam::Quat::from_rotation_z(w * t);
        p
    };
    let a: Vec<_> = (0..30).map(|k| turn(k as f32 / rate)).collect();
    let gap = 0.4;
    let b: Vec<_> = (0..30)
        .map(|k| turn(29.0 / rate + gap + k as f32 / rate))
        .collect();
    let feet = Feet::new(model()).unwrap();
    let (join, _) = odori::synthesis::join::transition(
        model(),
        &feet,
        &a,
        &b,
        Side::Left,
        rate,
        &JoinParams::default(),
    )
    .unwrap();
    let all = Motion {
        name: "turn".into(),
        frame_rate: rate,
        frames: a.iter().chain(&join).chain(&b).cloned().collect(),
    };
    let jump = omega_jump(&all, 1..all.len() - 1);
    let slowest = (0..all.len() - 1)
        .map(|f| waist_omega(&all, f).z)
        .fold(f32::INFINITY, f32::min);
    println!(
        "steady turn through a {} frame join: angular velocity jump {jump:.4} rad/s per frame, \
         slowest {slowest:.3} rad/s (the turn: {w})",
        join.len()
    );
    assert!(jump < 0.1 * w, "the turn jumps by {jump} rad/s at a seam");
}

#[test]
fn seams_keep_turning() {
    let c = dance("P6 P10 P8 P6 P11 P10", ArmBlend::MinJerk);
    let own = c
        .pieces
        .iter()
        .map(|p| omega_jump(&c.motion, p.start..p.end))
        .fold(0.0f32, f32::max);
    for j in &c.joins {
        let seam = omega_jump(&c.motion, j.start - 1..j.end + 1);
        let (into, out) = (
            waist_omega(&c.motion, j.start - 2).length(),
            waist_omega(&c.motion, j.end).length(),
        );
        println!(
            "join {}..{}: waist angular velocity jump {seam:.4} rad/s per frame (the \
             primitives' own largest {own:.4}); turning at {into:.3} and {out:.3} rad/s",
            j.start, j.end
        );
        assert!(seam <= own, "angular velocity jumps {seam} > {own}");
    }
}

#[test]
fn the_free_foot_speed_is_bell_shaped() {
    let c = dance("P6 P10 P8 P6 P11 P10", ArmBlend::MinJerk);
    let mut checked = 0;
    for j in &c.joins {
        let free = j.report.support.other();
        let path: Vec<Vec3> = (j.start - 1..=j.end)
            .map(|f| sole(model(), &c.motion.frames[f], free))
            .collect();
        if (path[path.len() - 1] - path[0]).length() < 0.01 {
            continue;
        }
        let speed: Vec<f32> = path.windows(2).map(|w| (w[1] - w[0]).length()).collect();
        let peak = speed.iter().copied().fold(0.0, f32::max);
        let at = speed.iter().position(|&s| s == peak).unwrap();
        // Rises to one peak, falls after it (a 1 % wobble of the leg solve allowed), and
        // starts and ends near rest.
        for k in 1..speed.len() {
            let d = speed[k] - speed[k - 1];
            if k <= at {
                assert!(
                    d > -0.01 * peak,
                    "join {}: speed falls before the peak at step {k}: {speed:?}",
                    j.start
                );
            } else {
                assert!(
                    d < 0.01 * peak,
                    "join {}: speed rises after the peak at step {k}: {speed:?}",
                    j.start
                );
            }
        }
        assert!(
            speed[0] < 0.2 * peak && speed[speed.len() - 1] < 0.2 * peak,
            "{speed:?}"
        );
        assert!(
            at > speed.len() / 5 && at < speed.len() * 4 / 5,
            "peak at {at} of {}",
            speed.len()
        );
        checked += 1;
    }
    assert!(checked >= 2, "only {checked} joins moved the free foot");
}

#[test]
fn the_same_primitive_twice_reproduces_it() {
    let c = dance("P0 P0", ArmBlend::MinJerk);
    let p0 = hops().primitives.iter().find(|p| p.name == "P0").unwrap();
    let original = primitive_motion(p0, "lib").unwrap();
    assert_eq!(c.pieces.len(), 2);
    let first = &c.motion.frames[c.pieces[0].start..c.pieces[0].end];
    let second = &c.motion.frames[c.pieces[1].start..c.pieces[1].end];
    assert_eq!(first.len(), original.len());
    assert_eq!(second.len(), original.len());
    let turn = |p: &odori::humanoid::Pose| {
        let x = p.root_orientation * Vec3::X;
        x.y.atan2(x.x)
    };
    for (k, o) in original.frames.iter().enumerate() {
        assert_eq!(first[k].angles, o.angles, "frame {k} of the first copy");
        assert_eq!(
            first[k].root_position, o.root_position,
            "frame {k} of the first copy"
        );
        assert!(first[k].root_orientation.dot(o.root_orientation).abs() > 1.0 - 1e-6);
        assert_eq!(
            second[k].angles, o.angles,
            "frame {k}: the second copy's angles"
        );
        // The second copy's waist path is the original's, turned and moved rigidly.
        let yaw = turn(&second[0]) - turn(&original.frames[0]);
        let r = glam::Quat::from_rotation_z(yaw);
        let expect = r * (o.root_position - original.frames[0].root_position);
        let got = second[k].root_position - second[0].root_position;
        assert!(
            (expect - got).length() < 1e-4,
            "frame {k}: {expect} vs {got}"
        );
    }
    // And the copy is placed where the first one's support foot stands.
    let j = &c.joins[0];
    let s = j.report.support;
    let d = sole(model(), &c.motion.frames[j.start - 1], s) - sole(model(), &second[0], s);
    assert!(d.truncate().length() < 1e-3, "{d}");
}

#[test]
fn bad_sequences_are_refused_by_name() {
    let p = JoinParams::default();
    let e = compose(model(), hops(), "hops.json", &names("P2 P99"), 1, &p).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("P99") && msg.contains("hops.json") && msg.contains("P0"),
        "{msg}"
    );
    assert!(matches!(
        compose(model(), hops(), "hops.json", &names("  , "), 1, &p),
        Err(SynthesisError::EmptySequence)
    ));
    assert!(matches!(
        compose(model(), hops(), "hops.json", &names("P0"), 0, &p),
        Err(SynthesisError::ZeroLoop)
    ));
    // --loop repeats the sequence.
    let c = compose(model(), hops(), "hops.json", &names("P0 P6"), 3, &p).unwrap();
    let order: Vec<&str> = c.pieces.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(order, ["P0", "P6", "P0", "P6", "P0", "P6"]);
    // A seam with no foot on the floor at both ends (a hop of both feet, P2, ends in the
    // air) is refused, naming the join and the feet's heights.
    let e = compose(model(), hops(), "hops.json", &names("P0 P2 P0"), 1, &p).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, SynthesisError::NoSupport { join: 2, .. })
            && msg.contains("P2 → P0")
            && msg.contains("above"),
        "{msg}"
    );
}

fn check_balanced(name: &str, input: &Motion, p: BalanceParams, inside: f64) {
    check_balanced_within(name, input, p, inside, 5.0);
}

/// As [`check_balanced`], the joints changed by under `rms_deg` RMS.
fn check_balanced_within(name: &str, input: &Motion, p: BalanceParams, inside: f64, rms_deg: f64) {
    let (out, r) = balance(model(), input, &p, &|_, _| {}).unwrap();
    println!(
        "{name}: inside {:.4} → {:.4} of {} supported frames, worst {:.1} → {:.1} mm, RMS change {:.2}°, max {:.2}°, waist ≤ {:.1} mm, slip {:.2} mm, {:.2} s",
        r.before.zmp_inside_fraction,
        r.after.zmp_inside_fraction,
        r.after.supported_frames,
        r.before.worst_outside_m * 1000.0,
        r.after.worst_outside_m * 1000.0,
        r.after.rms_change_deg,
        r.after.max_change_deg,
        r.after.waist_shift_max_m * 1000.0,
        r.after.foot_slip_max_m * 1000.0,
        r.seconds
    );
    assert!(
        r.before.zmp_inside_fraction < 0.99,
        "{name}: nothing to filter"
    );
    assert!(
        r.after.zmp_inside_fraction >= inside,
        "{name}: {}",
        r.after.zmp_inside_fraction
    );
    // No frame ends up further outside than the input's worst.
    assert!(
        r.after.worst_outside_m <= r.before.worst_outside_m,
        "{name}: worst {} m after, {} m before",
        r.after.worst_outside_m,
        r.before.worst_outside_m
    );
    assert!(
        r.after.rms_change_deg < rms_deg,
        "{name}: {}",
        r.after.rms_change_deg
    );
    assert!(
        r.after.foot_slip_max_m < 0.003,
        "{name}: feet slid {}",
        r.after.foot_slip_max_m
    );
    assert!(r.after.supported_frames > input.len() / 2);
    for (f, pose) in out.frames.iter().enumerate() {
        model()
            .check_angles(&pose.angles)
            .unwrap_or_else(|e| panic!("{name} frame {f}: {e}"));
    }
}

fn real(name: &str) -> Motion {
    odori::pipeline::load_motion(model(), &data(name), None)
        .unwrap()
        .motion
}

#[test]
fn balance_filter_on_the_real_hops() {
    check_balanced("01_01", &real("01_01.bvh"), BalanceParams::default(), 0.99);
}

#[test]
fn balance_filter_on_the_real_treadmill_gait() {
    // The belt carries the standing foot back at walking speed.
    let p = BalanceParams {
        contact_speed: 1.6,
        ..BalanceParams::default()
    };
    // 98.8 % aiming 1 cm inside (the frames left outside are where a straight stance leg
    // cannot let the waist move); aiming again at 0.5 cm the filter reaches 99.25 %.
    check_balanced("treadmill", &real("treadmill_events.c3d"), p, 0.99);
}

#[test]
fn local_steps_keep_a_held_out_gaits_correction_where_one_frame_goes_out() {
    // Two held-out gaits whose passes each throw a frame or two past the input's worst:
    // with one step for the whole motion the filter backs off everywhere (mac_walk1 keeps
    // nothing, ezc3d's gait little); shortened only around those frames, the rest of the
    // walk keeps its correction. mac_walk1's are the take's first frames, where even solving
    // the legs again throws the ZMP out: they keep their pose. (mac_evart was the third,
    // until its last 28 frames, where gap filling held its left foot's markers, were cut: see
    // `a_held_out_walk_read_without_its_held_markers_balances_in_one_step`.)
    // With local steps their feet are also put down sooner and lifted later where the ZMP
    // leans on them (`synthesis::landing`), a foot moved for it in 71 foot-frames of
    // ezc3d's 114 frames: its joints change by 5.36° RMS (4.07° before), so 6° here.
    for name in ["c3d/ezc3d_rewritten_gait.c3d", "c3d/mac_walk1.c3d"] {
        let input = real(name);
        let (_, one) = balance(model(), &input, &BalanceParams::default(), &|_, _| {}).unwrap();
        let p = BalanceParams {
            local_steps: true,
            ..BalanceParams::default()
        };
        println!(
            "{name}: one step for the motion: {:.4} inside",
            one.after.zmp_inside_fraction
        );
        check_balanced_within(name, &input, p, one.after.zmp_inside_fraction + 0.2, 6.0);
    }
}

#[test]
fn a_held_out_walk_read_without_its_held_markers_balances_in_one_step() {
    // The EVaRT walk (held out) loses its left toe, heel and ankle markers 28, 26 and 13
    // frames before its measured end. Read whole, the left foot "landed" on a heel marker
    // held mid-swing, its hip yaw went to its limit to follow, and the filter kept 89.5 %
    // inside with local steps, 47.5 % in one step. Read without those frames (as every
    // command reads it), the default one-step filter brings every frame inside.
    let input = real("c3d/mac_evart.c3d");
    assert_eq!(input.frames.len(), 191);
    check_balanced("mac_evart", &input, BalanceParams::default(), 0.99);
}

#[test]
fn what_the_filter_leaves_outside_on_a_held_out_kata_is_where_a_foot_lands_or_lifts() {
    // CMU 135_02 (held out of all tuning): the default filter brings 83 % of the supported
    // frames inside to 98.6 %. The frames it leaves out are not spread over the stances: they
    // sit within 0.1 s of a foot landing or lifting off, where the polygon changes within a
    // frame and the ZMP, smoothed over 40 ms, cannot follow (see BENCHMARKS.md).
    let input = real("c3d/cmu_135_02_first20s.c3d");
    let (_, r) = balance(model(), &input, &BalanceParams::default(), &|_, _| {}).unwrap();
    let (a, b) = (&r.after, &r.before);
    println!(
        "135_02: outside before {:?}, after {:?}; thrown out {:?}",
        b.outside, a.outside, r.thrown_out
    );
    for s in [a, b] {
        let outside = s
            .per_frame
            .iter()
            .filter(|z| z.outside_m.is_some_and(|d| d > 0.0));
        assert_eq!(outside.count(), s.outside.frames);
        let inside = s.supported_frames - s.outside.frames;
        assert!((inside as f64 / s.supported_frames as f64 - s.zmp_inside_fraction).abs() < 1e-12);
        assert_eq!(
            s.outside.frames,
            s.outside.near_contact_change
                + s.outside.mid_stance_just_out
                + s.outside.mid_stance_far
        );
    }
    assert!(a.outside.frames > 0 && a.zmp_inside_fraction > 0.98);
    assert!(
        a.outside.near_contact_change as f64 >= 0.9 * a.outside.frames as f64,
        "{:?}",
        a.outside
    );
    // Not by chance: far fewer of all the supported frames are that close to a change.
    assert!(
        2 * a.outside.supported_near_contact_change < a.supported_frames,
        "{:?}",
        a.outside
    );
    // The input had a hundred frames out in mid-stance, the filter not a tenth of them.
    let mid = |s: &odori::synthesis::balance::BalanceStats| {
        s.outside.mid_stance_just_out + s.outside.mid_stance_far
    };
    assert!(mid(b) >= 100 && 10 * mid(a) <= mid(b), "{:?}", b.outside);
    assert!(r.thrown_out.worst_m <= a.worst_outside_m && r.thrown_out.frames <= a.outside.frames);
}

#[test]
fn the_unfiltered_figures_are_the_filters_own_before() {
    // What `balance --physics` reports per frame when it hands the input over is what the
    // filter measures of its input (mac_walk1: held out, 151 frames).
    let input = real("c3d/mac_walk1.c3d");
    let p = BalanceParams::default();
    let (_, r) = balance(model(), &input, &p, &|_, _| {}).unwrap();
    let (s, contacts) = odori::synthesis::stats::unfiltered(model(), &input, &p).unwrap();
    assert_eq!(contacts, r.contacts);
    assert_eq!(s.per_frame, r.before.per_frame);
    assert_eq!(s.outside, r.before.outside);
    assert!(s.outside.frames > 100, "{:?}", s.outside);
}

#[test]
fn balance_filter_on_a_composed_dance() {
    let m = dance("P6 P10 P6 P11", ArmBlend::MinJerk).motion;
    check_balanced("P6 P10 P6 P11", &m, BalanceParams::default(), 0.99);
}

#[test]
fn balance_filter_on_a_composed_dance_of_six_joins() {
    // Six joins of the real library, seams included (the issue's "composed dance of ≥ 6
    // joins"); where aiming 1 cm inside leaves frames outside the filter aims again at 2 and
    // 0.5 cm and keeps the best answer.
    let m = dance("P6 P10 P11 P6 P10 P11 P6", ArmBlend::MinJerk).motion;
    check_balanced(
        "P6 P10 P11 P6 P10 P11 P6",
        &m,
        BalanceParams::default(),
        0.99,
    );
}

#[test]
fn balance_filter_never_returns_worse_than_it_got() {
    // The pirouette turns in relevé on one foot, with the ankles near their limits: the
    // waist alone cannot bring its ZMP inside (see BENCHMARKS.md), but the answer is never
    // worse than the input.
    let m = real("cmu_05_02_pirouette.bvh");
    let (out, r) = balance(model(), &m, &BalanceParams::default(), &|_, _| {}).unwrap();
    println!(
        "05_02: inside {:.4} → {:.4}, worst {:.1} → {:.1} mm",
        r.before.zmp_inside_fraction,
        r.after.zmp_inside_fraction,
        1000.0 * r.before.worst_outside_m,
        1000.0 * r.after.worst_outside_m
    );
    assert!(r.after.zmp_inside_fraction >= r.before.zmp_inside_fraction);
    // The filter used to push this one's worst frame from 0.43 m to 12.5 m outside.
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
    assert!(
        r.after.foot_slip_max_m < 0.003,
        "feet slid {}",
        r.after.foot_slip_max_m
    );
    assert_eq!(out.len(), m.len());
}

/// A YAML number (`1` reads as an integer, `1.5` as a real).
fn num(v: &yaml_rust2::Yaml) -> f64 {
    v.as_f64()
        .or(v.as_i64().map(|i| i as f64))
        .expect("a number")
}

#[test]
fn choreonoid_seq_reads_back_as_yaml_with_its_components() {
    use yaml_rust2::YamlLoader;
    let c = dance("P0 P6", ArmBlend::MinJerk);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("seq");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("dance.seq");
    odori::pipeline::write_motion(model(), &c.motion, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let doc = &YamlLoader::load_from_str(&text).unwrap()[0];
    assert_eq!(doc["type"].as_str(), Some("CompositeSeq"));
    assert_eq!(doc["content"].as_str(), Some("BodyMotion"));
    assert_eq!(doc["formatVersion"].as_i64(), Some(2));
    assert_eq!(doc["numFrames"].as_i64(), Some(c.motion.len() as i64));
    let comps = doc["components"].as_vec().unwrap();
    let find = |content: &str| {
        comps
            .iter()
            .find(|x| x["content"].as_str() == Some(content))
            .unwrap()
    };
    let link = find("LinkPosition");
    assert_eq!(link["SE3Format"].as_str(), Some("XYZQWQXQYQZ"));
    let frames = link["frames"].as_vec().unwrap();
    assert_eq!(frames.len(), c.motion.len());
    let f = 17;
    let row: Vec<f64> = frames[f][0].as_vec().unwrap().iter().map(num).collect();
    let p = &c.motion.frames[f];
    assert_eq!(row[0] as f32, p.root_position.x);
    assert_eq!(row[2] as f32, p.root_position.z);
    assert_eq!(row[3] as f32, p.root_orientation.w, "quaternion W first");
    let joints = find("JointDisplacement");
    assert_eq!(joints["numParts"].as_i64(), Some(31));
    let q: Vec<f64> = joints["frames"][f]
        .as_vec()
        .unwrap()
        .iter()
        .map(num)
        .collect();
    assert_eq!(q.len(), 31);
    for (a, b) in q.iter().zip(&p.angles) {
        assert_eq!(*a as f32, *b);
    }
    let zmp = find("ZMP");
    assert_eq!(zmp["type"].as_str(), Some("Vector3Seq"));
    assert_eq!(zmp["frames"].as_vec().unwrap().len(), c.motion.len());
    // The robot it is for lies beside it, so Choreonoid loads the two together.
    let body = std::fs::read_to_string(dir.join("humanoid31.body")).unwrap();
    check_body(&body);
}

/// A Choreonoid body file describes the glTF model's own body: its links in order, their
/// parents, joint ids (the `.seq` columns), axes, limits, masses, centres of mass,
/// inertias, and a shape wherever the glTF has a mesh.
fn check_body(text: &str) {
    use yaml_rust2::YamlLoader;
    let m = model();
    let doc = &YamlLoader::load_from_str(text).unwrap()[0];
    assert_eq!(doc["format"].as_str(), Some("ChoreonoidBody"));
    assert_eq!(doc["format_version"].as_f64(), Some(2.0));
    assert_eq!(doc["angle_unit"].as_str(), Some("radian"));
    assert_eq!(doc["root_link"].as_str(), Some(m.links[0].name.as_str()));
    let links = doc["links"].as_vec().unwrap();
    assert_eq!(links.len(), m.links.len());
    let v3 = |y: &yaml_rust2::Yaml| -> Vec3 {
        let v: Vec<f32> = y.as_vec().unwrap().iter().map(|x| num(x) as f32).collect();
        assert_eq!(v.len(), 3);
        Vec3::new(v[0], v[1], v[2])
    };
    let mut ids = Vec::new();
    for (y, l) in links.iter().zip(&m.links) {
        assert_eq!(y["name"].as_str(), Some(l.name.as_str()));
        assert_eq!(
            y["parent"].as_str(),
            l.parent.map(|p| m.links[p].name.as_str())
        );
        assert_eq!(v3(&y["translation"]), l.offset, "{}", l.name);
        assert_eq!(num(&y["mass"]) as f32, l.mass, "{}", l.name);
        assert_eq!(v3(&y["center_of_mass"]), l.com, "{}", l.name);
        let i: Vec<f32> = y["inertia"]
            .as_vec()
            .unwrap()
            .iter()
            .map(|x| num(x) as f32)
            .collect();
        assert_eq!([i[0], i[4], i[8]], l.inertia.to_array(), "{}", l.name);
        assert_eq!(
            y["elements"].as_vec().is_some(),
            l.mesh.is_some(),
            "{}: a shape where the glTF has a mesh",
            l.name
        );
        match l.joint.map(|j| &m.joints[j]) {
            None => assert_eq!(y["joint_type"].as_str(), Some("free")),
            Some(j) => {
                assert_eq!(y["joint_type"].as_str(), Some("revolute"));
                assert_eq!(v3(&y["joint_axis"]), j.axis, "{}", j.name);
                let r: Vec<f32> = y["joint_range"]
                    .as_vec()
                    .unwrap()
                    .iter()
                    .map(|x| num(x) as f32)
                    .collect();
                assert_eq!(r, [j.lower, j.upper], "{}", j.name);
                ids.push(y["joint_id"].as_i64().unwrap() as usize);
                assert_eq!(ids.last(), Some(&j.index));
            }
        }
    }
    ids.sort();
    assert_eq!(ids, (0..31).collect::<Vec<_>>());
    assert_eq!(doc["foot_links"].as_vec().unwrap().len(), 2);
}

#[test]
fn the_committed_choreonoid_body_is_the_model() {
    let committed = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/humanoid31.body"),
    )
    .expect("models/humanoid31.body (written by `odori model --out models`)");
    check_body(&committed);
    assert_eq!(
        committed,
        odori::humanoid::body_file::to_body(model()),
        "models/humanoid31.body is stale: run `odori model --out models`"
    );
}

#[test]
fn gltf_animation_opens_and_passes_the_khronos_validator() {
    let c = dance("P0 P6", ArmBlend::MinJerk);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("glb");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("dance.glb");
    odori::pipeline::write_motion(model(), &c.motion, &path).unwrap();
    let g = gltf::Gltf::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let anim = g.animations().next().expect("an animation");
    assert_eq!(
        anim.channels().count(),
        2 + 31,
        "waist translation + rotation + 31 joints"
    );
    let ch = anim.channels().next().unwrap();
    let reader = ch.reader(|_| g.blob.as_deref());
    let times: Vec<f32> = reader.read_inputs().unwrap().collect();
    assert_eq!(times.len(), c.motion.len());
    assert!(
        (times[times.len() - 1] - (c.motion.len() - 1) as f32 / c.motion.frame_rate).abs() < 1e-4
    );
    let tool = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/gltf-validator");
    let out = std::process::Command::new("node")
        .arg(tool.join("validate.mjs"))
        .arg(&path)
        .output()
        .expect("node runs (scripts/setup-debian.sh installs it)");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    assert_eq!(report["errors"], 0, "{report:#}");
    assert_eq!(report["warnings"], 0, "{report:#}");
}

#[test]
fn flat_feet_lays_a_nearly_level_planted_foot_level_as_well_as_a_heel_up_one() {
    // Standing on both feet, the right one tilted 3° about its ankle (toes down, then heels
    // down): a robot's sole standing so holds the floor on one edge and rocks. `--flat-feet`
    // lays it level; by default the filter keeps the captured foot.
    let m = model();
    let feet = Feet::new(m).unwrap();
    for tilt in [0.05f32, -0.05] {
        // Knees a little bent, as people stand (a straight leg cannot reach a lower heel).
        let mut pose = odori::humanoid::Pose::rest();
        for (j, v) in [
            ("left_hip_pitch", -0.15f32),
            ("left_knee_pitch", 0.3),
            ("left_ankle_pitch", -0.15),
            ("right_hip_pitch", -0.15),
            ("right_knee_pitch", 0.3),
            ("right_ankle_pitch", -0.15 + tilt),
        ] {
            pose.angles[m.joint_index(j).unwrap()] = v;
        }
        pose.root_position.z -= 0.805 * (1.0 - 0.15f32.cos());
        let input = Motion {
            name: "tilted foot".into(),
            frame_rate: 100.0,
            frames: vec![pose; 150],
        };
        let tilt_of = |motion: &Motion, f: usize| {
            let t = m.fk(&motion.frames[f]).unwrap();
            let up = feet.pose(&t, Side::Right).transform_vector3(Vec3::Z);
            up.z.clamp(-1.0, 1.0).acos().to_degrees()
        };
        assert!(tilt_of(&input, 75) > 2.5);
        let flat = BalanceParams {
            flat_feet: true,
            ..BalanceParams::default()
        };
        let (out, report) = balance(m, &input, &flat, &|_, _| {}).unwrap();
        assert!(
            report.flat_support.frames[1] > 100,
            "{:?}",
            report.flat_support
        );
        let after = tilt_of(&out, 75);
        assert!(after < 0.5, "ankle {tilt}: still tilted {after:.2}°");
        let (kept, _) = balance(m, &input, &BalanceParams::default(), &|_, _| {}).unwrap();
        assert!(tilt_of(&kept, 75) > 2.5);
    }
}

#[test]
fn a_treadmill_walk_comes_off_its_belt_with_its_standing_feet_still() {
    // The Vicon treadmill gait (real): seen from the lab the standing foot slides back with
    // the belt; carried along the belt's velocity, the walk is an overground one.
    let m = model();
    let motion = odori::pipeline::load_motion(m, &data("treadmill_events.c3d"), None)
        .unwrap()
        .motion;
    let belt = odori::synthesis::belt::belt_velocity(m, &motion)
        .unwrap()
        .expect("a moving floor");
    println!("belt {belt:?} ({:.3} m/s)", belt.length());
    assert!((0.5..2.0).contains(&belt.length()), "{belt:?}");
    let off = odori::synthesis::belt::off_the_belt(&motion, belt);
    // No belt is left: the same estimate on the carried walk finds the floor still.
    assert_eq!(
        odori::synthesis::belt::belt_velocity(m, &off).unwrap(),
        None
    );
    // A motion whose floor stands (the hops) has no belt.
    let hops = odori::pipeline::load_motion(m, &data("01_01.bvh"), None)
        .unwrap()
        .motion;
    assert_eq!(
        odori::synthesis::belt::belt_velocity(m, &hops).unwrap(),
        None
    );
    // The same walk on a belt 0.4 m/s faster along x is found so.
    let faster =
        odori::synthesis::belt::off_the_belt(&motion, Vec3::new(-0.4, 0.0, 0.0).truncate());
    let b2 = odori::synthesis::belt::belt_velocity(m, &faster)
        .unwrap()
        .unwrap();
    assert!(
        (b2 - belt - glam::Vec2::new(0.4, 0.0)).length() < 0.05,
        "{b2:?}"
    );
}

#[test]
fn a_kneeling_dancer_stands_on_a_knee_as_well_as_a_foot() {
    // test_mocapbank (real, 30 frames/s) kneels on its right knee from about 4.8 s to 11 s.
    // A support polygon of soles alone put 46 % of its frames outside; with the knee on the
    // floor in the polygon the input itself is mostly balanced, as a person kneeling is.
    let m = real("test_mocapbank.bvh");
    let (_, r) = balance(model(), &m, &BalanceParams::default(), &|_, _| {}).unwrap();
    println!(
        "test_mocapbank: other supports {:?}; inside {:.4} → {:.4}",
        r.other_supports, r.before.zmp_inside_fraction, r.after.zmp_inside_fraction
    );
    let knee = r.other_supports.get("right knee").copied().unwrap_or(0);
    assert!(knee > 100, "{:?}", r.other_supports);
    assert!(
        !r.other_supports.contains_key("left knee"),
        "{:?}",
        r.other_supports
    );
    assert!(
        r.before.zmp_inside_fraction > 0.8,
        "{}",
        r.before.zmp_inside_fraction
    );
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
    // The hops never kneel.
    let (_, hops) = balance(
        model(),
        &real("01_01.bvh"),
        &BalanceParams::default(),
        &|_, _| {},
    )
    .unwrap();
    assert!(hops.other_supports.is_empty(), "{:?}", hops.other_supports);
}

#[test]
fn the_balance_overlay_draws_the_kneeling_knee_inside_the_support_polygon() {
    // `render --overlay balance` draws the polygons of `support_polygons`: a kneeling frame
    // of test_mocapbank (the right knee on the floor at 8 s) must show the knee inside it,
    // as the filter counts it.
    let m = real("test_mocapbank.bvh");
    let p = BalanceParams::default();
    let contacts = odori::synthesis::balance::filter_contacts(model(), &m, &p).unwrap();
    let polygons = odori::synthesis::balance::support_polygons(model(), &m, &contacts, &p).unwrap();
    let knee = model().link_index("right_knee_pitch").unwrap();
    let f = (8.0 * m.frame_rate) as usize;
    let at = model().fk(&m.frames[f]).unwrap().origin(knee);
    assert!(at.z < 0.06, "frame {f}: the knee is {:.3} m up", at.z);
    let q = polygons[f].as_ref().expect("a support polygon");
    let d = q.signed_distance(glam::DVec2::new(at.x as f64, at.y as f64));
    assert!(
        d <= 1e-9,
        "frame {f}: the knee is {d:.3} m outside the drawn polygon"
    );
}

#[test]
fn the_report_says_where_a_raised_heel_leaves_the_zmp_without_support() {
    // CMU 05_02's pirouette turns on the ball of the foot: the whole sole, as the filter's
    // polygon counts it, holds the ZMP in about a third of the supported frames, the sole
    // corners that touch the floor in about half as many. A report on the whole soles only
    // said a robot copying the relevé could stand where its heel is in the air.
    let (_, r) = balance(
        model(),
        &real("cmu_05_02_pirouette.bvh"),
        &BalanceParams::default(),
        &|_, _| {},
    )
    .unwrap();
    for s in [&r.before, &r.after] {
        println!(
            "pirouette: whole soles {:.2}%, touching corners {:.2}% (worst {:.0} → {:.0} mm)",
            100.0 * s.zmp_inside_fraction,
            100.0 * s.zmp_inside_touching_fraction,
            1000.0 * s.worst_outside_m,
            1000.0 * s.worst_outside_touching_m
        );
        // What touches is part of the sole: never more inside, never less far outside.
        assert!(s.zmp_inside_touching_fraction <= s.zmp_inside_fraction);
        assert!(s.worst_outside_touching_m >= s.worst_outside_m);
    }
    assert!(
        r.before.zmp_inside_touching_fraction < r.before.zmp_inside_fraction - 0.1,
        "{} vs {}",
        r.before.zmp_inside_touching_fraction,
        r.before.zmp_inside_fraction
    );
}

#[test]
fn flat_feet_lays_a_foot_flat_after_it_lands_not_in_the_frame_it_lands() {
    // The right foot comes down tilted 3° and stands so: laid flat in its first frame on
    // the floor, its ankle turned 3° in one frame (a robot's ankle cannot; the ZMP of such a
    // step is metres out). It is laid flat over the first 0.25 s on the floor instead.
    let m = model();
    let feet = Feet::new(m).unwrap();
    let stand = |tilt: f32, lift: bool| {
        let mut pose = odori::humanoid::Pose::rest();
        for (j, v) in [
            ("left_hip_pitch", -0.15f32),
            ("left_knee_pitch", 0.3),
            ("left_ankle_pitch", -0.15),
            ("right_hip_pitch", if lift { -0.6 } else { -0.15 }),
            ("right_knee_pitch", if lift { 1.2 } else { 0.3 }),
            ("right_ankle_pitch", -0.15 + tilt),
        ] {
            pose.angles[m.joint_index(j).unwrap()] = v;
        }
        pose.root_position.z -= 0.805 * (1.0 - 0.15f32.cos());
        pose
    };
    let mut frames = vec![stand(0.05, true); 40];
    frames.extend(vec![stand(0.05, false); 110]);
    let input = Motion {
        name: "a tilted landing".into(),
        frame_rate: 100.0,
        frames,
    };
    let tilt_of = |motion: &Motion, f: usize| {
        let t = m.fk(&motion.frames[f]).unwrap();
        let up = feet.pose(&t, Side::Right).transform_vector3(Vec3::Z);
        up.z.clamp(-1.0, 1.0).acos().to_degrees()
    };
    let flat = BalanceParams {
        flat_feet: true,
        ..BalanceParams::default()
    };
    let (out, report) = balance(m, &input, &flat, &|_, _| {}).unwrap();
    let planted = odori::synthesis::balance::filter_contacts(m, &input, &flat).unwrap();
    let landed = (0..input.len()).find(|&f| planted[f].right).unwrap();
    println!(
        "landed at frame {landed}: tilt {:.2}° (input {:.2}°), 0.3 s later {:.2}°; flat {:?}",
        tilt_of(&out, landed),
        tilt_of(&input, landed),
        tilt_of(&out, landed + 30),
        report.flat_support
    );
    assert!(tilt_of(&input, landed) > 2.5);
    assert!(
        (tilt_of(&out, landed) - tilt_of(&input, landed)).abs() < 0.5,
        "laid flat in the frame it landed"
    );
    assert!(tilt_of(&out, landed + 30) < 0.5);
    for f in landed..input.len() - 1 {
        let step = (tilt_of(&out, f + 1) - tilt_of(&out, f)).abs();
        assert!(
            step < 0.5,
            "frame {f}: the foot turned {step:.2}° in one frame"
        );
    }
}
