//! The feet as synthesis and balance see them: a foot is the ankle-roll link, its contact
//! point is the centre of the sole, and a leg is placed by putting three points of the sole
//! where a target foot pose wants them (which pins all six degrees of freedom of the foot,
//! since the leg has exactly six joints).

use super::support::sole_corners;
use crate::humanoid::ik::{IkSolver, IkTarget};
use crate::humanoid::{HumanoidError, LinkTransforms, Model, Pose};
use glam::{Affine3A, Quat, Vec3};

/// Left or right.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Left,
    Right,
}

impl Side {
    pub fn index(self) -> usize {
        self as usize
    }
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// How far [`Feet::place_or_retry`] bends the knee before it places a foot again, where
/// the balance filter's pass (with local steps) missed a planted foot (radians). From the
/// straight knee of a push-off, the solver stopped 3–18 mm short for every share of the
/// pass (ezc3d's gait, frames 90–93), and the frames kept their pose while their
/// neighbours moved: a step in the waist path that threw the ZMP 846 mm out. Bent by
/// 0.15 rad first, they follow the pass, and the walk ends with every frame inside. The
/// filter keeps what it does without the bend as a candidate too: every later pass starts
/// from different poses, and on CMU 135_02 the best aim with the bend kept 98.81 % of its
/// frames inside against 99.32 % without.
pub const UNBEND_KNEE: f32 = 0.15;

const LEG: [&str; 6] = [
    "hip_yaw",
    "hip_roll",
    "hip_pitch",
    "knee_pitch",
    "ankle_pitch",
    "ankle_roll",
];

/// Where the feet are in the model.
#[derive(Debug, Clone)]
pub struct Feet {
    pub link: [usize; 2],
    /// Centre of the sole in the foot link's frame.
    pub sole: [Vec3; 2],
    /// The sole's corners in the foot link's frame.
    pub corners: [Vec<Vec3>; 2],
    pub leg_joints: [Vec<usize>; 2],
}

impl Feet {
    pub fn new(model: &Model) -> Result<Feet, HumanoidError> {
        let mut link = [0; 2];
        let mut sole = [Vec3::ZERO; 2];
        let mut corners = [Vec::new(), Vec::new()];
        let mut leg_joints = [Vec::new(), Vec::new()];
        for side in [Side::Left, Side::Right] {
            let i = side.index();
            link[i] = model.link_index(&format!("{}_ankle_roll", side.name()))?;
            let c = sole_corners(model, link[i]);
            sole[i] = c.iter().copied().sum::<Vec3>() / c.len() as f32;
            corners[i] = c;
            leg_joints[i] = LEG
                .iter()
                .map(|j| model.joint_index(&format!("{}_{j}", side.name())))
                .collect::<Result<_, _>>()?;
        }
        Ok(Feet {
            link,
            sole,
            corners,
            leg_joints,
        })
    }

    /// The height of the foot's lowest sole corner.
    pub fn lowest(&self, t: &LinkTransforms, side: Side) -> f32 {
        let i = side.index();
        self.corners[i]
            .iter()
            .map(|&c| t.point(self.link[i], c).z)
            .fold(f32::INFINITY, f32::min)
    }

    /// The floor a motion stands on: the 10th percentile of each frame's lowest sole
    /// corner. Not the minimum: a capture's toes dip below its floor by centimetres now and
    /// then, and averaged primitives more so; nor the median, which a hop's flight lifts.
    pub fn floor(&self, t: &[LinkTransforms]) -> f32 {
        let mut low: Vec<f32> = t
            .iter()
            .map(|t| self.lowest(t, Side::Left).min(self.lowest(t, Side::Right)))
            .filter(|z| z.is_finite())
            .collect();
        if low.is_empty() {
            return 0.0;
        }
        low.sort_by(f32::total_cmp);
        low[low.len() / 10]
    }

