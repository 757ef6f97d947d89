//! ZMP and support against cases with answers by hand.

use glam::{DVec2, DVec3, Vec3};
use odori::humanoid::{Model, Motion, Pose};
use odori::synthesis::support::{contacts, feet_corners, support_polygon};
use odori::synthesis::zmp::{zmp, G};
use odori::synthesis::SupportPolygon;

use crate::common;
use common::real;

fn model() -> Model {
    Model::builtin().unwrap()
}

#[test]
fn a_static_pose_has_its_zmp_under_the_centre_of_mass() {
    let m = model();
    let mut pose = Pose::rest();
    pose.angles[m.joint_index("left_shoulder_pitch").unwrap()] = -1.2;
    pose.angles[m.joint_index("chest_pitch").unwrap()] = 0.3;
    let motion = Motion {
        name: "still".into(),
        frame_rate: 100.0,
        frames: vec![pose; 10],
    };
    let t = zmp(&m, &motion).unwrap();
    for f in &t.frames {
        assert!(
            (f.zmp.x - f.com.x).abs() < 1e-6 && (f.zmp.y - f.com.y).abs() < 1e-6,
            "{:?}",
            f
        );
        assert_eq!(f.zmp.z, 0.0);
    }
    // Leaning forward moved the COM forward of the ankles.
    assert!(t.frames[0].com.x > 0.01);
}

#[test]
fn constant_horizontal_acceleration_shifts_the_zmp_back_by_a_z_over_g() {
    // The whole rigid body accelerates along +x at a = 2 m/s²: every link has ẍ = a, no
    // rotation, so x_zmp = x_com − a·z_com / g exactly (the cart-table answer).
    let m = model();
    let a = 2.0f64;
    let rate = 200.0;
    let frames = (0..60)
        .map(|i| {
            let t = i as f64 / rate;
            let mut p = Pose::rest();
            p.root_position.x = (0.5 * a * t * t) as f32;
            p
        })
        .collect();
    let motion = Motion {
        name: "cart".into(),
        frame_rate: rate as f32,
        frames,
    };
    let track = zmp(&m, &motion).unwrap();
    for f in &track.frames[5..55] {
        let expected = f.com.x - a * f.com.z / G;
        assert!(
            (f.zmp.x - expected).abs() < 2e-3,
            "zmp {} expected {expected}",
            f.zmp.x
        );
        assert!(f.zmp.y.abs() < 1e-5);
    }
}

#[test]
fn the_load_is_one_body_weight_standing_and_one_plus_a_over_g_accelerating_up() {
    // The whole rigid body rises with z̈ = a: the floor carries m (g + a), so 1 + a/g body
    // weights; falling freely (a = −g) it carries none.
    let m = model();
    let rate = 200.0;
    for a in [0.0f64, 4.9, -G] {
        let frames = (0..40)
            .map(|i| {
                let t = i as f64 / rate;
                let mut p = Pose::rest();
                p.root_position.z += (0.5 * a * t * t) as f32;
                p
            })
            .collect();
        let motion = Motion {
            name: "lift".into(),
            frame_rate: rate as f32,
            frames,
        };
        let track = zmp(&m, &motion).unwrap();
        for f in &track.frames[5..35] {
            let want = 1.0 + a / G;
            assert!((f.load - want).abs() < 0.02, "a {a}: load {}", f.load);
        }
    }
}

/// What the contact test calls flight, the ZMP's vertical force can check: in a hop's
/// flight the floor carries nothing, and a walk has no flight, so every frame of one that
/// has no foot in contact still carries the body. On the held-out CMU 131_01 walk the
/// contact test leaves frames without support (a foot sliding or still just above the
/// floor), and the report counts each of them as loaded; on the 01_01 hops the median frame
/// it calls flight carries under a quarter of the weight (the ZMP's 40 ms smoothing blurs
/// each landing and take-off over a few frames of a short flight).
#[test]
fn frames_called_in_the_air_that_carry_the_body_are_counted() {
    use odori::synthesis::balance::BalanceParams;
    use odori::synthesis::frames::LIGHT_LOAD;
    use odori::synthesis::stats::unfiltered;
    let m = model();
    let p = BalanceParams::default();
    let walk = real(&m, "tests/data/cmu_131_01_walk.bvh");
    let (s, _) = unfiltered(&m, &walk, &p).unwrap();
    let unsupported = s.frames - s.supported_frames;
    println!(
        "131_01: {unsupported} frames without support, {} loaded",
        s.unsupported_loaded
    );
    assert!(
        unsupported > 0,
        "the walk's contacts miss no frame: nothing to check"
    );
    assert_eq!(s.unsupported_loaded, unsupported);
    let hops = real(&m, "tests/data/c3d/cmu_01_01_first5s.c3d");
    let (s, _) = unfiltered(&m, &hops, &p).unwrap();
    let mut flight: Vec<f64> = s
        .per_frame
        .iter()
        .filter(|z| z.outside_m.is_none())
        .map(|z| z.load)
        .collect();
    flight.sort_by(f64::total_cmp);
    let median = flight[flight.len() / 2];
    println!(
        "01_01 C3D: {} frames without support, median load {median:.3}, {} loaded",
        flight.len(),
        s.unsupported_loaded
    );
    assert!(median < 0.25, "{median}");
    assert_eq!(
        s.unsupported_loaded,
        flight.iter().filter(|&&l| l > LIGHT_LOAD).count()
    );
}

