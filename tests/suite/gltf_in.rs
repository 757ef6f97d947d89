//! glTF animation in: odori's own `.glb` comes back as the motion it was made from, and a
//! Mixamo-style file (namespaced bone names, centimetres under an armature scaled 0.01 and
//! turned) reads as the real capture it was written from.

use glam::{Quat, Vec3};
use odori::humanoid::Model;
use odori::mocap::{self, bvh, Capture};
use odori::pipeline;
use serde_json::json;
use std::path::Path;

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

#[test]
fn odori_glb_round_trips_to_the_motion() {
    let model = Model::builtin().unwrap();
    let motion = pipeline::default_dance(&model).unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gltf-in");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("dance.glb");
    pipeline::write_motion(&model, &motion, &path).unwrap();
    let back = pipeline::load_motion(&model, &path, None).unwrap();
    assert!(
        back.report.is_none(),
        "the humanoid's own nodes are read directly"
    );
    assert_eq!(back.motion.len(), motion.len());
    assert!((back.motion.frame_rate - motion.frame_rate).abs() < 1e-3);
    // Hands and feet where the motion put them; leg angles as the motion had them.
    let mut worst = 0.0f32;
    let mut leg_rms = 0.0f64;
    let legs: Vec<usize> = model
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| {
            j.name.contains("hip") || j.name.contains("knee") || j.name.contains("ankle")
        })
        .map(|(i, _)| i)
        .collect();
    for (a, b) in motion.frames.iter().zip(&back.motion.frames) {
        let (fa, fb) = (model.fk(a).unwrap(), model.fk(b).unwrap());
        for link in [
            "left_wrist_roll",
            "right_wrist_roll",
            "left_ankle_roll",
            "right_ankle_roll",
        ] {
            let l = model.link_index(link).unwrap();
            worst = worst.max((fa.origin(l) - fb.origin(l)).length());
        }
        for &j in &legs {
            leg_rms += ((a.angles[j] - b.angles[j]) as f64).powi(2);
        }
    }
    let leg_rms = (leg_rms / (legs.len() * motion.len()) as f64)
        .sqrt()
        .to_degrees();
    eprintln!(
        "round trip: hands and feet within {:.1} mm, leg joints RMS {leg_rms:.2}°",
        worst * 1e3
    );
    assert!(worst < 1e-3, "an end effector moved {worst} m");
    assert!(leg_rms < 0.01, "leg angles differ by {leg_rms}° RMS");
    // The same file read as any capture (through the joint-name preset and retargeting)
    // lands close to it too: the route a foreign glTF takes.
    let clip = match odori::mocap::load(&path).unwrap() {
        Capture::Skeleton(c) => c,
        Capture::Markers(_) => panic!("a glTF reads as a skeleton"),
    };
    let track = odori::mocap::mapping::skeleton_landmarks(&clip, None).unwrap();
    assert_eq!(track.preset, "odori humanoid");
    let (again, report) = odori::humanoid::retarget::retarget(&model, &track, "dance.glb").unwrap();
    let uniform = report.uniform_scale.unwrap();
    eprintln!(
        "retargeted route: scale {:.4}, hands and feet median {:.1} mm, 95th pct {:.1} mm",
        report.scale,
        uniform.median_m * 1e3,
        uniform.p95_m * 1e3
    );
    assert_eq!(again.len(), motion.len());
    assert!((report.scale - 1.0).abs() < 1e-3 && uniform.median_m < 0.005);
}

