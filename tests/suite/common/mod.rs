//! Helpers shared by the integration tests: a GPU context (failing, never skipping, when
//! there is no adapter), golden-image comparison with a stated tolerance, and centroids.
#![allow(dead_code)]

use odori::humanoid::Model;
use odori::render::scene::MeshLibrary;
use odori::render::{GpuContext, Offscreen, Renderer, RgbaImage, Scene};
use odori::stereo::{ImagePlan, StereoRig};
use std::path::{Path, PathBuf};

pub struct Gpu {
    pub ctx: GpuContext,
    pub model: Model,
    pub library: MeshLibrary,
    pub renderer: Renderer,
    pub offscreen: Offscreen,
}

impl Gpu {
    pub fn new() -> Gpu {
        let ctx = GpuContext::headless()
            .unwrap_or_else(|e| panic!("render tests need a GPU adapter (lavapipe): {e}"));
        let model = Model::builtin().expect("built-in model loads");
        let library = MeshLibrary::for_model(&model);
        let renderer = Renderer::new(&ctx, &library.meshes, wgpu::TextureFormat::Rgba8UnormSrgb);
        Gpu {
            ctx,
            model,
            library,
            renderer,
            offscreen: Offscreen::default(),
        }
    }

    pub fn render(&mut self, plan: &ImagePlan, scene: &Scene, rig: &StereoRig) -> RgbaImage {
        self.offscreen
            .render(&self.ctx, &mut self.renderer, plan, scene, rig)
            .expect("render succeeds")
    }
}

/// How far an image may be from its reference: a pixel is an outlier when any channel
/// differs by more than `tolerance`; at most `max_outliers` of them are allowed.
#[derive(Debug, Clone, Copy)]
pub struct Tolerance {
    pub tolerance: u8,
    pub max_outliers: usize,
}

/// The result of a golden comparison; must be asserted.
#[must_use]
pub struct Snapshot {
    pub outliers: usize,
    pub max_diff: u8,
    pub message: String,
}

impl Snapshot {
    pub fn assert_ok(self) {
        assert!(self.message.is_empty(), "{}", self.message);
    }
}

pub fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Compares `actual` with `tests/golden/NAME.png`. A missing reference fails; setting
/// `ODORI_UPDATE_GOLDEN=1` (re)writes it instead. On failure `actual` and a difference
/// image are written to `target/golden-failures/`.
pub fn check_golden(name: &str, actual: &RgbaImage, tol: Tolerance) -> Snapshot {
    let path = golden_dir().join(format!("{name}.png"));
    if std::env::var_os("ODORI_UPDATE_GOLDEN").is_some_and(|v| v == "1") {
        odori::output::write_png(&path, actual).expect("write golden");
        return Snapshot {
            outliers: 0,
            max_diff: 0,
            message: String::new(),
        };
    }
    let fail_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/golden-failures");
    let expected = match odori::output::read_png(&path) {
        Ok(img) => img,
        Err(e) => {
            return Snapshot {
                outliers: usize::MAX,
                max_diff: 255,
                message: format!(
                    "golden reference {} is missing or unreadable ({e}); run with \
                     ODORI_UPDATE_GOLDEN=1 to create it on purpose",
                    path.display()
                ),
            }
        }
    };
    if (expected.width, expected.height) != (actual.width, actual.height) {
        return Snapshot {
            outliers: usize::MAX,
            max_diff: 255,
            message: format!(
                "{name}: size {}x{} differs from the reference's {}x{}",
                actual.width, actual.height, expected.width, expected.height
            ),
        };
    }
    let mut diff = actual.clone();
    let (mut outliers, mut max_diff) = (0usize, 0u8);
    for (i, (a, e)) in actual
        .pixels
        .chunks(4)
        .zip(expected.pixels.chunks(4))
        .enumerate()
    {
        let d = a
            .iter()
            .zip(e)
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap_or(0);
        max_diff = max_diff.max(d);
        if d > tol.tolerance {
            outliers += 1;
        }
        let v = d.saturating_mul(4);
        diff.pixels[4 * i..4 * i + 4].copy_from_slice(&[v, v, v, 255]);
    }
    let mut message = String::new();
    if outliers > tol.max_outliers {
        std::fs::create_dir_all(&fail_dir).ok();
        odori::output::write_png(&fail_dir.join(format!("{name}-actual.png")), actual).ok();
        odori::output::write_png(&fail_dir.join(format!("{name}-difference.png")), &diff).ok();
        message = format!(
            "{name}: {outliers} pixels differ by more than {} (allowed {}), max difference \
             {max_diff}; see {}",
            tol.tolerance,
            tol.max_outliers,
            fail_dir.display()
        );
    }
    Snapshot {
        outliers,
        max_diff,
        message,
    }
}

