//! A motion as a glTF animation of the shipped model, in one binary `.glb` that Blender,
//! three.js and any glTF viewer play: the model's own nodes, meshes and extras unchanged,
//! plus one animation with the waist's translation and rotation and each joint node's
//! rotation about its axis (linear interpolation, one key per frame). Joint nodes have no
//! rest rotation, so a joint's key is simply `axis-angle(axis, angle)`.

use super::motion::Pose;
use super::retarget::humanoid_point;
use super::{builtin_files, HumanoidError, Model, Motion};
use crate::mocap::mapping::Landmark;
use crate::mocap::SkeletonClip;
use glam::{EulerRot, Quat, Vec3};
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
    // End nodes at the toes, hand tips and head top (as the BVH export's End Sites), so a
    // reader finds the whole limb; they carry no mesh and no animation.
    for lm in [
        Landmark::LeftToe,
        Landmark::RightToe,
        Landmark::LeftHandTip,
        Landmark::RightHandTip,
        Landmark::Head,
    ] {
        let (link, offset) = humanoid_point(lm);
        let parent = node_index(&doc, link)?;
        let nodes = doc["nodes"]
            .as_array_mut()
            .ok_or_else(|| bad("no nodes".into()))?;
        nodes.push(json!({ "name": format!("{link}_end"), "translation": offset.to_array() }));
        let end = nodes.len() - 1;
        let children = &mut nodes[parent]["children"];
        match children.as_array_mut() {
            Some(c) => c.push(json!(end)),
            None => *children = json!([end]),
        }
    }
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
    let js = serde_json::to_vec(&doc).map_err(|e| bad(e.to_string()))?;
    Ok(glb(js, bin))
}

/// A binary glTF container: the JSON chunk (space-padded) and the BIN chunk (zero-padded).
pub fn glb(mut js: Vec<u8>, mut bin: Vec<u8>) -> Vec<u8> {
    pad(&mut js, b' ');
    pad(&mut bin, 0);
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
    out
}

/// Reads the skeletal clip of a `.glb` written by [`to_glb`] back into a motion exactly:
/// the waist node's own transform is the root pose, and each joint node's rotation about its
/// axis is the angle. `None` when the clip's nodes are not the humanoid's.
pub fn from_gltf_clip(model: &Model, clip: &SkeletonClip) -> Option<Motion> {
    let idx: Vec<usize> = model
        .links
        .iter()
        .map(|l| clip.joint(&l.name))
        .collect::<Option<_>>()?;
    for (l, &k) in model.links.iter().zip(&idx) {
        let parent_ok = l
            .parent
            .is_none_or(|p| clip.joints[k].parent == Some(idx[p]));
        if !parent_ok || clip.joints[k].channels.len() != 6 {
            return None;
        }
    }
    let local = |row: &[f64], k: usize| -> (Vec3, Quat) {
        let j = &clip.joints[k];
        let v = |c: usize| row[j.first_channel + c];
        let t = Vec3::new(
            (j.offset[0] + v(0)) as f32,
            (j.offset[1] + v(1)) as f32,
            (j.offset[2] + v(2)) as f32,
        );
        let [z, x, y] = [v(3), v(4), v(5)].map(|a| (a as f32).to_radians());
        (t, Quat::from_euler(EulerRot::ZXY, z, x, y))
    };
    let frames = clip
        .frames
        .iter()
        .map(|row| {
            let (t, q) = local(row, idx[0]);
            let mut angles = vec![0.0; model.dof()];
            for (l, &k) in model.links.iter().zip(&idx).skip(1) {
                let j = l.joint.expect("non-root links have joints");
                let (_, q) = local(row, k);
                let axis = model.joints[j].axis.normalize();
                angles[j] = 2.0 * Vec3::new(q.x, q.y, q.z).dot(axis).atan2(q.w);
                if angles[j] > std::f32::consts::PI {
                    angles[j] -= std::f32::consts::TAU;
                } else if angles[j] < -std::f32::consts::PI {
                    angles[j] += std::f32::consts::TAU;
                }
            }
            Pose {
                root_position: t * clip.to_metres as f32,
                root_orientation: q.normalize(),
                angles,
            }
        })
        .collect();
    Some(super::export::clip_motion(clip, frames))
}
