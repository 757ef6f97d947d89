//! SPEC §2.7, association across end effectors, against known truth and on real
//! captures: primitives of several effectors (an arm stroke with a step, two hands
//! together), and periodic ones (steps of both feet in turn), which the lift measure alone
//! can never associate because they cover most of the capture.

use crate::common;
use odori::analysis::params::AnalysisParams;

#[test]
fn primitives_across_the_body_are_recovered_from_synthetic_truth() {
    // An arm stroke that always comes with a step, a two-hand gesture, an arm stroke
    // alone, and the other foot stepping at random (meeting the others by chance). Seeds
    // 11 and up were kept out of choosing the association threshold (seeds 1–10).
    let model = odori::humanoid::Model::builtin().unwrap();
    let (precision, recall) = recovery_over(11..=14, |seed| {
        let s = odori::analysis::synthetic_body::generate(&model, 30, 120.0, 0.01, seed).unwrap();
        println!("seed {seed}: {} chance meetings", s.chance_meetings);
        assert!(s.chance_meetings > 0, "the distractor must meet the others");
        s
    });
    assert!(precision >= 0.9, "precision {precision}");
    assert!(recall >= 0.9, "recall {recall}");
}

#[test]
fn the_real_hops_have_primitives_of_both_feet_and_of_both_hands() {
    // CMU 01_01: the hops take off and land on both feet together, the arms swing together.
    // On both bodies. Their patterns fill half the capture, so the lift's ceiling (1 / the
    // coverage, 1.7) is under its threshold of 3: on the capture's points nothing was
    // associated at all until occurrences starting or ending together were counted
    // (`associate::synchronous`).
    let model = odori::humanoid::Model::builtin().unwrap();
    let path = common::data("01_01.bvh");
    let bytes = std::fs::read(&path).unwrap();
    let m = odori::pipeline::load_motion(&model, &path, None)
        .unwrap()
        .motion;
    let humanoid =
        odori::analysis::analyze(&model, &m, "01_01.bvh", &bytes, AnalysisParams::default())
            .unwrap();
    let (capture, _) = common::analyze_cli(&path, &[], "hops-body", "hops.json");
    assert_eq!(
        format!("{:?}", capture.params.body),
        "Capture",
        "the CLI's default body"
    );
    for lib in [&humanoid, &capture] {
        let spans = |a: &str, b: &str| {
            lib.primitives.iter().any(|p| {
                p.occurrences.len() >= 5
                    && p.members.iter().any(|x| x.effector == a)
                    && p.members.iter().any(|x| x.effector == b)
            })
        };
        let body = format!("{:?}", lib.params.body);
        assert!(
            spans("left_foot", "right_foot"),
            "{body}: no hop of both feet"
        );
        assert!(
            spans("left_hand", "right_hand"),
            "{body}: no swing of both arms"
        );
    }
}

/// Precision and recall (means over `seeds`) of the multi-effector primitives of
/// `generate`'s captures.
fn recovery_over(
    seeds: std::ops::RangeInclusive<u64>,
    generate: impl Fn(u64) -> odori::analysis::synthetic_body::SyntheticBody,
) -> (f64, f64) {
    let model = odori::humanoid::Model::builtin().unwrap();
    let (mut precision, mut recall) = (0.0, 0.0);
    for seed in seeds.clone() {
        let s = generate(seed);
        let lib = common::analyse_synthetic(&model, &s.motion);
        let r = odori::analysis::synthetic_body::recovery(&lib, &s.truth);
        println!(
            "seed {seed}: {} multi-effector primitives found, precision {:.2}, recall {:.2}",
            r.recovered, r.precision, r.recall
        );
        precision += r.precision;
        recall += r.recall;
    }
    let n = seeds.count() as f64;
    (precision / n, recall / n)
}

#[test]
fn periodic_steps_of_both_feet_are_associated_and_a_chance_rhythm_is_not() {
    // Both feet stepping in turn all through the capture, the left hand waving on a clock
    // of its own (it covers most of the capture too), the right hand at random.
    let model = odori::humanoid::Model::builtin().unwrap();
    let (precision, recall) = recovery_over(1..=6, |seed| {
        odori::analysis::synthetic_body::generate_periodic(&model, 16, 120.0, 0.01, seed).unwrap()
    });
    println!("periodic: precision {precision:.2}, recall {recall:.2}");
    assert!(precision >= 0.9, "precision {precision}");
    assert!(recall >= 0.9, "recall {recall}");
}

#[test]
fn the_real_treadmill_gait_has_a_primitive_of_both_feet() {
    // Vicon treadmill gait: each foot's step cycle repeats through the whole take and the
    // two are locked half a cycle apart. Labelled on the capture's own points, as
    // `odori analyze` does.
    let model = odori::humanoid::Model::builtin().unwrap();
    let path = common::data("treadmill_events.c3d");
    let loaded = odori::pipeline::load_motion(&model, &path, None).unwrap();
    let own = odori::pipeline::own_points(&loaded).unwrap();
    let lib = odori::analysis::analyze_body(
        &model,
        &loaded.motion,
        Some(&own),
        "treadmill_events.c3d",
        b"",
        AnalysisParams::default(),
        odori::pipeline::recorded_effectors(&loaded),
    )
    .unwrap();
    let feet = lib
        .primitives
        .iter()
        .find(|p| {
            p.members.iter().any(|m| m.effector == "left_foot")
                && p.members.iter().any(|m| m.effector == "right_foot")
        })
        .unwrap_or_else(|| panic!("no primitive of both feet: {:?}", lib.primitives));
    // One occurrence per gait cycle (about 1.15 s on this treadmill), not one for the take.
    let n = feet.occurrences.len();
    assert!((8..=11).contains(&n), "{n} occurrences");
    for o in &feet.occurrences {
        let d = o.end_s - o.start_s;
        assert!((0.9..1.5).contains(&d), "a cycle of {d:.2} s");
    }
}

#[test]
fn a_real_kata_has_a_primitive_of_hands_and_both_feet() {
    // CMU 135_02 (a karate kata, kept out of every choice of parameters): a technique of
    // steps and strikes performed twice in a row, from 8.4 s and from 10.8 s, is one
    // primitive of both feet and a hand, labelled on the performer's own points as
    // `odori analyze` does.
    let (lib, _) = common::analyze_cli(
        &common::data("c3d/cmu_135_02_first20s.c3d"),
        &[],
        "kata",
        "kata.json",
    );
    // Cut on the motion's clock (the default) the right hand repeats six labels exactly and
    // the left hand's do not recur; cut in real time all four effectors join, each with two.
    let whole_body = lib.primitives.iter().find(|p| {
        let has = |e: &str| p.members.iter().any(|m| m.effector == e);
        (has("left_hand") || has("right_hand")) && has("left_foot") && has("right_foot")
    });
    let p = whole_body.unwrap_or_else(|| {
        panic!(
            "no primitive of hands and feet: {:?}",
            lib.primitives
                .iter()
                .map(|p| &p.members)
                .collect::<Vec<_>>()
        )
    });
    // Where the technique is performed, and nowhere else.
    assert_eq!(p.occurrences.len(), 2, "{:?}", p.occurrences);
    for (o, t) in p.occurrences.iter().zip([8.4, 10.8]) {
        assert!((o.start_s - t).abs() < 0.2, "{:?}", p.occurrences);
    }
    // A phrase of movements on every effector, not one shared stillness.
    for m in &p.members {
        assert!(m.labels.len() >= 2 && m.labels[0] != m.labels[1], "{m:?}");
    }
}
