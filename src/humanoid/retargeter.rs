//! The per-capture state of retargeting, so that a clip and a live stream are solved by
//! the same code: [`Retargeter::calibrate`] measures the capture's proportions once, and
//! [`Retargeter::frame`] solves one frame of landmarks warm-started from the last.

use super::ik::{IkSolver, IkTarget};
use super::limb::{face_foot, frame_from, limb_guess, solve_limb, Limb};
use super::model::Model;
use super::motion::Pose;
use super::retarget::{
    chains, humanoid_point, level_soles, median, Chains, FrameResidual, EFFECTORS, SEGMENTS,
};
use super::{HumanoidError, LinkTransforms};
use crate::mocap::mapping::{Landmark, LandmarkTrack};
use glam::{EulerRot, Quat, Vec3};
use std::collections::BTreeMap;

use Landmark as L;

/// The per-capture state of retargeting: the proportions measured once (the legs' scale,
/// the floor, the humanoid's segment lengths) and the previous pose each frame starts from.
/// Offline, [`retarget`](super::retarget::retarget) calibrates on the whole clip; live, the first second received does.
pub struct Retargeter<'m> {
    model: &'m Model,
    /// Performer → humanoid scale factor.
    pub scale: f32,
    /// Vertical shift after scaling that puts the feet on the floor (metres).
    pub floor_shift: f32,
    seg_hum: BTreeMap<(Landmark, Landmark), f32>,
    trunk: f32,
    hum_neck: f32,
    hip_drop: f32,
    /// Per foot (left, right): how much further the capture's ankle → toe line points
    /// down than the humanoid's when the foot stands flat (radians), taken off every frame.
    pub toe_pitch: [f32; 2],
    ch: Chains,
    solver: IkSolver,
    prev: Option<Pose>,
}

/// One solved frame.
#[derive(Debug, Clone)]
pub struct Solved {
    pub pose: Pose,
    pub residual: FrameResidual,
    /// End-effector distances to the uniformly scaled capture, metres.
    pub world: Vec<f32>,
    /// Where the residuals are measured from, so a pose changed after the solve (a spread
    /// branch change) is measured again the same way.
    pub effectors: EffectorGoals,
    /// The IK targets each limb was solved for (left leg, right leg, left arm, right arm),
    /// so a limb moved after the solve can be solved again toward the same capture.
    pub limb_targets: [Vec<IkTarget>; 4],
}

/// Per reported end effector ([`EFFECTORS`] order): the solve's target (the capture's
/// direction at the humanoid's proportions) and the uniformly scaled capture.
#[derive(Debug, Clone, Default)]
pub struct EffectorGoals {
    pub goal: [Option<Vec3>; 4],
    pub capture: [Option<Vec3>; 4],
}

impl EffectorGoals {
    /// The residuals of `pose` against these goals, and its distances to the capture.
    pub fn measure(
        &self,
        model: &Model,
        pose: &Pose,
        f: usize,
    ) -> Result<(FrameResidual, Vec<f32>), HumanoidError> {
        let links = model.fk(pose)?;
        let mut res = [None; 4];
        let mut world = Vec::new();
        for (k, (_, l)) in EFFECTORS.iter().enumerate() {
            let (link, p) = landmark_point(model, *l)?;
            let at = links.point(link, p);
            res[k] = self.goal[k].map(|t| (at - t).length());
            if let Some(t) = self.capture[k] {
                world.push((at - t).length());
            }
        }
        Ok((
            FrameResidual {
                frame: f,
                left_hand: res[0],
                right_hand: res[1],
                left_foot: res[2],
                right_foot: res[3],
            },
            world,
        ))
    }
}

/// Where a landmark sits on `model`: the link's index, resolved once, and the point in it.
pub fn landmark_point(model: &Model, lm: Landmark) -> Result<(usize, Vec3), HumanoidError> {
    let (link, p) = humanoid_point(lm);
    Ok((model.link_index(link)?, p))
}

impl<'m> Retargeter<'m> {
    /// Measures the capture's proportions on `track`.
    pub fn calibrate(model: &'m Model, track: &LandmarkTrack) -> Result<Self, HumanoidError> {
        let rest = model.fk(&Pose::rest())?;
        let point = |lm: Landmark| landmark_point(model, lm);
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

        let hip_drop = model.links[model.link_index("left_hip_yaw")?].offset.z;
        let mut toe_pitch = [0.0; 2];
        for (s, (a, t)) in [(L::LeftAnkle, L::LeftToe), (L::RightAnkle, L::RightToe)]
            .into_iter()
            .enumerate()
        {
            let flat = slope(rest_pos(t)? - rest_pos(a)?);
            toe_pitch[s] = flat_foot_slope(track, a, t, scale).map_or(0.0, |c| c - flat);
        }
        Ok(Retargeter {
            model,
            scale,
            floor_shift,
            seg_hum,
            trunk,
            hum_neck,
            hip_drop,
            toe_pitch,
            ch: chains(model)?,
            solver: IkSolver::default(),
            prev: None,
        })
    }

