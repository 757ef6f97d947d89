//! Headless rendering through whatever adapter is present (lavapipe in CI). Without an
//! adapter these tests fail; they never skip.

use crate::common;

use common::{centroid, centroid_of, check_golden, Gpu, Tolerance};
use odori::humanoid::{dance, Pose};
use odori::render::scene::{calibration_scene, humanoid_scene, CALIBRATION_SPHERES};
use odori::render::RgbaImage;
use odori::stereo::{Layout, StagePlacement, StereoRig};

const GOLDEN_TOL: Tolerance = Tolerance {
    tolerance: 12,
    max_outliers: 40,
};

fn dance_scene(gpu: &Gpu, frame: usize) -> odori::render::Scene {
    let d = dance::procedural_dance(&gpu.model).unwrap();
    let links = gpu.model.fk(&d.frames[frame]).unwrap();
    humanoid_scene(&gpu.model, &links, &StagePlacement::behind_screen(1.8))
}

/// Pixels whose channels differ by more than `tol`, and the largest difference.
fn differences(a: &RgbaImage, b: &RgbaImage, tol: u8) -> (usize, u8) {
    assert_eq!((a.width, a.height), (b.width, b.height), "sizes differ");
    let mut n = 0;
    let mut max = 0;
    for (p, q) in a.pixels.chunks(4).zip(b.pixels.chunks(4)) {
        let d = p
            .iter()
            .zip(q)
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap_or(0);
        max = max.max(d);
        n += (d > tol) as usize;
    }
    (n, max)
}

fn assert_same(a: &RgbaImage, b: &RgbaImage, what: &str) {
    let (n, max) = differences(a, b, 0);
    println!("{what}: {n} pixels differ, max {max}");
    // Rasterisation at a shifted viewport may round sub-pixel edge coverage differently;
    // anything beyond a few edge pixels is a real difference.
    let (big, _) = differences(a, b, 2);
    assert!(
        big == 0 && n <= (a.width * a.height / 200) as usize,
        "{what}: {n} pixels differ (max {max})"
    );
}

fn render_layout(
    gpu: &mut Gpu,
    layout: Layout,
    w: u32,
    h: u32,
    swap: bool,
    scene: &odori::render::Scene,
) -> Vec<RgbaImage> {
    let rig = StereoRig::default();
    layout
        .plan(w, h, swap)
        .unwrap()
        .iter()
        .map(|p| gpu.render(p, scene, &rig))
        .collect()
}

#[test]
fn golden_dance_frame_mono_and_sbs() {
    let mut gpu = Gpu::new();
    let scene = dance_scene(&gpu, 20);
    let mono = render_layout(&mut gpu, Layout::Mono, 160, 90, false, &scene);
    check_golden("dance20_mono_160x90", &mono[0], GOLDEN_TOL).assert_ok();
    // An odd width: row padding must be handled (4·161 is not a multiple of 256).
    let sbs = render_layout(&mut gpu, Layout::Sbs, 161, 91, false, &scene);
    check_golden("dance20_sbs_161x91", &sbs[0], GOLDEN_TOL).assert_ok();
}

#[test]
fn golden_rest_pose_anaglyph() {
    let mut gpu = Gpu::new();
    let links = gpu.model.fk(&Pose::rest()).unwrap();
    let scene = humanoid_scene(&gpu.model, &links, &StagePlacement::behind_screen(1.8));
    let img = render_layout(&mut gpu, Layout::Anaglyph, 160, 90, false, &scene);
    check_golden("rest_anaglyph_160x90", &img[0], GOLDEN_TOL).assert_ok();
}

#[test]
fn golden_comparison_can_fail() {
    let mut gpu = Gpu::new();
    let scene = dance_scene(&gpu, 60); // a different frame than the reference
    let mono = render_layout(&mut gpu, Layout::Mono, 160, 90, false, &scene);
    let snap = check_golden("dance20_mono_160x90", &mono[0], GOLDEN_TOL);
    assert!(
        snap.outliers > GOLDEN_TOL.max_outliers,
        "frame 60 passed as frame 20"
    );
    let missing = check_golden("no_such_reference", &mono[0], GOLDEN_TOL);
    assert!(missing.message.contains("missing"));
}

