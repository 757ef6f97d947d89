//! A three-joint shoulder or hip has poses it can only pass by changing branch: the capture's
//! arm goes on turning where a joint sits at its limit, and the next frame's best solution
//! is the same arm with pitch and yaw turned half a turn the other way. Solved frame by
//! frame, that is a jump of up to 275° in one frame (the pirouette's left shoulder). A
//! position-controlled robot takes such a frame as a kick, and a motion analysis sees a
//! movement that no dancer made. So after the clip is solved, each such jump is spread
//! over the frames around it as a smooth displacement (a minimum-jerk ramp added before
//! and taken off after), and the limb is solved again over those frames, held near the
//! spread: its spare freedom (an arm's elbow swivel) then does the change while the hand
//! stays near the capture. Spread in joint space alone, the pirouette's left hand was
//! 123 mm off at the 95th percentile; solved again, 2.7 mm (13 mm before any of this,
//! when the solve stuck at the limit until it jumped). The frames moved are reported.

use super::ik::{IkSolver, IkTarget};
use super::limb::SPLIT;
use super::model::Model;
use super::motion::Pose;
use super::HumanoidError;
use crate::minjerk;
use serde::Serialize;

/// A joint's step beyond its neighbours' in one frame that is taken for a jump (radians
/// per second): 14° in one frame at 120 frames/s, 57° at 30. The branch changes on the
/// real files are 100 to 600 rad/s at 120 frames/s; a smooth fast swing changes its step
/// from frame to frame by far less (the unit test's 15 rad/s swing: under 4 rad/s).
pub const JUMP_SPEED: f32 = 30.0;

/// How fast a spread branch change turns its joints on top of the motion's own speed
/// (radians per second): two turns a second, a dancer's fast arm. A slower spread keeps
/// the limb longer between its branches, where even solved again it is off the capture:
/// at one turn a second the pirouette's left hand was 6.4 mm off at the 95th percentile
/// (2.7 mm at two), CMU 131_01's right hand 6.4 mm (2.2 mm), CMU 85_02's left hand 10.9 mm
/// (2.6 mm). A robot's joints may be slower still; the motion's own speeds are not limited
/// here either.
pub const SPREAD_SPEED: f32 = 2.0 * std::f32::consts::TAU;

/// One joint jump that was spread: mostly a branch change at a limit, sometimes a smaller
/// step of the solve (an ankle's 15°) that no body makes either.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct JointJump {
    /// The frame whose step was the jump.
    pub frame: usize,
    /// The joints that jumped, by name.
    pub joints: Vec<String>,
    /// The largest of their jumps (degrees).
    pub jump_deg: f32,
    /// The frames the spread moved, first and last.
    pub spread: (usize, usize),
    /// Which of the groups given to [`spread_jumps`].
    #[serde(skip)]
    pub group: usize,
}

/// How strongly a limb solved again over a spread stays on the spread (squared metres per
/// squared radian): a radian off it costs as much as 3 cm of the hand or foot. Held more
/// loosely the solve falls back into the branch it left and the jump returns at the
/// spread's end, to be spread again: at 1 cm a radian CMU 85_12's right hand was 63 mm off
/// at most (35 mm here), mac_evart's left foot 139 mm (66 mm).
const HOLD: f32 = 1e-3;

/// The solver's largest step (radians): from the spread pose the limb moves a little, never
/// to the far end of a joint's range.
const MAX_STEP: f32 = 0.1;