    /// The sole centre in the world.
    pub fn sole_centre(&self, t: &LinkTransforms, side: Side) -> Vec3 {
        t.point(self.link[side.index()], self.sole[side.index()])
    }

    /// The foot link's world transform.
    pub fn pose(&self, t: &LinkTransforms, side: Side) -> Affine3A {
        t.0[self.link[side.index()]]
    }

    /// Both feet's world transforms (left, right) in every frame of `motion`.
    pub fn poses(
        &self,
        model: &Model,
        motion: &crate::humanoid::Motion,
    ) -> Result<Vec<[Affine3A; 2]>, HumanoidError> {
        motion
            .frames
            .iter()
            .map(|pose| {
                let t = model.fk(pose)?;
                Ok([self.pose(&t, Side::Left), self.pose(&t, Side::Right)])
            })
            .collect()
    }

    /// The foot's heading: the turn about the vertical of its forward axis.
    pub fn heading(&self, t: &LinkTransforms, side: Side) -> f32 {
        crate::humanoid::heading::of_direction(self.pose(t, side).transform_vector3(Vec3::X))
    }

    /// The foot transform that has orientation `q` and its sole centre at `centre`.
    pub fn foot_with_sole_at(&self, side: Side, q: Quat, centre: Vec3) -> Affine3A {
        Affine3A::from_rotation_translation(q, centre - q * self.sole[side.index()])
    }

    /// Moves the leg's six joints so the foot has the world transform `target`, within
    /// limits; returns the remaining RMS distance of the three sole points (metres).
    pub fn place(
        &self,
        model: &Model,
        pose: &mut Pose,
        side: Side,
        target: Affine3A,
        reference: Option<&[f32]>,
    ) -> Result<f32, HumanoidError> {
        self.place_with(model, pose, side, target, reference, f32::INFINITY)
    }

    /// [`Feet::place`] with at most `max_step` radians per joint per iteration, keeping the
    /// best pose seen (see [`IkSolver::max_step`]): for targets that may be out of reach.
    pub fn place_carefully(
        &self,
        model: &Model,
        pose: &mut Pose,
        side: Side,
        target: Affine3A,
        reference: Option<&[f32]>,
    ) -> Result<f32, HumanoidError> {
        self.place_with(model, pose, side, target, reference, 0.1)
    }

    /// [`Feet::place`]; where that leaves the foot further than `miss` (metres) from its
    /// target, also [`Feet::place_carefully`] from the pose before it with the knee bent
    /// `bend` radians more (within its limits), and the better of the two. A straight knee
    /// is the leg's singular pose: the knee cannot move the ankle along the leg, and from
    /// there the damped solver stops millimetres short of a target it can reach once the
    /// knee bends (see [`UNBEND_KNEE`]).
    #[allow(clippy::too_many_arguments)]
    pub fn place_or_retry(
        &self,
        model: &Model,
        pose: &mut Pose,
        side: Side,
        target: Affine3A,
        reference: Option<&[f32]>,
        miss: f32,
        bend: f32,
    ) -> Result<f32, HumanoidError> {
        let start = pose.clone();
        let e = self.place(model, pose, side, target, reference)?;
        if e <= miss {
            return Ok(e);
        }
        let mut careful = start;
        if bend != 0.0 {
            let knee = &model.joints[self.leg_joints[side.index()][3]];
            let a = &mut careful.angles[knee.index];
            *a = (*a + bend).clamp(knee.lower, knee.upper);
        }
        let c = self.place_carefully(model, &mut careful, side, target, reference)?;
        if c < e {
            *pose = careful;
            return Ok(c);
        }
        Ok(e)
    }