/// Centroids of the three calibration spheres (by colour channel) in an eye image.
fn spheres(img: &RgbaImage) -> Vec<(f64, f64)> {
    (0..3)
        .map(|c| centroid(img, c, (0, 0, img.width, img.height)).expect("sphere visible"))
        .collect()
}

#[test]
fn calibration_parallax_matches_the_formula() {
    let mut gpu = Gpu::new();
    let rig = StereoRig::default();
    let scene = calibration_scene(gpu.library.sphere);
    let (w, h) = (960u32, 540u32);
    let img = render_layout(&mut gpu, Layout::Sbs, w, h, false, &scene).remove(0);
    let left = spheres(&img.crop(0, 0, w, h));
    let right = spheres(&img.crop(w, 0, w, h));
    for (k, (_, p)) in CALIBRATION_SPHERES.iter().enumerate() {
        let measured = right[k].0 - left[k].0;
        let expected = rig.parallax_px(p.z, w) as f64;
        assert!(
            (measured - expected).abs() < 0.25,
            "sphere {k} at z={}: parallax {measured:.3} px, formula {expected:.3} px",
            p.z
        );
        let vertical = right[k].1 - left[k].1;
        println!("sphere {k} z={}: measured {measured:.3} px, formula {expected:.3} px, vertical {vertical:.4} px", p.z);
        assert!(
            vertical.abs() < 0.05,
            "sphere {k}: vertical parallax {vertical:.3} px"
        );
        // And the screen position itself: x, y from the centre eye's projection.
        let mid_x = 0.5 * (left[k].0 + right[k].0);
        let cam = rig.camera(odori::stereo::Eye::Centre);
        let ndc = cam.project_ndc(*p).unwrap();
        let y = (1.0 - ndc.y as f64) * 0.5 * h as f64;
        assert!(
            (left[k].1 - y).abs() < 0.25,
            "sphere {k}: y {} vs {y}",
            left[k].1
        );
        let x_formula = (ndc.x as f64 + 1.0) * 0.5 * w as f64;
        assert!(
            (mid_x - x_formula).abs() < 0.5,
            "sphere {k}: x {mid_x} vs {x_formula}"
        );
    }
    // The red sphere sits on the screen plane: zero parallax.
    assert!((right[0].0 - left[0].0).abs() < 0.1);
}

#[test]
fn odd_width_reads_back_without_shear() {
    let mut gpu = Gpu::new();
    let scene = calibration_scene(gpu.library.sphere);
    for (w, h) in [(333u32, 187u32), (257, 144), (1, 1)] {
        let img = render_layout(&mut gpu, Layout::Mono, w, h, false, &scene).remove(0);
        assert_eq!(
            (img.width, img.height, img.pixels.len()),
            (w, h, (4 * w * h) as usize)
        );
        if w > 100 {
            // The red sphere sits at the screen centre: a padding error would shear it.
            let (x, y) = centroid(&img, 0, (0, 0, w, h)).unwrap();
            assert!(
                (x - w as f64 / 2.0).abs() < 0.3 && (y - h as f64 / 2.0).abs() < 0.3,
                "{w}x{h}: ({x}, {y})"
            );
        }
    }
}

/// x of the green (behind-the-screen) sphere: larger in the right eye's image.
fn green_x(img: &RgbaImage) -> f64 {
    centroid(img, 1, (0, 0, img.width, img.height)).unwrap().0
}

