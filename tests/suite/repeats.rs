//! The repeats benchmark, smaller (`odori bench repeats` has the full table): real snippets
//! of seven captures — three the defaults were looked at on, four kept out —
//! repeated, mirrored, stretched ×0.8 and ×1.25 and mixed with distractors from the other
//! files. At the default parameters, on the default body, a repeat must read as a repeat
//! and a distractor must not, on every file, over enough of its frames that the figure
//! means something.

use crate::common;

use odori::analysis::params::AnalysisParams;
use odori::analysis::repeats::{self, Agreement};
use odori::humanoid::{Model, Motion};
use std::path::Path;

fn snippet(model: &Model, file: &str) -> (Motion, [bool; 4]) {
    let loaded = odori::pipeline::load_motion(model, &common::data(file), None).unwrap();
    let rec = odori::pipeline::recorded_effectors(&loaded);
    let s = repeats::busiest_window(model, &loaded.motion, repeats::SNIPPET_S).unwrap();
    (s, rec)
}

#[test]
fn repeats_read_as_repeats_and_distractors_do_not() {
    // On the body `odori analyze` labels by default: the capture's own points where the file
    // has them all (cut from the capture's landmarks and retargeted once, as a real capture
    // is), the humanoid where it does not (the treadmill has no arm markers). The
    // humanoid's figures for every file are in BENCHMARKS.md.
    let model = Model::builtin().unwrap();
    let tuning = ["cmu_05_02_pirouette.bvh", "01_01.bvh", "test_mocapbank.bvh"];
    let held_out = [
        "c3d/mac_evart.c3d",
        "treadmill_events.c3d",
        "cmu_131_01_walk.bvh",
        "c3d/cmu_135_02_first20s.c3d",
    ];
    let files: Vec<&str> = tuning.iter().chain(&held_out).copied().collect();
    let snips: Vec<(Motion, [bool; 4])> = files.iter().map(|f| snippet(&model, f)).collect();
    let tracks: Vec<_> = files.iter().map(|f| landmark_snippet(&model, f)).collect();
    for (k, file) in files.iter().enumerate() {
        let others = (0..tuning.len()).filter(|&j| j != k);
        let p = AnalysisParams::default();
        let s = if odori::analysis::repeats_body::complete(&tracks[k]) {
            let distractors: Vec<_> = others.map(|j| tracks[j].clone()).collect();
            odori::analysis::repeats_body::measure_bodies(&model, &tracks[k], &distractors, &p)
                .unwrap()
                .1
        } else {
            let distractors: Vec<Motion> = others.map(|j| snips[j].0.clone()).collect();
            repeats::measure(&model, &snips[k].0, snips[k].1, &distractors, &p).unwrap()
        };
        eprintln!("{file}: {s:?}");
        let check = |what: &str, a: Option<Agreement>, ok: &dyn Fn(f64) -> bool| {
            let a = a.unwrap_or_else(|| panic!("{file}: no {what} pair"));
            assert!(ok(a.inside), "{file}: {what} agreement {:.2}", a.inside);
            assert!(
                a.inside_share >= 0.5,
                "{file}: {what} scored on only {:.0} % of its frames",
                100.0 * a.inside_share
            );
        };
        check("same", s.same, &|x| x >= 0.9);
        check("mirrored", s.mirrored, &|x| x >= 0.8);
        check("stretched", s.stretched, &|x| x >= 0.7);
        check("different", s.different, &|x| x <= 0.1);
    }
}

#[test]
fn a_mirrored_copy_is_scored_against_the_other_side() {
    // The mirrored piece's left hand is the original's right: scoring the same side
    // instead would see two different movements. Checked by breaking the construction:
    // a "mirrored" piece that is not mirrored must score lower than a true one.
    let model = Model::builtin().unwrap();
    let (s, rec) = snippet(&model, "01_01.bvh");
    let (d, _) = snippet(&model, "cmu_05_02_pirouette.bvh");
    let p = AnalysisParams::default();
    let true_mirror = repeats::measure(&model, &s, rec, std::slice::from_ref(&d), &p)
        .unwrap()
        .mirrored
        .unwrap();
    let mut cap = repeats::build(&model, &s, std::slice::from_ref(&d), repeats::FADE_S).unwrap();
    // Replace the mirrored piece by the unchanged snippet.
    let m = cap
        .pieces
        .iter()
        .find(|x| x.variant == repeats::Variant::Mirrored)
        .copied()
        .unwrap();
    let fade = cap.fade;
    for j in fade..m.len - fade {
        let mut pose = s.frames[j].clone();
        pose.root_position = cap.motion.frames[m.start + j].root_position;
        cap.motion.frames[m.start + j] = pose;
    }
    let lib = odori::analysis::analyze_recorded(&model, &cap.motion, "x", &[], p, rec).unwrap();
    let fake = repeats::score(&lib, &cap).mirrored.unwrap();
    assert!(
        fake.inside < true_mirror.inside - 0.2,
        "unmirrored {:.2} vs mirrored {:.2}",
        fake.inside,
        true_mirror.inside
    );
}

/// The targets on the inside figures.
fn meets_targets(file: &str, s: &repeats::Scores) {
    let inside = |a: Option<Agreement>| a.unwrap().inside;
    assert!(inside(s.same) >= 0.9, "{file}: {s:?}");
    assert!(inside(s.mirrored) >= 0.8, "{file}: {s:?}");
    assert!(inside(s.stretched) >= 0.7, "{file}: {s:?}");
    assert!(inside(s.different) <= 0.1, "{file}: {s:?}");
}

