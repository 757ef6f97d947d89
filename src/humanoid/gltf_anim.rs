//! A motion as a glTF animation of the shipped model, in one binary `.glb` that Blender,
//! three.js and any glTF viewer play: the model's own nodes, meshes and extras unchanged,
//! plus one animation with the waist's translation and rotation and each joint node's
//! rotation about its axis (linear interpolation, one key per frame). Joint nodes have no
//! rest rotation, so a joint's key is simply `axis-angle(axis, angle)`.

use super::{builtin_files, HumanoidError, Model, Motion};
use glam::Quat;
use serde_json::{json, Value};
use std::path::Path;

fn pad(bytes: &mut Vec<u8>, with: u8) {
    while !bytes.len().is_multiple_of(4) {
        bytes.push(with);
    }
}

/// The `.glb` bytes of the model animated by `motion`.
pub fn to_glb(model: &Model, motion: &Motion) -> Result<Vec<u8>, HumanoidError> {
    let (json_bytes, bin) = builtin_files();
    let bad = |what: String| HumanoidError::Model {
        file: Path::new("models/humanoid31.gltf").to_path_buf(),
        node: "animation".into(),
        what,
    };
    let mut doc: Value =
        serde_json::from_slice(json_bytes).map_err(|e| bad(format!("not JSON: {e}")))?;
    let mut bin = bin.to_vec();
    let node_index = |doc: &Value, name: &str| -> Result<usize, HumanoidError> {
        doc["nodes"]
            .as_array()
            .and_then(|n| n.iter().position(|x| x["name"] == name))
            .ok_or_else(|| bad(format!("no node named {name}")))
    };
    let n = motion.len();
    if n == 0 {
        return Err(bad("the motion has no frames to animate".into()));
    }
    let mut views = doc["bufferViews"].as_array().cloned().unwrap_or_default();
    let mut accessors = doc["accessors"].as_array().cloned().unwrap_or_default();
    let mut add = |bin: &mut Vec<u8>, data: &[f32], kind: &str, bounds: Option<(f32, f32)>| {
        pad(bin, 0);
        let offset = bin.len();
        bin.extend_from_slice(bytemuck::cast_slice(data));
        views.push(json!({ "buffer": 0, "byteOffset": offset, "byteLength": data.len() * 4 }));
        let width = match kind {
            "SCALAR" => 1,
            "VEC3" => 3,
            _ => 4,
        };
        let mut acc = json!({
            "bufferView": views.len() - 1, "componentType": 5126,
            "count": data.len() / width, "type": kind
        });
        if let Some((lo, hi)) = bounds {
            acc["min"] = json!([lo]);
            acc["max"] = json!([hi]);
        }
        accessors.push(acc);
        accessors.len() - 1
    };
    let times: Vec<f32> = (0..n).map(|i| i as f32 / motion.frame_rate).collect();
    let time = add(&mut bin, &times, "SCALAR", Some((0.0, times[n - 1])));
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    let waist = node_index(&doc, &model.links[0].name)?;
    let translation: Vec<f32> = motion
        .frames
        .iter()
        .flat_map(|p| p.root_position.to_array())
        .collect();
    let rotation: Vec<f32> = motion
        .frames
        .iter()
        .flat_map(|p| p.root_orientation.normalize().to_array())
        .collect();
    for (path, data, kind) in [
        ("translation", &translation, "VEC3"),
        ("rotation", &rotation, "VEC4"),
    ] {
        let out = add(&mut bin, data, kind, None);
        samplers.push(json!({ "input": time, "output": out, "interpolation": "LINEAR" }));
        channels.push(
            json!({ "sampler": samplers.len() - 1, "target": { "node": waist, "path": path } }),
        );
    }
    for (j, joint) in model.joints.iter().enumerate() {
        let node = node_index(&doc, &model.links[joint.link].name)?;
        let data: Vec<f32> = motion
            .frames
            .iter()
            .flat_map(|p| {
                Quat::from_axis_angle(
                    joint.axis.normalize(),
                    p.angles.get(j).copied().unwrap_or(0.0),
                )
                .to_array()
            })
            .collect();
        let out = add(&mut bin, &data, "VEC4", None);
        samplers.push(json!({ "input": time, "output": out, "interpolation": "LINEAR" }));
        channels.push(json!({ "sampler": samplers.len() - 1, "target": { "node": node, "path": "rotation" } }));
    }
    pad(&mut bin, 0);
    doc["bufferViews"] = json!(views);
    doc["accessors"] = json!(accessors);
    doc["buffers"] = json!([{ "byteLength": bin.len() }]);
    doc["animations"] =
        json!([{ "name": motion.name, "channels": channels, "samplers": samplers }]);
    doc["asset"]["generator"] = json!("odori motion export (src/humanoid/gltf_anim.rs)");
    let mut js = serde_json::to_vec(&doc).map_err(|e| bad(e.to_string()))?;
    pad(&mut js, b' ');
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    Ok(out)
}
