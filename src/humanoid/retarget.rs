//! Retargeting: capture landmarks → the humanoid's root pose and 31 joint angles, frame by
//! frame. Every source (any skeleton, any marker set) arrives as the same landmarks, is
//! scaled to the humanoid's size, and is solved the same way: each limb's rotation is first
//! decomposed onto the humanoid's joint axes from the landmark directions (hip yaw–roll–
//! pitch, knee, …), then refined by damped least squares toward the landmarks, warm-started
//! and smoothed against the previous frame. The residual at the end effectors (wrists and
//! ankles) is reported per frame.

use super::ik::{IkSolver, IkTarget};
use super::model::Model;
use super::motion::{Motion, Pose};
use super::HumanoidError;
use crate::mocap::mapping::{Landmark, LandmarkTrack};
use glam::{EulerRot, Mat3, Quat, Vec3};
use serde::Serialize;
use std::collections::BTreeMap;

use Landmark as L;

/// Where each landmark sits on the humanoid: link name and point in that link.
pub fn humanoid_point(lm: Landmark) -> (&'static str, Vec3) {
    let o = Vec3::ZERO;
    match lm {
        L::LeftHip => ("left_hip_yaw", o),
        L::RightHip => ("right_hip_yaw", o),
        L::Spine => ("chest_yaw", o),
        L::Neck => ("neck_yaw", o),
        L::Head => ("neck_pitch", Vec3::new(0.0, 0.0, 0.1)),
        L::LeftShoulder => ("left_shoulder_pitch", o),
        L::RightShoulder => ("right_shoulder_pitch", o),
        L::LeftElbow => ("left_elbow_pitch", o),
        L::RightElbow => ("right_elbow_pitch", o),
        L::LeftWrist => ("left_wrist_yaw", o),
        L::RightWrist => ("right_wrist_yaw", o),
        L::LeftHandTip => ("left_wrist_roll", Vec3::new(0.0, 0.0, -0.1)),
        L::RightHandTip => ("right_wrist_roll", Vec3::new(0.0, 0.0, -0.1)),
        L::LeftKnee => ("left_knee_pitch", o),
        L::RightKnee => ("right_knee_pitch", o),
        L::LeftAnkle => ("left_ankle_pitch", o),
        L::RightAnkle => ("right_ankle_pitch", o),
        L::LeftToe => ("left_ankle_roll", Vec3::new(0.14, 0.0, -0.04)),
        L::RightToe => ("right_ankle_roll", Vec3::new(0.14, 0.0, -0.04)),
    }
}

/// Segments used to scale the performer to the humanoid.
const SEGMENTS: [(Landmark, Landmark); 9] = [
    (L::LeftHip, L::LeftKnee),
    (L::LeftKnee, L::LeftAnkle),
    (L::RightHip, L::RightKnee),
    (L::RightKnee, L::RightAnkle),
    (L::LeftShoulder, L::LeftElbow),
    (L::LeftElbow, L::LeftWrist),
    (L::RightShoulder, L::RightElbow),
    (L::RightElbow, L::RightWrist),
    (L::LeftHip, L::Neck),
];

/// End effectors whose residual is reported, with their landmark.
pub const EFFECTORS: [(&str, Landmark); 4] =
    [("left_hand", L::LeftWrist), ("right_hand", L::RightWrist), ("left_foot", L::LeftAnkle), ("right_foot", L::RightAnkle)];

/// Residuals of one frame, metres (absent where the capture lacks the landmark).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FrameResidual {
    pub frame: usize,
    pub left_hand: Option<f32>,
    pub right_hand: Option<f32>,
    pub left_foot: Option<f32>,
    pub right_foot: Option<f32>,
}

/// Median, 95th percentile and maximum of one effector's residual.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ResidualStats {
    pub median_m: f32,
    pub p95_m: f32,
    pub max_m: f32,
    pub frames: usize,
}