#[test]
fn support_polygon_hull_and_signed_distance() {
    let sq = SupportPolygon::hull(&[
        DVec2::new(0.0, 0.0),
        DVec2::new(1.0, 0.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(0.0, 1.0),
        DVec2::new(0.5, 0.5),
    ]);
    assert_eq!(sq.vertices.len(), 4, "the interior point is not a vertex");
    assert!((sq.signed_distance(DVec2::new(0.5, 0.5)) + 0.5).abs() < 1e-12);
    assert!((sq.signed_distance(DVec2::new(2.0, 0.5)) - 1.0).abs() < 1e-12);
    // Standing at rest: both feet on the floor, the polygon spans both soles, the ZMP inside.
    let m = model();
    let motion = Motion {
        name: "rest".into(),
        frame_rate: 100.0,
        frames: vec![Pose::rest(); 5],
    };
    let c = contacts(&m, &motion, 0.01, 0.2).unwrap();
    assert!(c.iter().all(|c| c.left && c.right));
    let (l, r) = feet_corners(&m, &m.fk(&Pose::rest()).unwrap()).unwrap();
    assert!(
        l.iter().chain(&r).all(|p| p.z.abs() < 1e-5),
        "soles on the floor at rest"
    );
    let poly = support_polygon(c[0], &l, &r);
    let z = zmp(&m, &motion).unwrap().frames[0].zmp;
    let d = poly.signed_distance(DVec2::new(z.x, z.y));
    assert!(d < -0.02, "ZMP {d} m from the edge");
    // One foot lifted: only the other counts.
    let mut lift = Pose::rest();
    lift.root_position = Vec3::new(0.0, 0.0, 0.93);
    lift.angles[m.joint_index("left_hip_pitch").unwrap()] = -0.5;
    lift.angles[m.joint_index("left_knee_pitch").unwrap()] = 1.0;
    let one = Motion {
        name: "lift".into(),
        frame_rate: 100.0,
        frames: vec![lift; 3],
    };
    let c = contacts(&m, &one, 0.01, 0.2).unwrap();
    assert!(!c[1].left && c[1].right);
}

#[test]
fn the_gait_alternates_support() {
    let m = model();
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/treadmill_events.c3d");
    let motion = odori::pipeline::load_motion(&m, &path, None)
        .unwrap()
        .motion;
    // On a treadmill the stance foot moves back with the belt (~1 m/s): allow that speed.
    let c = contacts(&m, &motion, 0.03, 1.6).unwrap();
    let left = c.iter().filter(|c| c.left).count() as f64 / c.len() as f64;
    let right = c.iter().filter(|c| c.right).count() as f64 / c.len() as f64;
    let single = c.iter().filter(|c| c.left != c.right).count();
    println!("left in contact {left:.2}, right {right:.2}, single support in {single} frames");
    assert!((0.3..0.9).contains(&left) && (0.3..0.9).contains(&right));
    assert!(single > 100, "no single-support phases");
}

#[test]
fn a_swaying_body_has_the_pendulum_answer() {
    // The rigid body sways x = A sin ωt: ẍ = −ω² x, so x_zmp = x_com (1 + ω² z_com / g)
    // exactly — the linear inverted pendulum's relation, with no rotation involved.
    let m = model();
    let (amp, omega, rate) = (0.04f64, std::f64::consts::TAU * 1.5, 240.0);
    let frames = (0..480)
        .map(|i| {
            let t = i as f64 / rate;
            let mut p = Pose::rest();
            p.root_position.y = (amp * (omega * t).sin()) as f32;
            p
        })
        .collect();
    let motion = Motion {
        name: "sway".into(),
        frame_rate: rate as f32,
        frames,
    };
    let com0 = {
        let still = Motion {
            name: "still".into(),
            frame_rate: rate as f32,
            frames: vec![Pose::rest()],
        };
        zmp(&m, &still).unwrap().frames[0].com
    };
    let track = zmp(&m, &motion).unwrap();
    let mut worst = 0.0f64;
    for f in &track.frames[2..478] {
        let y = f.com.y - com0.y;
        let expected = com0.y + y * (1.0 + omega * omega * f.com.z / G);
        worst = worst.max((f.zmp.y - expected).abs());
    }
    println!(
        "sway: largest difference from the pendulum answer {:.2e} m",
        worst
    );
    assert!(worst < 1e-4, "{worst}");
    // Smoothing the paths (σ) attenuates a sinusoid by exp(−ω²σ²/2): the measured swing of
    // the ZMP must shrink by that factor.
    let sigma = 0.04;
    let smooth = odori::synthesis::zmp::zmp_smoothed(&m, &motion, sigma).unwrap();
    let swing = |t: &odori::synthesis::ZmpTrack| {
        t.frames[100..380]
            .iter()
            .map(|f| f.zmp.y - com0.y)
            .fold(0.0f64, |a, b| a.max(b.abs()))
    };
    let ratio = swing(&smooth) / swing(&track);
    let expected = (-(omega * sigma).powi(2) / 2.0).exp();
    assert!(
        (ratio - expected).abs() < 0.01,
        "ratio {ratio} expected {expected}"
    );
}

#[test]
fn shrinking_and_projecting_into_a_support_polygon() {
    let foot = SupportPolygon::hull(&[
        DVec2::new(0.0, 0.0),
        DVec2::new(0.25, 0.0),
        DVec2::new(0.25, 0.09),
        DVec2::new(0.0, 0.09),
    ]);
    let inner = foot.shrink(0.01).unwrap();
    assert_eq!(inner.vertices.len(), 4);
    for v in &inner.vertices {
        assert!((foot.signed_distance(*v) + 0.01).abs() < 1e-9, "{v}");
    }
    // A margin wider than half the foot leaves nothing.
    assert!(foot.shrink(0.05).is_none());
    let p = inner.closest_point(DVec2::new(0.5, 0.045));
    assert!((p - DVec2::new(0.24, 0.045)).length() < 1e-9, "{p}");
    assert_eq!(
        inner.closest_point(DVec2::new(0.1, 0.04)),
        DVec2::new(0.1, 0.04)
    );
}

#[test]
fn steady_contacts_drop_flickers_and_bridge_support_switches() {
    use odori::synthesis::support::steady_contacts;
    use odori::synthesis::Contact;
    let c = |l: bool, r: bool| Contact { left: l, right: r };
    // 100 frames/s, 0.05 s minimum: a 2-frame lift of the left foot is a flicker; the left
    // foot's lift at 20 with the right landing at 22 is a switch with no double support.
    let mut raw = vec![c(true, false); 20];
    raw[8] = c(false, false);
    raw[9] = c(false, false);
    raw.extend(vec![c(false, false); 2]);
    raw.extend(vec![c(false, true); 20]);
    let s = steady_contacts(&raw, 100.0, 0.05);
    assert!(s[8].left && s[9].left, "the flicker is gone");
    assert!(
        s[19].left && s[19].right && s[21].left && s[21].right,
        "bridged: {:?}",
        &s[18..24]
    );
    assert!(!s[30].left && s[30].right);
}

#[test]
fn with_local_steps_the_contacts_of_a_held_out_walk_keep_no_run_shorter_than_the_minimum() {
    use odori::synthesis::balance::{filter_contacts, BalanceParams};
    // CMU 131_01 (held out) ends standing with its left foot still 33–52 mm up, dipping
    // under the 3 cm contact height now and then. Taken left to right, its flickers came
    // out with runs of 2 and 3 frames in its last second (the minimum is 0.05 s, 6 frames),
    // and the filter's support polygon changed every few frames there. The one-step filters
    // keep that rule (their proofs were searched from it); with local steps none is left.
    let m = model();
    let input = real(&m, "tests/data/cmu_131_01_walk.bvh");
    let short_runs = |p: &BalanceParams| -> Vec<(usize, usize)> {
        let c = filter_contacts(&m, &input, p).unwrap();
        let min = (p.contact_min_s * input.frame_rate).round() as usize;
        let mut short = Vec::new();
        for v in [
            c.iter().map(|c| c.left).collect::<Vec<bool>>(),
            c.iter().map(|c| c.right).collect(),
        ] {
            let mut starts = vec![0];
            starts.extend((1..v.len()).filter(|&f| v[f] != v[f - 1]));
            starts.push(v.len());
            let inner = starts
                .windows(2)
                .skip(1)
                .take(starts.len().saturating_sub(3));
            short.extend(inner.map(|w| (w[0], w[1] - w[0])).filter(|&(_, n)| n < min));
        }
        short
    };
    let one_step = short_runs(&BalanceParams::default());
    assert!(
        one_step.iter().any(|&(f, _)| (786..800).contains(&f)),
        "left to right: {one_step:?}"
    );
    let local = BalanceParams {
        local_steps: true,
        ..BalanceParams::default()
    };
    let fixed = short_runs(&local);
    assert!(
        fixed.is_empty(),
        "runs (start, frames) under the minimum: {fixed:?}"
    );
}

/// The model with every link massless but those in `keep`.
fn only(m: &Model, keep: &[usize]) -> Model {
    let mut m = m.clone();
    for (i, l) in m.links.iter_mut().enumerate() {
        if !keep.contains(&i) {
            l.mass = 0.0;
            l.inertia = Vec3::ZERO;
        }
    }
    m
}

#[test]
fn a_rigid_body_spinning_up_about_a_horizontal_axis_shifts_its_zmp_by_ldot_over_mg() {
    // One body (the waist alone carries mass, its centre of mass at the waist origin, so
    // it stays put) turns about the world y axis with θ = ½αt². Nothing accelerates
    // linearly, so the whole ZMP shift is the rotational term: x = −L̇_y/(m g), with
    // L̇_y = I_yy α. (A positive pitch rate needs a +y torque about the centre of mass,
    // which the floor's vertical force gives from behind it: the ZMP moves to −x.)
    let mut m = only(&model(), &[0]);
    m.links[0].mass = 10.0;
    m.links[0].com = Vec3::ZERO;
    m.links[0].inertia = Vec3::new(0.2, 0.8, 0.3);
    let (alpha, rate) = (6.0f64, 1000.0f64);
    let frames = (0..200)
        .map(|i| {
            let t = i as f64 / rate;
            let mut p = Pose::rest();
            p.root_orientation = glam::Quat::from_rotation_y((0.5 * alpha * t * t) as f32);
            p
        })
        .collect();
    let motion = Motion {
        name: "spin".into(),
        frame_rate: rate as f32,
        frames,
    };
    let track = zmp(&m, &motion).unwrap();
    let expected = -0.8 * alpha / (10.0 * G);
    for f in &track.frames[5..195] {
        assert!(
            (f.zmp.x - f.com.x - expected).abs() < 1e-3,
            "ZMP shift {} m, expected {expected} m",
            f.zmp.x - f.com.x
        );
        assert!((f.zmp.y - f.com.y).abs() < 1e-4, "no roll: {}", f.zmp.y);
    }
}

#[test]
fn a_two_link_body_has_the_closed_form_zmp() {
    // Waist (static, 20 kg) and the upper arm link of the left shoulder pitch, given 4 kg,
    // an isotropic inertia I and its centre of mass 0.25 m down the arm. The shoulder
    // turns with θ = ½αt² about its axis u (horizontal): the arm's centre of mass moves on
    // a circle about the shoulder, r(θ) = Rot(u, θ) r₀, with acceleration
    // α u×r − ω² r, and its angular momentum rate is I α u. Then
    // x_zmp = (Σ m (z̈ + g) x − Σ m ẍ z − Σ L̇_y) / Σ m (z̈ + g), and y likewise with +L̇_x.
    let base = model();
    let j = base.joint_index("left_shoulder_pitch").unwrap();
    let arm = base.joints[j].link;
    let mut m = only(&base, &[0, arm]);
    let (m1, m2, inertia) = (20.0f64, 4.0f64, 0.3f64);
    m.links[0].mass = m1 as f32;
    m.links[arm].mass = m2 as f32;
    m.links[arm].inertia = Vec3::splat(inertia as f32);
    let rest = m.fk(&Pose::rest()).unwrap();
    // 0.25 m straight down in the world at rest, written in the link's frame.
    let down = rest.0[arm]
        .inverse()
        .transform_vector3(Vec3::new(0.0, 0.0, -0.25));
    m.links[arm].com = down;
    let pivot = rest.origin(arm).as_dvec3();
    let u = rest.0[m.links[arm].parent.unwrap()]
        .transform_vector3(m.joints[j].axis)
        .normalize()
        .as_dvec3();
    assert!(
        u.z.abs() < 1e-3,
        "the shoulder pitch axis is horizontal: {u}"
    );
    let c1 = rest.point(0, m.links[0].com).as_dvec3();
    let r0 = DVec3::new(0.0, 0.0, -0.25);
    let (alpha, rate) = (8.0f64, 1000.0f64);
    let frames: Vec<Pose> = (0..300)
        .map(|i| {
            let t = i as f64 / rate;
            let mut p = Pose::rest();
            p.angles[j] = (0.5 * alpha * t * t) as f32;
            p
        })
        .collect();
    let motion = Motion {
        name: "arm".into(),
        frame_rate: rate as f32,
        frames,
    };
    let track = zmp(&m, &motion).unwrap();
    let mut checked = 0;
    for (i, f) in track.frames.iter().enumerate().take(295).skip(5) {
        let t = i as f64 / rate;
        let (theta, omega) = (0.5 * alpha * t * t, alpha * t);
        let r = glam::DQuat::from_axis_angle(u, theta) * r0;
        let c2 = pivot + r;
        let acc = alpha * u.cross(r) - omega * omega * r;
        let ldot = inertia * alpha * u;
        let w2 = m2 * (acc.z + G);
        let den = m1 * G + w2;
        let x = (m1 * G * c1.x + w2 * c2.x - m2 * acc.x * c2.z - ldot.y) / den;
        let y = (m1 * G * c1.y + w2 * c2.y - m2 * acc.y * c2.z + ldot.x) / den;
        assert!(
            (f.zmp.x - x).abs() < 1e-3 && (f.zmp.y - y).abs() < 1e-3,
            "frame {i}: ZMP ({}, {}) closed form ({x}, {y})",
            f.zmp.x,
            f.zmp.y
        );
        checked += 1;
    }
    assert!(checked > 200);
}

#[test]
fn a_clip_cut_mid_stride_has_no_false_acceleration_at_its_ends() {
    // The rigid body glides at 1.2 m/s for 0.5 s at 60 frames/s: no acceleration in any
    // frame, so the (smoothed, as the balance filter computes it) ZMP is under the centre
    // of mass everywhere, the first and last frames too. Smoothing that reflected the path
    // about its ends braked it to a halt there: 2.0 m of ZMP at the first frame of this
    // clip (2.3 m on the real Motion Analysis walk, mac_walk1.c3d).
    let m = model();
    let frames = (0..30)
        .map(|f| {
            let mut p = Pose::rest();
            p.root_position = Vec3::new(1.2 * f as f32 / 60.0, 0.0, 0.93);
            p
        })
        .collect();
    let motion = Motion {
        name: "glide".into(),
        frame_rate: 60.0,
        frames,
    };
    let sigma = odori::synthesis::balance::ZMP_SMOOTHING_S;
    let t = odori::synthesis::zmp::zmp_smoothed(&m, &motion, sigma).unwrap();
    for (f, z) in t.frames.iter().enumerate() {
        let off = DVec2::new(z.zmp.x - z.com.x, z.zmp.y - z.com.y).length();
        assert!(
            off < 1e-3,
            "frame {f}: the ZMP is {off:.3} m from under the COM"
        );
    }
}

#[test]
fn a_leading_t_pose_frame_does_not_reach_into_the_take() {
    // CMU's cgspeed BVH files start with a T-pose frame; the take itself stands still here.
    // The cut is not motion: the take's ZMP stays under its centre of mass.
    let m = model();
    let mut t_pose = Pose::rest();
    t_pose.root_position = Vec3::new(0.0, 0.0, 0.93);
    for (j, a) in [("left_shoulder_roll", 1.5), ("right_shoulder_roll", -1.5)] {
        t_pose.angles[m.joint_index(j).unwrap()] = a;
    }
    let mut still = t_pose.clone();
    still.root_position = Vec3::new(0.4, 0.2, 0.90);
    for (j, a) in [("left_shoulder_roll", 0.0), ("right_shoulder_roll", 0.0)] {
        still.angles[m.joint_index(j).unwrap()] = a;
    }
    let mut frames = vec![t_pose];
    frames.extend(std::iter::repeat_n(still, 60));
    let motion = Motion {
        name: "t-pose then still".into(),
        frame_rate: 120.0,
        frames,
    };
    assert_eq!(motion.first_continuous_frame(), 1);
    let sigma = odori::synthesis::balance::ZMP_SMOOTHING_S;
    let t = odori::synthesis::zmp::zmp_smoothed(&m, &motion, sigma).unwrap();
    for (f, z) in t.frames.iter().enumerate().skip(1) {
        let off = DVec2::new(z.zmp.x - z.com.x, z.zmp.y - z.com.y).length();
        assert!(
            off < 1e-3,
            "frame {f}: the ZMP is {off:.3} m from under the COM"
        );
    }
}

#[test]
fn still_feet_above_the_contact_height_are_counted_by_hand_and_on_a_real_capture() {
    use odori::synthesis::feet::{Feet, Side};
    use odori::synthesis::still::still_feet;
    let m = model();
    // The rest pose held still with both soles 40 mm above the floor.
    let feet = Feet::new(&m).unwrap();
    let mut pose = Pose::rest();
    let t = m.fk(&pose).unwrap();
    let low = feet
        .lowest(&t, Side::Left)
        .min(feet.lowest(&t, Side::Right));
    pose.root_position.z += 0.04 - low;
    let held = Motion {
        name: "held".into(),
        frame_rate: 100.0,
        frames: vec![pose; 20],
    };
    let s = still_feet(&m, &held, 0.03).unwrap();
    // Both feet in every frame but the two ends (no speed there).
    assert_eq!((s.foot_frames, s.above_contact_height), (36, 36));
    assert!((s.highest_m - 0.04).abs() < 1e-4, "{s:?}");
    let s = still_feet(&m, &held, 0.05).unwrap();
    assert_eq!(
        (s.foot_frames, s.above_contact_height, s.highest_m),
        (36, 0, 0.0)
    );
    // CMU 131_01 (held out of all tuning) stands its last second with the feet 0.86 m apart
    // and the ZMP between them, its left foot 33–52 mm above the floor: about a fifth of its
    // still feet stand above the 30 mm contact height. NexGen's standing trial has none.
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let load = |name: &str| {
        odori::pipeline::load_motion(&m, &data.join(name), None)
            .unwrap()
            .motion
    };
    let walk = still_feet(&m, &load("cmu_131_01_walk.bvh"), 0.03).unwrap();
    assert!(walk.above_fraction() > 0.15, "{walk:?}");
    assert!((0.03..0.1).contains(&walk.highest_m), "{walk:?}");
    let stand = still_feet(&m, &load("c3d/nexgen_pig_fullbody.c3d"), 0.03).unwrap();
    assert!(
        stand.foot_frames > 1000 && stand.above_contact_height == 0,
        "{stand:?}"
    );
}

#[test]
fn a_zmp_over_a_still_foot_just_above_the_floor_is_counted_as_over_a_foot_called_in_the_air() {
    use odori::synthesis::balance::BalanceParams;
    use odori::synthesis::stats::unfiltered;
    let m = model();
    // The rest pose held still, its left foot lifted `up` straight up (see
    // `common::left_foot_held_up`).
    let held = |up: f32| common::left_foot_held_up(&m, up, 40);
    let p = BalanceParams::default();
    // 5 cm up: still and under 10 cm, so weight on it is what the polygon leaves out.
    let (s, contacts) = unfiltered(&m, &held(0.05), &p).unwrap();
    assert!(contacts.iter().all(|c| c.right && !c.left), "{contacts:?}");
    let o = s.outside;
    assert_eq!(s.supported_frames, 40);
    assert_eq!(o.frames, 40, "the ZMP is between the feet: {o:?}");
    // The end frames have no speed of their own and count as still too.
    assert_eq!(o.over_a_foot_called_in_the_air, 40, "{o:?}");
    assert_eq!(o.waist_at_its_limit, 0);
    // 20 cm up it is a foot held in the air (a passé): the same ZMP outside, not over it.
    let (s, _) = unfiltered(&m, &held(0.2), &p).unwrap();
    assert_eq!(s.outside.frames, 40);
    assert_eq!(s.outside.over_a_foot_called_in_the_air, 0);
    // Counted on the floor (a contact height of 6 cm), the frames are inside, not over.
    let q = BalanceParams {
        contact_height: 0.06,
        ..p
    };
    let (s, _) = unfiltered(&m, &held(0.05), &q).unwrap();
    assert_eq!(
        (s.outside.frames, s.outside.over_a_foot_called_in_the_air),
        (0, 0)
    );
    // CMU 131_01 (held out) stands its last second (frames 816–948) with the feet 0.86 m
    // apart, the ZMP between them and the left foot 33–52 mm up, still: most of the input's
    // frames outside there are over that foot.
    let walk = real(&m, "tests/data/cmu_131_01_walk.bvh");
    let (s, _) = unfiltered(&m, &walk, &p).unwrap();
    let last = &s.per_frame[816..949];
    let out = last.iter().filter(|z| z.outside_m.is_some_and(|d| d > 0.0));
    let over = out
        .clone()
        .filter(|z| z.over_a_foot_called_in_the_air)
        .count();
    let out = out.count();
    assert!(out > 100 && over * 4 > out * 3, "{over} of {out}");
    let whole = s
        .per_frame
        .iter()
        .filter(|z| z.over_a_foot_called_in_the_air);
    assert_eq!(whole.count(), s.outside.over_a_foot_called_in_the_air);
}

#[test]
fn the_filter_stops_where_it_converges_not_at_a_pass_count_it_is_still_gaining_at() {
    use odori::synthesis::balance::{balance, BalanceParams};
    // The last 5 s of CMU 85_12 (a held-out dance, 600 frames): cut off at 40 passes, the
    // filter left 97.86 % of the supported frames inside, still gaining; let run, it stops
    // by itself (every frame inside, or eight passes without a gain) at about 110.
    let m = model();
    let mut input = real(&m, "tests/data/c3d/cmu_85_12_first15s.c3d");
    input.frames.drain(..1200);
    let p = BalanceParams::default();
    let (_, r) = balance(&m, &input, &p, &|_, _| {}).unwrap();
    println!(
        "{} passes of at most {}: {:.2} % inside, worst {:.1} mm (input {:.2} %, {:.1} mm)",
        r.passes,
        p.iterations,
        100.0 * r.after.zmp_inside_fraction,
        1e3 * r.after.worst_outside_m,
        100.0 * r.before.zmp_inside_fraction,
        1e3 * r.before.worst_outside_m,
    );
    assert!(
        r.passes < p.iterations,
        "stopped by the cap at {}",
        r.passes
    );
    assert!(
        r.after.zmp_inside_fraction >= 0.99,
        "{:?}",
        r.after.zmp_inside_fraction
    );
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
}

#[test]
fn with_local_steps_the_filter_aims_four_times_the_margin_inside_then_tries_the_frames_left_out_alone(
) {
    use odori::synthesis::balance::{balance, BalanceParams};
    // CMU 85_02 (held out): aiming 4 cm keeps more of its supported frames inside than the
    // 1, 2 and 0.5 cm aims (98.92 % when measured, before the last step below). This was mac_walk1 (76.82 % at the best
    // of the other three) until its feet were put down sooner where its ZMP leans on them
    // (`synthesis::landing`): it now has every frame inside at the first aim.
    let m = model();
    let input = real(&m, "tests/data/c3d/cmu_85_02.c3d");
    let p = BalanceParams {
        local_steps: true,
        ..BalanceParams::default()
    };
    let (_, r) = balance(&m, &input, &p, &|_, _| {}).unwrap();
    println!(
        "aim {} m: {:.2} % inside, worst {:.1} mm",
        r.margin_m,
        100.0 * r.after.zmp_inside_fraction,
        1e3 * r.after.worst_outside_m
    );
    assert!(
        (r.margin_m - 4.0 * p.margin).abs() < 1e-12,
        "{}",
        r.margin_m
    );
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
    // The frames the passes left outside, tried alone (`synthesis::polish`): 98.92 % inside
    // before it, 99.46 % after when measured.
    let po = r.polish;
    println!(
        "tried alone: {} bumps up to {:.1} mm, {} -> {} inside",
        po.bumps,
        1e3 * po.max_bump_m,
        po.inside_before,
        po.inside_after
    );
    assert!(po.bumps > 0 && po.inside_after > po.inside_before, "{po:?}");
    assert!(r.after.zmp_inside_fraction >= 0.99);
    // Without local steps the aims are the three the proofs were searched from.
    let (_, one) = balance(&m, &input, &BalanceParams::default(), &|_, _| {}).unwrap();
    assert!(one.margin_m <= 2.0 * p.margin, "{}", one.margin_m);
    // Nor is any frame tried alone: the proofs' hand-overs stay as they were searched.
    assert_eq!(one.polish.bumps, 0);
}

#[test]
fn with_local_steps_a_straight_knee_bends_to_follow_the_pass() {
    use odori::synthesis::balance::{balance, BalanceParams};
    // ezc3d's gait: at a push-off (frames 90–93) the planted leg is straight, the solver
    // missed its foot for every share of every pass, and those frames kept the input's
    // pose while the waist beside them moved: 74.17 % inside, 846 mm out at worst.
    let m = model();
    let input = real(&m, "tests/data/c3d/ezc3d_rewritten_gait.c3d");
    let p = BalanceParams {
        local_steps: true,
        ..BalanceParams::default()
    };
    let (out, r) = balance(&m, &input, &p, &|_, _| {}).unwrap();
    println!(
        "{:.2} % inside, worst {:.1} mm (input {:.2} %, {:.1} mm)",
        100.0 * r.after.zmp_inside_fraction,
        1e3 * r.after.worst_outside_m,
        100.0 * r.before.zmp_inside_fraction,
        1e3 * r.before.worst_outside_m
    );
    assert!(r.after.zmp_inside_fraction >= 0.99);
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
    // The push-off frames moved with the rest.
    for f in 90..94 {
        let d = out.frames[f].root_position - input.frames[f].root_position;
        assert!(d.length() > 0.005, "frame {f}: {d}");
    }
}

#[test]
fn with_rolling_contacts_a_heel_strike_is_support() {
    use odori::synthesis::balance::{balance, filter_contacts, BalanceParams};
    // mac_walk1 (held out) starts at a right heel strike: the heel 2–3 mm up at 0.25–0.34
    // m/s, the sole centre swinging at 0.78–0.80 m/s. By the centre the take starts on the
    // left foot alone, and the ZMP must cross to the right within two frames of double
    // support: 78.15 % inside with local steps, frames 0–14 and 18–25 still out, up to 236 mm.
    let m = model();
    let input = real(&m, "tests/data/c3d/mac_walk1.c3d");
    // Both with local steps' flicker filter (see `steady_contacts`).
    let by_centre = BalanceParams {
        local_steps: true,
        ..BalanceParams::default()
    };
    let centre = filter_contacts(&m, &input, &by_centre).unwrap();
    let p = BalanceParams {
        rolling_contacts: true,
        ..by_centre
    };
    let rolling = filter_contacts(&m, &input, &p).unwrap();
    for f in 0..2 {
        assert!(
            centre[f].left && !centre[f].right,
            "frame {f}: {:?}",
            centre[f]
        );
        assert!(
            rolling[f].left && rolling[f].right,
            "frame {f}: {:?}",
            rolling[f]
        );
    }
    // Every foot the centre's rule has down, rolling has down too.
    for (f, (c, r)) in centre.iter().zip(&rolling).enumerate() {
        assert!((!c.left || r.left) && (!c.right || r.right), "frame {f}");
    }
    let (_, r) = balance(&m, &input, &p, &|_, _| {}).unwrap();
    println!(
        "{:.2} % inside of {} supported frames, worst {:.1} mm (input {:.2} %, {:.1} mm)",
        100.0 * r.after.zmp_inside_fraction,
        r.after.supported_frames,
        1e3 * r.after.worst_outside_m,
        100.0 * r.before.zmp_inside_fraction,
        1e3 * r.before.worst_outside_m
    );
    assert!(r.rolling_contacts);
    assert!(r.after.zmp_inside_fraction >= 0.99);
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
    // Leg tasks plan their supports as flat phases: rolling is not theirs (with it their
    // plan returned the input here, 19.21 % inside).
    let tasks = |rolling_contacts| BalanceParams {
        leg_tasks: true,
        rolling_contacts,
        ..p
    };
    let (with, r) = balance(&m, &input, &tasks(true), &|_, _| {}).unwrap();
    let (without, _) = balance(&m, &input, &tasks(false), &|_, _| {}).unwrap();
    assert!(!r.rolling_contacts && !r.returned_input);
    assert!(with == without);
}

#[test]
fn with_local_steps_a_leg_at_its_ankle_limit_reaches_at_another_waist_height() {
    use odori::synthesis::balance::{balance, BalanceParams};
    // CMU 131_01 (held out), frames 200–419: in frames 300–339 the right foot swings across
    // the planted left at 3–5.8 m/s, the left ankle at its limit. With the waist moved
    // sideways at its height the solver misses that foot by 2–4 mm, those frames took half
    // or a quarter of each pass while their neighbours took all of it, and the steps in the
    // waist path threw frames the input had at most 49 mm out 479 mm out (588 mm in the
    // whole take). Raised a centimetre or two, the leg reaches.
    let m = model();
    let mut input = real(&m, "tests/data/cmu_131_01_walk.bvh");
    input.frames.truncate(420);
    input.frames.drain(..200);
    let ankle = m
        .joints
        .iter()
        .position(|j| j.name == "left_ankle_pitch")
        .unwrap();
    let lower = m.joints[ankle].lower;
    let at_limit = input.frames[120..127]
        .iter()
        .filter(|f| f.angles[ankle] <= lower + 1e-3)
        .count();
    assert!(at_limit >= 5, "{at_limit}");
    let p = BalanceParams {
        local_steps: true,
        ..BalanceParams::default()
    };
    let (_, r) = balance(&m, &input, &p, &|_, _| {}).unwrap();
    let worst = |s: &odori::synthesis::balance::BalanceStats| {
        s.per_frame[100..140]
            .iter()
            .filter_map(|z| z.outside_m)
            .fold(0.0f64, f64::max)
    };
    println!(
        "frames 300–339: worst {:.1} mm (input {:.1}); {:.2} % inside (input {:.2} %); height to reach: {}",
        1000.0 * worst(&r.after),
        1000.0 * worst(&r.before),
        100.0 * r.after.zmp_inside_fraction,
        100.0 * r.before.zmp_inside_fraction,
        r.waist_height_to_reach
    );
    assert!(r.waist_height_to_reach);
    assert!(worst(&r.after) < 0.05 && worst(&r.before) < 0.05);
    assert!(r.after.worst_outside_m <= r.before.worst_outside_m);
}