    /// Places every foot `planted` says is on the floor at its target (left, right), from
    /// the knee bent `bend` more where [`Feet::place`] misses by over `miss`
    /// ([`Feet::place_or_retry`]); returns the larger miss.
    pub fn place_planted_feet(
        &self,
        model: &Model,
        pose: &mut Pose,
        planted: [bool; 2],
        targets: &[Affine3A; 2],
        bend: Option<f32>,
        miss: f32,
    ) -> Result<f32, HumanoidError> {
        let reference = pose.angles.clone();
        let r = Some(reference.as_slice());
        let mut worst = 0.0f32;
        for side in [Side::Left, Side::Right] {
            let (i, target) = (side.index(), targets[side.index()]);
            if planted[i] {
                let e = match bend {
                    Some(b) => self.place_or_retry(model, pose, side, target, r, miss, b)?,
                    None => self.place(model, pose, side, target, r)?,
                };
                worst = worst.max(e);
            }
        }
        Ok(worst)
    }

    fn place_with(
        &self,
        model: &Model,
        pose: &mut Pose,
        side: Side,
        target: Affine3A,
        reference: Option<&[f32]>,
        max_step: f32,
    ) -> Result<f32, HumanoidError> {
        let i = side.index();
        let probes = [
            self.sole[i],
            self.sole[i] + Vec3::new(0.1, 0.0, 0.0),
            self.sole[i] + Vec3::new(0.0, 0.05, 0.0),
        ];
        let targets: Vec<IkTarget> = probes
            .iter()
            .map(|&p| IkTarget {
                link: self.link[i],
                point: p,
                target: target.transform_point3(p),
                weight: 1.0,
            })
            .collect();
        let solver = IkSolver {
            max_iterations: 80,
            tolerance: 1e-7,
            max_step,
            ..IkSolver::default()
        };
        solver.solve(model, pose, &self.leg_joints[i], &targets, reference)?;
        // The solver reports the error before its last step; measure after it.
        let t = model.fk(pose)?;
        let sum: f32 = targets
            .iter()
            .map(|g| (t.point(g.link, g.point) - g.target).length_squared())
            .sum();
        Ok((sum / targets.len() as f32).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::{Feet, Side, UNBEND_KNEE};
    use crate::humanoid::{Model, Pose};
    use glam::Vec3;

    #[test]
    fn a_straight_knee_reaches_a_nearer_foot_once_it_bends() {
        // The rest pose stands on straight legs. Lowered by 5 mm and moved 1 cm forward, the
        // waist is nearer its planted foot than the leg is long: a pose reaches it (the knee
        // bent a few degrees), but from the straight knee the plain solve flies off (986 mm
        // short, measured) and the careful one stops 1.5 mm short.
        let model = Model::builtin().unwrap();
        let feet = Feet::new(&model).unwrap();
        let rest = Pose::rest();
        let target = feet.pose(&model.fk(&rest).unwrap(), Side::Left);
        let mut moved = rest.clone();
        moved.root_position += Vec3::new(0.01, 0.0, -0.005);
        let mut plain = moved.clone();
        let missed = feet
            .place(&model, &mut plain, Side::Left, target, Some(&rest.angles))
            .unwrap();
        let mut bent = moved.clone();
        let reached = feet
            .place_or_retry(
                &model,
                &mut bent,
                Side::Left,
                target,
                Some(&rest.angles),
                0.002,
                UNBEND_KNEE,
            )
            .unwrap();
        println!(
            "plain {:.2} mm, bent first {:.3} mm",
            1e3 * missed,
            1e3 * reached
        );
        assert!(missed > 0.002, "{missed}");
        assert!(reached < 0.0005, "{reached}");
        // The other leg is left as it was.
        let right = &feet.leg_joints[Side::Right.index()];
        assert!(right.iter().all(|&j| bent.angles[j] == moved.angles[j]));
        // Without the bend the careful solver, from the same straight knee, stops short.
        let mut unbent = moved.clone();
        let e = feet
            .place_or_retry(
                &model,
                &mut unbent,
                Side::Left,
                target,
                Some(&rest.angles),
                0.002,
                0.0,
            )
            .unwrap();
        assert!(e > 0.001, "{e}");
    }
}
