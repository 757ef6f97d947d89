//! glTF 2.0 animation in (`.glb`, or `.gltf` with its `.bin` beside it): what Blender,
//! Mixamo and most tools export. The node hierarchy that the animation and the skin touch
//! becomes a skeletal clip, so the same name-based presets as for BVH map it (Mixamo's
//! `mixamorig:` prefix, odori's own joint names…), and a leaf node named `…_end` / `…End`
//! becomes its parent's End Site.
//!
//! Sampling: the animation is sampled at the rate of its own keyframes (the median
//! keyframe interval of the densest channel), LINEAR channels interpolated (rotations by
//! slerp), STEP held, CUBICSPLINE by their values. Node scale is folded into the
//! translations below it (a Mixamo armature's 0.01, for example), so each joint keeps a
//! rigid transform, which is all a skeleton needs; non-uniform scale is reported.

use super::clip::{Axes, Channel, SkelJoint, SkeletonClip};
use super::error::{Location, MocapError};
use glam::{EulerRot, Quat, Vec3};
use gltf::animation::util::ReadOutputs;
use gltf::animation::Interpolation;
use std::path::Path;

/// One animated property of a node: keyframe times and values.
struct Track {
    times: Vec<f32>,
    values: Vec<[f32; 4]>,
    step: bool,
}

impl Track {
    fn sample(&self, t: f32, rotation: bool) -> [f32; 4] {
        let n = self.times.len();
        if n == 0 {
            return [0.0; 4];
        }
        if t <= self.times[0] {
            return self.values[0];
        }
        if t >= self.times[n - 1] {
            return self.values[n - 1];
        }
        let k = self.times.partition_point(|&x| x <= t).saturating_sub(1);
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let (a, b) = (self.values[k], self.values[k + 1]);
        if self.step || t1 <= t0 {
            return a;
        }
        let s = (t - t0) / (t1 - t0);
        if rotation {
            Quat::from_array(a)
                .normalize()
                .slerp(Quat::from_array(b).normalize(), s)
                .to_array()
        } else {
            std::array::from_fn(|i| a[i] + (b[i] - a[i]) * s)
        }
    }
}

#[derive(Default)]
struct NodeTracks {
    translation: Option<Track>,
    rotation: Option<Track>,
    scale: Option<Track>,
}

/// Parses glTF bytes; `file` names it and locates an external `.bin`.
pub fn parse(bytes: &[u8], file: &Path) -> Result<SkeletonClip, MocapError> {
    let err = |what: String| MocapError::parse(file, Location::File, what);
    let g =
        gltf::Gltf::from_slice(bytes).map_err(|e| err(format!("not a valid glTF file: {e}")))?;
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in g.document.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => g
                .blob
                .clone()
                .ok_or_else(|| err("the GLB has no binary chunk".into()))?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                return Err(err(
                    "embedded base64 buffers are not read; export as .glb or .gltf with a separate .bin"
                        .into(),
                ))
            }
            gltf::buffer::Source::Uri(uri) => {
                let path = file.parent().unwrap_or(Path::new(".")).join(uri);
                std::fs::read(&path).map_err(|source| MocapError::Io { file: path, source })?
            }
        };
        if data.len() < b.length() {
            return Err(err(format!(
                "buffer {} holds {} bytes, the file declares {}",
                b.index(),
                data.len(),
                b.length()
            )));
        }
        buffers.push(data);
    }
    // A reader of binary input from the wild: contain a panic as an error.
    std::panic::catch_unwind(|| build(&g.document, &buffers, file)).unwrap_or_else(|_| {
        Err(err(
            "invalid glTF (the reader gave up on its accessors)".into()
        ))
    })
}

