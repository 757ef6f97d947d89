//! Capture input on the real files: counts and rates equal the files' own, BVH round trip,
//! C3D gaps where the file has them, retargeting residuals, mappings, and a corpus of
//! malformed files each checked for its message.

use odori::humanoid::{export, retarget, Model};
use odori::mocap::mapping::{self, MappingFile};
use odori::mocap::{self, bvh, Capture};
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// The header facts of a BVH, read with plain string handling (independent of odori's parser).
fn bvh_header(name: &str) -> (usize, f64, usize, usize) {
    let text = std::fs::read_to_string(data(name)).unwrap();
    let joints = text
        .split_whitespace()
        .filter(|t| *t == "JOINT" || *t == "ROOT")
        .count();
    let frames = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("Frames:"))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let ft: f64 = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("Frame Time:"))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let channels = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("CHANNELS"))
        .map(|r| {
            r.split_whitespace()
                .next()
                .unwrap()
                .parse::<usize>()
                .unwrap()
        })
        .sum();
    (frames, 1.0 / ft, joints, channels)
}

#[test]
fn real_bvh_files_have_their_own_counts_and_rates() {
    for name in ["cmu_05_02_pirouette.bvh", "01_01.bvh", "test_mocapbank.bvh"] {
        let (frames, rate, joints, channels) = bvh_header(name);
        let c = bvh::read(&data(name)).unwrap();
        assert_eq!(c.frames.len(), frames, "{name}");
        assert_eq!(c.declared_frames, frames as u64, "{name}");
        assert!((c.frame_rate() - rate).abs() < 1e-9, "{name}");
        assert_eq!(c.joints.len(), joints, "{name}");
        assert_eq!(c.channel_count(), channels, "{name}");
        assert!(c.warnings.is_empty(), "{name}: {:?}", c.warnings);
    }
    // Units as the data README states them.
    assert!((bvh::read(&data("01_01.bvh")).unwrap().to_metres - 0.056444).abs() < 1e-6);
    assert_eq!(
        bvh::read(&data("cmu_05_02_pirouette.bvh"))
            .unwrap()
            .to_metres,
        0.01
    );
    assert_eq!(
        bvh::read(&data("test_mocapbank.bvh")).unwrap().to_metres,
        0.01
    );
}

#[test]
fn bvh_round_trips_exactly() {
    for name in ["cmu_05_02_pirouette.bvh", "test_mocapbank.bvh"] {
        let a = bvh::read(&data(name)).unwrap();
        let text = bvh::write(&a);
        let b = bvh::parse(text.as_bytes(), &data(name)).unwrap();
        assert_eq!(a.joints, b.joints, "{name}");
        assert_eq!(a.frames, b.frames, "{name}");
        assert_eq!(a.frame_time, b.frame_time, "{name}");
    }
}

/// The C3D header's own counts: points (word 2), first and last frame (words 4, 5) and the
/// rate (words 11–12, a float), read from the bytes.
fn c3d_header(bytes: &[u8]) -> (usize, usize, f32) {
    let w = |i: usize| u16::from_le_bytes([bytes[2 * i], bytes[2 * i + 1]]) as usize;
    let rate = f32::from_le_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    (w(1), w(4) - w(3) + 1, rate)
}

#[test]
fn real_c3d_counts_rate_units_and_gaps() {
    let bytes = std::fs::read(data("treadmill_events.c3d")).unwrap();
    let (points, frames, rate) = c3d_header(&bytes);
    let m = mocap::c3d::read(&data("treadmill_events.c3d")).unwrap();
    assert_eq!(
        (m.labels.len(), m.frames.len(), m.frame_rate as f32),
        (points, frames, rate)
    );
    assert!(m.conversions.iter().any(|c| c.contains("millimetres")));
    // Gaps are exactly the samples the file flags as not reconstructed (residual < 0).
    let raw = c3dio::C3d::from_bytes(&bytes).unwrap();
    let mut flagged = 0;
    for f in 0..raw.points.rows() {
        for p in 0..raw.points.cols() {
            let bad = raw.points[(f, p)].residual < 0.0;
            flagged += bad as usize;
            assert_eq!(m.measured[f][p], !bad, "frame {f} point {}", m.labels[p]);
        }
    }
    let filled: usize = m.gaps.iter().map(|g| g.len).sum();
    assert!(flagged > 0);
    assert_eq!(filled, flagged);
    // Filled, never zeros: every filled sample lies between its gap's neighbours.
    for g in &m.gaps {
        for f in g.start..g.start + g.len {
            let p = m.frames[f][g.marker];
            let before = g.start.checked_sub(1).map(|b| m.frames[b][g.marker]);
            let after =
                (g.start + g.len < m.frames.len()).then(|| m.frames[g.start + g.len][g.marker]);
            let ok = match (before, after) {
                (Some(a), Some(b)) => (p - a).length() <= (b - a).length() + 1e-5,
                (Some(a), None) => p == a,
                (None, Some(b)) => p == b,
                _ => false,
            };
            assert!(ok, "gap fill of {} at {f}", m.labels[g.marker]);
        }
    }
    // Model outputs (angles, forces…) are told apart from markers.
    let k = |n: &str| m.kinds[m.marker(n).unwrap()];
    assert_eq!(k("LHipAngles"), mocap::PointKind::ModelOutput);
    assert_eq!(k("LASI"), mocap::PointKind::Marker);
}