/// Intensity-weighted centroid (x, y in pixels, pixel centres at +0.5) of one channel
/// inside a rectangle, over pixels where the other channels are zero.
pub fn centroid(img: &RgbaImage, channel: usize, rect: (u32, u32, u32, u32)) -> Option<(f64, f64)> {
    centroid_of(img, channel, rect, true)
}

/// As [`centroid`], counting every pixel whatever its other channels hold.
pub fn centroid_of(
    img: &RgbaImage,
    channel: usize,
    rect: (u32, u32, u32, u32),
    exclusive: bool,
) -> Option<(f64, f64)> {
    let (x0, y0, w, h) = rect;
    let (mut sx, mut sy, mut s) = (0.0f64, 0.0f64, 0.0f64);
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            let p = img.pixel(x, y);
            let v = p[channel] as f64;
            let others = (0..3)
                .filter(|&c| c != channel)
                .map(|c| p[c])
                .max()
                .unwrap_or(0);
            if v > 0.0 && (others == 0 || !exclusive) {
                // Undo the sRGB encoding so coverage (linear) weights the centroid.
                let lin = srgb_to_linear(v / 255.0);
                sx += lin * (x as f64 + 0.5);
                sy += lin * (y as f64 + 0.5);
                s += lin;
            }
        }
    }
    (s > 0.0).then(|| (sx / s, sy / s))
}

pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Runs the `odori` binary; returns whether it succeeded and its stdout then stderr.
pub fn odori(args: &[&str]) -> (bool, String) {
    odori_on(None, args)
}

/// `odori analyze INPUT EXTRA… --out DIR/NAME` (DIR under the test target's temporary
/// folder) as a user runs it; the library it wrote and its text.
pub fn analyze_cli(
    input: &Path,
    extra: &[&str],
    dir: &str,
    name: &str,
) -> (odori::analysis::library::Library, String) {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(dir);
    std::fs::create_dir_all(&d).unwrap();
    let out = d.join(name);
    let mut args = vec!["analyze", input.to_str().unwrap()];
    args.extend_from_slice(extra);
    args.extend(["--out", out.to_str().unwrap()]);
    let (ok, text) = odori(&args);
    assert!(ok, "{text}");
    let text = std::fs::read_to_string(&out).unwrap();
    let lib = odori::analysis::library::Library::from_json(&text, &out).unwrap();
    (lib, text)
}

