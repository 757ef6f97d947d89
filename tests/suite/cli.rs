//! The `odori` command as a user runs it: outputs, file names, and error messages.

use crate::common;

use common::odori;
use std::path::Path;
use std::process::Command;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn png_size(p: &Path) -> (u32, u32) {
    let img = odori::output::read_png(p).unwrap();
    (img.width, img.height)
}

#[test]
fn frame_seq_folder_gets_two_images_per_frame_in_order() {
    let d = tmp("cli-frame-seq");
    let (ok, text) = odori(&[
        "render",
        "--layout",
        "frame-seq",
        "--size",
        "64x36",
        "--frames",
        "3..5",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["000000.png", "000001.png", "000002.png", "000003.png"]
    );
    assert_eq!(png_size(&d.join("000003.png")), (64, 36));
}

#[test]
fn single_png_and_layout_sizes() {
    let d = tmp("cli-single");
    std::fs::create_dir_all(&d).unwrap();
    for (layout, size) in [
        ("sbs", (130, 37)),
        ("tb", (65, 74)),
        ("sbs-half", (65, 37)),
        ("anaglyph", (65, 37)),
    ] {
        let f = d.join(format!("{layout}.png"));
        let (ok, text) = odori(&[
            "render",
            "--layout",
            layout,
            "--size",
            "65x37",
            "--out",
            f.to_str().unwrap(),
        ]);
        assert!(ok, "{layout}: {text}");
        assert_eq!(png_size(&f), size, "{layout}");
    }
    let f = d.join("cal.png");
    let (ok, text) = odori(&[
        "render",
        "--scene",
        "calibration",
        "--size",
        "64x36",
        "--out",
        f.to_str().unwrap(),
    ]);
    assert!(ok && text.contains("calibration"), "{text}");
    // No temporary files are left behind.
    assert!(std::fs::read_dir(&d).unwrap().all(|e| !e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .ends_with(".tmp")));
}

#[test]
fn errors_say_what_is_wrong() {
    let d = tmp("cli-errors");
    let out = d.join("x.png");
    let o = out.to_str().unwrap();
    let cases: [(&[&str], &str); 7] = [
        (
            &["render", "--frames", "0..700", "--out", o],
            "outside the motion, which has 592 frames",
        ),
        (
            &["render", "--frames", "5..5", "--out", o],
            "range is empty",
        ),
        (&["render", "--size", "64by36", "--out", o], "expected WxH"),
        (
            &["render", "--layout", "side-by-side", "--out", o],
            "[possible values: mono, sbs, sbs-half, tb, tb-half, frame-seq, anaglyph, frame-packing]",
        ),
        (
            &["render", "--frames", "0..3", "--out", o],
            "single .png but 3 images",
        ),
        (
            &["render", "--screen-width", "-2", "--out", o],
            "screen width must be",
        ),
        (
            &["render", "no-such-file.bvh", "--out", o],
            "no-such-file.bvh",
        ),
    ];
    for (args, want) in cases {
        let (ok, text) = odori(args);
        assert!(!ok, "{args:?} succeeded");
        assert!(text.contains(want), "{args:?}: {text}");
        assert!(!text.contains("panicked"), "{args:?}: {text}");
    }
    assert!(!out.exists());
}

#[test]
fn model_command_regenerates_identical_files() {
    let d = tmp("cli-model");
    let (ok, text) = odori(&["model", "--out", d.to_str().unwrap()]);
    assert!(ok, "{text}");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    for f in ["humanoid31.gltf", "humanoid31.bin"] {
        assert_eq!(
            std::fs::read(d.join(f)).unwrap(),
            std::fs::read(root.join(f)).unwrap(),
            "{f}"
        );
    }
}

use common::data_arg as data;

#[test]
fn info_json_has_frames_and_rate_for_every_real_file() {
    for (name, frames, rate) in [
        ("cmu_05_02_pirouette.bvh", 592, 120.0),
        ("01_01.bvh", 2752, 120.0),
        ("test_mocapbank.bvh", 455, 30.0),
        ("treadmill_events.c3d", 1206, 100.0),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_odori"))
            .args(["info", &data(name), "--json"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{name}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["frames"], frames, "{name}");
        assert!(
            (v["frame_rate"].as_f64().unwrap() - rate).abs() < 0.01,
            "{name}"
        );
        assert!(!v["conversions"].as_array().unwrap().is_empty(), "{name}");
    }
    let (ok, text) = odori(&["info", &data("treadmill_events.c3d")]);
    assert!(
        ok && text.contains("gaps:") && text.contains("LGroundReactionForce"),
        "{text}"
    );
}

#[test]
fn convert_writes_bvh_csv_and_a_report_that_render_plays() {
    let d = tmp("cli-convert");
    std::fs::create_dir_all(&d).unwrap();
    let bvh = d.join("gait.bvh");
    let report = d.join("gait.json");
    let (ok, text) = odori(&[
        "convert",
        &data("treadmill_events.c3d"),
        bvh.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    assert!(
        text.contains("left_foot") && text.contains("residual median"),
        "{text}"
    );
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    assert_eq!(r["frames"].as_array().unwrap().len(), 1206);
    assert!(r["per_effector"]["left_foot"]["median_m"].as_f64().unwrap() < 0.02);
    // The humanoid BVH: 6 root channels, then one per joint.
    let text = std::fs::read_to_string(&bvh).unwrap();
    assert!(text.contains("CHANNELS 6 Xposition Yposition Zposition"));
    assert_eq!(text.matches("CHANNELS 1 ").count(), 31);
    let csv = d.join("gait.csv");
    let (ok, text) = odori(&["convert", bvh.to_str().unwrap(), csv.to_str().unwrap()]);
    assert!(ok, "{text}");
    let png = d.join("gait.png");
    let (ok, text) = odori(&[
        "render",
        csv.to_str().unwrap(),
        "--size",
        "64x36",
        "--frames",
        "10..11",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    assert_eq!(png_size(&png), (128, 36));
    let (ok, text) = odori(&[
        "convert",
        &data("treadmill_events.c3d"),
        d.join("x.txt").to_str().unwrap(),
    ]);
    assert!(
        !ok && text.contains("must end in .bvh, .csv, .seq") && text.contains("x.txt"),
        "{text}"
    );
}

#[test]
fn synth_then_balance_then_render_as_a_user_would() {
    let d = tmp("cli-synth");
    std::fs::create_dir_all(&d).unwrap();
    let lib = d.join("hops.json");
    let (ok, text) = odori(&[
        "analyze",
        &data("01_01.bvh"),
        "--out",
        lib.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    let dance = d.join("dance.bvh");
    let report = d.join("synth.json");
    let (ok, text) = odori(&[
        "synth",
        "--library",
        lib.to_str().unwrap(),
        "--sequence",
        "P2 P10",
        "--loop",
        "2",
        "--out",
        dance.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(ok && text.contains("4 primitives, 3 joins"), "{text}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["joins"].as_array().unwrap().len(), 3);
    // The dance plays and balances.
    let png = d.join("f.png");
    let (ok, text) = odori(&[
        "render",
        dance.to_str().unwrap(),
        "--size",
        "64x36",
        "--frames",
        "10..11",
        "--overlay",
        "balance",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    let seq = d.join("dance.seq");
    let br = d.join("balance.json");
    let table = d.join("frames.csv");
    let (ok, text) = odori(&[
        "balance",
        dance.to_str().unwrap(),
        "--out",
        seq.to_str().unwrap(),
        "--report",
        br.to_str().unwrap(),
        "--frames",
        table.to_str().unwrap(),
    ]);
    assert!(ok && text.contains("after"), "{text}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&br).unwrap()).unwrap();
    for side in ["before", "after"] {
        let f = r[side]["zmp_inside_fraction"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&f), "{side}: {f}");
        assert!(r[side]["joint_change"]["left_knee_pitch"]["rms_deg"].is_number());
    }
    // The frame table: a row per frame, and as many frames outside as the report counts.
    let table = std::fs::read_to_string(&table).unwrap();
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len() as u64, r["before"]["frames"].as_u64().unwrap());
    assert!(table.starts_with("frame,time_s,left_on_floor,right_on_floor,"));
    for (side, col) in [("before", 6), ("after", 9)] {
        let outside = rows
            .iter()
            .filter(|row| row[col].parse::<f64>().is_ok_and(|d| d > 0.0))
            .count();
        let supported = rows.iter().filter(|row| !row[col].is_empty()).count();
        assert_eq!(
            outside as u64,
            r[side]["outside"]["frames"].as_u64().unwrap()
        );
        assert_eq!(
            supported as u64,
            r[side]["supported_frames"].as_u64().unwrap()
        );
    }
    assert!(r["thrown_out"]["frames"].is_u64());
    assert!(std::fs::read_to_string(&seq)
        .unwrap()
        .starts_with("# odori body motion"));
    // Mistakes get messages that say what to do.
    let (ok, text) = odori(&[
        "synth",
        "--library",
        lib.to_str().unwrap(),
        "--sequence",
        "P3 P42",
        "--out",
        dance.to_str().unwrap(),
    ]);
    assert!(
        !ok && text.contains("no primitive P42") && text.contains("P0"),
        "{text}"
    );
    let (ok, text) = odori(&[
        "synth",
        "--library",
        lib.to_str().unwrap(),
        "--sequence",
        " ",
        "--out",
        dance.to_str().unwrap(),
    ]);
    assert!(!ok && text.contains("sequence is empty"), "{text}");
    let old = d.join("old.json");
    let v1 = std::fs::read_to_string(&lib)
        .unwrap()
        .replacen("\"version\": 2", "\"version\": 1", 1);
    std::fs::write(&old, v1).unwrap();
    let (ok, text) = odori(&[
        "synth",
        "--library",
        old.to_str().unwrap(),
        "--sequence",
        "P0",
        "--out",
        dance.to_str().unwrap(),
    ]);
    assert!(
        !ok && text.contains("version 1") && text.contains("re-run odori analyze"),
        "{text}"
    );
    let (ok, text) = odori(&[
        "balance",
        dance.to_str().unwrap(),
        "--out",
        d.join("x.txt").to_str().unwrap(),
    ]);
    assert!(!ok && text.contains("x.txt"), "{text}");
}

#[test]
fn archive_and_search_as_a_researcher_would() {
    let d = tmp("cli-archive");
    let arc = d.join("arc");
    let a = arc.to_str().unwrap();
    let (ok, text) = odori(&["archive", "init", a]);
    assert!(ok, "{text}");
    let (ok, text) = odori(&["archive", "init", a]);
    assert!(!ok && text.contains("already an archive"), "{text}");
    // Empty: search says what to do.
    let (ok, text) = odori(&[
        "search",
        a,
        "--query",
        &data("01_01.bvh"),
        "--frames",
        "0..120",
    ]);
    assert!(!ok && text.contains("archive is empty"), "{text}");
    // A broken file among good ones: reported, the rest added, exit status says so.
    let (ok, text) = odori(&[
        "archive",
        "add",
        a,
        &data("01_01.bvh"),
        &data("malformed/truncated.c3d"),
        &data("test_mocapbank.bvh"),
    ]);
    assert!(
        !ok && text.contains("truncated.c3d") && text.contains("2 added"),
        "{text}"
    );
    let (ok, text) = odori(&["archive", "add", a, &data("01_01.bvh")]);
    assert!(
        ok && text.contains("already in the archive as 01_01.bvh"),
        "{text}"
    );
    let (ok, text) = odori(&["archive", "list", a]);
    assert!(
        ok && text.contains("01_01.bvh") && text.contains("test_mocapbank.bvh"),
        "{text}"
    );
    let png = d.join("matches.png");
    let (ok, text) = odori(&[
        "search",
        a,
        "--query",
        &data("01_01.bvh"),
        "--frames",
        "240..480",
        "--effector",
        "left_hand",
        "--top",
        "3",
        "--json",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    let json_start = text.find('{').unwrap();
    let v: serde_json::Value = serde_json::Deserializer::from_str(&text[json_start..])
        .into_iter::<serde_json::Value>()
        .next()
        .unwrap()
        .unwrap();
    let m = v["matches"].as_array().unwrap();
    assert_eq!(m.len(), 3);
    assert_eq!(m[0]["capture"], "01_01.bvh");
    assert_eq!(m[0]["distance"], 0.0);
    assert!(png.exists());
    // A query outside its file; a wrong effector name.
    let (ok, text) = odori(&[
        "search",
        a,
        "--query",
        &data("01_01.bvh"),
        "--frames",
        "9000..9100",
    ]);
    assert!(!ok && text.contains("outside the motion"), "{text}");
    let (ok, text) = odori(&[
        "search",
        a,
        "--query",
        &data("01_01.bvh"),
        "--frames",
        "0..100",
        "--effector",
        "nose",
    ]);
    assert!(!ok && text.contains("left_hand, right_hand"), "{text}");
    let (ok, text) = odori(&["archive", "remove", a, "test_mocapbank.bvh"]);
    assert!(ok, "{text}");
    let (ok, text) = odori(&["archive", "remove", a, "test_mocapbank.bvh"]);
    assert!(
        !ok && text.contains("no capture named test_mocapbank.bvh"),
        "{text}"
    );
    // Something that is not an archive.
    let junk = d.join("junk");
    std::fs::create_dir_all(&junk).unwrap();
    std::fs::write(
        junk.join("archive.sqlite"),
        b"not a database at all, sorry, just some text here",
    )
    .unwrap();
    let (ok, text) = odori(&["archive", "list", junk.to_str().unwrap()]);
    assert!(!ok && text.contains("not an odori archive"), "{text}");
}

#[test]
fn search_by_primitive_without_its_library_says_so() {
    // It used to panic ("clap requires --library": the requirement was on the other flag).
    let d = tmp("search-primitive");
    let (ok, text) = odori(&["search", d.to_str().unwrap(), "--primitive", "P0"]);
    assert!(!ok, "{text}");
    assert!(text.contains("--library"), "{text}");
    assert!(!text.contains("panicked"), "{text}");
}

#[test]
fn the_first_readme_command_prints_no_error_without_xdg_runtime_dir() {
    // Vulkan's loader opens libwayland, which used to print "error: XDG_RUNTIME_DIR is
    // invalid or not set" twice before a render that succeeded.
    let dir = tmp("xdg");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("one.png");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_odori"))
        .args(["render", "--size", "161x91", "--out", out.to_str().unwrap()])
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{text}");
    assert!(!text.to_lowercase().contains("error"), "{text}");
    assert!(out.exists());
}

#[test]
fn a_second_motion_is_drawn_beside_the_first() {
    // `--beside` draws another motion (the simulated robot, say) a metre to the dancer's
    // left: on the audience's right of the stage centre, where the plain render is empty.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-beside");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let hops = data("01_01.bvh");
    let shot = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let out_s = out.to_string_lossy().into_owned();
        let mut args = vec![
            "render", &hops, "--layout", "mono", "--size", "201x113", "--frames", "100..101",
            "--out", &out_s,
        ];
        args.extend(extra);
        let (ok, text) = odori(&args);
        assert!(ok, "{text}");
        odori::output::read_png(&out).unwrap()
    };
    let alone = shot("alone.png", &[]);
    let both = shot("both.png", &["--beside", &hops]);
    let (mut n, mut sx) = (0usize, 0u64);
    for y in 0..alone.height {
        for x in 0..alone.width {
            if alone.pixel(x, y) != both.pixel(x, y) {
                n += 1;
                sx += x as u64;
            }
        }
    }
    assert!(n > 200, "only {n} pixels changed");
    let cx = sx as f64 / n as f64;
    assert!(
        cx > alone.width as f64 / 2.0,
        "the second body is at x = {cx:.0}"
    );
    let (ok, text) = odori(&["render", "--scene", "calibration", "--beside", &hops]);
    assert!(!ok && text.contains("--beside"), "{text}");
}

#[test]
fn balance_takes_a_treadmill_walk_off_its_belt_and_names_a_bad_belt() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("belt.csv");
    let treadmill = common::data_arg("treadmill_events.c3d");
    let (ok, text) = common::odori(&[
        "balance",
        &treadmill,
        "--belt",
        "auto",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    assert!(
        text.contains("off the treadmill: the belt moves at"),
        "{text}"
    );
    let (ok, text) = common::odori(&["simulate", &treadmill, "--belt", "fast"]);
    assert!(!ok);
    assert!(
        text.contains("\"fast\": give auto, or the belt's velocity VX,VY"),
        "{text}"
    );
}

#[test]
fn the_physics_judge_writes_the_frame_table_of_what_it_hands_over() {
    // mac_walk1 (held out): no one-step filter keeps the robot up longer than the capture
    // (BENCHMARKS.md), so the input is handed over and its table has the same ZMP before
    // and after; the frames outside are the capture's own.
    let d = tmp("cli-physics-frames");
    std::fs::create_dir_all(&d).unwrap();
    let table = d.join("frames.csv");
    let (ok, text) = odori(&[
        "balance",
        &data("c3d/mac_walk1.c3d"),
        "--physics",
        "--out",
        d.join("w.csv").to_str().unwrap(),
        "--frames",
        table.to_str().unwrap(),
    ]);
    assert!(ok && text.contains("unchanged"), "{text}");
    let table = std::fs::read_to_string(&table).unwrap();
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 151);
    assert!(rows.iter().all(|r| r[4..7] == r[7..10]));
    let outside = rows
        .iter()
        .filter(|r| r[6].parse::<f64>().is_ok_and(|d| d > 0.0))
        .count();
    assert!(outside > 100, "{outside} of 151 outside");
}