fn build(
    doc: &gltf::Document,
    buffers: &[Vec<u8>],
    file: &Path,
) -> Result<SkeletonClip, MocapError> {
    let err = |what: String| MocapError::parse(file, Location::File, what);
    let mut warnings = Vec::new();
    let anims: Vec<gltf::Animation<'_>> = doc.animations().collect();
    let Some(anim) = anims.first() else {
        return Err(err(
            "the file holds no animation (a glTF capture needs one)".into(),
        ));
    };
    if anims.len() > 1 {
        let names: Vec<String> = anims[1..]
            .iter()
            .map(|a| a.name().unwrap_or("unnamed").to_string())
            .collect();
        warnings.push(format!(
            "animation {:?} read; {} more not read: {}",
            anim.name().unwrap_or("unnamed"),
            names.len(),
            names.join(", ")
        ));
    }
    let n_nodes = doc.nodes().count();
    let mut tracks: Vec<NodeTracks> = (0..n_nodes).map(|_| NodeTracks::default()).collect();
    let mut cubic = false;
    for ch in anim.channels() {
        let reader = ch.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
        let times: Vec<f32> = reader
            .read_inputs()
            .ok_or_else(|| err("an animation channel has no keyframe times".into()))?
            .collect();
        let interp = ch.sampler().interpolation();
        cubic |= interp == Interpolation::CubicSpline;
        let mut values: Vec<[f32; 4]> = match reader.read_outputs() {
            Some(ReadOutputs::Translations(it)) => it.map(|v| [v[0], v[1], v[2], 0.0]).collect(),
            Some(ReadOutputs::Scales(it)) => it.map(|v| [v[0], v[1], v[2], 0.0]).collect(),
            Some(ReadOutputs::Rotations(r)) => r.into_f32().collect(),
            Some(ReadOutputs::MorphTargetWeights(_)) => continue,
            None => return Err(err("an animation channel has no values".into())),
        };
        if interp == Interpolation::CubicSpline {
            // In-tangent, value, out-tangent per keyframe: keep the values.
            values = values.chunks(3).filter_map(|c| c.get(1).copied()).collect();
        }
        if values.len() != times.len() || times.windows(2).any(|w| w[1] < w[0]) {
            return Err(err(format!(
                "animation channel on node {} has {} times and {} values (or times going back)",
                ch.target().node().index(),
                times.len(),
                values.len()
            )));
        }
        let track = Track {
            times,
            values,
            step: interp == Interpolation::Step,
        };
        let slot = &mut tracks[ch.target().node().index()];
        match ch.target().property() {
            gltf::animation::Property::Translation => slot.translation = Some(track),
            gltf::animation::Property::Rotation => slot.rotation = Some(track),
            gltf::animation::Property::Scale => slot.scale = Some(track),
            gltf::animation::Property::MorphTargetWeights => {}
        }
    }
    if cubic {
        warnings.push("CUBICSPLINE channels sampled by their key values, linearly".into());
    }
    // The nodes that matter: animated ones, skin joints, and every ancestor of those.
    let mut parent = vec![None; n_nodes];
    for n in doc.nodes() {
        for c in n.children() {
            parent[c.index()] = Some(n.index());
        }
    }
    let mut keep = vec![false; n_nodes];
    let mark = |mut i: usize, keep: &mut Vec<bool>| loop {
        if keep[i] {
            break;
        }
        keep[i] = true;
        match parent[i] {
            Some(p) => i = p,
            None => break,
        }
    };
    for (i, t) in tracks.iter().enumerate() {
        if t.translation.is_some() || t.rotation.is_some() || t.scale.is_some() {
            mark(i, &mut keep);
        }
    }
    for s in doc.skins() {
        for j in s.joints() {
            mark(j.index(), &mut keep);
        }
    }
    // End nodes: kept leaves below a kept node, named as an end.
    for n in doc.nodes() {
        let is_end = n.children().len() == 0 && n.name().is_some_and(is_end_name);
        if is_end && parent[n.index()].is_some_and(|p| keep[p]) {
            keep[n.index()] = true;
        }
    }
    // Parents before children, in the scenes' order.
    let mut order = Vec::new();
    let roots: Vec<usize> = (0..n_nodes).filter(|&i| parent[i].is_none()).collect();
    let mut stack: Vec<usize> = roots.into_iter().rev().collect();
    let nodes: Vec<gltf::Node<'_>> = doc.nodes().collect();
    while let Some(i) = stack.pop() {
        if keep[i] {
            order.push(i);
        }
        let kids: Vec<usize> = nodes[i].children().map(|c| c.index()).collect();
        stack.extend(kids.into_iter().rev());
    }
    if order.is_empty() {
        return Err(err("the animation moves no node".into()));
    }
    // Sampling rate and length from the keyframes.
    let all_times = tracks
        .iter()
        .flat_map(|t| [&t.translation, &t.rotation, &t.scale])
        .flatten();
    let mut densest: &[f32] = &[];
    let mut end = 0.0f32;
    for t in all_times {
        if t.times.len() > densest.len() {
            densest = &t.times;
        }
        end = end.max(*t.times.last().unwrap_or(&0.0));
    }
    let mut dts: Vec<f32> = densest
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 1e-6)
        .collect();
    dts.sort_by(f32::total_cmp);
    let rate = match dts.get(dts.len() / 2) {
        Some(dt) => (1.0 / dt).clamp(1.0, 1000.0),
        None => 30.0,
    };
    let rate = if (rate - rate.round()).abs() < 0.01 {
        rate.round()
    } else {
        rate
    };
    let frames_n = ((end * rate).round() as usize + 1).max(1);
    // Rest transforms, and per frame the world transforms with scale folded in.
    let rest: Vec<([f32; 3], [f32; 4], [f32; 3])> =
        nodes.iter().map(|n| n.transform().decomposed()).collect();
    let index_of: Vec<Option<usize>> = {
        let mut v = vec![None; n_nodes];
        for (k, &i) in order.iter().enumerate() {
            v[i] = Some(k);
        }
        v
    };
    let mut non_uniform = false;
    let local = |i: usize, t: Option<f32>, non_uniform: &mut bool| -> (Vec3, Quat, Vec3) {
        let (rt, rr, rs) = rest[i];
        let tr = &tracks[i];
        let pick = |tk: &Option<Track>, rot: bool, def: [f32; 4]| match (tk, t) {
            (Some(tk), Some(t)) => tk.sample(t, rot),
            _ => def,
        };
        let tt = pick(&tr.translation, false, [rt[0], rt[1], rt[2], 0.0]);
        let rq = pick(&tr.rotation, true, rr);
        let sc = pick(&tr.scale, false, [rs[0], rs[1], rs[2], 0.0]);
        let s = Vec3::new(sc[0], sc[1], sc[2]);
        if (s.x - s.y).abs() > 1e-4 * s.x.abs().max(1e-6)
            || (s.x - s.z).abs() > 1e-4 * s.x.abs().max(1e-6)
        {
            *non_uniform = true;
        }
        (
            Vec3::new(tt[0], tt[1], tt[2]),
            Quat::from_array(rq).normalize(),
            s,
        )
    };
    // Rigid local transform of each kept node relative to its kept parent.
    let rigid = |t: Option<f32>, non_uniform: &mut bool| -> Vec<(Vec3, Quat)> {
        let mut world: Vec<(Vec3, Quat, f32)> = vec![(Vec3::ZERO, Quat::IDENTITY, 1.0); n_nodes];
        let mut out = vec![(Vec3::ZERO, Quat::IDENTITY); order.len()];
        for (k, &i) in order.iter().enumerate() {
            let (lt, lq, ls) = local(i, t, non_uniform);
            let (pp, pq, ps) = match parent[i] {
                Some(p) => world[p],
                None => (Vec3::ZERO, Quat::IDENTITY, 1.0),
            };
            let wp = pp + pq * (lt * ps);
            let wq = (pq * lq).normalize();
            world[i] = (wp, wq, ps * ls.x);
            out[k] = match parent[i].and_then(|p| index_of[p]) {
                Some(_) => (pq.inverse() * (wp - pp), lq),
                None => (wp, wq),
            };
        }
        out
    };
    let rest_pose = rigid(None, &mut non_uniform);
    let mut joints: Vec<SkelJoint> = Vec::new();
    let mut end_of: Vec<Option<usize>> = vec![None; order.len()];
    for (k, &i) in order.iter().enumerate() {
        let name = nodes[i]
            .name()
            .map(String::from)
            .unwrap_or_else(|| format!("node{i}"));
        let parent_k = parent[i].and_then(|p| index_of[p]);
        if nodes[i].children().len() == 0 && nodes[i].name().is_some_and(is_end_name) {
            if let Some(p) = parent_k {
                end_of[p] = Some(k);
            }
        }
        let o = rest_pose[k].0;
        joints.push(SkelJoint {
            name,
            parent: parent_k,
            offset: [o.x as f64, o.y as f64, o.z as f64],
            channels: vec![
                Channel::Xposition,
                Channel::Yposition,
                Channel::Zposition,
                Channel::Zrotation,
                Channel::Xrotation,
                Channel::Yrotation,
            ],
            end_site: None,
            first_channel: 6 * k,
        });
    }
    for (p, e) in end_of.iter().enumerate() {
        if let Some(e) = e {
            joints[p].end_site = Some(joints[*e].offset);
        }
    }
    let frames: Vec<Vec<f64>> = (0..frames_n)
        .map(|f| {
            let pose = rigid(Some(f as f32 / rate), &mut non_uniform);
            let mut row = Vec::with_capacity(6 * order.len());
            for (k, (t, q)) in pose.iter().enumerate() {
                let d = *t - rest_pose[k].0;
                let (z, x, y) = q.to_euler(EulerRot::ZXY);
                row.extend([d.x, d.y, d.z].map(|v| v as f64));
                row.extend([z, x, y].map(|a| a.to_degrees() as f64));
            }
            row
        })
        .collect();
    if non_uniform {
        warnings
            .push("non-uniform node scale: only its x component is applied below the node".into());
    }
    Ok(SkeletonClip {
        source: file.to_path_buf(),
        joints,
        frame_time: 1.0 / rate as f64,
        declared_frames: frames_n as u64,
        frames,
        to_metres: 1.0,
        axes: Axes::y_up(),
        conversions: vec![
            format!(
                "animation {:?} sampled at {rate} frames/s from its keyframes ({} nodes)",
                anim.name().unwrap_or("unnamed"),
                order.len()
            ),
            "axes: glTF Y up, facing +Z → odori Z up".into(),
            "units: metres (glTF), node scale folded into translations".into(),
        ],
        warnings,
    })
}

fn is_end_name(name: &str) -> bool {
    let l = name.to_ascii_lowercase();
    l.ends_with("_end") || l.ends_with("end") && !l.ends_with("bend") || l.ends_with("_tip")
}
