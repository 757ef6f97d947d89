//! The analysis engine, step by step on inputs whose answers can be worked out by hand,
//! then on the real files.

use glam::DVec3;
use odori::analysis::apriori::{self, occurrences};
use odori::analysis::associate;
use odori::analysis::cluster::single_linkage;
use odori::analysis::dtw::{distance_matrix, Dtw};
use odori::analysis::frames::{to_body_frames, BodyPoints};
use odori::analysis::params::{AnalysisParams, DtwCost};
use odori::analysis::{segment, smooth};
use std::path::Path;

fn v(x: f64) -> DVec3 {
    DVec3::new(x, 0.0, 0.0)
}

#[test]
fn mirrored_limbs_have_equal_body_frame_coordinates() {
    // Waist along y, turned 90° in the world; the left hand at +side, the right mirrored.
    let n = 5;
    let pts = BodyPoints {
        frame_rate: 100.0,
        left_waist: vec![DVec3::new(-0.1, 0.0, 1.0); n],
        right_waist: vec![DVec3::new(0.1, 0.0, 1.0); n],
        effectors: [
            (0..n)
                .map(|i| DVec3::new(-0.3, 0.2 + 0.01 * i as f64, 1.2))
                .collect(),
            (0..n)
                .map(|i| DVec3::new(0.3, 0.2 + 0.01 * i as f64, 1.2))
                .collect(),
            vec![DVec3::new(-0.1, 0.0, 0.0); n],
            vec![DVec3::new(0.1, 0.0, 0.0); n],
        ],
    };
    let b = to_body_frames(&pts);
    for (f, (l, r)) in b[0].iter().zip(&b[1]).enumerate() {
        assert!((*l - *r).length() < 1e-12, "hands differ at {f}: {l} {r}");
    }
    assert!(b[2]
        .iter()
        .zip(&b[3])
        .all(|(l, r)| (*l - *r).length() < 1e-12));
    // Left is −x in the world here: e_y = −x, e_x = e_y × e_z = +y (forward).
    assert!(
        (b[0][0] - DVec3::new(0.2, 0.3, 0.2)).length() < 1e-12,
        "{}",
        b[0][0]
    );
}

#[test]
fn smoothing_is_in_seconds_and_keeps_constants() {
    let c = vec![DVec3::splat(2.0); 50];
    assert!(smooth::gaussian(&c, 0.05, 100.0)
        .iter()
        .all(|p| (*p - DVec3::splat(2.0)).length() < 1e-12));
    // A 1 Hz sine at 30 and at 120 frames/s, smoothed with the same σ in seconds, agrees.
    let sine = |rate: f64| {
        (0..(2.0 * rate) as usize)
            .map(|i| v((std::f64::consts::TAU * i as f64 / rate).sin()))
            .collect::<Vec<_>>()
    };
    let (a, b) = (
        smooth::gaussian(&sine(30.0), 0.05, 30.0),
        smooth::gaussian(&sine(120.0), 0.05, 120.0),
    );
    for k in 5..25 {
        assert!(
            (a[k].x - b[4 * k].x).abs() < 0.01,
            "{k}: {} vs {}",
            a[k].x,
            b[4 * k].x
        );
    }
}

/// A point making strokes of 0.3 m with smooth (minimum-jerk) speed, back and forth.
fn strokes(durations: &[f64], rate: f64) -> Vec<DVec3> {
    let mut x = Vec::new();
    let mut pos = 0.0;
    let mut dir = 1.0;
    for &d in durations {
        let n = (d * rate) as usize;
        for i in 0..n {
            let s = i as f64 / n as f64;
            x.push(v(pos
                + dir
                    * 0.3
                    * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5))));
        }
        pos += dir * 0.3;
        dir = -dir;
    }
    x
}

