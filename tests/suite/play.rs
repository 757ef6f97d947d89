//! The theatre window under Xvfb with lavapipe: what the window shows equals the offscreen
//! render of the same frame in every layout, frame-sequential eyes follow the refresh
//! count, and session files are read (and refused with the line) as a technician writes
//! them. Needs Xvfb (scripts/setup-debian.sh installs it).

use crate::common;

use common::{odori_on, Xvfb};
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn log_lines(p: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

#[test]
fn the_window_shows_the_offscreen_render_in_every_layout() {
    let x = Xvfb::start();
    let d = tmp("play-layouts");
    // layout, window size, eye size for `odori render`.
    let cases = [
        ("mono", "320x180", "320x180"),
        ("sbs", "320x180", "160x180"),
        ("sbs-half", "320x180", "320x180"),
        ("tb", "320x180", "320x90"),
        ("tb-half", "320x180", "320x180"),
        ("anaglyph", "320x180", "320x180"),
        ("frame-packing", "320x368", "320x180"),
        ("frame-seq", "320x180", "320x180"),
    ];
    for (layout, window, eye) in cases {
        let shot = d.join(format!("{layout}-window.png"));
        let log = d.join(format!("{layout}.jsonl"));
        let (ok, text) = odori_on(
            Some(&x.1),
            &[
                "play",
                "--layout",
                layout,
                "--size",
                window,
                "--start-frame",
                "100",
                "--paused",
                "--no-hud",
                "--quit-after",
                "8",
                "--screenshot",
                &format!("5:{}", shot.display()),
                "--log",
                log.to_str().unwrap(),
            ],
        );
        assert!(ok, "{layout}: {text}");
        let reference = d.join(format!("{layout}-offscreen"));
        let (ok, text) = odori_on(
            None,
            &[
                "render",
                "--layout",
                layout,
                "--size",
                eye,
                "--frames",
                "100..101",
                "--out",
                reference.to_str().unwrap(),
            ],
        );
        assert!(ok, "{layout}: {text}");
        let lines = log_lines(&log);
        // frame-seq: compare with the eye that present 5 showed.
        let index = if layout == "frame-seq" && lines[5]["eye"] == "Right" {
            1
        } else {
            0
        };
        let want =
            odori::output::read_png(&reference.join(odori::output::sequence_name(index))).unwrap();
        let got = odori::output::read_png(&shot).unwrap();
        assert_eq!(
            (got.width, got.height),
            (want.width, want.height),
            "{layout}"
        );
        let differ = got
            .pixels
            .chunks(4)
            .zip(want.pixels.chunks(4))
            .filter(|(a, b)| {
                a.iter()
                    .zip(b.iter())
                    .take(3)
                    .any(|(x, y)| x.abs_diff(*y) > 2)
            })
            .count();
        println!("{layout}: {differ} pixels differ by more than 2");
        assert!(
            differ <= (got.width * got.height / 100) as usize,
            "{layout}: {differ} pixels differ"
        );
    }
}

#[test]
fn frame_sequential_eyes_follow_the_refresh_count() {
    let x = Xvfb::start();
    let d = tmp("play-eyes");
    for swap in [false, true] {
        let log = d.join(format!("eyes-{swap}.jsonl"));
        let mut args = vec![
            "play",
            "--layout",
            "frame-seq",
            "--size",
            "160x90",
            "--quit-after",
            "240",
            "--no-hud",
            "--sync-mark",
            "--log",
            log.to_str().unwrap(),
        ];
        if swap {
            args.push("--swap-eyes");
        }
        let (ok, text) = odori_on(Some(&x.1), &args);
        assert!(ok, "{text}");
        let lines = log_lines(&log);
        assert_eq!(lines.len(), 240);
        let mut alternations = 0;
        for (i, l) in lines.iter().enumerate() {
            let refresh = l["refresh"].as_u64().unwrap();
            let left = (refresh % 2 == 0) != swap;
            assert_eq!(
                l["eye"],
                if left { "Left" } else { "Right" },
                "present {i}: {l}"
            );
            if i > 0 && lines[i - 1]["eye"] != l["eye"] {
                alternations += 1;
            }
        }
        // Without drops every present alternates; a drop repeats an eye once, never swaps
        // the order (checked above against the refresh count).
        let dropped = lines.last().unwrap()["dropped"].as_u64().unwrap();
        println!(
            "swap {swap}: {alternations} alternations in 240 presents, {dropped} refreshes dropped"
        );
        assert!(
            alternations as u64 + 2 * dropped >= 239,
            "{alternations} alternations, {dropped} dropped"
        );
    }
}

#[test]
fn sessions_play_and_bad_ones_name_the_line() {
    let x = Xvfb::start();
    let d = tmp("play-session");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let good = d.join("show.toml");
    std::fs::write(
        &good,
        format!(
            "[screen]\nwidth = 3.2\nheight = 1.8\ndistance = 4.0\n\n[stereo]\neye_separation = 0.06\nlayout = \"sbs-half\"\nsync_mark = true\n\n[display]\nsize = \"320x180\"\n\n[playlist]\nloop = true\npause_s = 0.0\nitems = [\"{}\", {{ file = \"{}\", repeat = 2 }}]\n",
            data.join("test_mocapbank.bvh").display(),
            data.join("cmu_05_02_pirouette.bvh").display()
        ),
    )
    .unwrap();
    let log = d.join("show.jsonl");
    let (ok, text) = odori_on(
        Some(&x.1),
        &[
            "play",
            "--session",
            good.to_str().unwrap(),
            "--quit-after",
            "20",
            "--log",
            log.to_str().unwrap(),
        ],
    );
    assert!(ok && text.contains("sbs-half"), "{text}");
    assert!(log_lines(&log).iter().all(|l| l["layout"] == "sbs-half"));
    for (body, line, what) in [
        (
            "[screen]\nwidth = 3.2\n\n[stereo]\nlayout = \"sideways\"\n",
            5,
            "sideways",
        ),
        ("[stereo]\neye_separation = 0.06\ncolour = 3\n", 3, "colour"),
        (
            "[playlist]\nitems = [\n  \"nowhere.bvh\",\n]\n",
            3,
            "nowhere.bvh",
        ),
        ("[display]\nsize = 320x180\n", 2, ""),
    ] {
        let bad = d.join("bad.toml");
        std::fs::write(&bad, body).unwrap();
        let (ok, text) = odori_on(
            Some(&x.1),
            &[
                "play",
                "--session",
                bad.to_str().unwrap(),
                "--quit-after",
                "2",
            ],
        );
        assert!(
            !ok && text.contains(&format!("bad.toml line {line}")) && text.contains(what),
            "{body}: {text}"
        );
    }
}

#[test]
fn the_keys_do_what_the_list_says() {
    let x = Xvfb::start();
    let d = tmp("play-keys");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let log = d.join("keys.jsonl");
    let mut player = Command::new(env!("CARGO_BIN_EXE_odori"))
        .args([
            "play",
            data.join("test_mocapbank.bvh").to_str().unwrap(),
            data.join("cmu_05_02_pirouette.bvh").to_str().unwrap(),
        ])
        .args([
            "--size",
            "320x180",
            "--quit-after",
            "100000",
            "--log",
            log.to_str().unwrap(),
        ])
        .env("DISPLAY", &x.1)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .stderr(std::fs::File::create(d.join("player.stderr")).unwrap())
        .spawn()
        .unwrap();
    let xdo = |args: &[&str]| {
        Command::new("xdotool")
            .args(args)
            .env("DISPLAY", &x.1)
            .stderr(std::process::Stdio::null())
            .output()
            .expect("xdotool runs (scripts/setup-debian.sh installs it)")
    };
    let mut window = String::new();
    // Generous: under a loaded CI machine the player may take a while to open.
    for _ in 0..600 {
        window = String::from_utf8_lossy(&xdo(&["search", "--name", "^odori$"]).stdout)
            .lines()
            .next()
            .unwrap_or("")
            .to_string();
        if !window.is_empty() || player.try_wait().ok().flatten().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    // When it fails, say why: the player's exit status (it may have quit) and what it said.
    assert!(
        !window.is_empty(),
        "no odori window appeared in 60 s; the player {}; its stderr: {}",
        match player.try_wait() {
            Ok(Some(status)) => format!("exited with {status}"),
            _ => "is still running".to_string(),
        },
        std::fs::read_to_string(d.join("player.stderr")).unwrap_or_default()
    );
    // No window manager under Xvfb: give the window the keyboard by hand.
    xdo(&["windowfocus", &window]);
    xdo(&["mousemove", "--window", &window, "50", "50"]);
    // Keys go in once the player is presenting (its log has lines).
    let t0 = std::time::Instant::now();
    while log_lines(&log).len() < 5 && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    std::thread::sleep(std::time::Duration::from_millis(500));
    let keys = [
        "space",
        "bracketright",
        "s",
        "minus",
        "Tab",
        "n",
        "h",
        "m",
        "question",
        "l",
    ];
    for k in keys {
        xdo(&["key", k]);
        std::thread::sleep(std::time::Duration::from_millis(250));
    }
    let state = |l: &serde_json::Value| {
        (
            l["playing"].as_bool().unwrap(),
            l["speed"].as_f64().unwrap(),
            l["swap"].as_bool().unwrap(),
            l["eye_sep_mm"].as_f64().unwrap(),
            l["layout"].as_str().unwrap().to_string(),
            l["item"].as_u64().unwrap(),
            (
                l["hud"].as_bool().unwrap(),
                l["sync_mark"].as_bool().unwrap(),
                l["help"].as_bool().unwrap(),
                l["looping"].as_bool().unwrap(),
            ),
        )
    };
    // The last presented frame's state, once the player has caught up with the keys.
    let settled = |want: &dyn Fn(&serde_json::Value) -> bool| {
        let t0 = std::time::Instant::now();
        loop {
            let last = log_lines(&log).last().cloned().unwrap();
            if want(&last) || t0.elapsed().as_secs() > 30 {
                return last;
            }
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
    };
    let after = state(&settled(&|l: &serde_json::Value| l["looping"] == true));
    assert_eq!(
        after,
        (
            false,
            1.1,
            true,
            60.0,
            "sbs".to_string(),
            1,
            (false, true, true, true)
        ),
        "after {keys:?}"
    );
    xdo(&["key", "0"]);
    std::thread::sleep(std::time::Duration::from_millis(250));
    let reset = state(&settled(&|l: &serde_json::Value| l["speed"] == 1.0));
    assert_eq!(
        (reset.1, reset.3),
        (1.0, 65.0),
        "0 resets speed and eye separation"
    );
    xdo(&["key", "q"]);
    let t0 = std::time::Instant::now();
    loop {
        if let Some(status) = player.try_wait().unwrap() {
            assert!(status.success(), "q quits cleanly: {status}");
            break;
        }
        assert!(t0.elapsed().as_secs() < 20, "q did not quit the player");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

#[test]
fn an_x_server_screenshot_of_the_window_equals_the_offscreen_render() {
    // The X server's own pixels (ffmpeg's x11grab), not the swap chain's.
    let x = Xvfb::start();
    let d = tmp("play-x11grab");
    let mut player = Command::new(env!("CARGO_BIN_EXE_odori"))
        .args([
            "play",
            "--layout",
            "sbs",
            "--size",
            "320x180",
            "--start-frame",
            "100",
            "--paused",
            "--no-hud",
            "--quit-after",
            "100000",
        ])
        .env("DISPLAY", &x.1)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(2500));
    let shot = d.join("x11grab.png");
    let grab = Command::new("ffmpeg")
        .args([
            "-v",
            "error",
            "-y",
            "-f",
            "x11grab",
            "-video_size",
            "320x180",
            "-i",
            &format!("{}+0,0", x.1),
            "-frames:v",
            "1",
        ])
        .arg(&shot)
        .output()
        .expect("ffmpeg runs");
    let _ = player.kill();
    let _ = player.wait();
    assert!(
        grab.status.success(),
        "{}",
        String::from_utf8_lossy(&grab.stderr)
    );
    let reference = d.join("offscreen.png");
    let (ok, text) = odori_on(
        None,
        &[
            "render",
            "--layout",
            "sbs",
            "--size",
            "160x180",
            "--frames",
            "100..101",
            "--out",
            reference.to_str().unwrap(),
        ],
    );
    assert!(ok, "{text}");
    let (a, b) = (
        odori::output::read_png(&shot).unwrap(),
        odori::output::read_png(&reference).unwrap(),
    );
    assert_eq!((a.width, a.height), (b.width, b.height));
    let differ = a
        .pixels
        .chunks(4)
        .zip(b.pixels.chunks(4))
        .filter(|(p, q)| {
            p.iter()
                .zip(q.iter())
                .take(3)
                .any(|(x, y)| x.abs_diff(*y) > 2)
        })
        .count();
    println!("x11grab: {differ} pixels differ by more than 2");
    assert!(differ <= 576, "{differ} pixels differ (1 % allowed)");
}

#[test]
fn in_packed_layouts_each_eye_shows_the_whole_heads_up_line() {
    // The heads-up line is drawn into each eye's image at the same place (zero parallax):
    // in side-by-side and top-bottom the two eyes' corners hold the same pixels, and the
    // line is wrapped to one eye's width rather than running across both.
    let x = Xvfb::start();
    let d = tmp("play-hud-eyes");
    for (layout, size) in [("sbs", "641x241"), ("tb", "641x361")] {
        let shot = d.join(format!("{layout}.png"));
        let (ok, text) = odori_on(
            Some(&x.1),
            &[
                "play",
                "--layout",
                layout,
                "--size",
                size,
                "--paused",
                "--quit-after",
                "34",
                "--screenshot",
                &format!("32:{}", shot.display()),
            ],
        );
        assert!(ok, "{layout}: {text}");
        let img = odori::output::read_png(&shot).unwrap();
        let (w, h) = (img.width, img.height);
        let (dx, dy) = if layout == "sbs" {
            (w / 2, 0)
        } else {
            (0, h / 2)
        };
        let px = |x: u32, y: u32| {
            let i = 4 * (y * w + x) as usize;
            [img.pixels[i], img.pixels[i + 1], img.pixels[i + 2]]
        };
        // The band: dark (10, 10, 14) at the eye's top-left corner, with light text in it.
        let band = |x0: u32, y0: u32| {
            let mut text_pixels = 0;
            for y in y0..y0 + 12 {
                for x in x0..x0 + 200 {
                    let p = px(x, y);
                    text_pixels += (p[0] > 200 && p[1] > 200) as usize;
                }
            }
            text_pixels
        };
        let (left, right) = (band(0, 0), band(dx, dy));
        assert!(
            left > 50,
            "{layout}: no heads-up text in the first eye ({left} text pixels)"
        );
        assert_eq!(
            left, right,
            "{layout}: the second eye's heads-up line differs"
        );
        for y in 0..12 {
            for x in 0..200 {
                assert_eq!(px(x, y), px(x + dx, y + dy), "{layout}: pixel {x},{y}");
            }
        }
    }
}