#[test]
fn csv_markers_with_a_gap_are_filled_linearly() {
    let text = "time,A_x,A_y,A_z,B_x,B_y,B_z\n0,0,0,1000,1,1,1\n0.01,,,,1,1,1\n0.02,,,,1,1,1\n0.03,300,0,1000,1,1,1\n";
    let m = mocap::csv::parse(text.as_bytes(), Path::new("gap.csv")).unwrap();
    assert!((m.frame_rate - 100.0).abs() < 1e-6);
    assert!(m.conversions[0].contains("millimetres"));
    assert_eq!(m.gaps.len(), 1);
    assert_eq!((m.gaps[0].start, m.gaps[0].len), (1, 2));
    assert!((m.frames[1][0].x - 0.1).abs() < 1e-6 && (m.frames[2][0].x - 0.2).abs() < 1e-6);
    assert!((m.frames[1][0].z - 1.0).abs() < 1e-6);
}

fn retargeted(name: &str) -> retarget::RetargetReport {
    let model = Model::builtin().unwrap();
    let loaded = odori::pipeline::load_motion(&model, &data(name), None).unwrap();
    loaded.report.unwrap()
}

#[test]
fn retargeting_residuals_on_the_real_files() {
    for name in [
        "cmu_05_02_pirouette.bvh",
        "01_01.bvh",
        "test_mocapbank.bvh",
        "treadmill_events.c3d",
    ] {
        let r = retargeted(name);
        let all = r.all.as_ref().unwrap();
        let u = r.uniform_scale.as_ref().unwrap();
        println!(
            "{name}: {} scale {:.3}: residual median {:.1} mm, p95 {:.1} mm (uniform scale: {:.1} / {:.1} mm)",
            r.preset,
            r.scale,
            all.median_m * 1e3,
            all.p95_m * 1e3,
            u.median_m * 1e3,
            u.p95_m * 1e3
        );
        assert!(all.median_m < 0.02 && all.p95_m < 0.05, "{name}: {all:?}");
        for (effector, s) in &r.per_effector {
            assert!(
                s.median_m < 0.02 && s.p95_m < 0.05,
                "{name} {effector}: {s:?}"
            );
        }
        assert!((0.8..1.25).contains(&r.scale), "{name}: scale {}", r.scale);
        let effectors = if name.ends_with(".c3d") { 2 } else { 4 };
        assert_eq!(r.per_effector.len(), effectors, "{name}");
    }
}

#[test]
fn the_gait_steps_and_the_dance_stays_on_the_floor() {
    let model = Model::builtin().unwrap();
    for name in ["treadmill_events.c3d", "cmu_05_02_pirouette.bvh"] {
        let m = odori::pipeline::load_motion(&model, &data(name), None)
            .unwrap()
            .motion;
        let feet: Vec<f32> = m
            .frames
            .iter()
            .map(|p| {
                let t = model.fk(p).unwrap();
                model
                    .end_effector_positions(&t)
                    .iter()
                    .filter(|(n, _)| n.ends_with("_foot"))
                    .map(|(_, p)| p.z)
                    .fold(f32::INFINITY, f32::min)
            })
            .collect();
        let mut sorted = feet.clone();
        sorted.sort_by(f32::total_cmp);
        // The lower sole touches the floor (within 3 cm) most of the time, never far below.
        assert!(
            sorted[sorted.len() / 2].abs() < 0.03,
            "{name}: median lowest sole {}",
            sorted[sorted.len() / 2]
        );
        assert!(
            sorted[0] > -0.05,
            "{name}: a foot {} m under the floor",
            sorted[0]
        );
    }
}

fn assert_close(a: &odori::humanoid::Motion, b: &odori::humanoid::Motion) {
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.frames.iter().zip(&b.frames).enumerate() {
        let dp = (x.root_position - y.root_position).length();
        // angle_between goes through acos, good to about 3e-4 rad in f32.
        let dq = x.root_orientation.angle_between(y.root_orientation);
        let da = x
            .angles
            .iter()
            .zip(&y.angles)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f32::max);
        assert!(
            dp < 1e-4 && dq < 1e-3 && da < 1e-4,
            "frame {i}: position {dp}, orientation {dq}, angle {da}"
        );
    }
}

