//! Stereo geometry, exactly: off-axis frusta, zero parallax on the screen plane, the
//! parallax formula, no vertical parallax, layouts and their eye order.

use glam::Vec3;
use odori::stereo::{Eye, Layout, StagePlacement, StereoError, StereoRig};

fn rig() -> StereoRig {
    StereoRig::default()
}

#[test]
fn screen_corners_fill_both_eyes_and_have_zero_parallax() {
    let r = rig();
    for eye in [Eye::Left, Eye::Right, Eye::Centre] {
        let c = r.camera(eye);
        for (sx, sy) in [
            (-1.0f32, -1.0f32),
            (1.0, -1.0),
            (1.0, 1.0),
            (-1.0, 1.0),
            (0.3, -0.2),
        ] {
            let p = Vec3::new(sx * 1.6, sy * 0.9, 0.0);
            let q = c.project_ndc(p).unwrap();
            assert!(
                (q.x - sx).abs() < 1e-5 && (q.y - sy).abs() < 1e-5,
                "{eye:?} {p} → {q}"
            );
        }
    }
}

#[test]
fn parallax_follows_the_formula_and_is_horizontal() {
    let r = rig();
    let (l, rt) = (r.camera(Eye::Left), r.camera(Eye::Right));
    for p in [
        Vec3::new(-0.4, 0.2, -1.0),
        Vec3::new(0.4, -0.2, 0.5),
        Vec3::new(0.1, 0.7, -10.0),
    ] {
        let (a, b) = (l.project_ndc(p).unwrap(), rt.project_ndc(p).unwrap());
        // NDC → metres on the screen.
        let dx = (b.x - a.x) * 0.5 * r.screen_width;
        let dy = (b.y - a.y) * 0.5 * r.screen_height;
        let expected = 0.065 * (-p.z) / (4.0 - p.z);
        assert!((dx - expected).abs() < 1e-6, "{p}: {dx} vs {expected}");
        assert!(dy.abs() < 1e-7, "vertical parallax {dy}");
        assert!((r.parallax(p.z) - expected).abs() < 1e-7);
    }
    assert!((r.parallax_px(-1.0, 960) - 0.013 * 300.0).abs() < 1e-4);
}

#[test]
fn the_eyes_are_parallel_never_toed_in() {
    let r = rig();
    let (l, rt) = (r.camera(Eye::Left), r.camera(Eye::Right));
    // Same orientation: the view matrices differ only by a translation along x.
    let d = l.view.inverse() * rt.view;
    let rot = glam::Mat3::from_mat4(d);
    assert!((rot - glam::Mat3::IDENTITY).abs_diff_eq(glam::Mat3::ZERO, 1e-6));
    assert!((l.position - Vec3::new(-0.0325, 0.0, 4.0)).length() < 1e-6);
    assert!((rt.position - Vec3::new(0.0325, 0.0, 4.0)).length() < 1e-6);
}

#[test]
fn parallax_budget_warns_only_when_eyes_would_diverge() {
    let r = rig();
    let far = [Vec3::new(0.0, 0.0, -50.0)];
    let ok = r.parallax_budget(far);
    assert!(!ok.diverges && ok.max < 0.065 && ok.max > 0.06);
    let wide = StereoRig {
        eye_separation: 0.12,
        ..r
    };
    let bad = wide.parallax_budget(far);
    assert!(bad.diverges, "{bad:?}");
    let near = r.parallax_budget([Vec3::new(0.0, 0.0, 1.0)]);
    assert!(near.min < 0.0 && !near.diverges);
}

#[test]
fn bad_rig_parameters_are_named() {
    let e = StereoRig {
        screen_width: -1.0,
        ..rig()
    }
    .check()
    .unwrap_err();
    assert!(e.to_string().contains("screen width"), "{e}");
    let e = StereoRig {
        eye_separation: f32::NAN,
        ..rig()
    }
    .check()
    .unwrap_err();
    assert!(e.to_string().contains("eye separation"), "{e}");
    let e = StereoRig {
        viewer_distance: 0.05,
        ..rig()
    }
    .check()
    .unwrap_err();
    assert!(matches!(e, StereoError::BadParameter { .. }), "{e}");
    assert!(rig().check().is_ok());
}

