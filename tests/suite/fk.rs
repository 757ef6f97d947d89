//! Forward kinematics against poses computed by hand from the design's dimensions
//! (waist 0.93 m, hip joints 0.06 below it and 0.085 to the side, thigh 0.40, shank 0.405,
//! ankle 0.065 above the sole; shoulders 0.43 above the waist and 0.19 to the side, upper
//! arm 0.305, forearm 0.245, palm centre 0.08 beyond the wrist).

use glam::{Quat, Vec3};
use odori::humanoid::{HumanoidError, Model, Pose};
use std::f32::consts::FRAC_PI_2;

fn close(a: Vec3, b: Vec3) {
    assert!((a - b).length() < 1e-4, "{a} != {b}");
}

fn model() -> Model {
    Model::builtin().unwrap()
}

fn ee(m: &Model, pose: &Pose, name: &str) -> Vec3 {
    let t = m.fk(pose).unwrap();
    let e = m.end_effectors.iter().find(|e| e.name == name).unwrap();
    t.point(e.link, e.point)
}

fn with(m: &Model, joints: &[(&str, f32)]) -> Pose {
    let mut p = Pose::rest();
    for &(n, v) in joints {
        p.angles[m.joint_index(n).unwrap()] = v;
    }
    p
}

#[test]
fn rest_pose_points() {
    let m = model();
    let p = Pose::rest();
    close(ee(&m, &p, "left_foot"), Vec3::new(0.0, 0.085, 0.0));
    close(ee(&m, &p, "right_foot"), Vec3::new(0.0, -0.085, 0.0));
    close(
        ee(&m, &p, "left_hand"),
        Vec3::new(0.0, 0.19, 1.36 - 0.305 - 0.245 - 0.08),
    );
    let t = m.fk(&p).unwrap();
    close(
        t.origin(m.link_index("right_knee_pitch").unwrap()),
        Vec3::new(0.0, -0.085, 0.47),
    );
}

#[test]
fn knee_flexion_swings_the_foot_backward() {
    let m = model();
    let p = with(&m, &[("left_knee_pitch", FRAC_PI_2)]);
    let t = m.fk(&p).unwrap();
    // The shank turns to horizontal, pointing backward (−x): ankle at knee − (0.405, 0, 0).
    close(
        t.origin(m.joints[m.joint_index("left_ankle_pitch").unwrap()].link),
        Vec3::new(-0.405, 0.085, 0.47),
    );
    // The sole point is 0.065 below the ankle in the foot frame, which turned with the shank.
    close(
        ee(&m, &p, "left_foot"),
        Vec3::new(-0.405 - 0.065, 0.085, 0.47),
    );
}

#[test]
fn shoulder_roll_raises_the_left_arm_sideways() {
    let m = model();
    let p = with(&m, &[("left_shoulder_roll", FRAC_PI_2)]);
    close(ee(&m, &p, "left_hand"), Vec3::new(0.0, 0.19 + 0.63, 1.36));
    // The same angle on the right arm moves it *into* the body (axes are not mirrored).
    let p = with(&m, &[("right_shoulder_roll", -FRAC_PI_2)]);
    close(ee(&m, &p, "right_hand"), Vec3::new(0.0, -0.19 - 0.63, 1.36));
}

#[test]
fn elbow_flexion_brings_the_hand_forward() {
    let m = model();
    let p = with(&m, &[("left_elbow_pitch", -FRAC_PI_2)]);
    close(
        ee(&m, &p, "left_hand"),
        Vec3::new(0.325, 0.19, 1.36 - 0.305),
    );
}

#[test]
fn chained_rotations_compose() {
    // Chest yaw 90° turns the whole upper body: the left shoulder goes behind (−x).
    let m = model();
    let p = with(&m, &[("chest_yaw", FRAC_PI_2)]);
    close(ee(&m, &p, "left_hand"), Vec3::new(-0.19, 0.0, 0.73));
    // Plus hip pitch −90° on the left: the thigh points forward, knee at hip + (0.4, 0, 0).
    let p = with(&m, &[("left_hip_pitch", -FRAC_PI_2)]);
    let t = m.fk(&p).unwrap();
    close(
        t.origin(m.link_index("left_knee_pitch").unwrap()),
        Vec3::new(0.40, 0.085, 0.87),
    );
}