/// A file's busiest snippet as the capture's landmarks.
fn landmark_snippet(model: &Model, file: &str) -> odori::mocap::mapping::LandmarkTrack {
    let loaded = odori::pipeline::load_motion(model, &common::data(file), None).unwrap();
    let r = repeats::busiest_range(model, &loaded.motion, repeats::SNIPPET_S).unwrap();
    let t = loaded.track.unwrap();
    odori::mocap::mapping::LandmarkTrack {
        frames: t.frames[r].to_vec(),
        ..t
    }
}

#[test]
fn on_a_retargeted_capture_the_capture_body_reads_repeats_as_repeats() {
    // The repeats capture built on the capture's landmarks and retargeted once, as a real
    // capture is: the capture's own points must meet the targets (they are the default).
    let model = Model::builtin().unwrap();
    let track = |file: &str| landmark_snippet(&model, file);
    let distractors = [
        track("cmu_05_02_pirouette.bvh"),
        track("test_mocapbank.bvh"),
    ];
    for file in ["01_01.bvh", "c3d/mac_walk1.c3d"] {
        let t = track(file);
        assert!(odori::analysis::repeats_body::complete(&t), "{file}");
        let (humanoid, capture) = odori::analysis::repeats_body::measure_bodies(
            &model,
            &t,
            &distractors,
            &AnalysisParams::default(),
        )
        .unwrap();
        eprintln!("{file}: humanoid {humanoid:?}\n  capture {capture:?}");
        meets_targets(file, &capture);
    }
}

#[test]
fn analyze_labels_the_capture_body_where_the_file_has_one() {
    let body = |input: &Path, extra: &[&str], out: &str| -> String {
        let (lib, _) = common::analyze_cli(input, extra, "body", out);
        format!("{:?}", lib.params.body)
    };
    let hops = common::data("01_01.bvh");
    assert_eq!(body(&hops, &[], "auto.json"), "Capture");
    assert_eq!(body(&hops, &["--body", "humanoid"], "h.json"), "Humanoid");
    // A humanoid motion has no capture of its own: auto falls back, capture is refused.
    let csv = Path::new(env!("CARGO_TARGET_TMPDIR")).join("body/hops.csv");
    let (ok, text) = common::odori(&["convert", hops.to_str().unwrap(), csv.to_str().unwrap()]);
    assert!(ok, "{text}");
    assert_eq!(body(&csv, &[], "csv.json"), "Humanoid");
    let (ok, text) = common::odori(&["analyze", csv.to_str().unwrap(), "--body", "capture"]);
    assert!(
        !ok && text.contains("no capture points of its own"),
        "{text}"
    );
}

#[test]
fn on_the_motions_own_clock_a_slower_repeat_is_cut_as_the_original() {
    // The two held-out files whose stretched copies miss in real time (a fixed σ and
    // rest speed meet a slowed copy elsewhere): CMU 85_02's 8 m/s strokes and NexGen's
    // hand drifting at the rest speed. With `tempo` (the default) the cuts are found on a
    // clock that runs with the body's activity, and every target is met on the capture's
    // own points.
    let model = Model::builtin().unwrap();
    let track = |file: &str| landmark_snippet(&model, file);
    let distractors = [
        track("cmu_05_02_pirouette.bvh"),
        track("01_01.bvh"),
        track("test_mocapbank.bvh"),
    ];
    let tempo = AnalysisParams::default();
    assert!(tempo.tempo, "the motion's clock is the default");
    let inside = |a: Option<Agreement>| a.unwrap().inside;
    for file in ["c3d/cmu_85_02.c3d", "c3d/nexgen_pig_fullbody.c3d"] {
        let t = track(file);
        let (_, capture) =
            odori::analysis::repeats_body::measure_bodies(&model, &t, &distractors, &tempo)
                .unwrap();
        eprintln!("{file} on its own clock: {capture:?}");
        meets_targets(file, &capture);
    }
    // In real time, 85_02's slower copies are cut elsewhere.
    let (_, plain) = odori::analysis::repeats_body::measure_bodies(
        &model,
        &track("c3d/cmu_85_02.c3d"),
        &distractors,
        &AnalysisParams {
            tempo: false,
            ..AnalysisParams::default()
        },
    )
    .unwrap();
    assert!(inside(plain.stretched) < 0.7, "{plain:?}");
}

#[test]
fn the_library_records_which_clock_it_was_cut_on() {
    let hops = common::data("01_01.bvh");
    let run = |extra: &[&str], out: &str| common::analyze_cli(&hops, extra, "clock", out);
    let (clock, _) = run(&[], "clock.json");
    let (real, text) = run(&["--no-tempo"], "real.json");
    assert!(clock.params.tempo && !real.params.tempo);
    // Cut in real time the segments differ: the flag reaches the analysis.
    let count = |l: &odori::analysis::library::Library| {
        l.effectors
            .values()
            .map(|e| e.segments.len())
            .sum::<usize>()
    };
    assert_ne!(count(&clock), count(&real));
    // A library written before the clock existed has no `tempo`: it was cut in real time.
    let old = text.replace("\"tempo\": false,", "");
    assert!(!old.contains("\"tempo\""), "the field is written");
    let lib = odori::analysis::library::Library::from_json(&old, Path::new("old.json")).unwrap();
    assert!(!lib.params.tempo);
}