#[test]
fn minimum_segments_cut_at_speed_minima_and_ignore_noise() {
    let rate = 120.0;
    let durs = [0.5, 0.7, 0.4, 0.6];
    let mut x = strokes(&durs, rate);
    // Noise of 1 mm must not add cuts.
    for (i, p) in x.iter_mut().enumerate() {
        p.y += 0.001 * ((i * 7919) % 13) as f64 / 13.0;
    }
    let p = AnalysisParams::default().check().unwrap();
    let sm = smooth::gaussian(&x, p.sigma_s, rate);
    let cuts = segment::cut_points(&smooth::speed(&sm, rate), rate, &p);
    let mut expected = vec![0usize];
    let mut t = 0.0;
    for d in &durs[..durs.len() - 1] {
        t += d;
        expected.push((t * rate) as usize);
    }
    expected.push(x.len() - 1);
    assert_eq!(cuts.len(), expected.len(), "{cuts:?} vs {expected:?}");
    for (c, e) in cuts.iter().zip(&expected) {
        // Within ±50 ms (6 frames), the tolerance of the boundary F1 score.
        assert!(
            (*c as i64 - *e as i64).abs() <= 6,
            "{cuts:?} vs {expected:?}"
        );
    }
    // At rest nothing is cut.
    let still = vec![v(0.0); 300];
    assert_eq!(
        segment::cut_points(&smooth::speed(&still, rate), rate, &p),
        vec![0, 299]
    );
}

#[test]
fn dtw_matches_hand_computed_values() {
    let d = Dtw::new(DtwCost::Euclidean);
    // a = 0,1,2 and b = 0,2 (1-D). Local costs |a_i − b_j|: [[0,2],[1,1],[2,0]].
    // S: [[0,2],[1,1],[3,1]] → D = 1.
    let (a, b) = ([v(0.0), v(1.0), v(2.0)], [v(0.0), v(2.0)]);
    assert_eq!(d.distance(&a, &b), 1.0);
    assert_eq!(d.normalised(&a, &b), 1.0 / 5.0);
    // Squared costs [[0,4],[1,1],[4,0]] → S [[0,4],[1,1],[5,1]] → √1.
    assert_eq!(Dtw::new(DtwCost::SquaredSqrt).distance(&a, &b), 1.0);
    // Where the two forms differ: a = 0,2 against b = 0: costs 0,2 (sum 2) or 0,4 (√4 = 2)…
    // and a = 0,1,1 against b = 0: 0+1+1 = 2 but √(0+1+1) = √2.
    let c = [v(0.0), v(1.0), v(1.0)];
    assert_eq!(d.distance(&c, &[v(0.0)]), 2.0);
    assert!((Dtw::new(DtwCost::SquaredSqrt).distance(&c, &[v(0.0)]) - 2f64.sqrt()).abs() < 1e-15);
    // A time-warped copy is at distance 0; symmetric.
    let slow = [v(0.0), v(0.0), v(1.0), v(1.0), v(2.0), v(2.0)];
    assert_eq!(d.distance(&a, &slow), 0.0);
    assert_eq!(d.distance(&b, &a), d.distance(&a, &b));
    // Early abandoning: INFINITY under the bound, the exact value above it.
    assert_eq!(d.with_max_distance(0.5).distance(&a, &b), f64::INFINITY);
    assert_eq!(d.with_max_distance(1.5).distance(&a, &b), 1.0);
    // The warping path of the example.
    assert_eq!(d.path(&a, &b), vec![(0, 0), (1, 0), (2, 1)]);
    let m = distance_matrix(&d, &[&a, &b, &slow]);
    assert_eq!(m[0][2], 0.0);
    assert_eq!(m[1][0], m[0][1]);
}

#[test]
fn clusters_are_connected_groups_under_the_threshold() {
    // 0–1 close, 1–2 close (so 0, 1, 2 chain together), 3 alone.
    let d = vec![
        vec![0.0, 0.1, 0.5, 0.9],
        vec![0.1, 0.0, 0.1, 0.9],
        vec![0.5, 0.1, 0.0, 0.9],
        vec![0.9, 0.9, 0.9, 0.0],
    ];
    let c = single_linkage(&d, 0.2, &[3.0, 1.0, 2.0, 0.0]);
    // Numbered by first appearance: item 3 (time 0) is label 0.
    assert_eq!(c.label, vec![1, 1, 1, 0]);
    assert_eq!(c.medoid[1], 1);
}

