//! `odori export` as a user runs it: ffprobe must see the size, frame count, rate and
//! stereo signalling that were asked for; an interrupted export leaves no corrupt file and
//! a PNG export resumes to the same images. Needs ffmpeg/ffprobe (scripts/setup-debian.sh).

use crate::common;

use common::odori;
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn probe(file: &Path, extra: &[&str]) -> serde_json::Value {
    let out = Command::new("ffprobe")
        .args(["-v", "error", "-of", "json"])
        .args(extra)
        .arg(file)
        .output()
        .expect("ffprobe runs (scripts/setup-debian.sh installs ffmpeg)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn stream(file: &Path) -> serde_json::Value {
    probe(
        file,
        &["-count_frames", "-select_streams", "v:0", "-show_streams"],
    )["streams"][0]
        .clone()
}

/// Exports frames 0..24 of the built-in dance (eyes 160×90) and probes the video stream.
fn export(out: &Path, layout: &str, fps: Option<&str>) -> serde_json::Value {
    let mut args = vec!["export", "--out", out.to_str().unwrap(), "--layout", layout];
    args.extend(["--size", "160x90", "--frames", "0..24"]);
    if let Some(f) = fps {
        args.extend(["--fps", f]);
    }
    let (ok, text) = odori(&args);
    assert!(ok, "{layout}: {text}");
    stream(out)
}

fn size(s: &serde_json::Value) -> (i64, i64) {
    (s["width"].as_i64().unwrap(), s["height"].as_i64().unwrap())
}

#[test]
fn mkv_and_mp4_carry_size_count_rate_and_stereo_mode() {
    let d = tmp("export-video");
    let mkv = d.join("dance.mkv");
    let s = export(&mkv, "sbs", None);
    assert_eq!(size(&s), (320, 90));
    assert_eq!(s["nb_read_frames"], "24");
    assert_eq!(s["r_frame_rate"], "120/1");
    assert_eq!(s["tags"]["stereo_mode"], "left_right", "{s:#}");
    assert_eq!(s["side_data_list"][0]["type"], "side by side", "{s:#}");

    let mp4 = d.join("dance.mp4");
    let s = export(&mp4, "tb", Some("60"));
    assert_eq!(size(&s), (160, 180));
    assert_eq!(
        s["nb_read_frames"], "12",
        "0..24 at 120 frames/s is 0.2 s: 12 frames at 60"
    );
    assert_eq!(s["r_frame_rate"], "60/1");
    // The H.264 frame-packing SEI: ffprobe reports it as Stereo 3D side data per frame.
    let f = probe(
        &mp4,
        &[
            "-select_streams",
            "v:0",
            "-read_intervals",
            "%+#1",
            "-show_frames",
        ],
    );
    let sd = f["frames"][0]["side_data_list"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    assert!(
        sd.iter().any(|x| x["side_data_type"] == "Stereo 3D"),
        "{f:#}"
    );

    // Frame-sequential: two video frames per motion frame, at twice the rate.
    let seq = d.join("seq.mkv");
    let s = export(&seq, "frame-seq", Some("60"));
    assert_eq!(size(&s), (160, 90));
    assert_eq!(s["nb_read_frames"], "24");
    assert_eq!(s["r_frame_rate"], "120/1");
    assert_eq!(s["tags"]["stereo_mode"], "block_lr", "{s:#}");
    // Nothing but the finished files is left beside them.
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["dance.mkv", "dance.mp4", "seq.mkv"]);
}

#[test]
fn a_killed_export_leaves_no_corrupt_file_and_a_png_export_resumes_to_the_same_result() {
    let d = tmp("export-kill");
    let args = |out: &Path| -> Vec<String> {
        [
            "export",
            "--out",
            out.to_str().unwrap(),
            "--layout",
            "sbs-half",
            "--size",
            "96x54",
            "--frames",
            "0..240",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    // Uninterrupted reference.
    let whole = d.join("whole");
    let (ok, text) = odori(&args(&whole).iter().map(String::as_str).collect::<Vec<_>>());
    assert!(ok, "{text}");
    // Killed part-way.
    let part = d.join("part");
    let mut child = Command::new(env!("CARGO_BIN_EXE_odori"))
        .args(args(&part))
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    loop {
        let n = std::fs::read_dir(&part).map(|r| r.count()).unwrap_or(0);
        if n >= 20 || t0.elapsed().as_secs() > 60 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let pngs: Vec<PathBuf> = std::fs::read_dir(&part)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    assert!(
        !pngs.is_empty() && pngs.len() < 240,
        "{} images after the kill",
        pngs.len()
    );
    for p in &pngs {
        odori::output::read_png(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
    // Resume: only the rest is exported, and the result equals the reference.
    let (ok, text) = odori(&args(&part).iter().map(String::as_str).collect::<Vec<_>>());
    assert!(ok && text.contains("already in"), "{text}");
    for i in 0..240 {
        let n = odori::output::sequence_name(i);
        let (a, b) = (
            odori::output::read_png(&whole.join(&n)).unwrap(),
            odori::output::read_png(&part.join(&n)).unwrap(),
        );
        assert!(a == b, "{n} differs after resuming");
    }
    let extra: Vec<_> = std::fs::read_dir(&part)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_none_or(|x| x != "png"))
        .collect();
    assert!(extra.is_empty(), "temporary files left: {extra:?}");

    // A video killed part-way leaves nothing under its name.
    let mkv = d.join("killed.mkv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_odori"))
        .args(["export", "--out", mkv.to_str().unwrap(), "--size", "96x54"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!mkv.exists(), "a killed export left {}", mkv.display());
}

#[test]
fn export_says_what_is_wrong() {
    let d = tmp("export-errors");
    let out = Command::new(env!("CARGO_BIN_EXE_odori"))
        .args([
            "export",
            "--out",
            d.join("x.mkv").to_str().unwrap(),
            "--frames",
            "0..2",
        ])
        .env("ODORI_FFMPEG", "/nonexistent/ffmpeg")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && text.contains("needs ffmpeg") && text.contains("x.mkv"),
        "{text}"
    );
    let (ok, text) = odori(&["export", "--out", d.join("x.avi").to_str().unwrap()]);
    assert!(!ok && text.contains(".mkv or .mp4"), "{text}");
    let (ok, text) = odori(&[
        "export",
        "--out",
        d.join("f").to_str().unwrap(),
        "--frames",
        "900..1000",
    ]);
    assert!(!ok && text.contains("outside the motion"), "{text}");
}