/// What retargeting did and how well.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RetargetReport {
    pub preset: String,
    /// Performer → humanoid scale factor.
    pub scale: f32,
    /// Vertical shift applied after scaling (metres) to put the feet on the floor.
    pub floor_shift_m: f32,
    pub landmarks: BTreeMap<String, String>,
    pub per_effector: BTreeMap<String, ResidualStats>,
    /// All effectors pooled.
    pub all: Option<ResidualStats>,
    pub frames: Vec<FrameResidual>,
}

fn stats(mut v: Vec<f32>) -> Option<ResidualStats> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f32::total_cmp);
    let q = |p: f32| v[((v.len() - 1) as f32 * p).round() as usize];
    Some(ResidualStats { median_m: q(0.5), p95_m: q(0.95), max_m: v[v.len() - 1], frames: v.len() })
}

fn median(mut v: Vec<f32>) -> Option<f32> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f32::total_cmp);
    Some(v[v.len() / 2])
}

struct Chains {
    legs: [Vec<usize>; 2],
    chest: Vec<usize>,
    neck: Vec<usize>,
    arms: [Vec<usize>; 2],
}

fn chains(model: &Model) -> Result<Chains, HumanoidError> {
    let ids = |names: &[&str]| names.iter().map(|n| model.joint_index(n)).collect::<Result<Vec<_>, _>>();
    let leg = |s: &str| {
        ids(&[
            &format!("{s}_hip_yaw"),
            &format!("{s}_hip_roll"),
            &format!("{s}_hip_pitch"),
            &format!("{s}_knee_pitch"),
            &format!("{s}_ankle_pitch"),
            &format!("{s}_ankle_roll"),
        ])
    };
    let arm = |s: &str| {
        ids(&[
            &format!("{s}_shoulder_pitch"),
            &format!("{s}_shoulder_roll"),
            &format!("{s}_shoulder_yaw"),
            &format!("{s}_elbow_pitch"),
            &format!("{s}_wrist_yaw"),
            &format!("{s}_wrist_pitch"),
            &format!("{s}_wrist_roll"),
        ])
    };
    Ok(Chains {
        legs: [leg("left")?, leg("right")?],
        chest: ids(&["chest_yaw", "chest_pitch", "chest_roll"])?,
        neck: ids(&["neck_yaw", "neck_pitch"])?,
        arms: [arm("left")?, arm("right")?],
    })
}