#[test]
fn frequent_sequences_follow_the_registration_rules() {
    let (a, b, c, d, x) = (0, 1, 2, 3, 9);
    // "A B" is always inside "A B C": it adds nothing; "A B C" is maximal.
    let seq = [a, b, c, x, a, b, c, x, x];
    let (pats, _) = apriori::frequent(&seq, 2, 6);
    let find = |l: &[usize]| {
        pats.iter()
            .find(|p| p.labels == l)
            .unwrap_or_else(|| panic!("{l:?} not frequent"))
    };
    assert!(find(&[a, b, c, x]).registered && find(&[a, b, c, x]).level == 0);
    assert!(!find(&[a, b]).registered, "{}", find(&[a, b]).rule);
    // "A B" inside both "A B C" and "A B D": registered one level below them.
    let seq = [a, b, c, x, a, b, d, x, a, b, c, x, a, b, d];
    let (pats, _) = apriori::frequent(&seq, 2, 3);
    let ab = pats.iter().find(|p| p.labels == [a, b]).unwrap();
    assert!(ab.registered && ab.level >= 1, "{ab:?}");
    // A repeated A B C A B C…: where the unit starts is ambiguous.
    let seq = [a, b, c, a, b, c, a, b, c];
    let (_, amb) = apriori::frequent(&seq, 2, 3);
    assert!(!amb.is_empty());
    assert_eq!(
        amb[0].kept,
        vec![a, b, c],
        "the more frequent rotation is kept"
    );
    assert_eq!(occurrences(&[a, a, a, a], &[a, a]), vec![0, 2]);
}

#[test]
fn association_lift_by_hand() {
    // 100 frames; A covers 0–20 and 50–70 (40 %), B covers 0–20 and 50–70 too: lift 1/0.4.
    let a = vec![(0, 20), (50, 70)];
    assert!((associate::lift(&a, &a, 100) - 2.5).abs() < 1e-12);
    // Disjoint: 0.
    assert_eq!(associate::lift(&a, &[(20, 50)], 100), 0.0);
    assert_eq!(
        associate::groups(4, &[(0, 2), (2, 3)]),
        vec![vec![0, 2, 3], vec![1]]
    );
}

#[test]
fn parameters_are_checked_by_name() {
    let e = AnalysisParams::default().sigma_s(-1.0).check().unwrap_err();
    assert!(e.to_string().contains("sigma_s"), "{e}");
    let e = AnalysisParams::default()
        .label_threshold(f64::NAN)
        .check()
        .unwrap_err();
    assert!(e.to_string().contains("label_threshold"), "{e}");
    let p = AnalysisParams {
        min_support: 1,
        ..Default::default()
    };
    assert!(p.check().unwrap_err().to_string().contains("min_support"));
}

use crate::common;
use common::analyse;

fn labels(lib: &odori::analysis::library::Library, e: &str) -> Vec<String> {
    lib.effectors[e]
        .segments
        .iter()
        .map(|s| s.label.clone())
        .collect()
}

#[test]
fn gait_steps_of_both_feet_share_labels_and_repeat() {
    let lib = analyse("treadmill_events.c3d");
    let (l, r) = (labels(&lib, "left_foot"), labels(&lib, "right_foot"));
    println!("left  {}\nright {}", l.join(" "), r.join(" "));
    // Segments of each foot whose label the other foot also has.
    let shared = |x: &[String], y: &[String]| {
        x.iter().filter(|a| y.contains(a)).count() as f64 / x.len() as f64
    };
    assert!(
        shared(&l, &r) > 0.8 && shared(&r, &l) > 0.8,
        "left {l:?} right {r:?}"
    );
    // Periodic: a two-label step cycle repeats at least four times in each foot.
    for e in ["left_foot", "right_foot"] {
        let best = lib.effectors[e]
            .sequences
            .iter()
            .filter(|s| s.labels.len() >= 2)
            .map(|s| s.support)
            .max()
            .unwrap_or(0);
        assert!(best >= 4, "{e}: no repeated step cycle");
    }
    assert!(!lib.primitives.is_empty());
}

