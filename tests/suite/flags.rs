//! Every subcommand driven with missing, unknown, conflicting and malformed flags: each
//! must stop with a message that says what is wrong and a failing exit code — never a
//! panic, never a hang, never work started on a value that makes no sense.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::common;
use common::data_arg as data;

fn scratch() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("flags");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs odori with `args` (no display, 60 s at most): exit code and all it printed.
fn run(args: &[String]) -> (Option<i32>, String) {
    let dir = scratch_dir();
    let mut child = Command::new(env!("CARGO_BIN_EXE_odori"))
        .args(args)
        .current_dir(&dir)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if started.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("odori {args:?} still running after 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    (out.status.code(), text)
}

fn scratch_dir() -> PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(scratch).clone()
}

fn refused(args: &[&str], says: &str) {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let (code, text) = run(&args);
    assert!(
        !text.contains("panicked") && !text.contains("RUST_BACKTRACE"),
        "odori {args:?} panicked:\n{text}"
    );
    assert!(
        matches!(code, Some(c) if c != 0),
        "odori {args:?} should fail, exit {code:?}:\n{text}"
    );
    assert!(
        text.to_lowercase().contains(&says.to_lowercase()),
        "odori {args:?} should say {says:?}:\n{text}"
    );
}

const SUBCOMMANDS: [&str; 14] = [
    "render", "export", "play", "info", "convert", "analyze", "synth", "balance", "simulate",
    "archive", "search", "model", "bench", "stream",
];

#[test]
fn unknown_flags_are_refused_by_every_subcommand() {
    for sub in SUBCOMMANDS {
        refused(&[sub, "--no-such-flag"], "unexpected argument");
    }
}

#[test]
fn missing_inputs_are_named() {
    let missing = "no-such-capture.bvh";
    refused(&["info", missing], missing);
    refused(&["convert", missing, "out.bvh"], missing);
    refused(&["analyze", missing, "--out", "l.json"], missing);
    refused(&["balance", missing, "--out", "b.bvh"], missing);
    refused(&["simulate", missing], missing);
    refused(
        &[
            "stream",
            missing,
            "--protocol",
            "vmc",
            "--to",
            "127.0.0.1:9",
        ],
        missing,
    );
    refused(
        &[
            "synth",
            "--library",
            "no-such.json",
            "--sequence",
            "P0",
            "--out",
            "d.bvh",
        ],
        "no-such.json",
    );
    refused(&["render", missing, "--out", "x.png"], missing);
    refused(&["export", missing, "--out", "x.mkv"], missing);
    refused(&["play", missing], missing);
    refused(
        &[
            "search",
            "no-such-archive",
            "--query",
            missing,
            "--frames",
            "0..10",
        ],
        "no-such-archive",
    );
    // Required flags.
    refused(&["synth", "--library", "l.json"], "--sequence");
    refused(&["balance", &data("01_01.bvh")], "--out");
}

#[test]
fn values_that_make_no_sense_are_refused_before_any_work() {
    let hops = data("01_01.bvh");
    for (flag, value) in [
        ("--screen-width", "NaN"),
        ("--screen-height", "-1"),
        ("--screen-distance", "inf"),
        ("--eye-sep", "NaN"),
        ("--stage-depth", "NaN"),
    ] {
        refused(&["render", &hops, "--out", "x.png", flag, value], flag);
    }
    refused(
        &["render", &hops, "--out", "x.png", "--size", "0x0"],
        "size",
    );
    refused(&["render", &hops, "--out", "x.png", "--size", "12"], "size");
    refused(&["render", &hops, "--frames", "5..2", "--out", "d"], "5..2");
    refused(
        &["render", &hops, "--frames", "abc", "--out", "d"],
        "frames",
    );
    refused(&["export", &hops, "--out", "x.mkv", "--fps", "NaN"], "fps");
    refused(
        &["export", &hops, "--out", "x.mkv", "--eye-sep", "NaN"],
        "eye",
    );
    refused(&["export", &hops, "--out", "x.xyz"], "x.xyz");
    refused(&["play", &hops, "--eye-sep", "NaN"], "eye");
    refused(&["convert", &hops, "out.xyz"], "out.xyz");
    refused(
        &["analyze", &hops, "--out", "l.json", "--sigma", "NaN"],
        "sigma",
    );
    refused(
        &["analyze", &hops, "--out", "l.json", "--threshold", "-1"],
        "threshold",
    );
    refused(
        &["balance", &hops, "--out", "b.bvh", "--margin", "NaN"],
        "margin",
    );
    refused(
        &["balance", &hops, "--out", "b.bvh", "--contact-speed", "-1"],
        "contact-speed",
    );
    for h in ["0", "0.5", "NaN"] {
        refused(
            &["balance", &hops, "--out", "b.bvh", "--contact-height", h],
            "contact-height",
        );
    }
    refused(&["balance", &hops, "--out", "b.xyz"], "b.xyz");
    refused(
        &[
            "balance",
            &hops,
            "--out",
            "b.bvh",
            "--leg-tasks",
            "--flat-feet",
        ],
        "--flat-feet",
    );
    refused(
        &[
            "balance",
            &hops,
            "--out",
            "b.bvh",
            "--physics",
            "--leg-tasks",
        ],
        "--leg-tasks",
    );
    refused(&["simulate", &hops, "--step-hz", "NaN"], "step-hz");
    // A replay's start needs its floor, and the floor a finite height.
    refused(&["simulate", &hops, "--start-frame", "3"], "--floor");
    refused(
        &["simulate", &hops, "--start-frame", "3", "--floor", "NaN"],
        "--floor",
    );
    refused(
        &[
            "simulate",
            &hops,
            "--track",
            "t.csv",
            "--track-lookahead",
            "11",
        ],
        "--track-lookahead 11: at most 10",
    );
    for spot in ["0", "NaN", "11"] {
        let args = ["simulate", &hops, "--track", "t.csv", "--track-spot", spot];
        refused(&args, &format!("--track-spot {spot}: must be between"));
    }
    refused(&["simulate", &hops, "--track-spot", "0.1"], "--track");
    for rate in ["NaN", "-5", "0"] {
        let args = [
            "stream",
            &hops,
            "--protocol",
            "mvn",
            "--to",
            "127.0.0.1:9",
            "--rate",
            rate,
        ];
        refused(&args, "rate");
    }
    refused(
        &["stream", &hops, "--protocol", "osc", "--to", "127.0.0.1:9"],
        "invalid value",
    );
    refused(
        &["stream", &hops, "--protocol", "mvn", "--to", "no such host"],
        "--to",
    );
    refused(
        &["play", "--live", "osc://127.0.0.1:9"],
        "osc://127.0.0.1:9",
    );
    refused(&["play", "--from", "127.0.0.1"], "--live");
    refused(
        &["play", "--live", "mvn://127.0.0.1:0", "--record", "x.xyz"],
        "x.xyz",
    );
    refused(
        &["play", &hops, "--live", "mvn://127.0.0.1:0"],
        "cannot be used with",
    );
    refused(&["simulate", &hops, "--friction", "0"], "friction");
    refused(&["simulate", &hops, "--out", "s.xyz"], "s.xyz");
    for n in ["0", "-1"] {
        let synth = [
            "synth",
            "--library",
            "l.json",
            "--sequence",
            "P0",
            "--out",
            "d.bvh",
        ];
        refused(&[&synth[..], &["--loop", n]].concat(), "loop");
    }
    refused(
        &[
            "search", "a.sqlite", "--query", &hops, "--frames", "0..10", "--top", "0",
        ],
        "top",
    );
}