#[test]
fn every_layout_has_its_size_and_eye_order() {
    let mut gpu = Gpu::new();
    let scene = calibration_scene(gpu.library.sphere);
    let (w, h) = (240u32, 135u32);
    for swap in [false, true] {
        // +1 when the first view is the left eye.
        let order = |a: f64, b: f64| if a < b { 1 } else { -1 };
        let want = if swap { -1 } else { 1 };
        let sbs = render_layout(&mut gpu, Layout::Sbs, w, h, swap, &scene).remove(0);
        assert_eq!((sbs.width, sbs.height), (2 * w, h));
        let (l, r) = (sbs.crop(0, 0, w, h), sbs.crop(w, 0, w, h));
        assert_eq!(order(green_x(&l), green_x(&r)), want, "sbs swap={swap}");

        let half = render_layout(&mut gpu, Layout::SbsHalf, w, h, swap, &scene).remove(0);
        assert_eq!((half.width, half.height), (w, h));
        let (l, r) = (half.crop(0, 0, w / 2, h), half.crop(w / 2, 0, w / 2, h));
        assert_eq!(
            order(green_x(&l), green_x(&r)),
            want,
            "sbs-half swap={swap}"
        );

        let tb = render_layout(&mut gpu, Layout::Tb, w, h, swap, &scene).remove(0);
        assert_eq!((tb.width, tb.height), (w, 2 * h));
        let (t, b) = (tb.crop(0, 0, w, h), tb.crop(0, h, w, h));
        assert_eq!(order(green_x(&t), green_x(&b)), want, "tb swap={swap}");

        // HDMI 1.4a frame packing: the eyes of tb with a blank gap of h/24 lines.
        let fp = render_layout(&mut gpu, Layout::FramePacking, w, h, swap, &scene).remove(0);
        let gap = odori::stereo::layout::frame_packing_gap(h);
        assert_eq!(gap, 6, "135 × 45 / 1080 rounded");
        assert_eq!((fp.width, fp.height), (w, 2 * h + gap));
        assert_same(&fp.crop(0, 0, w, h), &t, "frame-packing top vs tb top");
        assert_same(
            &fp.crop(0, h + gap, w, h),
            &b,
            "frame-packing bottom vs tb bottom",
        );
        assert_eq!(odori::stereo::layout::frame_packing_gap(1080), 45);

        let tbh = render_layout(&mut gpu, Layout::TbHalf, w, h, swap, &scene).remove(0);
        assert_eq!((tbh.width, tbh.height), (w, h));
        let (t, b) = (tbh.crop(0, 0, w, h / 2), tbh.crop(0, h / 2, w, h - h / 2));
        assert_eq!(order(green_x(&t), green_x(&b)), want, "tb-half swap={swap}");

        let seq = render_layout(&mut gpu, Layout::FrameSeq, w, h, swap, &scene);
        assert_eq!(seq.len(), 2);
        assert!(seq.iter().all(|i| (i.width, i.height) == (w, h)));
        assert_eq!(
            order(green_x(&seq[0]), green_x(&seq[1])),
            want,
            "frame-seq swap={swap}"
        );
        // Frame-sequential images are exactly the side-by-side halves.
        assert_same(&seq[0], &sbs.crop(0, 0, w, h), "frame-seq L vs sbs");
        assert_same(&seq[1], &sbs.crop(w, 0, w, h), "frame-seq R vs sbs");

        // Anaglyph: red carries the left eye, green and blue the right.
        let ana = render_layout(&mut gpu, Layout::Anaglyph, 2 * w, 2 * h, swap, &scene).remove(0);
        assert_eq!((ana.width, ana.height), (2 * w, 2 * h));
        let g = centroid_of(&ana, 1, (0, 0, 2 * w, 2 * h), false).unwrap();
        let window = (
            (g.0 as u32).saturating_sub(15),
            (g.1 as u32).saturating_sub(15),
            30,
            30,
        );
        let red_there = centroid_of(&ana, 0, window, false).unwrap();
        assert_eq!(order(red_there.0, g.0), want, "anaglyph swap={swap}");

        // Mono is the centre eye: halfway between the two.
        let mono = render_layout(&mut gpu, Layout::Mono, w, h, swap, &scene).remove(0);
        let mid = 0.5 * (green_x(&seq[0]) + green_x(&seq[1]));
        assert!(
            (green_x(&mono) - mid).abs() < 0.25,
            "mono {} vs {mid}",
            green_x(&mono)
        );
    }
}

#[test]
fn frame_seq_of_a_dance_equals_sbs_at_an_odd_size() {
    let mut gpu = Gpu::new();
    let scene = dance_scene(&gpu, 45);
    let (w, h) = (161u32, 91u32);
    let sbs = render_layout(&mut gpu, Layout::Sbs, w, h, false, &scene).remove(0);
    let seq = render_layout(&mut gpu, Layout::FrameSeq, w, h, false, &scene);
    assert_same(&seq[0], &sbs.crop(0, 0, w, h), "dance frame-seq L vs sbs");
    assert_same(&seq[1], &sbs.crop(w, 0, w, h), "dance frame-seq R vs sbs");
    // And the two eyes do differ.
    assert!(differences(&seq[0], &seq[1], 0).0 > 50);
}

