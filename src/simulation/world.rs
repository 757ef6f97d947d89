//! The humanoid built in rapier3d: one dynamic body per link with the model's mass, centre
//! of mass and inertia, one revolute multibody joint per joint (the model's axis, offset
//! and limits, a force-based position motor), the link shapes as colliders for the floor,
//! and the floor itself. rapier uses its own glam version: values cross here as plain
//! components, once.

use super::{Gains, SimParams, SimulationError};
use crate::humanoid::design::{shape_of, Shape};
use crate::humanoid::{Model, Pose};
use rapier3d::prelude::*;

/// glam 0.34 → rapier's vector.
fn v(x: glam::Vec3) -> Vector {
    Vector::new(x.x, x.y, x.z)
}

fn q(x: glam::Quat) -> Rotation {
    Rotation::from_xyzw(x.x, x.y, x.z, x.w)
}

/// Penetration the contact solver leaves alone (metres).
const CONTACT_SLOP_M: f32 = 0.0005;
/// How fast the contact solver removes a penetration (Hz, critically damped).
const CONTACT_HZ: f32 = 240.0;

/// The smallest principal inertia a link gets (kg·m²): the model's joint-only links are
/// point masses, which a rigid-body solver cannot turn.
const MIN_INERTIA: f32 = 1e-4;

fn collider(shape: Shape) -> Option<ColliderBuilder> {
    Some(match shape {
        Shape::None => return None,
        Shape::Capsule { end, r } => {
            ColliderBuilder::capsule_from_endpoints(Vector::ZERO, v(end), r)
        }
        Shape::Ellipsoid { c, radii } => {
            ColliderBuilder::ball(radii.min_element()).translation(v(c))
        }
        Shape::Box { c, half } => ColliderBuilder::cuboid(half.x, half.y, half.z).translation(v(c)),
        Shape::Head { c, r } => ColliderBuilder::ball(r).translation(v(c)),
    })
}

pub struct RobotWorld {
    world: PhysicsWorld,
    /// Per link: its body. Per joint (by index): the multibody joint of its link.
    bodies: Vec<RigidBodyHandle>,
    joints: Vec<MultibodyJointHandle>,
    gains: Vec<Gains>,
    floor: ColliderHandle,
    /// Per link with a shape: its collider.
    shapes: Vec<(ColliderHandle, usize)>,
}

/// What the floor pushed on the robot in one step, from the contact solver's impulses: the
/// vertical force per link, and its first moment over the floor, from which the centre of
/// pressure follows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FloorPush {
    /// Newtons, per link (the model's link order).
    pub per_link: Vec<f64>,
    /// Σ f_z (x, y) over the contact points, N·m.
    pub moment: glam::DVec2,
}

impl Clone for RobotWorld {
    /// The physics state, with a fresh workspace (rapier's pipelines are not `Clone`).
    fn clone(&self) -> Self {
        let w = &self.world;
        RobotWorld {
            world: PhysicsWorld {
                gravity: w.gravity,
                integration_parameters: w.integration_parameters,
                physics_pipeline: PhysicsPipeline::new(),
                collision_pipeline: CollisionPipeline::new(),
                islands: w.islands.clone(),
                broad_phase: w.broad_phase.clone(),
                narrow_phase: w.narrow_phase.clone(),
                bodies: w.bodies.clone(),
                colliders: w.colliders.clone(),
                impulse_joints: w.impulse_joints.clone(),
                multibody_joints: w.multibody_joints.clone(),
                soft_bodies: w.soft_bodies.clone(),
                ccd_solver: CCDSolver::new(),
            },
            bodies: self.bodies.clone(),
            joints: self.joints.clone(),
            gains: self.gains.clone(),
            floor: self.floor,
            shapes: self.shapes.clone(),
        }
    }
}