#[test]
fn conflicting_flags_are_refused() {
    let hops = data("01_01.bvh");
    refused(
        &[
            "search",
            "a.sqlite",
            "--primitive",
            "P0",
            "--library",
            "l.json",
            "--query",
            &hops,
        ],
        "cannot be used with",
    );
    refused(
        &["search", "a.sqlite", "--library", "l.json"],
        "--primitive",
    );
}

#[test]
fn every_command_that_renders_takes_the_same_theatre_flags_and_session() {
    // The same screen flags and session file reach render, export and play; a bad value
    // is named by its flag, a bad session line by its file and line, in all three.
    let d = scratch_dir();
    let bad = d.join("bad-size.toml");
    std::fs::write(
        &bad,
        "[screen]\nwidth = 3.0\n\n[display]\nsize = \"wide\"\n",
    )
    .unwrap();
    let bad = bad.to_string_lossy().into_owned();
    let cases: [&[&str]; 3] = [
        &["render", "--out", "x.png"],
        &["export", "--out", "x.mkv"],
        &["play"],
    ];
    for command in cases {
        for (flags, says) in [
            (&["--screen-width", "-2"][..], "--screen-width"),
            (&["--screen-distance", "0"][..], "--screen-distance"),
            (&["--session", &bad][..], "bad-size.toml line 5"),
        ] {
            refused(&[command, flags].concat(), says);
        }
    }
}

#[test]
fn a_render_follows_the_session_file_unless_a_flag_says_otherwise() {
    // sessions/show.toml asks for frame-seq: two images a frame; --layout sbs wins over it.
    let session = Path::new(env!("CARGO_MANIFEST_DIR")).join("sessions/show.toml");
    let session = session.to_string_lossy().into_owned();
    let d = scratch_dir();
    for (layout, images) in [(None, 2), (Some("sbs"), 1)] {
        let out = d.join(format!("session-{}", layout.unwrap_or("file")));
        let mut args = vec![
            "render".to_string(),
            "--session".into(),
            session.clone(),
            "--frames".into(),
            "0..1".into(),
            "--size".into(),
            "161x91".into(),
            "--out".into(),
            out.to_string_lossy().into_owned(),
        ];
        if let Some(l) = layout {
            args.extend(["--layout".into(), l.into()]);
        }
        let (code, text) = run(&args);
        assert_eq!(code, Some(0), "{text}");
        let n = std::fs::read_dir(&out).unwrap().count();
        assert_eq!(n, images, "layout {layout:?}: {text}");
    }
}

#[test]
fn every_command_that_reads_a_motion_takes_the_same_mapping_flag() {
    // One motion group: a missing mapping file is named the same way by every command.
    let hops = data("01_01.bvh");
    let cases: [&[&str]; 6] = [
        &["render", &hops, "--out", "x.png"],
        &["export", &hops, "--out", "x.mkv"],
        &["analyze", &hops],
        &["balance", &hops, "--out", "b.bvh"],
        &["simulate", &hops],
        &["stream", &hops, "--protocol", "vmc", "--to", "127.0.0.1:9"],
    ];
    for args in cases {
        refused(
            &[args, &["--mapping", "no-such-map.toml"]].concat(),
            "no-such-map.toml",
        );
    }
}