    /// Solves one frame of landmarks (capture units and axes, as the track's), warm-started
    /// from the previous frame solved.
    pub fn frame(
        &mut self,
        raw: &BTreeMap<Landmark, Vec3>,
        f: usize,
    ) -> Result<Solved, HumanoidError> {
        let (model, scale, floor_shift, trunk, hum_neck, hip_drop) = (
            self.model,
            self.scale,
            self.floor_shift,
            self.trunk,
            self.hum_neck,
            self.hip_drop,
        );
        let (seg_hum, ch, solver) = (&self.seg_hum, &self.ch, &self.solver);
        let toe_pitch = self.toe_pitch;
        let point = |lm: Landmark| landmark_point(model, lm);
        // The capture, scaled by the legs' ratio and put on the floor.
        let lm: BTreeMap<Landmark, Vec3> = raw
            .iter()
            .map(|(k, p)| (*k, *p * scale + Vec3::Z * floor_shift))
            .collect();
        let get = |l: Landmark| lm.get(&l).copied();
        let mut pose = self.prev.clone().unwrap_or_else(Pose::rest);
        let empty = FrameResidual {
            frame: f,
            left_hand: None,
            right_hand: None,
            left_foot: None,
            right_foot: None,
        };
        // 1. The waist: origin above the hip centre, axes from the hips and the spine.
        let (Some(lh), Some(rh)) = (get(L::LeftHip), get(L::RightHip)) else {
            return Ok(Solved {
                pose,
                residual: empty,
                world: Vec::new(),
                effectors: EffectorGoals::default(),
                limb_targets: Default::default(),
            });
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
        let reference = self.prev.as_ref().map(|p| p.angles.clone());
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
                let mut dir = (b - a).normalize_or_zero();
                if let Some(s) = [L::LeftToe, L::RightToe].iter().position(|&x| x == l) {
                    dir = pitched_up(dir, toe_pitch[s]);
                }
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
         -> Result<Vec<IkTarget>, HumanoidError> {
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
                solver,
                model,
                pose,
                joints,
                &ts,
                guess,
                reference.as_deref(),
            )?;
            if kind == Limb::Leg {
                face_foot(solver, model, pose, joints, &ts, reference.as_deref())?;
            }
            Ok(ts.into_iter().map(|t| t.1).collect())
        };
        // 2. Legs.
        let left_leg = limb(
            &mut pose,
            &mut goal,
            Limb::Leg,
            L::LeftHip,
            [(L::LeftKnee, 0.3), (L::LeftAnkle, 1.0), (L::LeftToe, 0.4)],
            &ch.legs[0],
        )?;
        let right_leg = limb(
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
            if self.prev.is_none() {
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
        let left_arm = limb(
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
        let right_arm = limb(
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
        let effectors = EffectorGoals {
            goal: EFFECTORS.map(|(_, l)| goal.get(&l).copied()),
            capture: EFFECTORS.map(|(_, l)| get(l)),
        };
        let (residual, world) = effectors.measure(model, &pose, f)?;
        self.prev = Some(pose.clone());
        Ok(Solved {
            pose,
            residual,
            world,
            effectors,
            limb_targets: [left_leg, right_leg, left_arm, right_arm],
        })
    }
}

/// How far below the horizontal `d` points (radians).
fn slope(d: Vec3) -> f32 {
    (-d.z).atan2(d.truncate().length())
}

/// `d` with its slope below the horizontal reduced by `by` radians, its heading kept.
fn pitched_up(d: Vec3, by: f32) -> Vec3 {
    let h = d.truncate();
    if by == 0.0 || h.length() < 1e-6 {
        return d;
    }
    let s = slope(d) - by;
    let h = h.normalize();
    Vec3::new(h.x * s.cos(), h.y * s.cos(), -s.sin()) * d.length()
}

/// A foot stands still (ankle and toe both slower than this, m/s) …
const STILL_M_S: f32 = 0.1;
/// … for at least this long in all before its flat slope is measured (seconds): about one
/// stance's foot-flat phase of a walk (15–45 % of a 1.1 s gait cycle). At 0.5 s the left
/// feet of the EVaRT walk (0.40 s still) and of ezc3d's gait (0.46 s) were levelled only
/// while their takes kept the frames gap filling held their markers still in (see
/// `mocap::markers::held_ends`): those frames counted as standing.
const STILL_MIN_S: f64 = 0.3;

/// The capture's ankle → toe slope while the foot stands still on the floor: the median
/// over the frames where ankle and toe are both still and the toe is within 3 cm of its
/// lowest. A marker set's toe and ankle markers sit at their own heights (Plug-in Gait's
/// TOE lies on the forefoot, its ANK on the malleolus), so the slope of a flat foot is the
/// capture's own; the humanoid's flat foot has another. Without this the humanoid of a
/// lab standing quietly stands in relevé. `None` without [`STILL_MIN_S`] of still foot.
fn flat_foot_slope(
    track: &LandmarkTrack,
    ankle: Landmark,
    toe: Landmark,
    scale: f32,
) -> Option<f32> {
    let n = track.frames.len();
    let at = |f: usize| Some((*track.frames[f].get(&ankle)?, *track.frames[f].get(&toe)?));
    let low = track
        .frames
        .iter()
        .filter_map(|f| f.get(&toe).map(|p| p.z * scale))
        .fold(f32::INFINITY, f32::min);
    let rate = track.frame_rate as f32;
    let mut slopes = Vec::new();
    for f in 1..n.saturating_sub(1) {
        let (Some((a0, t0)), Some((a, t)), Some((a1, t1))) = (at(f - 1), at(f), at(f + 1)) else {
            continue;
        };
        let speed = |p0: Vec3, p1: Vec3| (p1 - p0).length() * scale * rate / 2.0;
        if speed(a0, a1) < STILL_M_S && speed(t0, t1) < STILL_M_S && t.z * scale < low + 0.03 {
            slopes.push(slope(t - a));
        }
    }
    if (slopes.len() as f64) < STILL_MIN_S * track.frame_rate {
        return None;
    }
    median(slopes)
}