impl RobotWorld {
    /// The robot standing in `pose`, on a floor at height `floor`, stepped by `dt` seconds.
    pub fn new(
        model: &Model,
        pose: &Pose,
        floor: f32,
        p: &SimParams,
        dt: f32,
    ) -> Result<RobotWorld, SimulationError> {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -crate::synthesis::zmp::G as f32);
        world.integration_parameters.dt = dt;
        // Contacts stiff enough that a sole cannot roll into the floor: rapier's defaults
        // (5 mm allowed penetration, heavily damped correction) are made for piles of boxes,
        // and let a foot standing on one edge sink by millimetres, which tips a standing
        // body as surely as a wrong ZMP.
        let ip = &mut world.integration_parameters;
        ip.normalized_allowed_linear_error = CONTACT_SLOP_M;
        ip.static_contact_softness = SpringCoefficients {
            natural_frequency: CONTACT_HZ,
            damping_ratio: 1.0,
        };
        ip.contact_softness = ip.static_contact_softness;
        // The floor: a large slab whose top is at `floor`.
        let floor_collider = world.insert_collider(
            ColliderBuilder::cuboid(50.0, 50.0, 0.5)
                .translation(Vector::new(0.0, 0.0, floor - 0.5))
                .friction(p.friction),
            None,
        );
        let t = model.fk(pose)?;
        let mut bodies = Vec::with_capacity(model.links.len());
        let mut shapes = Vec::new();
        for (i, link) in model.links.iter().enumerate() {
            let x = t.0[i];
            let (_, rot, pos) = x.to_scale_rotation_translation();
            let inertia = link.inertia.max(glam::Vec3::splat(MIN_INERTIA));
            let body = RigidBodyBuilder::dynamic()
                .pose(Pose3::from_parts(v(pos), q(rot)))
                .can_sleep(false)
                .additional_mass_properties(MassProperties::new(
                    v(link.com),
                    link.mass.max(1e-3),
                    v(inertia),
                ));
            let h = world.insert_body(body);
            if let Some(c) = collider(shape_of(&link.name)) {
                let c = world.insert_collider(c.density(0.0).friction(p.friction), Some(h));
                shapes.push((c, i));
            }
            bodies.push(h);
        }
        let mut joints = vec![None; model.joints.len()];
        let mut gains = vec![Gains::for_joint(""); model.joints.len()];
        for (i, link) in model.links.iter().enumerate().skip(1) {
            let (Some(parent), Some(j)) = (link.parent, link.joint) else {
                continue;
            };
            let joint = &model.joints[j];
            let g = Gains::for_joint(&joint.name);
            let data = RevoluteJointBuilder::new(v(joint.axis))
                .local_anchor1(v(link.offset))
                .local_anchor2(Vector::ZERO)
                .limits([joint.lower, joint.upper])
                .motor_model(MotorModel::ForceBased)
                .motor_position(pose.angles[joint.index], g.stiffness, g.damping)
                .motor_max_force(g.max_torque);
            let h = world
                .insert_multibody_joint(bodies[parent], bodies[i], data)
                .ok_or_else(|| SimulationError::Joint {
                    link: link.name.clone(),
                })?;
            joints[joint.index] = Some(h);
            gains[joint.index] = g;
        }
        let joints: Vec<MultibodyJointHandle> = joints
            .into_iter()
            .enumerate()
            .map(|(j, h)| {
                h.ok_or_else(|| SimulationError::Joint {
                    link: model.joints[j].name.clone(),
                })
            })
            .collect::<Result<_, _>>()?;
        // The joints start at the pose's angles, not at zero.
        for (j, h) in joints.iter().enumerate() {
            if let Some((mb, id)) = world.multibody_joints.get_mut(*h) {
                if let Some(link) = mb.link_mut(id) {
                    link.joint.apply_displacement(&[pose.angles[j]]);
                }
            }
        }
        if let Some((mb, _)) = joints
            .first()
            .and_then(|h| world.multibody_joints.get_mut(*h))
        {
            // The link shapes overlap at the joints (a thigh in the waist): the body does
            // not collide with itself, only with the floor.
            mb.set_self_contacts_enabled(false);
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }
        Ok(RobotWorld {
            world,
            bodies,
            joints,
            gains,
            floor: floor_collider,
            shapes,
        })
    }

    /// Sets every joint's motor to `target` (radians) moving at `velocity` (rad/s).
    pub fn drive(&mut self, target: &[f32], velocity: &[f32]) {
        for (j, h) in self.joints.iter().enumerate() {
            let g = self.gains[j];
            if let Some((mb, id)) = self.world.multibody_joints.get_mut(*h) {
                if let Some(link) = mb.link_mut(id) {
                    link.joint.data.set_motor(
                        JointAxis::AngX,
                        target[j],
                        velocity[j],
                        g.stiffness,
                        g.damping,
                    );
                }
            }
        }
    }

    /// Sets the robot moving: the waist at `linear` (m/s, its origin) turning at `angular`
    /// (rad/s, world axes), every joint at `joints` (rad/s).
    pub fn set_velocities(&mut self, linear: glam::Vec3, angular: glam::Vec3, joints: &[f32]) {
        let Some(first) = self.joints.first() else {
            return;
        };
        let ids: Vec<usize> = self
            .joints
            .iter()
            .map(|h| self.link(*h).map_or(usize::MAX, |l| l.assembly_id()))
            .collect();
        if let Some((mb, _)) = self.world.multibody_joints.get_mut(*first) {
            let mut g = mb.generalized_velocity_mut();
            if g.len() < 6 {
                return;
            }
            for k in 0..3 {
                g[k] = linear[k];
                g[3 + k] = angular[k];
            }
            for (id, w) in ids.into_iter().zip(joints) {
                if id < g.len() {
                    g[id] = *w;
                }
            }
            mb.forward_kinematics(&self.world.bodies, true);
            mb.update_rigid_bodies(&mut self.world.bodies, true);
        }
    }

    pub fn step(&mut self) {
        self.world.step();
    }

    /// Starts the solver's workspace afresh. Called at every frame, so that a world cloned
    /// at a frame boundary (the tracking search's samples) steps exactly as the one it was
    /// cloned from: the workspace is not state, but rapier memoises in it.
    pub fn renew(&mut self) {
        self.world.physics_pipeline = PhysicsPipeline::new();
        self.world.collision_pipeline = CollisionPipeline::new();
        self.world.ccd_solver = CCDSolver::new();
    }

    /// What the floor pushed on each link in the last step, read from the contact solver's
    /// normal impulses at their contact points (on the robot's collider, in the world).
    /// The centre of pressure a force plate would measure is `moment / Σ per_link`.
    pub fn floor_push(&self) -> FloorPush {
        let dt = self.world.integration_parameters.dt as f64;
        let mut push = FloorPush {
            per_link: vec![0.0; self.bodies.len()],
            moment: glam::DVec2::ZERO,
        };
        for pair in self.world.contact_pairs_with(self.floor) {
            let robot_first = pair.collider1 != self.floor;
            let robot = if robot_first {
                pair.collider1
            } else {
                pair.collider2
            };
            let Some(&(_, link)) = self.shapes.iter().find(|(c, _)| *c == robot) else {
                continue;
            };
            let Some(pose) = self.world.colliders.get(robot).map(|c| *c.position()) else {
                continue;
            };
            for m in pair.solver_manifolds() {
                let nz = (m.data.normal.z as f64).abs();
                for pt in &m.points {
                    let local = if robot_first {
                        pt.local_p1
                    } else {
                        pt.local_p2
                    };
                    let at = pose * local;
                    let f = (pt.data.impulse as f64).max(0.0) * nz / dt;
                    push.per_link[link] += f;
                    push.moment += f * glam::DVec2::new(at.x as f64, at.y as f64);
                }
            }
        }
        push
    }

    /// The waist's linear velocity (m/s).
    pub fn waist_velocity(&self) -> glam::Vec3 {
        let v = self.world.bodies[self.bodies[0]].linvel();
        glam::Vec3::new(v.x, v.y, v.z)
    }

    /// The multibody link a joint moves.
    fn link(&self, h: MultibodyJointHandle) -> Option<&MultibodyLink> {
        self.world
            .multibody_joints
            .get(h)
            .and_then(|(mb, id)| mb.link(id))
    }

    /// The robot's pose now: the waist body and the joint coordinates.
    pub fn pose(&self) -> Pose {
        let waist = self.world.bodies[self.bodies[0]].position();
        let (t, r) = (waist.translation, waist.rotation);
        let angles = self
            .joints
            .iter()
            .map(|h| self.link(*h).map_or(f32::NAN, |l| l.joint().coords()[3]))
            .collect();
        Pose {
            root_position: glam::Vec3::new(t.x, t.y, t.z),
            root_orientation: glam::Quat::from_xyzw(r.x, r.y, r.z, r.w).normalize(),
            angles,
        }
    }
}