/// Solves the spread frames of each limb again toward its own end target (the wrist, the
/// ankle), from the spread pose and held near it: the limb's spare freedom (an arm's elbow
/// swivel, a leg's hip yaw over a straight knee) then carries the branch change while the
/// hand or foot stays near the capture. `targets[f][g]` are limb `g`'s targets in frame
/// `f` as the solve had them (the legs, then the arms: the first four groups), the end
/// target second; groups without targets (the trunk) are left.
pub fn resolve_spread(
    model: &Model,
    frames: &mut [Pose],
    changes: &[JointJump],
    groups: &[&[usize]],
    targets: &[[Vec<IkTarget>; 4]],
) -> Result<(), HumanoidError> {
    let solver = IkSolver {
        smoothness: HOLD,
        max_step: MAX_STEP,
        ..IkSolver::default()
    };
    let mut todo = vec![vec![false; groups.len()]; frames.len()];
    for c in changes {
        for row in &mut todo[c.spread.0..=c.spread.1] {
            row[c.group] = true;
        }
    }
    for (f, row) in todo.iter().enumerate() {
        for (g, _) in row.iter().enumerate().filter(|r| *r.1) {
            let Some(end) = targets.get(f).and_then(|t| t.get(g)).and_then(|t| t.get(1)) else {
                continue;
            };
            let joints = &groups[g][..SPLIT.min(groups[g].len())];
            let spread = frames[f].clone();
            let off = |p: &Pose| -> Result<f32, HumanoidError> {
                Ok((model.fk(p)?.point(end.link, end.point) - end.target).length())
            };
            solver.solve(model, &mut frames[f], joints, &[*end], Some(&spread.angles))?;
            if off(&frames[f])? > off(&spread)? {
                frames[f] = spread;
            }
        }
    }
    Ok(())
}

