//! C3D files from other labs and vendors (tests/data/c3d, see its README for sources): the
//! marker sets they use are recognised, odd groups do not stop them, their gaps are the
//! samples the file flags, and they reach the humanoid. Expected counts come from the files
//! themselves or from a peer reader (the Python `c3d` package 0.6.0), never from odori.

use odori::humanoid::Model;
use odori::mocap::{self, marker_sets, Capture};
use odori::pipeline;
use std::path::{Path, PathBuf};
use std::process::Command;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/c3d")
        .join(name)
}

fn markers(name: &str) -> mocap::MarkerClip {
    match mocap::load(&data(name)).unwrap_or_else(|e| panic!("{name}: {e}")) {
        Capture::Markers(m) => m,
        Capture::Skeleton(_) => panic!("{name} is not a marker file"),
    }
}

fn set_of(m: &mocap::MarkerClip) -> marker_sets::Recognition {
    let usable: Vec<bool> = (0..m.labels.len())
        .map(|i| !m.never_seen.contains(&i))
        .collect();
    marker_sets::recognise(&marker_sets::Labels::new(&m.labels, &usable))
}

fn odori(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_odori"))
        .args(args)
        .output()
        .expect("odori runs");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

#[test]
fn every_vendor_file_names_its_marker_set() {
    for (file, set, found, prefix) in [
        // `Male:` is a namespace, removed before any prefix is looked for.
        ("cmu_85_02.c3d", "CMU Graphics Lab (41 markers)", 41, ""),
        (
            "cmu_01_01_first5s.c3d",
            "CMU Graphics Lab (41 markers)",
            41,
            "",
        ),
        (
            "nexgen_pig_fullbody.c3d",
            "Vicon Plug-in Gait full body",
            38,
            "",
        ),
        ("mac_walk1.c3d", "Helen Hayes (Motion Analysis)", 15, ""),
        ("mac_evart.c3d", "Helen Hayes (Motion Analysis)", 15, ""),
        (
            "ezc3d_rewritten_gait.c3d",
            "Vicon Plug-in Gait lower body",
            14,
            "",
        ),
    ] {
        let r = set_of(&markers(file));
        assert!(r.recognised, "{file}: {r:?}");
        assert_eq!((r.set, r.found), (set, found), "{file}");
        assert_eq!(r.prefix, prefix, "{file}: {r:?}");
    }
}

#[test]
fn vendor_skeleton_sets_are_recognised_from_their_documented_labels() {
    // The labels as the vendors' documentation lists them, with the prefixes their software
    // writes; no such file with a licence that allows copying was found (see BENCHMARKS).
    let optitrack = marker_sets::SETS[4].markers();
    let labels: Vec<String> = optitrack
        .iter()
        .map(|m| format!("Skeleton_1_{m}"))
        .collect();
    let r = marker_sets::recognise(&marker_sets::Labels::new(
        &labels,
        &vec![true; labels.len()],
    ));
    assert_eq!(
        (r.set, r.found, r.of),
        ("OptiTrack Motive Baseline (41)", 41, 41)
    );
    assert_eq!(r.prefix, "Skeleton_1_");
    let qualisys: Vec<String> = marker_sets::SETS[6]
        .markers()
        .iter()
        .map(|m| format!("Q_{m}"))
        .collect();
    let r = marker_sets::recognise(&marker_sets::Labels::new(
        &qualisys,
        &vec![true; qualisys.len()],
    ));
    assert_eq!(r.set, "Qualisys Sports Marker Set");
    assert!(r.recognised);
}

#[test]
fn cmu_float_residual_words_are_read_as_the_standard_says() {
    // 600 frames × 42 points; the Python c3d reader counts 592 samples with a negative
    // residual word (all of them RBAC-1, a duplicate label). c3dio 0.8 reads the residual as
    // a signed byte times the negative scale and flagged thousands of good samples here.
    let m = markers("cmu_01_01_first5s.c3d");
    let filled: usize = m.gaps.iter().map(|g| g.len).sum();
    assert_eq!((m.frames.len(), m.labels.len()), (600, 42));
    assert_eq!(filled, 592);
    let rbac1 = m.labels.iter().position(|l| l == "RBAC-1").unwrap();
    assert!(m.gaps.iter().all(|g| g.marker == rbac1));
    // The reader before this one took c3dio's residual < 0 as the gap flag.
    let raw =
        c3dio::C3d::from_bytes(&std::fs::read(data("cmu_01_01_first5s.c3d")).unwrap()).unwrap();
    let mut c3dio_gaps = 0;
    for f in 0..raw.points.rows() {
        for p in 0..raw.points.cols() {
            c3dio_gaps += (raw.points[(f, p)].residual < 0.0) as usize;
        }
    }
    eprintln!("c3dio flags {c3dio_gaps} samples, the file {filled}");
    assert!(c3dio_gaps > 10 * filled);
}

#[test]
fn intel_dec_and_sgi_files_read_alike_and_agree_with_c3dio() {
    let pc = markers("pc_real.c3d");
    let raw = c3dio::C3d::from_bytes(&std::fs::read(data("pc_real.c3d")).unwrap()).unwrap();
    for other in ["dec_real.c3d", "sgi_real.c3d"] {
        let o = markers(other);
        assert_eq!(
            (o.frames.len(), o.labels.len()),
            (pc.frames.len(), pc.labels.len())
        );
        for (a, b) in pc.frames.iter().zip(&o.frames) {
            for (p, q) in a.iter().zip(b) {
                assert!((*p - *q).length() < 1e-5, "{other}: {p} vs {q}");
            }
        }
    }
    // Positions of measured samples equal c3dio's (which reads these files) to the float.
    let to_m = 0.001;
    let mut compared = 0;
    for f in 0..pc.frames.len() {
        for p in 0..pc.labels.len() {
            if pc.measured[f][p] {
                let q = glam::Vec3::from(raw.points[(f, p)].point) * to_m;
                assert!((pc.frames[f][p] - q).length() < 1e-6, "frame {f} point {p}");
                compared += 1;
            }
        }
    }
    assert!(compared > 1000);
}

#[test]
fn files_that_c3dio_refuses_still_give_their_markers() {
    for (file, frames) in [
        ("mac_evart.c3d", 243),
        ("dance_channels.c3d", 499),
        ("ezc3d_rewritten_gait.c3d", 142),
    ] {
        let bytes = std::fs::read(data(file)).unwrap();
        assert!(
            c3dio::C3d::from_bytes(&bytes).is_err(),
            "{file}: c3dio now reads it"
        );
        let m = markers(file);
        assert_eq!(m.frames.len(), frames, "{file}");
    }
    // ezc3d writes an empty CAL_MATRIX: a warning that says what is not read.
    let m = markers("ezc3d_rewritten_gait.c3d");
    assert!(
        m.warnings.iter().any(
            |w| w.contains("FORCE_PLATFORM:CAL_MATRIX") && w.contains("markers are unaffected")
        ),
        "{:?}",
        m.warnings
    );
    // A file without POINT:UNITS is read as millimetres and says so.
    let m = markers("no_units.c3d");
    assert!(m.warnings.iter().any(|w| w.contains("millimetres assumed")));
}

#[test]
fn every_recognised_file_converts_and_info_names_the_set() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("c3d-convert");
    std::fs::create_dir_all(&out).unwrap();
    for (file, set) in [
        ("cmu_85_02.c3d", "CMU Graphics Lab"),
        ("nexgen_pig_fullbody.c3d", "Vicon Plug-in Gait full body"),
        ("mac_walk1.c3d", "Helen Hayes"),
        ("ezc3d_rewritten_gait.c3d", "Plug-in Gait lower body"),
    ] {
        let (ok, text) = odori(&["info", data(file).to_str().unwrap()]);
        let line = text
            .lines()
            .find(|l| l.contains("marker set:"))
            .unwrap_or("");
        assert!(ok && line.contains(set), "{file}: {text}");
        let bvh = out.join(file.replace(".c3d", ".bvh"));
        let report = out.join(file.replace(".c3d", ".json"));
        let (ok, text) = odori(&[
            "convert",
            data(file).to_str().unwrap(),
            bvh.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
        ]);
        assert!(ok, "{file}: {text}");
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        assert!(
            r["preset"].as_str().unwrap().contains(set),
            "{file}: {}",
            r["preset"]
        );
        // Feet within 2 cm (median) of the performer's, scaled: the landmarks are sound.
        let feet = r["per_effector"]["left_foot"]["median_m"].as_f64().unwrap();
        assert!(feet < 0.02, "{file}: left foot residual {feet}");
    }
}

