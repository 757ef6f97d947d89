//! Forward kinematics: (root pose, 31 angles) → each link's world transform. This is the
//! one function between joint angles and everything that is drawn, balanced or exported,
//! so it is allocation-free when given a buffer and has no notion of frames or time.

use super::error::HumanoidError;
use super::model::Model;
use super::motion::Pose;
use glam::{Affine3A, Quat, Vec3, Vec3A};

/// World transforms of every link, in [`Model::links`] order.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkTransforms(pub Vec<Affine3A>);

impl LinkTransforms {
    /// World position of a point fixed in a link.
    pub fn point(&self, link: usize, local: Vec3) -> Vec3 {
        self.0[link].transform_point3(local)
    }

    /// World position of a link's origin (its joint).
    pub fn origin(&self, link: usize) -> Vec3 {
        Vec3::from(self.0[link].translation)
    }
}

impl Model {
    /// Link transforms of a pose. Angles must be finite and one per joint; limits are not
    /// enforced here (see [`Model::check_angles`] and [`Model::clamp_angles`]).
    pub fn fk(&self, pose: &Pose) -> Result<LinkTransforms, HumanoidError> {
        let mut out = LinkTransforms(vec![Affine3A::IDENTITY; self.links.len()]);
        self.fk_into(pose, &mut out)?;
        Ok(out)
    }

    /// The link transforms of every pose, in order: what each stage that looks at a whole
    /// motion's links (contacts, floors, seams, the simulation's reference) starts from.
    pub fn fk_all<'a>(
        &self,
        poses: impl IntoIterator<Item = &'a Pose>,
    ) -> Result<Vec<LinkTransforms>, HumanoidError> {
        poses.into_iter().map(|p| self.fk(p)).collect()
    }

    /// As [`Model::fk`], writing into an existing buffer.
    pub fn fk_into(&self, pose: &Pose, out: &mut LinkTransforms) -> Result<(), HumanoidError> {
        self.check_count(&pose.angles)?;
        if !pose.root_position.is_finite() || !pose.root_orientation.is_finite() {
            return Err(HumanoidError::RootNotFinite {
                what: format!(
                    "position {} orientation {}",
                    pose.root_position, pose.root_orientation
                ),
            });
        }
        if let Some((j, &a)) = self
            .joints
            .iter()
            .zip(&pose.angles)
            .find(|(_, a)| !a.is_finite())
        {
            return Err(HumanoidError::NotFinite {
                joint: j.name.clone(),
                value: a,
            });
        }
        out.0.resize(self.links.len(), Affine3A::IDENTITY);
        let root_q = pose.root_orientation.normalize();
        out.0[0] = Affine3A::from_rotation_translation(root_q, pose.root_position);
        for (i, link) in self.links.iter().enumerate().skip(1) {
            let parent = out.0[link.parent.expect("non-root links have a parent")];
            let j = &self.joints[link.joint.expect("non-root links have a joint")];
            let angle = pose.angles[j.index];
            let local = Affine3A {
                matrix3: glam::Mat3A::from_quat(Quat::from_axis_angle(j.axis, angle)),
                translation: Vec3A::from(link.offset),
            };
            out.0[i] = parent * local;
        }
        Ok(())
    }

    /// World positions of the end effectors (`left_hand`, `right_hand`, `left_foot`,
    /// `right_foot`, in the model's order) for given link transforms.
    pub fn end_effector_positions(&self, t: &LinkTransforms) -> Vec<(String, Vec3)> {
        self.end_effectors
            .iter()
            .map(|e| (e.name.clone(), t.point(e.link, e.point)))
            .collect()
    }

    /// World centre of mass for given link transforms.
    pub fn centre_of_mass(&self, t: &LinkTransforms) -> Vec3 {
        let (mut sum, mut m) = (Vec3::ZERO, 0.0);
        for (l, x) in self.links.iter().zip(&t.0) {
            sum += l.mass * x.transform_point3(l.com);
            m += l.mass;
        }
        sum / m
    }
}