#[test]
fn stage_faces_the_audience() {
    let s = StagePlacement::behind_screen(1.8);
    let m = s.screen_from_world();
    // The stage centre sits 1.5 m behind the screen on the screen's bottom edge.
    assert!((m.transform_point3(Vec3::ZERO) - Vec3::new(0.0, -0.9, -1.5)).length() < 1e-6);
    // Forward (+x) comes toward the viewer, up stays up, the dancer's left is the
    // audience's right.
    assert!((m.transform_vector3(Vec3::X) - Vec3::Z).length() < 1e-6);
    assert!((m.transform_vector3(Vec3::Z) - Vec3::Y).length() < 1e-6);
    assert!((m.transform_vector3(Vec3::Y) - Vec3::X).length() < 1e-6);
}

#[test]
fn layouts_have_the_documented_sizes_and_eye_order() {
    let (w, h) = (161, 91);
    let cases = [
        ("mono", (161, 91), vec![vec![Eye::Centre]]),
        ("sbs", (322, 91), vec![vec![Eye::Left, Eye::Right]]),
        ("sbs-half", (161, 91), vec![vec![Eye::Left, Eye::Right]]),
        ("tb", (161, 182), vec![vec![Eye::Left, Eye::Right]]),
        ("tb-half", (161, 91), vec![vec![Eye::Left, Eye::Right]]),
        (
            "frame-seq",
            (161, 91),
            vec![vec![Eye::Left], vec![Eye::Right]],
        ),
        ("anaglyph", (161, 91), vec![vec![Eye::Left, Eye::Right]]),
    ];
    for (name, size, eyes) in cases {
        let layout: Layout = name.parse().unwrap();
        assert_eq!(layout.to_string(), name);
        assert_eq!(layout.output_size(w, h), size, "{name}");
        for swap in [false, true] {
            let plans = layout.plan(w, h, swap).unwrap();
            let got: Vec<Vec<Eye>> = plans
                .iter()
                .map(|p| p.views.iter().map(|v| v.eye).collect())
                .collect();
            let want: Vec<Vec<Eye>> = eyes
                .iter()
                .map(|v| {
                    v.iter()
                        .map(|&e| if swap { e.other() } else { e })
                        .collect()
                })
                .collect();
            assert_eq!(got, want, "{name} swap={swap}");
            for p in &plans {
                assert_eq!((p.width, p.height), size, "{name}");
                // Views tile the image without overlap (anaglyph: a 2W scratch image).
                let area: u32 = p
                    .views
                    .iter()
                    .map(|v| v.viewport.width * v.viewport.height)
                    .sum();
                let full = if p.anaglyph {
                    2 * p.width * p.height
                } else {
                    p.width * p.height
                };
                assert_eq!(area, full, "{name}");
            }
        }
    }
    // Side by side: the left eye is on the left; top-bottom: on top.
    let sbs = Layout::Sbs.plan(w, h, false).unwrap();
    assert_eq!(sbs[0].views[0].viewport.x, 0);
    assert_eq!(sbs[0].views[1].viewport.x, w);
    let tb = Layout::TbHalf.plan(w, h, false).unwrap();
    assert_eq!(
        (tb[0].views[0].viewport.y, tb[0].views[1].viewport.y),
        (0, 45)
    );
    assert!("side-by-side".parse::<Layout>().is_err());
    assert!(Layout::Sbs.plan(0, 10, false).is_err());
    assert!(Layout::SbsHalf.plan(1, 10, false).is_err());
}

#[test]
fn every_name_parses_back_and_agrees_with_the_json_and_the_command_line() {
    // Names come from derives, once per enum: the CLI, a session file, the JSON and the
    // messages must all say the same, and an unknown one must list all of them.
    use clap::ValueEnum;
    use odori::analysis::frames::Effector;
    use odori::stereo::Layout;
    for l in Layout::value_variants() {
        let name = l.name();
        assert_eq!(name.parse::<Layout>().unwrap(), *l);
        assert_eq!(l.to_possible_value().unwrap().get_name(), name);
        assert_eq!(l.to_string(), name);
    }
    let e = "side".parse::<Layout>().unwrap_err().to_string();
    for l in Layout::value_variants() {
        assert!(e.contains(l.name()), "{e}");
    }
    for f in Effector::value_variants() {
        let json = serde_json::to_string(f).unwrap();
        assert_eq!(json, format!("\"{}\"", f.name()));
        assert_eq!(f.name().parse::<Effector>().unwrap(), *f);
        assert_eq!(f.to_possible_value().unwrap().get_name(), f.name());
    }
}