#[test]
fn humanoid_bvh_and_csv_round_trip() {
    let model = Model::builtin().unwrap();
    let motion = odori::pipeline::default_dance(&model).unwrap();
    let text = bvh::write(&export::to_skeleton_clip(&model, &motion));
    let path = Path::new("dance.bvh");
    let back = odori::pipeline::load_motion_bytes(&model, text.as_bytes(), path, None).unwrap();
    assert!(
        back.report.is_none(),
        "the humanoid's own BVH must be read directly"
    );
    let clip = bvh::parse(text.as_bytes(), path).unwrap();
    assert_eq!(clip.channel_count(), 6 + 31);
    assert_close(&motion, &back.motion);
    let csv = export::to_csv(&model, &motion);
    let back = export::from_csv(&model, &csv, Path::new("dance.csv")).unwrap();
    assert_close(&motion, &back);
    assert!((back.frame_rate - motion.frame_rate).abs() < 1e-2);
}

/// A tracked motion is only evidence if its file replays the robot the search saw, and the
/// physics amplifies a last bit: the CSV must give back every number as it was.
#[test]
fn a_real_motion_reads_back_from_csv_bit_for_bit() {
    let model = Model::builtin().unwrap();
    let path = data("cmu_131_01_walk.bvh");
    let motion = odori::pipeline::load_motion(&model, &path, None)
        .unwrap()
        .motion;
    let csv = export::to_csv(&model, &motion);
    let back = export::from_csv(&model, &csv, Path::new("walk.csv")).unwrap();
    assert_eq!(back.frame_rate.to_bits(), motion.frame_rate.to_bits());
    assert_eq!(back.frames.len(), motion.frames.len());
    for (i, (x, y)) in motion.frames.iter().zip(&back.frames).enumerate() {
        assert!(
            x.root_position == y.root_position
                && x.root_orientation == y.root_orientation
                && x.angles == y.angles,
            "frame {i}: {x:?} read back as {y:?}"
        );
    }
}

#[test]
fn an_unknown_skeleton_lists_what_is_missing_and_a_mapping_file_fixes_it() {
    let text = std::fs::read_to_string(data("test_mocapbank.bvh")).unwrap();
    let renamed = text
        .replace("LeftHip", "Lh")
        .replace("RightHip", "Rh")
        .replace("LeftKnee", "Lk")
        .replace("LeftAnkle", "La");
    let clip = bvh::parse(renamed.as_bytes(), Path::new("odd.bvh")).unwrap();
    let e = mapping::skeleton_landmarks(&clip, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("odd.bvh")
            && e.contains("left_hip")
            && e.contains("left_knee")
            && e.contains("Lh"),
        "{e}"
    );
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let map = dir.join("odd.toml");
    let mut toml = String::from("[landmarks]\n");
    for (k, v) in [
        ("left_hip", "Lh"),
        ("right_hip", "Rh"),
        ("left_knee", "Lk"),
        ("right_knee", "RightKnee"),
        ("left_ankle", "La"),
        ("right_ankle", "RightAnkle"),
        ("neck", "Neck"),
        ("left_shoulder", "LeftShoulder"),
        ("right_shoulder", "RightShoulder"),
    ] {
        toml.push_str(&format!("{k} = \"{v}\"\n"));
    }
    std::fs::write(&map, &toml).unwrap();
    let m = MappingFile::read(&map).unwrap();
    let track = mapping::skeleton_landmarks(&clip, Some(&m)).unwrap();
    assert_eq!(track.preset, "mapping file");
    assert_eq!(track.frames.len(), 455);
    // A typo in a mapping file names the line.
    std::fs::write(&map, "[landmarks]\nleft_hip = \"Lh\"\nleft_hipp = \"x\"\n").unwrap();
    let e = MappingFile::read(&map).unwrap_err().to_string();
    assert!(e.contains("line 3"), "{e}");
}

#[test]
fn marker_files_without_a_pelvis_are_refused_with_the_marker_list() {
    let text = "time,A_x,A_y,A_z\n0,0,0,1\n0.01,0,0,1\n";
    let m = mocap::csv::parse(text.as_bytes(), Path::new("few.csv")).unwrap();
    let e = mapping::marker_landmarks(&m, None).unwrap_err().to_string();
    assert!(
        e.contains("few.csv") && e.contains("LASI") && e.contains("markers in the file: A"),
        "{e}"
    );
}

