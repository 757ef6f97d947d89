//! The glTF model: it matches its generator, passes the Khronos validator, and carries
//! exactly the joints, proportions and masses SPEC §4 asks for.

use odori::humanoid::gltf_gen;
use odori::humanoid::{HumanoidError, Model, Pose};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn committed_model_matches_its_generator() {
    let (json, bin) = gltf_gen::generate();
    let on_disk = std::fs::read_to_string(root().join("models/humanoid31.gltf")).unwrap();
    let bin_disk = std::fs::read(root().join("models/humanoid31.bin")).unwrap();
    assert!(
        on_disk == json && bin_disk == bin,
        "models/ is stale: regenerate with `cargo run -- model --out models`"
    );
}

#[test]
fn model_passes_khronos_gltf_validator() {
    let tool = root().join("tools/gltf-validator");
    assert!(
        tool.join("node_modules/gltf-validator").exists(),
        "the Khronos glTF-Validator is not installed: run `npm ci --prefix tools/gltf-validator` \
         (scripts/setup-debian.sh does it)"
    );
    let out = std::process::Command::new("node")
        .arg(tool.join("validate.mjs"))
        .arg(root().join("models/humanoid31.gltf"))
        .output()
        .expect("node runs (install nodejs)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON report");
    assert_eq!(report["errors"], 0, "validator errors: {report:#}");
    assert_eq!(report["warnings"], 0, "validator warnings: {report:#}");
}

/// SPEC §4's joint list, written out by hand in its order.
const SPEC_JOINTS: [&str; 31] = [
    "left_hip_yaw",
    "left_hip_roll",
    "left_hip_pitch",
    "left_knee_pitch",
    "left_ankle_pitch",
    "left_ankle_roll",
    "right_hip_yaw",
    "right_hip_roll",
    "right_hip_pitch",
    "right_knee_pitch",
    "right_ankle_pitch",
    "right_ankle_roll",
    "chest_yaw",
    "chest_pitch",
    "chest_roll",
    "neck_yaw",
    "neck_pitch",
    "left_shoulder_pitch",
    "left_shoulder_roll",
    "left_shoulder_yaw",
    "left_elbow_pitch",
    "left_wrist_yaw",
    "left_wrist_pitch",
    "left_wrist_roll",
    "right_shoulder_pitch",
    "right_shoulder_roll",
    "right_shoulder_yaw",
    "right_elbow_pitch",
    "right_wrist_yaw",
    "right_wrist_pitch",
    "right_wrist_roll",
];

#[test]
fn joints_are_the_specs_31_in_order_with_axes_and_limits() {
    let m = Model::builtin().unwrap();
    assert_eq!(m.dof(), 31);
    let names: Vec<&str> = m.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, SPEC_JOINTS);
    for j in &m.joints {
        let axis = if j.name.ends_with("_yaw") {
            glam::Vec3::Z
        } else if j.name.ends_with("_roll") {
            glam::Vec3::X
        } else {
            glam::Vec3::Y
        };
        assert_eq!(j.axis, axis, "{}", j.name);
        assert!(
            j.lower < j.upper && j.lower <= 0.0 && j.upper >= 0.0,
            "{}",
            j.name
        );
        assert_eq!(m.links[j.link].name, j.name);
    }
    // Mirrored limits for roll and yaw between the sides.
    for (l, r) in [
        ("left_hip_roll", "right_hip_roll"),
        ("left_shoulder_roll", "right_shoulder_roll"),
    ] {
        let (l, r) = (
            &m.joints[m.joint_index(l).unwrap()],
            &m.joints[m.joint_index(r).unwrap()],
        );
        assert_eq!((l.lower, l.upper), (-r.upper, -r.lower));
    }
    // Parents come before children.
    for (i, l) in m.links.iter().enumerate() {
        assert!(l.parent.is_none_or(|p| p < i), "{}", l.name);
    }
}

#[test]
fn proportions_and_masses_are_human() {
    let m = Model::builtin().unwrap();
    assert!((m.mass() - 58.0).abs() < 0.01, "total mass {}", m.mass());
    assert!(m.links.iter().all(|l| l.mass >= 0.0 && l.com.is_finite()));
    let links = m.fk(&Pose::rest()).unwrap();
    // Top of the head and the soles, from the meshes in world coordinates at rest.
    let (mut top, mut bottom) = (f32::NEG_INFINITY, f32::INFINITY);
    for (l, t) in m.links.iter().zip(&links.0) {
        if let Some(k) = l.mesh {
            for p in &m.meshes[k].mesh.positions {
                let z = t.transform_point3(glam::Vec3::from(*p)).z;
                top = top.max(z);
                bottom = bottom.min(z);
            }
        }
    }
    assert!((top - 1.65).abs() < 0.01, "height {top}");
    assert!(bottom.abs() < 0.002, "soles at {bottom}");
    // Centre of mass of a standing adult: about 55 % of the height, on the midline.
    let com = m.centre_of_mass(&links);
    assert!((com.z / 1.65 - 0.55).abs() < 0.04, "COM height {}", com.z);
    assert!(com.y.abs() < 1e-4, "COM off the midline: {com}");
}

#[test]
fn left_and_right_limbs_have_distinct_materials() {
    let m = Model::builtin().unwrap();
    let colour = |name: &str| {
        let l = &m.links[m.link_index(name).unwrap()];
        m.meshes[l.mesh.unwrap()].colour
    };
    let (l, r) = (colour("left_knee_pitch"), colour("right_knee_pitch"));
    let diff: f32 = l.iter().zip(&r).map(|(a, b)| (a - b).abs()).sum();
    assert!(diff > 0.5, "left {l:?} right {r:?}");
    assert_eq!(colour("left_knee_pitch"), colour("left_elbow_pitch"));
}

#[test]
fn meshes_face_outward() {
    // Every non-degenerate triangle's winding agrees with its vertex normals, so back-face
    // culling never removes a visible face.
    let m = Model::builtin().unwrap();
    for lm in &m.meshes {
        let mesh = &lm.mesh;
        for t in mesh.indices.chunks(3) {
            let p = |i: u16| glam::Vec3::from(mesh.positions[i as usize]);
            let n: glam::Vec3 = t
                .iter()
                .map(|&i| glam::Vec3::from(mesh.normals[i as usize]))
                .sum();
            let face = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
            if face.length() > 1e-9 {
                assert!(face.dot(n) > 0.0, "{}: inward triangle {t:?}", lm.name);
            }
        }
    }
}

#[test]
fn a_broken_model_file_is_an_error_naming_the_file() {
    let e = Model::from_gltf(b"{ not json", b"", Path::new("broken.gltf")).unwrap_err();
    assert!(matches!(e, HumanoidError::Gltf { .. }));
    assert!(e.to_string().starts_with("broken.gltf:"), "{e}");

    // A valid glTF that is not an odori humanoid.
    let other = br#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[]}]}"#;
    let e = Model::from_gltf(other, b"", Path::new("other.gltf")).unwrap_err();
    assert!(e.to_string().contains("not an odori humanoid"), "{e}");

    // A joint removed: the error says which joints are expected.
    let (json, bin) = gltf_gen::generate();
    let broken = json.replacen("\"odori_joint\"", "\"not_a_joint\"", 1);
    let e = Model::from_gltf(broken.as_bytes(), &bin, Path::new("m.gltf")).unwrap_err();
    assert!(
        e.to_string().contains("m.gltf") && e.to_string().contains("without a joint"),
        "{e}"
    );

    let e = Model::load(Path::new("/nonexistent/model.gltf")).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/model.gltf"), "{e}");
}
