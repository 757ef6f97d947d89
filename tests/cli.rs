//! The `odori` command as a user runs it: outputs, file names, and error messages.

use std::path::Path;
use std::process::Command;

fn odori(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_odori"))
        .args(args)
        .output()
        .expect("runs");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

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
            &["render", "--frames", "0..500", "--out", o],
            "outside the motion, which has 120 frames",
        ),
        (
            &["render", "--frames", "5..5", "--out", o],
            "range is empty",
        ),
        (&["render", "--size", "64by36", "--out", o], "expected WxH"),
        (
            &["render", "--layout", "side-by-side", "--out", o],
            "unknown layout",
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