/// Retargets a landmark track onto the humanoid.
pub fn retarget(model: &Model, track: &LandmarkTrack, name: &str) -> Result<(Motion, RetargetReport), HumanoidError> {
    let rest = model.fk(&Pose::rest())?;
    let point = |lm: Landmark| -> Result<(usize, Vec3), HumanoidError> {
        let (link, p) = humanoid_point(lm);
        Ok((model.link_index(link)?, p))
    };
    let rest_pos = |lm: Landmark| point(lm).map(|(l, p)| rest.point(l, p));
    // Scale: humanoid segment lengths over the performer's (medians over the clip).
    let (mut hum, mut src) = (0.0f32, 0.0f32);
    for (a, b) in SEGMENTS {
        let lengths: Vec<f32> = track
            .frames
            .iter()
            .filter_map(|f| Some((*f.get(&a)? - *f.get(&b)?).length()))
            .collect();
        if let Some(m) = median(lengths) {
            if m > 1e-3 {
                src += m;
                hum += (rest_pos(a)? - rest_pos(b)?).length();
            }
        }
    }
    let scale = if src > 0.0 { hum / src } else { 1.0 };
    // Floor: the lower ankle at the humanoid's ankle height in the 2nd-percentile frame.
    let ankle_h = rest_pos(L::LeftAnkle)?.z;
    let lows: Vec<f32> = track
        .frames
        .iter()
        .filter_map(|f| Some(f.get(&L::LeftAnkle)?.z.min(f.get(&L::RightAnkle)?.z) * scale))
        .collect();
    let mut sorted = lows.clone();
    sorted.sort_by(f32::total_cmp);
    let floor_shift = sorted.get(sorted.len() / 50).map_or(0.0, |low| ankle_h - low);

    let ch = chains(model)?;
    let solver = IkSolver::default();
    let mut frames = Vec::with_capacity(track.frames.len());
    let mut residuals = Vec::with_capacity(track.frames.len());
    let mut prev: Option<Pose> = None;
    let hip_drop = model.links[model.link_index("left_hip_yaw")?].offset.z;
    for (f, raw) in track.frames.iter().enumerate() {
        let lm: BTreeMap<Landmark, Vec3> =
            raw.iter().map(|(k, p)| (*k, *p * scale + Vec3::Z * floor_shift)).collect();
        let get = |l: Landmark| lm.get(&l).copied();
        let mut pose = prev.clone().unwrap_or_else(Pose::rest);
        // 1. The waist: origin above the hip centre, axes from the hips and the spine.
        let (lh, rh) = (get(L::LeftHip), get(L::RightHip));
        let (Some(lh), Some(rh)) = (lh, rh) else {
            frames.push(pose.clone());
            residuals.push(FrameResidual { frame: f, left_hand: None, right_hand: None, left_foot: None, right_foot: None });
            continue;
        };
        let centre = 0.5 * (lh + rh);
        let up_hint = get(L::Spine).or(get(L::Neck)).map_or(Vec3::Z, |s| s - centre);
        let root_rot = frame_from(lh - rh, up_hint);
        pose.root_orientation = root_rot;
        pose.root_position = centre - root_rot * Vec3::new(0.0, 0.0, hip_drop);
        let reference = prev.as_ref().map(|p| p.angles.clone());
        let target = |l: Landmark, w: f32| -> Result<Option<IkTarget>, HumanoidError> {
            let Some(t) = get(l) else { return Ok(None) };
            let (link, p) = point(l)?;
            Ok(Some(IkTarget { link, point: p, target: t, weight: w }))
        };
        // 2. Legs.
        for (s, (hip, knee, ankle, toe)) in [
            (0, (L::LeftHip, L::LeftKnee, L::LeftAnkle, L::LeftToe)),
            (1, (L::RightHip, L::RightKnee, L::RightAnkle, L::RightToe)),
        ] {
            let j = &ch.legs[s];
            if prev.is_none() {
                if let (Some(h), Some(k), Some(a)) = (get(hip), get(knee), get(ankle)) {
                    decompose_leg(model, &mut pose, j, h, k, a, get(toe))?;
                }
            }
            let ts: Vec<IkTarget> =
                [target(knee, 0.3)?, target(ankle, 1.0)?, target(toe, 0.4)?].into_iter().flatten().collect();
            solver.solve(model, &mut pose, j, &ts, reference.as_deref())?;
        }
        // 3. Trunk and neck.
        if let (Some(ls), Some(rs)) = (get(L::LeftShoulder), get(L::RightShoulder)) {
            if prev.is_none() {
                let up = get(L::Neck).map_or(Vec3::Z, |n| n - centre);
                let chest = frame_from(ls - rs, up);
                let rel = root_rot.inverse() * chest;
                let (yaw, pitch, roll) = rel.to_euler(EulerRot::ZYX);
                for (k, v) in [yaw, pitch, roll].into_iter().enumerate() {
                    pose.angles[ch.chest[k]] = v;
                }
                model.clamp_angles(&mut pose.angles)?;
            }
        }
        let ts: Vec<IkTarget> = [target(L::LeftShoulder, 0.5)?, target(L::RightShoulder, 0.5)?, target(L::Neck, 1.0)?]
            .into_iter()
            .flatten()
            .collect();
        solver.solve(model, &mut pose, &ch.chest, &ts, reference.as_deref())?;
        let ts: Vec<IkTarget> = [target(L::Head, 1.0)?].into_iter().flatten().collect();
        solver.solve(model, &mut pose, &ch.neck, &ts, reference.as_deref())?;
        // 4. Arms.
        for (s, (elbow, wrist, tip)) in
            [(0, (L::LeftElbow, L::LeftWrist, L::LeftHandTip)), (1, (L::RightElbow, L::RightWrist, L::RightHandTip))]
        {
            let ts: Vec<IkTarget> =
                [target(elbow, 0.3)?, target(wrist, 1.0)?, target(tip, 0.3)?].into_iter().flatten().collect();
            solver.solve(model, &mut pose, &ch.arms[s], &ts, reference.as_deref())?;
        }
        // Residuals at the end effectors.
        let links = model.fk(&pose)?;
        let res = |l: Landmark| -> Result<Option<f32>, HumanoidError> {
            let Some(t) = get(l) else { return Ok(None) };
            let (link, p) = point(l)?;
            Ok(Some((links.point(link, p) - t).length()))
        };
        residuals.push(FrameResidual {
            frame: f,
            left_hand: res(L::LeftWrist)?,
            right_hand: res(L::RightWrist)?,
            left_foot: res(L::LeftAnkle)?,
            right_foot: res(L::RightAnkle)?,
        });
        prev = Some(pose.clone());
        frames.push(pose);
    }
    let mut per_effector = BTreeMap::new();
    let pick: [fn(&FrameResidual) -> Option<f32>; 4] =
        [|r| r.left_hand, |r| r.right_hand, |r| r.left_foot, |r| r.right_foot];
    let mut pooled = Vec::new();
    for ((name, _), get) in EFFECTORS.iter().zip(pick) {
        let v: Vec<f32> = residuals.iter().filter_map(get).collect();
        pooled.extend_from_slice(&v);
        if let Some(s) = stats(v) {
            per_effector.insert(name.to_string(), s);
        }
    }
    let report = RetargetReport {
        preset: track.preset.clone(),
        scale,
        floor_shift_m: floor_shift,
        landmarks: track.sources.iter().map(|(k, v)| (k.name(), v.clone())).collect(),
        per_effector,
        all: stats(pooled),
        frames: residuals,
    };
    Ok((Motion { name: name.to_string(), frame_rate: track.frame_rate as f32, frames }, report))
}

