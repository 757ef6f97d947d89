//! The tracking search (`odori simulate --track`): what it hands over replays on the robot
//! as the search saw it, and where every sample of a window falls it goes back rather than
//! stop. Both on a held-out walk (Motion Analysis' EVaRT sample, never tuned on).

use odori::humanoid::{Model, Motion};
use odori::simulation::track::{track, track_from, Resume, TrackParams, TrackReport};
use odori::simulation::{simulate, simulate_pressed, SimParams, SimReport};
use std::sync::OnceLock;

use crate::common;
use common::{real, real_whole};

/// The tracking search (`odori simulate --track`) on a held-out walk (Motion Analysis'
/// EVaRT sample, never tuned on): the corrected motion stands longer than the input, the
/// arms and neck are the input's, and the motion written as CSV and read back replays on
/// the robot to the same frames as the search saw, from the start the search reports.
#[test]
fn tracking_keeps_a_held_out_walk_up_longer_and_its_file_replays_it_exactly() {
    let model = Model::builtin().unwrap();
    // The take as read before its unmeasured end was cut (all 243 frames): this scenario
    // was built on that retargeting; the cut take's figures are in BENCHMARKS.md.
    let mut input = real_whole(&model, "tests/data/c3d/mac_evart.c3d");
    // The first 1.6 s: the input falls at 1.10 s.
    input.frames.truncate((1.6 * input.frame_rate) as usize);
    let sim = SimParams {
        after_fall_s: 0.0,
        ..SimParams::default()
    };
    let tp = TrackParams {
        samples: 8,
        beam: 3,
        ..TrackParams::default()
    };
    let (tracked, report) = track(&model, &input, &sim, &tp, &|_, _| {}).unwrap();
    let (_, before) = simulate(&model, &input, &sim, &|_, _| {}).unwrap();
    let fell_at =
        |r: &odori::simulation::SimReport| r.fall.as_ref().map_or(r.duration_s, |f| f.time_s);
    println!(
        "mac_evart's first 1.6 s: the input fell at {:.2} s, tracked stood {:.2} s",
        fell_at(&before),
        report.tracked_stood_s
    );
    assert!(before.fell, "the input should fall within 1.6 s");
    assert_eq!(report.input_stood_s, fell_at(&before));
    assert!(!report.kept_input, "{report:?}");
    assert!(
        report.tracked_stood_s > report.input_stood_s + 0.2,
        "tracked {:.2} s, input {:.2} s",
        report.tracked_stood_s,
        report.input_stood_s
    );
    // Only the legs and the trunk are searched.
    for (a, b) in tracked.frames.iter().zip(&input.frames) {
        assert_eq!(a.root_position, b.root_position);
        for (j, joint) in model.joints.iter().enumerate() {
            let searched = searched(&joint.name);
            if !searched {
                assert_eq!(a.angles[j], b.angles[j], "{}", joint.name);
            }
        }
    }
    // Written and read back, replayed from the reported start: the same robot.
    let dir = tempfile_dir("track");
    let path = dir.join("tracked.csv");
    odori::pipeline::write_motion(&model, &tracked, &path).unwrap();
    let read = odori::pipeline::load_motion(&model, &path, None)
        .unwrap()
        .motion;
    let replay = SimParams {
        start: Some((report.start_frame, report.floor_m as f32)),
        ..sim
    };
    let (a, ra) = simulate(&model, &tracked, &replay, &|_, _| {}).unwrap();
    let (b, rb) = simulate(&model, &read, &replay, &|_, _| {}).unwrap();
    assert_eq!(fell_at(&ra), report.tracked_stood_s);
    assert_eq!(fell_at(&rb), report.tracked_stood_s);
    // The replay from scratch is the search's own robot: it stands as long, to within the
    // window the search stopped in.
    assert!(
        (report.tracked_stood_s - report.searched_to_s).abs()
            <= tp.window_s + 2.0 / input.frame_rate as f64,
        "replayed {:.3} s, searched to {:.3} s",
        report.tracked_stood_s,
        report.searched_to_s
    );
    assert_eq!(a.frames.len(), b.frames.len());
    for (x, y) in a.frames.iter().zip(&b.frames) {
        assert!((x.root_position - y.root_position).length() < 1e-4);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The joints the search moves (the legs and the trunk); the rest are the input's.
fn searched(joint: &str) -> bool {
    ["hip", "knee", "ankle", "chest"]
        .iter()
        .any(|k| joint.contains(k))
}

fn tempfile_dir(test: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("odori-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The EVaRT walk's first 1.6 s (held out), its length, the judge, and a search too narrow
/// for it (4 samples, 2 states kept, judged where each window ends, never going back):
/// the case the going-back and going-on tests start from.
fn narrow_search_of_the_evart_walk(model: &Model) -> (Motion, f64, SimParams, TrackParams) {
    // The take as read before its unmeasured end was cut (all 243 frames): this scenario
    // was built on that retargeting; the cut take's figures are in BENCHMARKS.md.
    let mut input = real_whole(model, "tests/data/c3d/mac_evart.c3d");
    input.frames.truncate((1.6 * input.frame_rate) as usize);
    let end = input.frames.len() as f64 / input.frame_rate as f64;
    let sim = SimParams {
        after_fall_s: 0.0,
        ..SimParams::default()
    };
    let narrow = TrackParams {
        samples: 4,
        beam: 2,
        lookahead: 0,
        backtracks: 0,
        ..TrackParams::default()
    };
    (input, end, sim, narrow)
}

/// The narrow search's file and report, searched once for the three tests that start from
/// it (it is deterministic: the going-on test checks its frames are kept bit for bit).
fn stopped_narrow_search(model: &Model) -> &'static (Motion, TrackReport) {
    static STOPPED: OnceLock<(Motion, TrackReport)> = OnceLock::new();
    STOPPED.get_or_init(|| {
        let (input, _, sim, narrow) = narrow_search_of_the_evart_walk(model);
        track(model, &input, &sim, &narrow, &|_, _| {}).unwrap()
    })
}

/// A search too narrow for the walk (4 samples, 2 states kept, judged where each window
/// ends) stops where every sample falls; going back two windows and more, sampling wider,
/// it gets through the same motion to the end, and the file it hands over stands there
/// when replayed from scratch. Failed before backtracking: the search stopped at 1.22 s.
#[test]
fn a_stuck_search_goes_back_and_gets_through_a_held_out_walk() {
    let model = Model::builtin().unwrap();
    let (input, end, sim, narrow) = narrow_search_of_the_evart_walk(&model);
    let (_, stopped) = stopped_narrow_search(&model);
    let going_back = TrackParams {
        backtracks: 6,
        ..narrow
    };
    let (tracked, through) = track(&model, &input, &sim, &going_back, &|_, _| {}).unwrap();
    println!(
        "without going back: stuck at {:?}, replay stood {:.2} s; going back {} times: stuck at {:?}, replay stood {:.2} s of {end:.2}",
        stopped.stuck_at_s,
        stopped.tracked_stood_s,
        through.backtracked,
        through.stuck_at_s,
        through.tracked_stood_s
    );
    assert!(
        stopped.stuck_at_s.is_some_and(|s| s < end - 0.2),
        "{stopped:?}"
    );
    assert_eq!(stopped.backtracked, 0);
    assert!(through.backtracked > 0);
    assert_eq!(through.stuck_at_s, None, "{through:?}");
    assert!(!through.kept_input);
    assert_eq!(through.tracked_stood_s, end);
    let replay = SimParams {
        start: Some((through.start_frame, through.floor_m as f32)),
        ..sim
    };
    let (_, r) = simulate(&model, &tracked, &replay, &|_, _| {}).unwrap();
    assert!(r.fall.is_none(), "{:?}", r.fall);
    // The file that got through is a floor for a search going on from it: a search of
    // one sample a window (the offsets carried on, fading), gone on from it at 0.4 s,
    // gets stuck, and the file it hands over is the one it went on from, not its own.
    // Failed before the earlier file was a floor: its own file, which falls, was handed
    // over.
    let resume = Resume {
        tracked: &tracked,
        at_s: 0.4,
    };
    let carried = TrackParams {
        samples: 1,
        beam: 1,
        ..narrow
    };
    let (again, worse) =
        track_from(&model, &input, &sim, &carried, Some(resume), &|_, _| {}).unwrap();
    println!(
        "gone on from it with one sample at 0.4 s: stuck at {:?}, its own file stood {:.2} s, the earlier {:?}",
        worse.stuck_at_s, worse.tracked_stood_s, worse.earlier_stood_s
    );
    assert!(worse.stuck_at_s.is_some(), "{worse:?}");
    assert_eq!(worse.earlier_stood_s, Some(end));
    assert!(worse.tracked_stood_s < end, "{worse:?}");
    assert!(worse.kept_earlier && !worse.kept_input, "{worse:?}");
    assert_eq!(again.frames.len(), tracked.frames.len());
    for (f, (x, y)) in again.frames.iter().zip(&tracked.frames).enumerate() {
        assert_eq!(x.angles, y.angles, "frame {f}");
    }
}

/// A search stopped part way need not start again: going on from its file at 0.8 s, the
/// frames up to there are the earlier file's exactly, the search gets past where the
/// earlier one stopped, and the file replayed from scratch stands to the end. A file of
/// another motion, or a time after the earlier file's robot fell, is refused.
#[test]
fn a_search_goes_on_from_an_earlier_searchs_file_where_it_is_told() {
    let model = Model::builtin().unwrap();
    let (input, end, sim, narrow) = narrow_search_of_the_evart_walk(&model);
    let (earlier, stopped) = stopped_narrow_search(&model);
    assert!(stopped.stuck_at_s.is_some_and(|s| s < end - 0.2));
    // Written and read back, as `--track-resume` reads it.
    let dir = tempfile_dir("resume");
    let path = dir.join("earlier.csv");
    odori::pipeline::write_motion(&model, earlier, &path).unwrap();
    let earlier = odori::pipeline::load_motion(&model, &path, None)
        .unwrap()
        .motion;
    let _ = std::fs::remove_dir_all(&dir);
    let on = TrackParams {
        backtracks: 6,
        ..narrow
    };
    let go_on = |m: &odori::humanoid::Motion, at_s: f64| {
        let resume = Resume { tracked: m, at_s };
        track_from(&model, &input, &sim, &on, Some(resume), &|_, _| {})
    };
    let (tracked, report) = go_on(&earlier, 0.8).unwrap();
    let at = report.resumed_at_s.expect("resumed");
    println!(
        "the earlier search stopped at {:?}; went on from {at:.3} s, went back {} times, stuck at {:?}, replay stood {:.2} s of {end:.2}",
        stopped.stuck_at_s, report.backtracked, report.stuck_at_s, report.tracked_stood_s
    );
    assert!((at - 0.8).abs() <= on.window_s, "{at}");
    let kept = (at * input.frame_rate as f64).round() as usize;
    for f in 0..=kept {
        assert_eq!(
            tracked.frames[f].angles, earlier.frames[f].angles,
            "frame {f}"
        );
    }
    assert!(
        tracked.frames[kept + 5..]
            .iter()
            .zip(&earlier.frames[kept + 5..])
            .any(|(a, b)| a.angles != b.angles),
        "the search went on with offsets of its own"
    );
    assert_eq!(report.stuck_at_s, None, "{report:?}");
    assert_eq!(report.tracked_stood_s, end);
    let replay = SimParams {
        start: Some((report.start_frame, report.floor_m as f32)),
        ..sim
    };
    let (_, r) = simulate(&model, &tracked, &replay, &|_, _| {}).unwrap();
    assert!(r.fall.is_none(), "{:?}", r.fall);
    // Refused: past where the earlier file's robot fell, and a file of another motion.
    let late = go_on(&earlier, end - 0.05).unwrap_err();
    assert!(late.to_string().contains("falls at"), "{late}");
    let mut other = earlier.clone();
    other.frames[10].root_position.x += 0.1;
    let wrong = go_on(&other, 0.8).unwrap_err();
    assert!(wrong.to_string().contains("frame 10"), "{wrong}");
}

/// Gone on from 0.15 s before where the earlier search stopped, going back reaches into
/// the kept part (to 0.72 s, before the 1.02 s it went on from) and the search then gets
/// past where it first got stuck: the file handed over replays as far as the search got,
/// and its offsets move from knot to knot past the kept part. Failed before the states
/// kept on the way through the kept part carried their knots: the search got to 1.52 s
/// and its file fell at 1.28 s (and a resumed search of CMU 85_02 reached its end and
/// handed over a file that fell at 5.09 s).
#[test]
fn going_back_into_the_kept_part_keeps_its_offsets() {
    let model = Model::builtin().unwrap();
    let (input, end, sim, narrow) = narrow_search_of_the_evart_walk(&model);
    let (earlier, stopped) = stopped_narrow_search(&model);
    let stuck = stopped.stuck_at_s.unwrap();
    let on = TrackParams {
        backtracks: 6,
        ..narrow
    };
    let resume = Resume {
        tracked: earlier,
        at_s: stuck - 0.15,
    };
    let (tracked, report) =
        track_from(&model, &input, &sim, &on, Some(resume), &|_, _| {}).unwrap();
    println!("{report:?}");
    let resumed = report.resumed_at_s.unwrap();
    assert!(
        report.went_back_to_s.is_some_and(|s| s < resumed),
        "it went back into the kept part: {report:?}"
    );
    assert!(
        report.searched_to_s > stuck + on.window_s / 2.0,
        "it got past where the earlier search stopped: {report:?}"
    );
    // Past the kept part the offsets move from knot to knot (lost knots held the last one).
    let w = (on.window_s * input.frame_rate as f64).round() as usize;
    let from = (report.resumed_at_s.unwrap() * input.frame_rate as f64).round() as usize;
    let offset = |f: usize| -> Vec<f32> {
        tracked.frames[f]
            .angles
            .iter()
            .zip(&input.frames[f].angles)
            .map(|(a, b)| a - b)
            .collect()
    };
    assert_ne!(
        offset(from + w),
        offset(from + 3 * w),
        "offsets held past frame {from}"
    );
    let replay = SimParams {
        start: Some((report.start_frame, report.floor_m as f32)),
        ..sim
    };
    let (_, r) = simulate(&model, &tracked, &replay, &|_, _| {}).unwrap();
    let stood = r.fall.as_ref().map_or(r.duration_s, |f| f.time_s);
    assert!(
        (stood - report.searched_to_s).abs() <= on.window_s + 2.0 / input.frame_rate as f64,
        "replayed {stood:.3} s, searched to {:.3} s of {end:.2}",
        report.searched_to_s
    );
}

/// The proof for CMU 85_02 (held out: a dance that crouches while it spins), the file
/// whose search took longest to get through: the motion `balance --physics` hands over
/// falls on the robot at 1.65 s, and the search's file in the repository
/// (`tests/data/tracked/`, made by the commands its README gives) is that motion with
/// offsets on the legs and trunk alone, and stands all 6.75 s, replayed from the start
/// frame and floor its search reported. It fails where the simulation, the model or the
/// physics filter changes what the robot does: then the search is to be run again.
/// Searched holding the dancer's spot (`--track-spot 0.1`), the robot's waist stays within
/// 0.75 m of the dancer's (0.57 m when measured; the file searched at the default went
/// 1.31 m off).
#[test]
fn the_searched_file_of_a_held_out_dance_stands_where_its_handed_over_motion_falls() {
    proof_stands(
        "tests/data/c3d/cmu_85_02.c3d",
        "tests/data/tracked/cmu_85_02_tracked.csv",
        (55, 0.008116454),
        6.7,
        Some(0.75),
    );
}

/// The proof for the pirouette (CMU 05_02), the issue's own dance: `balance --physics`
/// hands over leg tasks, which fall at 1.82 s; the search's file stands all 4.93 s of its
/// nearly two turns. Its hand-over goes through the leg-task plan, so a change there that
/// changes what the robot is handed fails here (the change of 2026-12-19 changed this and
/// six other hand-overs, and no test said so). Searched holding the dancer's spot
/// (`--track-spot 0.1`), the robot's waist stays within half a metre of the dancer's
/// (0.34 m when measured; the file searched at the default 0.3 m went 2.99 m off).
#[test]
fn the_searched_file_of_the_pirouette_stands_where_its_handed_over_leg_tasks_fall() {
    proof_stands(
        "tests/data/cmu_05_02_pirouette.bvh",
        "tests/data/tracked/cmu_05_02_pirouette_tracked.csv",
        (39, 0.017299637),
        4.9,
        Some(0.5),
    );
}

/// The proof that the filter's own answer can stand: CMU 131_01 (held out of all tuning)
/// as `odori balance --local-steps` writes it, its ZMP inside in 99.48 % of its supported
/// frames when measured, falls on the robot in its first stride (0.75 s). The search's
/// file (`tests/data/tracked/`, the commands in its README) is that motion with offsets
/// on the legs and trunk alone, and stands all 8.28 s, its waist within 0.69 m of the
/// dancer's when measured.
#[test]
fn the_searched_file_of_a_held_out_walk_the_filter_brings_inside_stands() {
    use odori::synthesis::balance::{balance, BalanceParams};
    let model = Model::builtin().unwrap();
    let input = real(&model, "tests/data/cmu_131_01_walk.bvh");
    let p = BalanceParams {
        local_steps: true,
        ..BalanceParams::default()
    };
    let (handed, r) = balance(&model, &input, &p, &|_, _| {}).unwrap();
    assert!(r.after.zmp_inside_fraction >= 0.99, "{:?}", r.after.outside);
    let proof = "tests/data/tracked/cmu_131_01_local_steps_tracked.csv";
    let tracked = real(&model, proof);
    only_the_searched_joints_differ(&model, proof, &tracked, &handed);
    let after = replayed(&model, &handed, &tracked, proof, (8, -0.010679483), 8.2);
    assert!(after.travel.furthest_m < 1.0, "{:?}", after.travel);
}

/// `handed` and the search's file `tracked` replayed from the search's start frame and
/// floor (the report's start_frame, floor_m; the README of tests/data/tracked/): the
/// handed-over motion falls within 2 s, the file stands at least `stands_s`. What the
/// file's robot did, with where the floor pushed it.
fn replayed(
    model: &Model,
    handed: &Motion,
    tracked: &Motion,
    proof: &str,
    start: (usize, f32),
    stands_s: f64,
) -> SimReport {
    let replay = SimParams {
        start: Some(start),
        after_fall_s: 0.0,
        ..SimParams::default()
    };
    let (_, before) = simulate(model, handed, &replay, &|_, _| {}).unwrap();
    let (_, after, _) = simulate_pressed(model, tracked, &replay, &|_, _| {}).unwrap();
    println!(
        "{proof}: handed over {:?}, tracked {:?} of {:.2} s, feet slipped {:.0} mm, {:?}",
        before.fall.as_ref().map(|f| f.time_s),
        after.fall.as_ref().map(|f| f.time_s),
        after.duration_s,
        1000.0 * after.foot_slip_max_m,
        after.travel
    );
    assert!(
        before.fall.as_ref().is_some_and(|f| f.time_s < 2.0),
        "{proof}: {:?}",
        before.fall
    );
    assert!(after.fall.is_none(), "{proof}: {:?}", after.fall);
    assert!(after.duration_s > stands_s, "{proof}: {}", after.duration_s);
    after
}

/// The file `proof` is `handed` with offsets on the searched joints alone: the waist and
/// every other joint equal.
fn only_the_searched_joints_differ(model: &Model, proof: &str, tracked: &Motion, handed: &Motion) {
    assert_eq!(tracked.frames.len(), handed.frames.len());
    for (f, (t, h)) in tracked.frames.iter().zip(&handed.frames).enumerate() {
        assert!(
            (t.root_position - h.root_position).length() < 1e-4,
            "{proof} frame {f}: the waist is not the handed-over motion's"
        );
        for (j, joint) in model.joints.iter().enumerate() {
            if !searched(&joint.name) {
                assert!(
                    (t.angles[j] - h.angles[j]).abs() < 1e-5,
                    "{proof} frame {f}: {} is not the handed-over motion's",
                    joint.name
                );
            }
        }
    }
}

/// A kept proof holds: the file is the motion `balance --physics` hands over today with
/// offsets on the legs and trunk alone; replayed from its search's start frame and floor,
/// the handed-over motion falls within 2 s and the file stands at least `stands_s`, its
/// waist within `spot_m` of the dancer's throughout where given.
fn proof_stands(
    capture: &str,
    proof: &str,
    start: (usize, f32),
    stands_s: f64,
    spot_m: Option<f64>,
) {
    use odori::simulation::choose::balance_by_physics;
    use odori::synthesis::balance::BalanceParams;
    let model = Model::builtin().unwrap();
    let input = real(&model, capture);
    let sim = SimParams::default();
    let handed = balance_by_physics(&model, &input, &BalanceParams::default(), &sim, &|_| {})
        .unwrap()
        .motion;
    let tracked = real(&model, proof);
    only_the_searched_joints_differ(&model, proof, &tracked, &handed);
    let after = replayed(&model, &handed, &tracked, proof, start, stands_s);
    // Both dances turn over one and a half turns from the search's start, and the robot
    // that stands turns with them (within 5 %; 3 and 4° when measured), not only upright
    // with its feet sliding round.
    let t = after.turn;
    println!(
        "{proof}: turned {:.1}° where the motion turns {:.1}°",
        t.robot_deg, t.motion_deg
    );
    assert!(t.motion_deg.abs() > 540.0, "{proof}: {t:?}");
    assert!(
        (t.robot_deg - t.motion_deg).abs() < 0.05 * t.motion_deg.abs(),
        "{proof}: {t:?}"
    );
    // Where the waist went on the floor: its furthest from the dancer's (0.34 and 0.57 m
    // when measured) is at least the report's end figure (0.15 and 0.21 m), and its path is
    // longer than that.
    let w = after.travel;
    println!("{proof}: {w:?}");
    assert!(w.furthest_m >= after.waist_drift_m - 1e-6, "{proof}: {w:?}");
    assert!(w.robot_path_m > w.furthest_m, "{proof}: {w:?}");
    if let Some(spot) = spot_m {
        assert!(w.furthest_m < spot, "{proof}: {w:?}");
    }
    // What the robot did, against where the floor pushed it (rapier's contact solver, not
    // odori's code): odori's ZMP of the robot's links is the centre of pressure within a
    // centimetre in most frames (3.0 and 5.4 mm median when measured), and the balance
    // filter's 40 ms smoothing is most of its error on a dance.
    let c = after.pressure.as_ref().unwrap();
    println!("{proof}: where the floor pushed: {c:?}");
    assert!(c.frames > 250, "{c:?}");
    assert!(c.zmp_error_median_mm < 10.0, "{c:?}");
    assert!(
        c.smoothed_zmp_error_median_mm > 3.0 * c.zmp_error_median_mm,
        "{c:?}"
    );
    assert!(
        c.cop_inside_bearing_polygon as f64 > 0.9 * c.bearing_supported as f64,
        "{c:?}"
    );
}