/// Spreads every jump after `start` (the first continuous frame) of the joints in each of
/// `groups` (a limb, a trunk). A group's joints that did not jump still get their own
/// step's excess spread over the same frames, so the limb changes branch as one.
pub fn spread_jumps(
    model: &Model,
    frames: &mut [Pose],
    frame_rate: f32,
    start: usize,
    groups: &[&[usize]],
) -> Vec<JointJump> {
    let n = frames.len();
    if n < 3 || frame_rate <= 0.0 {
        return Vec::new();
    }
    let dt = 1.0 / frame_rate;
    let original: Vec<Vec<f32>> = frames.iter().map(|p| p.angles.clone()).collect();
    let step = |j: usize, k: usize| original[k][j] - original[k - 1][j];
    // A step's excess over the motion's own speed there: the median of the three steps
    // either side, which one jump among them does not move. Once per joint and frame.
    let joints = model.joints.len();
    let mut excess = vec![vec![0.0f32; joints]; n];
    for (k, row) in excess.iter_mut().enumerate().skip((start + 1).max(1)) {
        let around: Vec<usize> = (k.saturating_sub(3).max(start + 1)..(k + 4).min(n))
            .filter(|&i| i != k)
            .collect();
        let mut steps = Vec::with_capacity(around.len());
        for (j, e) in row.iter_mut().enumerate() {
            steps.clear();
            steps.extend(around.iter().map(|&i| step(j, i)));
            steps.sort_by(f32::total_cmp);
            let own = steps.get(steps.len() / 2).copied().unwrap_or(0.0);
            *e = step(j, k) - own;
        }
    }
    // Where the waist itself turns in one frame (a capture's glitch: CMU 135_02 at frame
    // 723), the joints' jump is what keeps the hands and feet in place; spread, the feet
    // came off the capture by 150 mm.
    let turn = |k: usize| {
        frames[k - 1]
            .root_orientation
            .angle_between(frames[k].root_orientation)
    };
    let waist_jumps = |k: usize| {
        let mut around: Vec<f32> = (k.saturating_sub(3).max(start + 1)..(k + 4).min(n))
            .filter(|&i| i != k)
            .map(turn)
            .collect();
        around.sort_by(f32::total_cmp);
        let own = around.get(around.len() / 2).copied().unwrap_or(0.0);
        turn(k) - own > 0.5 * JUMP_SPEED * dt
    };
    let mut offset = vec![vec![0.0f32; model.joints.len()]; n];
    let mut changes = Vec::new();
    for (k, ex) in excess.iter().enumerate().skip((start + 1).max(1)) {
        if waist_jumps(k) {
            continue;
        }
        for (gi, group) in groups.iter().enumerate() {
            let jumped: Vec<usize> = group
                .iter()
                .copied()
                .filter(|&j| ex[j].abs() > JUMP_SPEED * dt)
                .collect();
            if jumped.is_empty() {
                continue;
            }
            let d: Vec<f32> = group.iter().map(|&j| ex[j]).collect();
            let largest = d.iter().fold(0.0f32, |m, x| m.max(x.abs()));
            // A minimum-jerk ramp of height |d| over 2h frames, at most SPREAD_SPEED fast.
            let duration = minjerk::peak_speed(largest as f64, 1.0) / SPREAD_SPEED as f64;
            let h = ((duration / (2.0 * dt as f64)).ceil() as usize).max(1);
            let (first, last) = (k.saturating_sub(h).max(start), (k + h - 1).min(n - 1));
            for (f, row) in offset.iter_mut().enumerate().take(last + 1).skip(first) {
                // s runs 0 → 1 from frame k − h to k + h − 1; before the jump the frames
                // take on s of it, from the jump on they give back 1 − s.
                let s = minjerk::s((f as f64 - (k as f64 - h as f64)) / (2 * h) as f64) as f32;
                let w = if f < k { s } else { s - 1.0 };
                for (&j, dj) in group.iter().zip(&d) {
                    row[j] += w * dj;
                }
            }
            changes.push(JointJump {
                frame: k,
                joints: jumped
                    .iter()
                    .map(|&j| model.joints[j].name.clone())
                    .collect(),
                jump_deg: largest.to_degrees(),
                spread: (first, last),
                group: gi,
            });
        }
    }
    for (pose, row) in frames.iter_mut().zip(&offset) {
        for (j, (a, o)) in pose.angles.iter_mut().zip(row).enumerate() {
            if *o != 0.0 {
                let jt = &model.joints[j];
                *a = (*a + o).clamp(jt.lower, jt.upper);
            }
        }
    }
    changes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_jump_is_spread_and_a_fast_turn_is_not() {
        let model = Model::builtin().unwrap();
        let j = model.joint_index("left_shoulder_pitch").unwrap();
        let rate = 120.0;
        // A steady 2 rad/s turn with a 1.5 rad jump at frame 60.
        let mut frames: Vec<Pose> = (0..120)
            .map(|k| {
                let mut p = Pose::rest();
                p.angles[j] = -2.5 + 2.0 * k as f32 / rate + if k >= 60 { -1.5 } else { 0.0 };
                p
            })
            .collect();
        let before: Vec<f32> = frames.iter().map(|p| p.angles[j]).collect();
        let changes = spread_jumps(&model, &mut frames, rate, 0, &[&[j]]);
        assert_eq!(changes.len(), 1, "{changes:?}");
        assert_eq!(changes[0].frame, 60);
        assert!((changes[0].jump_deg - 1.5f32.to_degrees()).abs() < 1.0);
        let largest = frames
            .windows(2)
            .map(|w| (w[1].angles[j] - w[0].angles[j]).abs() * rate)
            .fold(0.0f32, f32::max);
        assert!(largest < 2.0 + SPREAD_SPEED * 1.05, "{largest} rad/s");
        // Outside the spread the motion is untouched.
        let (a, b) = changes[0].spread;
        for (k, p) in frames.iter().enumerate() {
            if k < a || k > b {
                assert_eq!(p.angles[j], before[k]);
            }
        }
        // A fast swing (15 rad/s at its peak) is a body's, and is left alone.
        let mut smooth: Vec<Pose> = (0..120)
            .map(|k| {
                let mut p = Pose::rest();
                p.angles[j] = -1.0 + 0.5 * (30.0 * k as f32 / rate).sin();
                p
            })
            .collect();
        assert!(spread_jumps(&model, &mut smooth, rate, 0, &[&[j]]).is_empty());
    }
}