/// A glTF of `clip` as Mixamo writes one: bones `mixamorig:<name>` in centimetres under an
/// `Armature` node scaled 0.01 and turned −90° about x (a Z-up armature in a Y-up file).
fn mixamo_style(clip: &mocap::SkeletonClip) -> Vec<u8> {
    let n = clip.frames.len();
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut add = |bin: &mut Vec<u8>, data: &[f32], kind: &str| {
        let offset = bin.len();
        bin.extend_from_slice(bytemuck::cast_slice(data));
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": data.len() * 4}));
        let width = match kind {
            "SCALAR" => 1,
            "VEC3" => 3,
            _ => 4,
        };
        let mut a = json!({"bufferView": views.len() - 1, "componentType": 5126, "count": data.len() / width, "type": kind});
        if kind == "SCALAR" {
            a["min"] = json!([data[0]]);
            a["max"] = json!([data[data.len() - 1]]);
        }
        accessors.push(a);
        accessors.len() - 1
    };
    let times: Vec<f32> = (0..n)
        .map(|f| (f as f64 * clip.frame_time) as f32)
        .collect();
    let time = add(&mut bin, &times, "SCALAR");
    // The armature is turned −90° about x and scaled 0.01; the root bone is turned back
    // +90°, so the file's world is the BVH's Y-up in metres.
    let inner = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
    let mut nodes = vec![json!({
        "name": "Armature", "scale": [0.01, 0.01, 0.01],
        "rotation": Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2).to_array(),
        "children": [1]
    })];
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for (k, j) in clip.joints.iter().enumerate() {
        let node = k + 1;
        let children: Vec<usize> = clip
            .joints
            .iter()
            .enumerate()
            .filter(|(_, c)| c.parent == Some(k))
            .map(|(i, _)| i + 1)
            .collect();
        let o = Vec3::new(j.offset[0] as f32, j.offset[1] as f32, j.offset[2] as f32);
        let mut rot = Vec::with_capacity(4 * n);
        let mut tr = Vec::with_capacity(3 * n);
        for row in &clip.frames {
            let mut q = Quat::IDENTITY;
            let mut t = o;
            for (c, ch) in j.channels.iter().enumerate() {
                let v = row[j.first_channel + c] as f32;
                match ch {
                    mocap::Channel::Xposition => t.x += v,
                    mocap::Channel::Yposition => t.y += v,
                    mocap::Channel::Zposition => t.z += v,
                    mocap::Channel::Xrotation => q *= Quat::from_rotation_x(v.to_radians()),
                    mocap::Channel::Yrotation => q *= Quat::from_rotation_y(v.to_radians()),
                    mocap::Channel::Zrotation => q *= Quat::from_rotation_z(v.to_radians()),
                }
            }
            if j.parent.is_none() {
                q = inner * q;
                t = inner * t;
            }
            rot.extend(q.to_array());
            tr.extend(t.to_array());
        }
        let mut nd = json!({"name": format!("mixamorig:{}", j.name), "translation": o.to_array()});
        if j.parent.is_none() {
            nd["translation"] = json!((inner * o).to_array());
        }
        if !children.is_empty() {
            nd["children"] = json!(children);
        }
        nodes.push(nd);
        for (path, data, kind) in [("rotation", &rot, "VEC4"), ("translation", &tr, "VEC3")] {
            let out = add(&mut bin, data, kind);
            samplers.push(json!({"input": time, "output": out, "interpolation": "LINEAR"}));
            channels.push(
                json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": path}}),
            );
        }
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": "odori test: Mixamo-style writer"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": nodes,
        "buffers": [{"byteLength": bin.len()}], "bufferViews": views, "accessors": accessors,
        "animations": [{"name": "mixamo.com", "samplers": samplers, "channels": channels}],
    });
    odori::humanoid::gltf_anim::glb(serde_json::to_vec(&doc).unwrap(), bin)
}

#[test]
fn a_mixamo_style_glb_reads_as_the_capture_it_was_written_from() {
    let text = std::fs::read(data("01_01.bvh")).unwrap();
    let mut clip = bvh::parse(&text, Path::new("01_01.bvh")).unwrap();
    clip.frames.truncate(240);
    let glb = mixamo_style(&clip);
    let Capture::Skeleton(back) = mocap::load_bytes(&glb, Path::new("mixamo.glb")).unwrap() else {
        panic!("a glTF reads as a skeleton");
    };
    assert_eq!(back.frames.len(), clip.frames.len());
    assert!((back.frame_rate() - clip.frame_rate()).abs() < 1e-3);
    // Every joint where the BVH puts it (metres, odori axes). The BVH's file unit is CMU's
    // (≈ 5.6 cm): the glTF wrote it as centimetres, so compare in the glTF's scale.
    let s = (0.01 / clip.to_metres) as f32;
    let mut worst = 0.0f32;
    for f in [0, 60, 239] {
        let (want, _) = clip.positions(f);
        let (got, _) = back.positions(f);
        for (k, j) in clip.joints.iter().enumerate() {
            let g = back
                .joints
                .iter()
                .position(|b| b.name == format!("mixamorig:{}", j.name))
                .unwrap();
            worst = worst.max((got[g] - want[k] * s).length());
        }
    }
    assert!(worst < 1e-4, "a joint is {worst} m off");
    // And the name presets map it like the BVH (the prefix is ignored).
    let model = Model::builtin().unwrap();
    let loaded = pipeline::load_motion_bytes(&model, &glb, Path::new("mixamo.glb"), None).unwrap();
    assert_eq!(loaded.report.unwrap().preset, "CMU / cgspeed");
}

#[test]
fn broken_gltf_is_an_error_naming_the_file() {
    for (bytes, want) in [
        (b"glTF\x02\0\0\0\x10\0\0\0".to_vec(), "not a valid glTF"),
        (br#"{"asset":{"version":"2.0"}}"#.to_vec(), "no animation"),
    ] {
        let e = mocap::load_bytes(&bytes, Path::new("bad.gltf"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.gltf") && e.contains(want), "{e}");
    }
}