/// A rotation whose y axis is along `left` and z axis as close to `up` as possible.
fn frame_from(left: Vec3, up: Vec3) -> Quat {
    let y = left.normalize_or(Vec3::Y);
    let z = up.reject_from(y).normalize_or(Vec3::Z);
    let x = y.cross(z);
    Quat::from_mat3(&Mat3::from_cols(x, y, z)).normalize()
}

/// First guess for a leg from its landmark directions: the thigh frame from the thigh and
/// shank directions (knee flexion bends the shank backward, about the thigh's y axis), hip
/// yaw–roll–pitch from that frame relative to the waist, the knee from the angle between
/// thigh and shank, the ankle pitch from the foot direction.
fn decompose_leg(
    model: &Model,
    pose: &mut Pose,
    j: &[usize],
    hip: Vec3,
    knee: Vec3,
    ankle: Vec3,
    toe: Option<Vec3>,
) -> Result<(), HumanoidError> {
    let dt = (knee - hip).normalize_or(Vec3::NEG_Z);
    let ds = (ankle - knee).normalize_or(dt);
    let z = -dt;
    let back = ds.reject_from(dt);
    let x = if back.length() > 1e-3 { -back.normalize() } else { pose.root_orientation * Vec3::X };
    let x = x.reject_from(z).normalize_or(Vec3::X);
    let thigh = Quat::from_mat3(&Mat3::from_cols(x, z.cross(x), z));
    let rel = pose.root_orientation.inverse() * thigh;
    let (yaw, roll, pitch) = rel.to_euler(EulerRot::ZXY);
    pose.angles[j[0]] = yaw;
    pose.angles[j[1]] = roll;
    pose.angles[j[2]] = pitch;
    pose.angles[j[3]] = dt.angle_between(ds);
    if let Some(t) = toe {
        let shank = thigh * Quat::from_rotation_y(pose.angles[j[3]]);
        let f = shank.inverse() * (t - ankle);
        pose.angles[j[4]] = (-f.z).atan2(f.x) - 0.25;
    }
    model.clamp_angles(&mut pose.angles)?;
    Ok(())
}
