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
        let c = dance("P3 P5 P3 P1 P0 P2", arms);
        assert_eq!(c.joins.len(), 5);
        for j in &c.joins {
            // From the first primitive's last frame to the second's first, inclusive.
            let side = j.report.support;
            let anchor = sole(model(), &c.motion.frames[j.start - 1], side);
            let worst = (j.start..=j.end)
                .map(|f| (sole(model(), &c.motion.frames[f], side) - anchor).length())
                .fold(0.0f32, f32::max);
            println!(
                "{arms:?} join {}..{} ({side:?}): support foot moved {:.4} mm",
                j.start,
                j.end,
                worst * 1000.0
            );
            assert!(worst < 0.001, "support foot moved {worst} m");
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
    let c = dance("P3 P5 P3 P1 P0 P2", ArmBlend::MinJerk);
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

#[test]
fn the_free_foot_speed_is_bell_shaped() {
    let c = dance("P3 P5 P3 P1 P0 P2", ArmBlend::MinJerk);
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
    let c = dance("P3 P3", ArmBlend::MinJerk);
    let p3 = hops().primitives.iter().find(|p| p.name == "P3").unwrap();
    let original = primitive_motion(p3, "lib").unwrap();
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
    assert!(d.length() < 1e-3, "{d}");
}

#[test]
fn bad_sequences_are_refused_by_name() {
    let p = JoinParams::default();
    let e = compose(model(), hops(), "hops.json", &names("P3 P99"), 1, &p).unwrap_err();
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
    let c = compose(model(), hops(), "hops.json", &names("P0 P3"), 3, &p).unwrap();
    let order: Vec<&str> = c.pieces.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(order, ["P0", "P3", "P0", "P3", "P0", "P3"]);
}

fn check_balanced(name: &str, input: &Motion, p: BalanceParams) {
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
        r.after.zmp_inside_fraction >= 0.99,
        "{name}: {}",
        r.after.zmp_inside_fraction
    );
    assert!(
        r.after.rms_change_deg < 5.0,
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
    check_balanced("01_01", &real("01_01.bvh"), BalanceParams::default());
}

#[test]
fn balance_filter_on_the_real_treadmill_gait() {
    // The belt carries the standing foot back at walking speed.
    let p = BalanceParams {
        contact_speed: 1.6,
        ..BalanceParams::default()
    };
    check_balanced("treadmill", &real("treadmill_events.c3d"), p);
}

#[test]
fn balance_filter_on_a_composed_dance() {
    let m = dance("P3 P5 P3 P1", ArmBlend::MinJerk).motion;
    check_balanced("P3 P5 P3 P1", &m, BalanceParams::default());
}

#[test]
fn balance_filter_never_returns_worse_than_it_got() {
    // The pirouette turns in relevé on one foot, with the ankles near their limits: the
    // waist alone cannot bring its ZMP inside (see BENCHMARKS.md), but the answer is never
    // worse than the input.
    let m = real("cmu_05_02_pirouette.bvh");
    let (out, r) = balance(model(), &m, &BalanceParams::default(), &|_, _| {}).unwrap();
    println!(
        "05_02: inside {:.4} → {:.4}",
        r.before.zmp_inside_fraction, r.after.zmp_inside_fraction
    );
    assert!(r.after.zmp_inside_fraction >= r.before.zmp_inside_fraction);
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
    let c = dance("P3 P0", ArmBlend::MinJerk);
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
}

#[test]
fn gltf_animation_opens_and_passes_the_khronos_validator() {
    let c = dance("P3 P0", ArmBlend::MinJerk);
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