#[test]
fn root_pose_moves_everything() {
    let m = model();
    let mut p = Pose::rest();
    p.root_position = Vec3::new(1.0, 2.0, 0.93);
    p.root_orientation = Quat::from_rotation_z(FRAC_PI_2);
    // Facing +y now: the left foot (at +y) is at −x.
    close(ee(&m, &p, "left_foot"), Vec3::new(1.0 - 0.085, 2.0, 0.0));
}

#[test]
fn limits_clamp_and_errors_name_the_joint() {
    let m = model();
    let knee = m.joint_index("left_knee_pitch").unwrap();
    let lower = m.joints[knee].lower;
    assert!((-0.2..=0.0).contains(&lower), "knee lower limit {lower}");
    let mut a = vec![0.0; 31];
    a[knee] = -0.5;
    let e = m.check_angles(&a).unwrap_err();
    match &e {
        HumanoidError::OutOfLimit {
            joint,
            value,
            min,
            max,
        } => {
            assert_eq!(joint, "left_knee_pitch");
            assert_eq!((*value, *min), (-0.5, lower));
            assert!(*max > 2.0);
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("left_knee_pitch") && e.to_string().contains("-0.5"));
    assert_eq!(m.clamp_angles(&mut a).unwrap(), 1);
    assert_eq!(a[knee], lower);
    m.check_angles(&a).unwrap();

    a[3] = f32::NAN;
    assert!(matches!(
        m.clamp_angles(&mut a),
        Err(HumanoidError::NotFinite { .. })
    ));
    let mut p = Pose::rest();
    p.angles[3] = f32::INFINITY;
    assert!(m
        .fk(&p)
        .unwrap_err()
        .to_string()
        .contains("left_knee_pitch"));
    p.angles.pop();
    assert!(matches!(
        m.fk(&p),
        Err(HumanoidError::AngleCount {
            expected: 31,
            found: 30
        })
    ));
    let mut p = Pose::rest();
    p.root_position.x = f32::NAN;
    assert!(matches!(m.fk(&p), Err(HumanoidError::RootNotFinite { .. })));
}

#[test]
fn built_in_dance_keeps_a_foot_on_the_floor_within_limits() {
    let m = model();
    let d = odori::humanoid::dance::procedural_dance(&m).unwrap();
    assert_eq!(d.len(), 120);
    for pose in &d.frames {
        m.check_angles(&pose.angles).unwrap();
        let lowest = ee(&m, pose, "left_foot")
            .z
            .min(ee(&m, pose, "right_foot").z);
        assert!(lowest.abs() < 1e-4, "sole at {lowest}");
    }
    // It moves: the hands travel.
    let a = ee(&m, &d.frames[0], "left_hand");
    let b = ee(&m, &d.frames[30], "left_hand");
    assert!((a - b).length() > 0.2);
}

#[test]
fn a_mirrored_pose_is_the_mirror_image_of_the_pose() {
    let m = odori::humanoid::Model::builtin().unwrap();
    let mut pose = odori::humanoid::Pose::rest();
    for (i, a) in pose.angles.iter_mut().enumerate() {
        *a = 0.05 * ((i * 7) % 11) as f32 - 0.2;
    }
    pose.root_position = glam::Vec3::new(0.3, 0.2, 0.9);
    pose.root_orientation = glam::Quat::from_euler(glam::EulerRot::ZYX, 0.4, 0.1, -0.2);
    let table = odori::humanoid::mirror::mirror_table(&m).unwrap();
    let mirrored = odori::humanoid::mirror::mirror_pose(&table, &pose);
    let (a, b) = (m.fk(&pose).unwrap(), m.fk(&mirrored).unwrap());
    let flip = glam::Vec3::new(1.0, -1.0, 1.0);
    for (i, link) in m.links.iter().enumerate() {
        let other = if let Some(r) = link.name.strip_prefix("left_") {
            m.link_index(&format!("right_{r}")).unwrap()
        } else if let Some(r) = link.name.strip_prefix("right_") {
            m.link_index(&format!("left_{r}")).unwrap()
        } else {
            i
        };
        let d = (a.origin(i) * flip - b.origin(other)).length();
        assert!(d < 1e-5, "{}: {d}", link.name);
    }
}