#[test]
fn repeated_hops_share_labels() {
    let lib = analyse("01_01.bvh");
    for e in ["left_foot", "right_foot"] {
        let l = labels(&lib, e);
        let top = l.iter().filter(|x| **x == l[0]).count();
        println!("{e}: {} of {} segments are {}", top, l.len(), l[0]);
        assert!(top * 2 > l.len(), "{e}: {l:?}");
    }
    assert_eq!(
        labels(&lib, "left_foot")[0],
        labels(&lib, "right_foot")[0],
        "both feet hop alike"
    );
}

#[test]
fn library_round_trips_and_refuses_other_versions() {
    // Every real file's library reads back (no distance written as a JSON null).
    for file in ["01_01.bvh", "cmu_05_02_pirouette.bvh"] {
        let lib = analyse(file);
        let text = serde_json::to_string(&lib).unwrap();
        assert!(!text.contains("null"), "{file}: a value is not a number");
        let back = odori::analysis::library::Library::from_json(&text, Path::new("l.json"));
        assert!(
            back.unwrap() == lib,
            "{file}: the library does not read back equal"
        );
    }
    let lib = analyse("treadmill_events.c3d");
    assert_eq!(lib.source.sha256.len(), 64);
    let text = serde_json::to_string(&lib).unwrap();
    let back = odori::analysis::library::Library::from_json(&text, Path::new("l.json")).unwrap();
    assert!(back == lib, "the library does not read back equal");
    let old = text.replacen("\"version\":2", "\"version\":99", 1);
    let e = odori::analysis::library::Library::from_json(&old, Path::new("old.json")).unwrap_err();
    assert!(
        e.to_string().contains("old.json") && e.to_string().contains("version 99"),
        "{e}"
    );
    // Averages have one row per frame with 31 angles.
    for p in &lib.primitives {
        assert!(p.average.angles.iter().all(|r| r.len() == 31));
        assert_eq!(p.average.angles.len(), p.average.root.len());
    }
}

#[test]
fn a_noisy_trackers_stillness_stays_one_segment() {
    // 2.3° of joint noise in every frame (a jittery tracker): the hands' jitter alone
    // crosses the rest speed, and at the fixed rest speed the stillness between phrases
    // was cut into pieces (boundary F1 0.75 over seeds 1–5). The rest speed now rises to
    // the capture's jitter.
    let model = odori::humanoid::Model::builtin().unwrap();
    for seed in [1, 7] {
        let s = odori::analysis::synthetic::generate(&model, 16, 120.0, 0.04, seed).unwrap();
        let lib = common::analyse_synthetic(&model, &s.motion);
        let (ari, f1) = odori::analysis::synthetic::score(&lib, &s.strokes);
        assert!(ari >= 0.9 && f1 >= 0.9, "seed {seed}: ARI {ari}, F1 {f1}");
    }
}

#[test]
fn synthetic_accuracy_at_the_default_noise() {
    let model = odori::humanoid::Model::builtin().unwrap();
    for seed in [1, 7] {
        let s = odori::analysis::synthetic::generate(
            &model,
            16,
            120.0,
            odori::analysis::synthetic::DEFAULT_NOISE,
            seed,
        )
        .unwrap();
        let lib = common::analyse_synthetic(&model, &s.motion);
        let (ari, f1) = odori::analysis::synthetic::score(&lib, &s.strokes);
        println!("seed {seed}: ARI {ari:.3}, boundary F1 {f1:.3}");
        assert!(ari >= 0.9 && f1 >= 0.9, "seed {seed}: ARI {ari}, F1 {f1}");
    }
    // The metrics can fail: a random labelling scores near 0.
    let a: Vec<usize> = (0..200).map(|i| i % 5).collect();
    let b: Vec<usize> = (0..200).map(|i| (i * 7919 / 13) % 5).collect();
    assert!(odori::analysis::synthetic::adjusted_rand_index(&a, &b).abs() < 0.2);
    assert_eq!(odori::analysis::synthetic::adjusted_rand_index(&a, &a), 1.0);
    assert!((odori::analysis::synthetic::boundary_f1(&[10, 50], &[12, 90], 6) - 0.5).abs() < 1e-12);
}