#[test]
fn the_picture_shows_a_lit_humanoid_on_a_floor() {
    let mut gpu = Gpu::new();
    let scene = dance_scene(&gpu, 0);
    let img = render_layout(&mut gpu, Layout::Mono, 320, 180, false, &scene).remove(0);
    let count = |f: &dyn Fn([u8; 4]) -> bool| {
        (0..img.height)
            .flat_map(|y| (0..img.width).map(move |x| (x, y)))
            .filter(|&(x, y)| f(img.pixel(x, y)))
            .count()
    };
    // Blue (left) and orange (right) limbs are both visible.
    let blue = count(&|p| p[2] > 150 && p[0] < 100);
    let orange = count(&|p| p[0] > 150 && p[2] < 100);
    assert!(blue > 150 && orange > 150, "blue {blue} orange {orange}");
    // Shading varies across the body (lit, not flat).
    let greys: Vec<u8> = (0..img.width)
        .map(|x| img.pixel(x, 60))
        .filter(|p| p[0] > 80 && p[0].abs_diff(p[2]) < 20)
        .map(|p| p[0])
        .collect();
    let spread = greys.iter().max().unwrap_or(&0) - greys.iter().min().unwrap_or(&0);
    assert!(spread > 20, "flat shading: {greys:?}");
    // The floor's grid lines appear in the lower part of the image.
    let bright_floor = (img.height * 3 / 4..img.height)
        .flat_map(|y| (0..img.width).map(move |x| (x, y)))
        .filter(|&(x, y)| img.pixel(x, y)[0] > 60)
        .count();
    assert!(bright_floor > 100, "no grid lines: {bright_floor}");
    // The sky above the head is background.
    assert!(img.pixel(5, 5)[0] < 40, "{:?}", img.pixel(5, 5));
}

#[test]
fn balance_overlay_marks_the_centre_of_mass_zmp_and_support() {
    use odori::render::scene::{balance_overlay, OVERLAY_COM, OVERLAY_SUPPORT, OVERLAY_ZMP};
    let mut gpu = Gpu::new();
    let pose = Pose::rest();
    let links = gpu.model.fk(&pose).unwrap();
    let plain = humanoid_scene(&gpu.model, &links, &StagePlacement::behind_screen(1.8));
    let com = gpu.model.centre_of_mass(&links);
    let mut marked = plain.clone();
    // ZMP and polygon a little in front of the feet, where the audience sees them.
    let zmp = glam::Vec3::new(0.25, 0.1, 0.0);
    let square = [
        glam::Vec2::new(0.15, -0.2),
        glam::Vec2::new(0.35, -0.2),
        glam::Vec2::new(0.35, 0.2),
        glam::Vec2::new(0.15, 0.2),
    ];
    marked
        .objects
        .extend(balance_overlay(gpu.library.sphere, com, zmp, &square));
    let a = render_layout(&mut gpu, Layout::Mono, 960, 540, false, &plain).remove(0);
    let b = render_layout(&mut gpu, Layout::Mono, 960, 540, false, &marked).remove(0);
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    odori::output::write_png(&dir.join("overlay.png"), &b).unwrap();
    // Unlit marks keep their colour: count pixels near each (sRGB of the linear colour).
    let near = |img: &RgbaImage, rgb: [f32; 3]| {
        let want: Vec<f64> = rgb
            .iter()
            .map(|&c| {
                255.0
                    * if c <= 0.003_130_8 {
                        12.92 * c as f64
                    } else {
                        1.055 * (c as f64).powf(1.0 / 2.4) - 0.055
                    }
            })
            .collect();
        img.pixels
            .chunks(4)
            .filter(|p| (0..3).all(|k| (p[k] as f64 - want[k]).abs() < 30.0))
            .count()
    };
    for (name, rgb) in [
        ("centre of mass", OVERLAY_COM),
        ("ZMP", OVERLAY_ZMP),
        ("support", OVERLAY_SUPPORT),
    ] {
        let (before, after) = (near(&a, rgb), near(&b, rgb));
        println!("{name}: {before} → {after} pixels");
        assert!(after >= before + 10, "{name}: {before} → {after}");
    }
}