#[test]
fn malformed_corpus_gets_its_messages() {
    let dir = data("malformed");
    let table = std::fs::read_to_string(dir.join("expected.tsv")).unwrap();
    let mut n = 0;
    for line in table
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let (file, want) = line.split_once('\t').unwrap();
        let path = dir.join(file);
        let result = std::panic::catch_unwind(|| mocap::load(&path));
        let result = result.unwrap_or_else(|_| panic!("{file}: the reader panicked"));
        match want.strip_prefix("OK:") {
            Some(warning) => {
                let cap = result.unwrap_or_else(|e| panic!("{file} should load: {e}"));
                if !warning.is_empty() {
                    let Capture::Skeleton(c) = cap else {
                        panic!("{file}")
                    };
                    assert!(
                        c.warnings.iter().any(|w| w.contains(warning)),
                        "{file}: {:?}",
                        c.warnings
                    );
                }
            }
            None => {
                let e = result
                    .err()
                    .unwrap_or_else(|| panic!("{file} loaded but should not"))
                    .to_string();
                assert!(
                    e.contains(file),
                    "{file}: message does not name the file: {e}"
                );
                assert!(e.contains(want), "{file}: {e:?} lacks {want:?}");
            }
        }
        n += 1;
    }
    assert!(n >= 20, "only {n} malformed files");
}

#[test]
fn the_humanoids_own_skeleton_gives_every_landmark_where_the_humanoid_has_it() {
    // One table says where each landmark sits on the humanoid; read back from the
    // humanoid's own skeleton, every landmark must come out at that point of the posed body.
    let model = Model::builtin().unwrap();
    let motion = odori::humanoid::dance::procedural_dance(&model).unwrap();
    let clip = export::to_skeleton_clip(&model, &motion);
    let track = mapping::skeleton_landmarks(&clip, None).unwrap();
    assert_eq!(track.preset, mapping::HUMANOID_PRESET);
    for f in [0, motion.len() / 2] {
        let links = model.fk(&motion.frames[f]).unwrap();
        for lm in mapping::ALL_LANDMARKS {
            let (link, p) = lm.on_humanoid();
            let want = links.point(model.link_index(link).unwrap(), p);
            let got = track.frames[f][&lm];
            assert!(
                got.distance(want) < 1e-3,
                "frame {f} {}: {got} against {want}",
                lm.name()
            );
        }
    }
}

/// A shoulder whose joint sits at its limit while the capture's arm goes on turning can
/// only follow by changing branch: pitch and yaw half a turn the other way for nearly the
/// same arm. Solved frame by frame that was one frame: the pirouette's left shoulder turned
/// 275° between two frames, CMU 131_01's right 174°, CMU 85_12's 176°, and the hand was off
/// the capture while the joint waited at its limit (p95 13 mm, max 183 mm for the
/// pirouette's left hand; maxima 90 and 49 mm for the other two). A robot takes such a
/// frame as a kick, and averaging occurrences of a primitive mixes the two branches. The
/// retargeting spreads each jump and solves the limb again over it.
#[test]
fn no_joint_turns_a_half_turn_in_one_frame_and_the_hand_stays_on_the_capture() {
    let model = Model::builtin().unwrap();
    for (name, side) in [
        ("cmu_05_02_pirouette.bvh", "left"),
        ("cmu_131_01_walk.bvh", "right"),
        ("c3d/cmu_85_12_first15s.c3d", "right"),
    ] {
        let loaded = odori::pipeline::load_motion(&model, &data(name), None).unwrap();
        let (m, r) = (loaded.motion, loaded.report.unwrap());
        let first = m.first_continuous_frame();
        let mut worst = (0.0f32, 0, String::new());
        for k in first + 1..m.len() {
            let steps = m.frames[k - 1].angles.iter().zip(&m.frames[k].angles);
            for (j, (a, b)) in steps.enumerate() {
                if (a - b).abs() > worst.0 {
                    worst = ((a - b).abs(), k, model.joints[j].name.clone());
                }
            }
        }
        let hand = &r.per_effector[&format!("{side}_hand")];
        println!(
            "{name}: largest one-frame step {:.1}° ({} at frame {}); {} jumps spread; \
             {side} hand p95 {:.1} mm, max {:.1} mm",
            worst.0.to_degrees(),
            worst.2,
            worst.1,
            r.joint_jumps.len(),
            hand.p95_m * 1e3,
            hand.max_m * 1e3
        );
        assert!(worst.0.to_degrees() < 40.0, "{name}: {worst:?}");
        let shoulder = format!("{side}_shoulder");
        assert!(
            r.joint_jumps
                .iter()
                .any(|c| c.joints.iter().any(|j| j.starts_with(&shoulder))),
            "{name}: no {shoulder} jump reported: {:?}",
            r.joint_jumps
        );
        assert!(
            hand.p95_m < 0.005 && hand.max_m < 0.04,
            "{name} {side} hand: {hand:?}"
        );
    }
}