#[test]
fn analyze_command_writes_library_plot_and_explains() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("analyze-cli");
    std::fs::create_dir_all(&dir).unwrap();
    let (lib, png) = (dir.join("gait.json"), dir.join("gait.png"));
    let data = common::data("treadmill_events.c3d");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_odori"))
        .arg("analyze")
        .arg(&data)
        .arg("--out")
        .arg(&lib)
        .arg("--plot")
        .arg(&png)
        .arg("--explain")
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("minimum segments") && text.contains("P0"),
        "{text}"
    );
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&lib).unwrap()).unwrap();
    // A gait capture with leg markers only: the feet are segmented, the hands are not
    // recorded (and say so).
    for key in ["left_foot", "right_foot"] {
        assert!(
            v["effectors"][key]["segments"]
                .as_array()
                .is_some_and(|s| !s.is_empty()),
            "{key}"
        );
    }
    for key in ["left_hand", "right_hand"] {
        assert_eq!(v["effectors"][key]["recorded"], false, "{key}");
        assert_eq!(
            v["effectors"][key]["segments"].as_array().map(Vec::len),
            Some(0)
        );
    }
    assert!(text.contains("not recorded"), "{text}");
    assert_eq!(v["primitives"][0]["name"], "P0");
    assert!(odori::output::read_png(&png).is_ok());
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_odori"))
        .args(["analyze", "--sigma", "-1"])
        .arg(&data)
        .output()
        .unwrap();
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("sigma_s"));
}

#[test]
fn averaging_aligns_occurrences_before_averaging() {
    use odori::analysis::average::{dtw_average, Window};
    // The same stroke at two tempi, and a copy offset by 2 cm: after alignment the mean is
    // the stroke offset by 1 cm, frame for frame of the medoid.
    let stroke = |n: usize, dx: f64| -> Window {
        let key: Vec<DVec3> = (0..n)
            .map(|i| DVec3::new(i as f64 / (n - 1) as f64 + dx, 0.0, 0.0))
            .collect();
        let values = key.iter().map(|p| vec![p.x]).collect();
        Window { key, values }
    };
    let ws = [stroke(20, 0.0), stroke(20, 0.02), stroke(20, 0.01)];
    let (medoid, key, values) = dtw_average(&Dtw::new(DtwCost::Euclidean), &ws, 0.0).unwrap();
    assert_eq!(medoid, 2, "the middle copy is closest to both others");
    for (k, p) in key.iter().enumerate() {
        assert!(
            (p.x - ws[2].key[k].x).abs() < 0.011,
            "frame {k}: {} vs {}",
            p.x,
            ws[2].key[k].x
        );
        assert!((values[k][0] - p.x).abs() < 1e-12);
    }
    assert!(dtw_average(&Dtw::new(DtwCost::Euclidean), &[], 0.0).is_none());
}

#[test]
fn a_mirrored_performance_gets_the_same_label() {
    use odori::analysis::synthetic::{generate, Arm};
    let model = odori::humanoid::Model::builtin().unwrap();
    let s = generate(&model, 16, 120.0, 0.0, 3).unwrap();
    let lib = common::analyse_synthetic(&model, &s.motion);
    let label_at = |effector: &str, frame: usize| {
        lib.effectors[effector]
            .segments
            .iter()
            .find(|g| g.span.start_frame <= frame && frame < g.span.end_frame)
            .unwrap()
            .label
            .clone()
    };
    let mut compared = 0;
    for l in s.strokes.iter().filter(|x| x.arm == Arm::Left) {
        for r in s
            .strokes
            .iter()
            .filter(|x| x.arm == Arm::Right && x.kind == l.kind)
        {
            let (a, b) = (
                label_at("left_hand", (l.start + l.end) / 2),
                label_at("right_hand", (r.start + r.end) / 2),
            );
            assert_eq!(
                a, b,
                "stroke kind {} by the left arm and mirrored by the right",
                l.kind
            );
            compared += 1;
        }
    }
    assert!(compared > 0, "the synthetic capture has mirrored strokes");
}