/// As [`odori`], on X display `display` when given (for the window).
pub fn odori_on(display: Option<&str>, args: &[&str]) -> (bool, String) {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_odori"));
    c.args(args);
    if let Some(d) = display {
        c.env("DISPLAY", d)
            .env("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    let out = c.output().expect("runs");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

/// An X server for a window test; killed when dropped.
/// The third field keeps Xvfb's stdout open, so a late write there cannot kill it.
pub struct Xvfb(
    pub std::process::Child,
    pub String,
    std::io::BufReader<std::process::ChildStdout>,
);

impl Xvfb {
    /// Xvfb picks a free display itself and writes its number once it takes connections
    /// (`-displayfd`): a fixed number could be held by another server or a stale lock, and a
    /// socket polled against a deadline may not be ready on a loaded machine.
    pub fn start() -> Xvfb {
        use std::io::BufRead;
        let mut child = std::process::Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1280x800x24",
                "-nolisten",
                "tcp",
                // Without it the server resets whenever its last client leaves: a test
                // polling with xdotool (connect, search, disconnect) then resets it under
                // the player while it connects, and the player finds no display.
                "-noreset",
            ])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("Xvfb runs (scripts/setup-debian.sh installs it)");
        let mut out = std::io::BufReader::new(child.stdout.take().expect("piped"));
        let mut line = String::new();
        let read = out.read_line(&mut line);
        let number = line.trim();
        assert!(
            read.is_ok() && !number.is_empty() && number.chars().all(|c| c.is_ascii_digit()),
            "Xvfb did not report a display (it said {line:?}; exit: {:?})",
            child.try_wait()
        );
        let name = format!(":{number}");
        Xvfb(child, name, out)
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The library `analyze` makes of `tests/data/NAME` on the humanoid, at the defaults.
pub fn analyse(name: &str) -> odori::analysis::library::Library {
    let model = odori::humanoid::Model::builtin().unwrap();
    let path = data(name);
    let m = odori::pipeline::load_motion(&model, &path, None)
        .unwrap()
        .motion;
    odori::analysis::analyze(
        &model,
        &m,
        name,
        &std::fs::read(&path).unwrap(),
        odori::analysis::params::AnalysisParams::default(),
    )
    .unwrap()
}

/// `tests/data/NAME`.
pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// `tests/data/NAME` as a command-line argument.
pub fn data_arg(name: &str) -> String {
    data(name).to_string_lossy().into_owned()
}

/// The library `analyze` makes of a synthetic capture at the default parameters.
pub fn analyse_synthetic(
    model: &Model,
    motion: &odori::humanoid::Motion,
) -> odori::analysis::library::Library {
    odori::analysis::analyze(
        model,
        motion,
        "synthetic",
        b"",
        odori::analysis::params::AnalysisParams::default(),
    )
    .unwrap()
}

/// A real capture in the repository (a path from its root), as the humanoid's motion.
pub fn real(model: &Model, path: &str) -> odori::humanoid::Motion {
    read(model, path, odori::pipeline::UnmeasuredEnds::Cut)
}

/// As [`real`], with a marker take's unmeasured ends kept (gap filling's still copies): the
/// take as odori read it before 2026-12-21, for the tests whose scenario is built on it.
pub fn real_whole(model: &Model, path: &str) -> odori::humanoid::Motion {
    read(model, path, odori::pipeline::UnmeasuredEnds::Kept)
}

fn read(
    model: &Model,
    path: &str,
    ends: odori::pipeline::UnmeasuredEnds,
) -> odori::humanoid::Motion {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    odori::pipeline::load_motion_with(model, &path, None, ends)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .motion
}

/// The rest pose on the floor held still for `frames` frames at 100 frames/s, its left foot
/// lifted `up` straight up by its leg: a body standing so has its ZMP under its centre of
/// mass, between the feet, outside the right sole (the only one the contact test counts
/// once the left is above 3 cm).
pub fn left_foot_held_up(m: &Model, up: f32, frames: usize) -> odori::humanoid::Motion {
    left_foot_at(m, &vec![up; frames])
}

/// The rest pose at 100 frames/s standing on its right foot, its left sole lifted straight
/// up `heights[f]` at frame `f` (0: on the floor beside the right).
pub fn left_foot_at(m: &Model, heights: &[f32]) -> odori::humanoid::Motion {
    let moves: Vec<glam::Vec3> = heights.iter().map(|&up| glam::Vec3::Z * up).collect();
    left_foot_moved(m, &moves)
}

/// As [`left_foot_at`], the left sole moved by `moves[f]` (metres) at frame `f`.
pub fn left_foot_moved(m: &Model, moves: &[glam::Vec3]) -> odori::humanoid::Motion {
    use glam::Affine3A;
    use odori::humanoid::Pose;
    use odori::synthesis::feet::{Feet, Side};
    let feet = Feet::new(m).unwrap();
    let mut rest = Pose::rest();
    let t = m.fk(&rest).unwrap();
    let low = feet
        .lowest(&t, Side::Left)
        .min(feet.lowest(&t, Side::Right));
    rest.root_position.z -= low;
    let t = m.fk(&rest).unwrap();
    let on_floor = feet.pose(&t, Side::Left);
    let frames = moves
        .iter()
        .map(|&moved| {
            let mut pose = rest.clone();
            let target = Affine3A::from_translation(moved) * on_floor;
            feet.place_or_retry(m, &mut pose, Side::Left, target, None, 0.001, 0.3)
                .unwrap();
            // Where the solver put it: within 5 mm of the height asked (a straight knee is
            // its singular pose), the right foot still on the floor.
            let t = m.fk(&pose).unwrap();
            let (l, r) = (feet.lowest(&t, Side::Left), feet.lowest(&t, Side::Right));
            assert!((l - moved.z).abs() < 0.005 && r.abs() < 1e-4, "{l} {r}");
            pose
        })
        .collect();
    odori::humanoid::Motion {
        name: "held".into(),
        frame_rate: 100.0,
        frames,
    }
}
