//! Retargeting: capture landmarks → the humanoid's root pose and 31 joint angles, frame by
//! frame. Every source (any skeleton, any marker set) arrives as the same landmarks, is
//! scaled to the humanoid's size, and is solved the same way: each limb's rotation is first
//! decomposed onto the humanoid's joint axes from the landmark directions (hip yaw–roll–
//! pitch, knee, …), then refined by damped least squares toward the landmarks, warm-started
//! and smoothed against the previous frame. The residual at the end effectors (wrists and
//! ankles) is reported per frame. A limb that changed branch in one frame is spread over
//! the frames around it (`continuity`).

use super::continuity::{resolve_spread, spread_jumps, JointJump};
use super::model::Model;
use super::motion::{Motion, Pose};
pub use super::retargeter::{landmark_point, Retargeter, Solved};
use super::HumanoidError;
use crate::mocap::mapping::{Landmark, LandmarkTrack};
use glam::Vec3;
use serde::Serialize;
use std::collections::BTreeMap;

use Landmark as L;

/// Where each landmark sits on the humanoid: link name and point in that link (the one
/// table, [`Landmark::on_humanoid`]).
pub fn humanoid_point(lm: Landmark) -> (&'static str, Vec3) {
    lm.on_humanoid()
}

/// Limb segments (parent landmark, child landmark): a child's target is its parent's
/// (solved) position plus the capture's segment direction at the humanoid's segment length.
pub(super) const SEGMENTS: [(Landmark, Landmark); 14] = [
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
    /// Per foot (left, right): the capture's flat-foot ankle → toe slope less the
    /// humanoid's (degrees), taken off every frame so a foot standing flat in the capture
    /// stands flat on the humanoid (0 where the foot never stands still for 0.5 s).
    pub toe_pitch_deg: [f32; 2],
    pub landmarks: BTreeMap<String, String>,
    pub per_effector: BTreeMap<String, ResidualStats>,
    /// All effectors pooled.
    pub all: Option<ResidualStats>,
    /// For comparison: the same end effectors against the capture scaled uniformly (by the
    /// legs' ratio) in the world, before the per-segment change of proportions. This is how
    /// far the humanoid's hands and feet are from the performer's own, its different
    /// proportions included.
    pub uniform_scale: Option<ResidualStats>,
    /// Joints that changed branch in one frame (a shoulder past its limit), each spread
    /// over the frames around it; the residuals above are those of the spread frames.
    pub joint_jumps: Vec<JointJump>,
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

pub(super) fn median(mut v: Vec<f32>) -> Option<f32> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f32::total_cmp);
    Some(v[v.len() / 2])
}

pub(super) struct Chains {
    pub(super) legs: [Vec<usize>; 2],
    pub(super) chest: Vec<usize>,
    pub(super) neck: Vec<usize>,
    pub(super) arms: [Vec<usize>; 2],
}

pub(super) fn chains(model: &Model) -> Result<Chains, HumanoidError> {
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
pub(super) fn level_soles(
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

/// Passes of spreading joint jumps and solving the spread limbs again: each solve can leave
/// a smaller jump of its own. With three, CMU 85_12's right hand was 154 mm off the capture
/// in a frame spread in joint space alone by the last pass; with six, 35 mm.
const SPREAD_PASSES: usize = 6;

/// Retargets a landmark track onto the humanoid.
pub fn retarget(
    model: &Model,
    track: &LandmarkTrack,
    name: &str,
) -> Result<(Motion, RetargetReport), HumanoidError> {
    let mut r = Retargeter::calibrate(model, track)?;
    let (scale, floor_shift, toe_pitch) = (r.scale, r.floor_shift, r.toe_pitch);
    let mut frames = Vec::with_capacity(track.frames.len());
    let mut residuals = Vec::with_capacity(track.frames.len());
    let mut goals = Vec::with_capacity(track.frames.len());
    let mut world = Vec::with_capacity(track.frames.len());
    let mut limb_targets = Vec::with_capacity(track.frames.len());
    for (f, raw) in track.frames.iter().enumerate() {
        let solved = r.frame(raw, f)?;
        limb_targets.push(solved.limb_targets);
        frames.push(solved.pose);
        residuals.push(solved.residual);
        world.push(solved.world);
        goals.push(solved.effectors);
    }
    let ch = chains(model)?;
    let groups: Vec<&[usize]> = ch
        .legs
        .iter()
        .chain(&ch.arms)
        .chain([&ch.chest, &ch.neck])
        .map(Vec::as_slice)
        .collect();
    let start = Motion::first_continuous(&frames);
    // Solving a spread limb again can leave a smaller jump of its own (a second local
    // minimum); the last pass only spreads.
    let mut joint_jumps = Vec::new();
    for pass in 0..SPREAD_PASSES {
        let changes = spread_jumps(model, &mut frames, track.frame_rate as f32, start, &groups);
        if changes.is_empty() {
            break;
        }
        if pass + 1 < SPREAD_PASSES {
            resolve_spread(model, &mut frames, &changes, &groups, &limb_targets)?;
        }
        joint_jumps.extend(changes);
    }
    // A jump the solve brought back is one jump, listed once over all its spreads.
    joint_jumps.sort_by_key(|c| (c.frame, c.group));
    joint_jumps.dedup_by(|later, kept| {
        let same = (later.frame, later.group) == (kept.frame, kept.group);
        if same {
            kept.jump_deg = kept.jump_deg.max(later.jump_deg);
            kept.spread = (
                kept.spread.0.min(later.spread.0),
                kept.spread.1.max(later.spread.1),
            );
            for j in &later.joints {
                if !kept.joints.contains(j) {
                    kept.joints.push(j.clone());
                }
            }
        }
        same
    });
    let mut moved = vec![false; frames.len()];
    for c in &joint_jumps {
        moved[c.spread.0..=c.spread.1]
            .iter_mut()
            .for_each(|m| *m = true);
    }
    for (f, _) in moved.iter().enumerate().filter(|m| *m.1) {
        (residuals[f], world[f]) = goals[f].measure(model, &frames[f], f)?;
    }
    let world: Vec<f32> = world.into_iter().flatten().collect();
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
        toe_pitch_deg: toe_pitch.map(f32::to_degrees),
        landmarks: track
            .sources
            .iter()
            .map(|(k, v)| (k.name(), v.clone()))
            .collect(),
        per_effector,
        all: stats(pooled),
        uniform_scale: stats(world),
        joint_jumps,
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