#[test]
fn effectors_the_capture_lacks_are_not_recorded_and_get_no_segments() {
    // The Vicon treadmill C3D has markers for the legs only; its hands used to be
    // segmented and labelled from the rest pose retargeting left them in.
    let model = odori::humanoid::Model::builtin().unwrap();
    let path = common::data("treadmill_events.c3d");
    let bytes = std::fs::read(&path).unwrap();
    let loaded = odori::pipeline::load_motion(&model, &path, None).unwrap();
    let recorded = odori::pipeline::recorded_effectors(&loaded);
    assert_eq!(recorded, [false, false, true, true]);
    let lib = odori::analysis::analyze_recorded(
        &model,
        &loaded.motion,
        "treadmill_events.c3d",
        &bytes,
        AnalysisParams::default(),
        recorded,
    )
    .unwrap();
    for hand in ["left_hand", "right_hand"] {
        let e = &lib.effectors[hand];
        assert!(
            !e.recorded && e.segments.is_empty() && e.sequences.is_empty(),
            "{hand}"
        );
    }
    for foot in ["left_foot", "right_foot"] {
        let e = &lib.effectors[foot];
        assert!(
            e.recorded && e.segments.len() > 10,
            "{foot}: {}",
            e.segments.len()
        );
    }
    assert!(lib.labels.iter().all(|l| l.name.starts_with('F')));
    // The mark survives the library file, and a whole-body capture has all four.
    let back = odori::analysis::library::Library::from_json(
        &serde_json::to_string(&lib).unwrap(),
        Path::new("t.json"),
    )
    .unwrap();
    assert!(!back.effectors["left_hand"].recorded);
    let bvh = common::data("01_01.bvh");
    let all = odori::pipeline::load_motion(&model, &bvh, None).unwrap();
    assert_eq!(odori::pipeline::recorded_effectors(&all), [true; 4]);
}

fn grouped_shapes(file: &str, repeat: usize) -> [odori::analysis::sparse::ShapeGroup; 2] {
    let model = odori::humanoid::Model::builtin().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(file);
    let mut m = odori::pipeline::load_motion(&model, &path, None)
        .unwrap()
        .motion;
    let one = m.frames.clone();
    for _ in 1..repeat {
        m.frames.extend_from_slice(&one);
    }
    odori::analysis::sparse::segment_groups(&model, &m, &AnalysisParams::default()).unwrap()
}

#[test]
fn pruned_labels_equal_the_all_pairs_method() {
    use odori::analysis::{cluster, dtw, sparse};
    let p = AnalysisParams::default();
    let d = dtw::Dtw::new(p.dtw_cost);
    let mut pairs_total = 0usize;
    let mut pairs_matched = 0usize;
    for (file, repeat) in [
        ("01_01.bvh", 2),
        ("cmu_05_02_pirouette.bvh", 1),
        ("test_mocapbank.bvh", 1),
        ("treadmill_events.c3d", 1),
    ] {
        for g in grouped_shapes(file, repeat) {
            let (still, times) = (&g.still, &g.starts);
            let series: Vec<&[glam::DVec3]> = g.shapes.iter().map(|s| s.as_slice()).collect();
            for threshold in [
                p.label_threshold * 0.5,
                p.label_threshold,
                p.label_threshold * 2.0,
            ] {
                let full = dtw::distance_matrix_within(&d, &series, p.max_duration_ratio, still);
                let brute = cluster::single_linkage(&full, threshold, times);
                let (pruned, centre) =
                    sparse::linkage(&d, &series, p.max_duration_ratio, still, threshold, times);
                assert_eq!(brute, pruned, "{file}: clusters at threshold {threshold}");
                for (a, c) in centre.iter().enumerate() {
                    let m = brute.medoid[brute.label[a]];
                    let want = if full[a][m].is_finite() {
                        full[a][m]
                    } else {
                        d.normalised(series[a], series[m])
                    };
                    assert_eq!(
                        c.to_bits(),
                        want.to_bits(),
                        "{file}: centre distance of {a}"
                    );
                }
                let n = series.len();
                pairs_total += n * n.saturating_sub(1) / 2;
                pairs_matched +=
                    sparse::close_pairs(&d, &series, p.max_duration_ratio, still, threshold).len();
            }
        }
    }
    eprintln!("{pairs_matched} close pairs of {pairs_total}");
}
