//! Retargeting: capture landmarks → the humanoid's root pose and 31 joint angles, frame by
//! frame. Every source (any skeleton, any marker set) arrives as the same landmarks, is
//! scaled to the humanoid's size, and is solved the same way: each limb's rotation is first
//! decomposed onto the humanoid's joint axes from the landmark directions (hip yaw–roll–
//! pitch, knee, …), then refined by damped least squares toward the landmarks, warm-started
//! and smoothed against the previous frame. The residual at the end effectors (wrists and
//! ankles) is reported per frame.

use super::ik::{IkSolver, IkTarget};
use super::limb::{frame_from, limb_guess, solve_limb, Limb};
use super::model::Model;
use super::motion::{Motion, Pose};
use super::{HumanoidError, LinkTransforms};
use crate::mocap::mapping::{Landmark, LandmarkTrack};
use glam::{EulerRot, Quat, Vec3};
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

/// Limb segments (parent landmark, child landmark): a child's target is its parent's
/// (solved) position plus the capture's segment direction at the humanoid's segment length.
const SEGMENTS: [(Landmark, Landmark); 14] = [
    (L::LeftHip, L::LeftKnee),
    (L::LeftKnee, L::LeftAnkle),
    (L::LeftAnkle, L::LeftToe),
    (L::RightHip, L::RightKnee),
    (L::RightKnee, L::RightAnkle),
    (L::RightAnkle, L::RightToe),
    (L::LeftShoulder, L::LeftElbow),
    (L::LeftElbow, L::LeftWrist),
    (L::LeftWrist, L::LeftHandTip),
    (L::RightShoulder, L::RightElbow),
    (L::RightElbow, L::RightWrist),
    (L::RightWrist, L::RightHandTip),
    (L::Neck, L::Head),
    (L::Neck, L::LeftShoulder),
];

/// End effectors whose residual is reported, with their landmark.
pub const EFFECTORS: [(&str, Landmark); 4] = [
    ("left_hand", L::LeftWrist),
    ("right_hand", L::RightWrist),
    ("left_foot", L::LeftAnkle),
    ("right_foot", L::RightAnkle),
];

/// Residuals of one frame, metres (absent where the capture lacks the landmark): the
/// distance between the humanoid's wrist or ankle centre and the capture's, after scaling
/// each segment to the humanoid's length along the capture's own direction.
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
    /// For comparison: the same end effectors against the capture scaled uniformly (by the
    /// legs' ratio) in the world, before the per-segment change of proportions. This is how
    /// far the humanoid's hands and feet are from the performer's own, its different
    /// proportions included.
    pub uniform_scale: Option<ResidualStats>,
    pub frames: Vec<FrameResidual>,
}

fn stats(mut v: Vec<f32>) -> Option<ResidualStats> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f32::total_cmp);
    let q = |p: f32| v[((v.len() - 1) as f32 * p).round() as usize];
    Some(ResidualStats {
        median_m: q(0.5),
        p95_m: q(0.95),
        max_m: v[v.len() - 1],
        frames: v.len(),
    })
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
    let ids = |names: &[&str]| {
        names
            .iter()
            .map(|n| model.joint_index(n))
            .collect::<Result<Vec<_>, _>>()
    };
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

/// Sets each ankle roll so the foot's lateral axis is horizontal, within limits.
fn level_soles(
    model: &Model,
    pose: &mut Pose,
    legs: &[Vec<usize>; 2],
) -> Result<(), HumanoidError> {
    let links = model.fk(pose)?;
    for leg in legs {
        let (pitch, roll) = (leg[4], leg[5]);
        let p = links.0[model.joints[pitch].link].matrix3;
        let (py, pz) = (p * glam::Vec3A::Y, p * glam::Vec3A::Z);
        let j = &model.joints[roll];
        pose.angles[roll] = (-py.z).atan2(pz.z).clamp(j.lower, j.upper);
    }
    Ok(())
}