#[test]
fn an_unknown_set_is_refused_with_the_known_sets_and_the_way_out() {
    let (ok, text) = odori(&[
        "convert",
        data("dance_channels.c3d").to_str().unwrap(),
        "/tmp/never.bvh",
    ]);
    assert!(!ok);
    for want in [
        "dance_channels.c3d",
        "Channel101",
        "CMU Graphics Lab",
        "mapping file",
        "--mapping",
    ] {
        assert!(text.contains(want), "missing {want:?} in: {text}");
    }
    assert!(!text.contains("panicked"));
}

#[test]
fn the_same_cmu_take_as_c3d_and_as_bvh_gives_the_same_knees() {
    // CMU 01_01 exists as the lab's C3D markers and as cgspeed's BVH conversion of the same
    // take: two independent routes to the humanoid. Their knee angles must agree.
    let model = Model::builtin().unwrap();
    let c3d = pipeline::load_motion(&model, &data("cmu_01_01_first5s.c3d"), None).unwrap();
    let bvh_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/01_01.bvh");
    let bvh = pipeline::load_motion(&model, &bvh_path, None).unwrap();
    for knee in ["left_knee_pitch", "right_knee_pitch"] {
        let j = model.joint_index(knee).unwrap();
        let a: Vec<f64> = c3d
            .motion
            .frames
            .iter()
            .map(|p| p.angles[j] as f64)
            .collect();
        let b: Vec<f64> = bvh.motion.frames[..a.len()]
            .iter()
            .map(|p| p.angles[j] as f64)
            .collect();
        let r = correlation(&a, &b);
        let rms =
            (a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
        eprintln!(
            "{knee}: correlation {r:.3}, RMS difference {:.1}°",
            rms.to_degrees()
        );
        assert!(r > 0.9, "{knee}: correlation {r}");
    }
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

#[test]
fn every_lab_frame_gives_an_upright_performer() {
    // NexGen's Plug-in Gait sample is recorded Y up with no X_SCREEN/Y_SCREEN, c3d.org's
    // Dance.c3d stands along +X although its Y_SCREEN says +Z; the others are Z up. A
    // performer lying on its back has its waist at the height of its feet.
    let model = Model::builtin().unwrap();
    for (file, up) in [
        ("nexgen_pig_fullbody.c3d", "+Y up in the file"),
        ("cmu_85_02.c3d", "Z up (C3D lab frame, kept"),
        ("mac_walk1.c3d", "Z up (C3D lab frame, kept"),
        ("ezc3d_rewritten_gait.c3d", "Z up (C3D lab frame, kept"),
    ] {
        let m = markers(file);
        assert!(
            m.conversions.iter().any(|c| c.contains(up)),
            "{file}: {:?}",
            m.conversions
        );
        let loaded = pipeline::load_motion(&model, &data(file), None).unwrap();
        let mid = &loaded.motion.frames[loaded.motion.len() / 2];
        let t = model.fk(mid).unwrap();
        let ankle = model.link_index("left_ankle_roll").unwrap();
        let above = mid.root_position.z - t.origin(ankle).z;
        assert!(
            above > 0.6,
            "{file}: the waist is {above:.2} m above the ankle"
        );
    }
    let dance = markers("dance_channels.c3d");
    assert!(
        dance.conversions.iter().any(|c| c.contains("+X up")),
        "{:?}",
        dance.conversions
    );
}

#[test]
fn a_performer_standing_still_stands_on_flat_feet_facing_where_the_toes_point() {
    // NexGen's standing trial: the Plug-in Gait TOE marker lies on the forefoot 6 cm below
    // the ANK marker, the knees are straight. Before the foot calibration the humanoid
    // stood heel-up by 34° with its feet turned out by 44° (the toes point out by 7°).
    let model = Model::builtin().unwrap();
    let loaded = pipeline::load_motion(&model, &data("nexgen_pig_fullbody.c3d"), None).unwrap();
    let m = markers("nexgen_pig_fullbody.c3d");
    let feet = odori::synthesis::feet::Feet::new(&model).unwrap();
    for (f, pose) in loaded.motion.frames.iter().enumerate().step_by(60) {
        let t = model.fk(pose).unwrap();
        // The foot's long axis from the heel and toe markers (not the ankle landmark
        // odori makes): the two markers sit on the foot's midline within the marker
        // placement's few degrees, so the limit is wide and still far below 44°.
        for (side, hee, toe) in [
            (odori::synthesis::feet::Side::Left, "LHEE", "LTOE"),
            (odori::synthesis::feet::Side::Right, "RHEE", "RTOE"),
        ] {
            let foot = feet.pose(&t, side);
            let up = foot.transform_vector3(glam::Vec3::Z);
            let tilt = up.z.clamp(-1.0, 1.0).acos().to_degrees();
            assert!(
                tilt < 4.0,
                "frame {f} {side:?}: the sole is tilted {tilt:.1}°"
            );
            let d = m.frames[f][m.marker(toe).unwrap()] - m.frames[f][m.marker(hee).unwrap()];
            let fw = foot.transform_vector3(glam::Vec3::X);
            let off = fw.truncate().angle_to(d.truncate()).to_degrees().abs();
            assert!(
                off < 20.0,
                "frame {f} {side:?}: the foot points {off:.1}° off heel → toe"
            );
        }
    }
    let r = loaded.report.unwrap();
    assert!(
        r.toe_pitch_deg.iter().all(|p| *p > 5.0),
        "{:?}",
        r.toe_pitch_deg
    );
}

/// The real captures of the repository with a measured marker in their first and last
/// frame (every one but the EVaRT walk; ezc3d's pelvis markers are not, see
/// `frames_where_a_marker_the_motion_is_made_of_is_held_are_cut_when_it_is_read`).
const MEASURED_TO_THEIR_ENDS: [&str; 7] = [
    "cmu_01_01_first5s.c3d",
    "cmu_135_02_first20s.c3d",
    "cmu_85_02.c3d",
    "cmu_85_12_first15s.c3d",
    "ezc3d_rewritten_gait.c3d",
    "mac_walk1.c3d",
    "nexgen_pig_fullbody.c3d",
];

#[test]
fn frames_with_no_measured_marker_at_a_takes_ends_are_found_and_named() {
    // EVaRT's walk: every marker's data ends at frame 218 and gap filling holds it for the
    // last 24 frames: the body stands frozen there, each marker where it was last seen.
    let m = markers("mac_evart.c3d");
    assert_eq!(mocap::markers::unmeasured_ends(&m), (0, 24));
    let n = m.frames.len();
    for f in n - 24..n {
        assert_eq!(m.frames[f], m.frames[n - 25], "frame {f} is not held");
    }
    assert_ne!(
        m.frames[n - 25],
        m.frames[n - 26],
        "frame 218 is still moving"
    );
    let (ok, text) = odori(&["info", data("mac_evart.c3d").to_str().unwrap()]);
    assert!(ok, "{text}");
    assert!(
        text.contains("frames 219–242 (the last 24) have no measured marker"),
        "{text}"
    );
    // The other captures are measured to their ends; a file with no measured sample is
    // named as such.
    for file in MEASURED_TO_THEIR_ENDS {
        assert_eq!(
            mocap::markers::unmeasured_ends(&markers(file)),
            (0, 0),
            "{file}"
        );
    }
    let none = markers("no_units.c3d");
    assert_eq!(
        mocap::markers::unmeasured_ends(&none),
        (none.frames.len(), 0)
    );
    let (_, text) = odori(&["info", data("no_units.c3d").to_str().unwrap()]);
    assert!(text.contains("no frame has a measured marker"), "{text}");
}

/// Read as a motion, the EVaRT walk loses the frozen copy of frame 218 that gap filling
/// made of its last 24, so the walk ends walking instead of stopping dead (the stop its ZMP
/// was thrown 657 mm out by), and every command says so; then the 28 before them, in which
/// markers it is made of are held (see the next test). The other captures lose no frame
/// with no measured marker.
#[test]
fn a_takes_unmeasured_ends_are_cut_when_it_is_read() {
    let model = Model::builtin().unwrap();
    let load = |file: &str| pipeline::load_motion(&model, &data(file), None).unwrap();
    let raw = markers("mac_evart.c3d");
    let loaded = load("mac_evart.c3d");
    assert_eq!(loaded.cut_ends, (0, 24));
    assert_eq!(loaded.held_ends.trailing, 28);
    assert_eq!(loaded.motion.frames.len(), 191);
    let kept = pipeline::load_motion_with(
        &model,
        &data("mac_evart.c3d"),
        None,
        pipeline::UnmeasuredEnds::Kept,
    )
    .unwrap();
    assert_eq!((kept.cut_ends, kept.motion.frames.len()), ((0, 0), 243));
    let Some(Capture::Markers(cut)) = &loaded.capture else {
        panic!("EVaRT's capture is its markers")
    };
    assert_eq!(cut.frames, raw.frames[..191].to_vec());
    assert!(raw.measured[218].iter().any(|&m| m));
    assert!(cut.gaps.iter().all(|g| g.start + g.len <= 191));
    // The waist in the motion's last 0.1 s moves at walking pace; held, it stood still.
    let (f, rate) = (&loaded.motion.frames, loaded.motion.frame_rate);
    let k = (0.1 * rate).round() as usize;
    let speed = (f[190].root_position - f[190 - k].root_position).length() * rate / k as f32;
    assert!(speed > 0.5, "the waist ends at {speed:.2} m/s");
    let out = std::env::temp_dir().join(format!("odori-cut-{}.csv", std::process::id()));
    let (ok, text) = odori(&[
        "convert",
        data("mac_evart.c3d").to_str().unwrap(),
        out.to_str().unwrap(),
    ]);
    let rows = std::fs::read_to_string(&out)
        .unwrap_or_default()
        .lines()
        .count();
    std::fs::remove_file(&out).ok();
    assert!(ok, "{text}");
    assert!(
        text.contains("frames 219–242 (the last 24) of 243 have no measured marker")
            && text.contains("cut, the take is its 219 measured frames")
            && text
                .contains("frames 191–218 (the last 28) of 219 come after the last sample of LTOE")
            && text.contains("cut, the take is its 191 frames"),
        "{text}"
    );
    assert_eq!(rows, 1 + 191, "header and 191 frames");
    for file in MEASURED_TO_THEIR_ENDS {
        let l = load(file);
        assert_eq!(l.cut_ends, (0, 0), "{file}");
        let held = l.held_ends.leading + l.held_ends.trailing;
        assert_eq!(
            l.motion.frames.len() + held,
            markers(file).frames.len(),
            "{file}"
        );
    }
}

/// A marker lost before a take ends is held by gap filling where it was last seen, and the
/// body part it places stands still while the rest walks on. The EVaRT walk's left toe is
/// lost 28 frames before its measured end, its heel 26, its ankle (after one more sample)
/// 13: the left foot read from them "landed" on the held heel, and the retargeting counted
/// those frames as a foot standing still. ezc3d's gait loses both front pelvis markers for
/// its last 28 frames, so its hips stood still there. Every command cuts such frames and
/// says so; a take whose markers are measured to its ends loses nothing.
#[test]
fn frames_where_a_marker_the_motion_is_made_of_is_held_are_cut_when_it_is_read() {
    let model = Model::builtin().unwrap();
    let load = |file: &str| pipeline::load_motion(&model, &data(file), None).unwrap();
    let label = |c: &mocap::MarkerClip, name: &str| c.labels.iter().position(|l| l == name);
    // On the file as written: the markers and where they are last measured.
    let mut raw = markers("mac_evart.c3d");
    mocap::markers::cut_unmeasured_ends(&mut raw);
    let last = |c: &mocap::MarkerClip, name: &str| {
        let m = label(c, name).unwrap();
        (0..c.frames.len())
            .rev()
            .find(|&f| c.measured[f][m])
            .unwrap()
    };
    assert_eq!(raw.frames.len(), 219);
    assert_eq!((last(&raw, "LTOE"), last(&raw, "LHEE")), (190, 192));
    let used = mocap::mapping::used_markers(&raw, None).unwrap();
    assert!(used.contains(&label(&raw, "LTOE").unwrap()));
    let toe = label(&raw, "LTOE").unwrap();
    assert!(
        (191..219).all(|f| raw.frames[f][toe] == raw.frames[190][toe]),
        "LTOE is held"
    );
    let held = mocap::markers::held_ends(&raw, &used);
    assert_eq!((held.leading, held.trailing), (0, 28));
    assert_eq!(
        held.trailing_markers.first().map(String::as_str),
        Some("LTOE")
    );
    // Read as a motion: every marker it is made of is measured in the last frame kept or
    // after it (where it is not, it is interpolated between measured samples).
    for &m in &used {
        assert!((190..219).any(|f| raw.measured[f][m]), "{}", raw.labels[m]);
    }
    let loaded = load("mac_evart.c3d");
    let Some(Capture::Markers(cut)) = &loaded.capture else {
        panic!("EVaRT's capture is its markers")
    };
    assert_eq!(cut.frames, raw.frames[..191].to_vec());
    assert!(cut.measured[190][toe]);
    // ezc3d: LASI and RASI are last measured in frame 113 of 142.
    let e = load("ezc3d_rewritten_gait.c3d");
    assert_eq!((e.held_ends.leading, e.held_ends.trailing), (0, 28));
    for name in ["LASI", "RASI"] {
        assert!(
            e.held_ends.trailing_markers.iter().any(|m| m == name),
            "{name}"
        );
    }
    assert_eq!(e.motion.frames.len(), 114);
    let (ok, text) = odori(&["info", data("ezc3d_rewritten_gait.c3d").to_str().unwrap()]);
    assert!(ok, "{text}");
    assert!(
        text.contains("held:        frames 114–141 (the last 28) of 142 come after the last sample of LASI, RASI"),
        "{text}"
    );
    // The others: nothing held at either end; kept whole on request.
    for file in MEASURED_TO_THEIR_ENDS
        .iter()
        .filter(|f| !f.starts_with("ezc3d"))
    {
        assert_eq!(load(file).held_ends, Default::default(), "{file}");
    }
    let kept = pipeline::load_motion_with(
        &model,
        &data("ezc3d_rewritten_gait.c3d"),
        None,
        pipeline::UnmeasuredEnds::Kept,
    )
    .unwrap();
    assert_eq!(kept.motion.frames.len(), 142);
}