/// Retargets a landmark track onto the humanoid.
pub fn retarget(
    model: &Model,
    track: &LandmarkTrack,
    name: &str,
) -> Result<(Motion, RetargetReport), HumanoidError> {
    let rest = model.fk(&Pose::rest())?;
    let point = |lm: Landmark| -> Result<(usize, Vec3), HumanoidError> {
        let (link, p) = humanoid_point(lm);
        Ok((model.link_index(link)?, p))
    };
    let rest_pos = |lm: Landmark| point(lm).map(|(l, p)| rest.point(l, p));
    // Scale: the root travels scaled by the legs' length ratio; each limb segment keeps the
    // capture's direction with the humanoid's own length (per-segment ratios, medians over
    // the clip), so the limbs' shapes survive the change of proportions.
    let seg_len = |a: Landmark, b: Landmark| {
        median(
            track
                .frames
                .iter()
                .filter_map(|f| Some((*f.get(&a)? - *f.get(&b)?).length()))
                .collect(),
        )
        .filter(|m| *m > 1e-3)
    };
    let mut seg_hum: BTreeMap<(Landmark, Landmark), f32> = BTreeMap::new();
    for (a, b) in SEGMENTS {
        seg_hum.insert((a, b), (rest_pos(a)? - rest_pos(b)?).length());
    }
    let leg = |s: usize| {
        let (h, k, a) = if s == 0 {
            (L::LeftHip, L::LeftKnee, L::LeftAnkle)
        } else {
            (L::RightHip, L::RightKnee, L::RightAnkle)
        };
        Some((
            seg_len(h, k)? + seg_len(k, a)?,
            (rest_pos(h).ok()? - rest_pos(k).ok()?).length()
                + (rest_pos(k).ok()? - rest_pos(a).ok()?).length(),
        ))
    };
    let scale = match (leg(0), leg(1)) {
        (Some((s0, h0)), Some((s1, h1))) => (h0 + h1) / (s0 + s1),
        _ => 1.0,
    };
    // Floor: the lower ankle at the humanoid's ankle height in the 2nd-percentile frame.
    let ankle_h = rest_pos(L::LeftAnkle)?.z;
    let mut lows: Vec<f32> = track
        .frames
        .iter()
        .filter_map(|f| Some(f.get(&L::LeftAnkle)?.z.min(f.get(&L::RightAnkle)?.z) * scale))
        .collect();
    lows.sort_by(f32::total_cmp);
    let floor_shift = lows.get(lows.len() / 50).map_or(0.0, |low| ankle_h - low);

    // The shoulders sit around the neck at the humanoid's shoulder breadth.
    let trunk = seg_len(L::Neck, L::LeftShoulder)
        .map_or(scale, |m| seg_hum[&(L::Neck, L::LeftShoulder)] / m);
    let hum_neck = (rest_pos(L::Neck)? - model.links[0].offset).length();
    let ch = chains(model)?;
    let solver = IkSolver::default();
    let mut frames = Vec::with_capacity(track.frames.len());
    let mut residuals = Vec::with_capacity(track.frames.len());
    let mut prev: Option<Pose> = None;
    let mut world = Vec::new();
    let hip_drop = model.links[model.link_index("left_hip_yaw")?].offset.z;
    for (f, raw) in track.frames.iter().enumerate() {
        // The capture, scaled by the legs' ratio and put on the floor.
        let lm: BTreeMap<Landmark, Vec3> = raw
            .iter()
            .map(|(k, p)| (*k, *p * scale + Vec3::Z * floor_shift))
            .collect();
        let get = |l: Landmark| lm.get(&l).copied();
        let mut pose = prev.clone().unwrap_or_else(Pose::rest);
        let empty = FrameResidual {
            frame: f,
            left_hand: None,
            right_hand: None,
            left_foot: None,
            right_foot: None,
        };
        // 1. The waist: origin above the hip centre, axes from the hips and the spine.
        let (Some(lh), Some(rh)) = (get(L::LeftHip), get(L::RightHip)) else {
            frames.push(pose.clone());
            residuals.push(empty);
            continue;
        };
        let centre = 0.5 * (lh + rh);
        // The trunk's lean is shared between the pelvis and the lumbar spine (lumbopelvic
        // rhythm): the waist takes half the angle between the vertical and the spine.
        let spine = get(L::Spine)
            .or(get(L::Neck))
            .map_or(Vec3::Z, |s| (s - centre).normalize_or(Vec3::Z));
        let up_hint = (spine + Vec3::Z).normalize_or(spine);
        let root_rot = frame_from(lh - rh, up_hint);
        pose.root_orientation = root_rot;
        pose.root_position = centre - root_rot * Vec3::new(0.0, 0.0, hip_drop);
        let reference = prev.as_ref().map(|p| p.angles.clone());
        // Targets of a chain: from the humanoid's solved chain root, each segment along the
        // capture's direction at the humanoid's length.
        let chain_targets = |links: &LinkTransforms,
                             root: Landmark,
                             chain: &[(Landmark, f32)]|
         -> Result<Vec<(Landmark, IkTarget)>, HumanoidError> {
            let (rl, rp) = point(root)?;
            let mut anchor = links.point(rl, rp);
            let mut parent = root;
            let mut out = Vec::new();
            for &(l, w) in chain {
                let (Some(a), Some(b)) = (get(parent), get(l)) else {
                    break;
                };
                // The humanoid's own segment length: marker-based segment lengths change from
                // frame to frame (skin moves), the humanoid's bones do not.
                let len = seg_hum
                    .get(&(parent, l))
                    .copied()
                    .unwrap_or(scale * (b - a).length());
                let dir = (b - a).normalize_or_zero();
                anchor += dir * len;
                let (link, p) = point(l)?;
                out.push((
                    l,
                    IkTarget {
                        link,
                        point: p,
                        target: anchor,
                        weight: w,
                    },
                ));
                parent = l;
            }
            Ok(out)
        };
        let mut goal: BTreeMap<Landmark, Vec3> = BTreeMap::new();
        // One limb: targets from its solved root, a decomposed first guess, the solve.
        let limb = |pose: &mut Pose,
                    goal: &mut BTreeMap<Landmark, Vec3>,
                    kind: Limb,
                    root: Landmark,
                    chain: [(Landmark, f32); 3],
                    joints: &[usize]|
         -> Result<(), HumanoidError> {
            let links = model.fk(pose)?;
            let ts = chain_targets(&links, root, &chain)?;
            let guess = if ts.len() >= 2 {
                let (rl, rp) = point(root)?;
                let parent = model.links[rl]
                    .parent
                    .expect("a limb's root link has a parent");
                let parent_rot = Quat::from_mat3a(&links.0[parent].matrix3);
                Some(limb_guess(
                    parent_rot,
                    links.point(rl, rp),
                    ts[0].1.target,
                    ts[1].1.target,
                    kind,
                ))
            } else {
                None
            };
            goal.extend(ts.iter().map(|(l, t)| (*l, t.target)));
            solve_limb(
                &solver,
                model,
                pose,
                joints,
                &ts,
                guess,
                reference.as_deref(),
            )
        };
        // 2. Legs.
        limb(
            &mut pose,
            &mut goal,
            Limb::Leg,
            L::LeftHip,
            [(L::LeftKnee, 0.3), (L::LeftAnkle, 1.0), (L::LeftToe, 0.4)],
            &ch.legs[0],
        )?;
        limb(
            &mut pose,
            &mut goal,
            Limb::Leg,
            L::RightHip,
            [
                (L::RightKnee, 0.3),
                (L::RightAnkle, 1.0),
                (L::RightToe, 0.4),
            ],
            &ch.legs[1],
        )?;
        //    Ankle and toe fix the foot's pitch but not its roll; left to the solver, the
        //    roll would steer the toe sideways through its 4 cm lever and sit at its limit.
        //    The roll that keeps the sole level across is what a foot on the floor does.
        level_soles(model, &mut pose, &ch.legs)?;
        // 3. Trunk (toward the capture's shoulder line and neck, scaled about the waist) and
        //    neck (toward the head).
        let neck_t = get(L::Neck);
        if let (Some(ls), Some(rs)) = (get(L::LeftShoulder), get(L::RightShoulder)) {
            if prev.is_none() {
                let up = neck_t.map_or(Vec3::Z, |n| n - centre);
                let rel = root_rot.inverse() * frame_from(ls - rs, up);
                let (yaw, pitch, roll) = rel.to_euler(EulerRot::ZYX);
                for (k, v) in [yaw, pitch, roll].into_iter().enumerate() {
                    pose.angles[ch.chest[k]] = v;
                }
                model.clamp_angles(&mut pose.angles)?;
            }
        }
        let mut ts = Vec::new();
        if let Some(n) = neck_t {
            let (link, p) = point(L::Neck)?;
            let links = model.fk(&pose)?;
            let waist = links.origin(0);
            let src_neck = (n - centre).length().max(1e-3);
            let nt = waist + (n - centre) * (hum_neck / src_neck);
            ts.push(IkTarget {
                link,
                point: p,
                target: nt,
                weight: 1.0,
            });
            for sh in [L::LeftShoulder, L::RightShoulder] {
                if let Some(x) = get(sh) {
                    let (link, p) = point(sh)?;
                    ts.push(IkTarget {
                        link,
                        point: p,
                        target: nt + (x - n) * trunk,
                        weight: 0.5,
                    });
                }
            }
        }
        solver.solve(model, &mut pose, &ch.chest, &ts, reference.as_deref())?;
        let ts: Vec<IkTarget> = chain_targets(&model.fk(&pose)?, L::Neck, &[(L::Head, 1.0)])?
            .into_iter()
            .map(|t| t.1)
            .collect();
        // A head *point* says how far the head leans but not where it looks: the yaw about
        // the neck's own axis would be guessed from millimetres of offset and flip between
        // frames. Only the pitch follows the capture.
        solver.solve(model, &mut pose, &ch.neck[1..], &ts, reference.as_deref())?;
        // 4. Arms, from the humanoid's shoulders.
        limb(
            &mut pose,
            &mut goal,
            Limb::Arm,
            L::LeftShoulder,
            [
                (L::LeftElbow, 0.3),
                (L::LeftWrist, 1.0),
                (L::LeftHandTip, 0.3),
            ],
            &ch.arms[0],
        )?;
        limb(
            &mut pose,
            &mut goal,
            Limb::Arm,
            L::RightShoulder,
            [
                (L::RightElbow, 0.3),
                (L::RightWrist, 1.0),
                (L::RightHandTip, 0.3),
            ],
            &ch.arms[1],
        )?;
        // Residuals at the end effectors, against the scaled capture.
        let links = model.fk(&pose)?;
        let res = |l: Landmark| -> Result<Option<f32>, HumanoidError> {
            let Some(t) = goal.get(&l) else {
                return Ok(None);
            };
            let (link, p) = point(l)?;
            Ok(Some((links.point(link, p) - *t).length()))
        };
        residuals.push(FrameResidual {
            frame: f,
            left_hand: res(L::LeftWrist)?,
            right_hand: res(L::RightWrist)?,
            left_foot: res(L::LeftAnkle)?,
            right_foot: res(L::RightAnkle)?,
        });
        for (_, l) in EFFECTORS {
            if let Some(t) = get(l) {
                let (link, p) = point(l)?;
                world.push((links.point(link, p) - t).length());
            }
        }
        prev = Some(pose.clone());
        frames.push(pose);
    }
    let mut per_effector = BTreeMap::new();
    let pick: [fn(&FrameResidual) -> Option<f32>; 4] = [
        |r| r.left_hand,
        |r| r.right_hand,
        |r| r.left_foot,
        |r| r.right_foot,
    ];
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
        landmarks: track
            .sources
            .iter()
            .map(|(k, v)| (k.name(), v.clone()))
            .collect(),
        per_effector,
        all: stats(pooled),
        uniform_scale: stats(world),
        frames: residuals,
    };
    Ok((
        Motion {
            name: name.to_string(),
            frame_rate: track.frame_rate as f32,
            frames,
        },
        report,
    ))
}
