//! Off the treadmill. A gait lab's treadmill belt runs at a constant speed, so its surface
//! is an inertial frame: the walk seen from the belt is the same physics as a walk over
//! ground, with every standing foot still. Seen from the lab, as the capture is, the
//! standing foot slides back at the belt's speed — no floor contact test can call it
//! planted, no robot can stand on a floor that moves, and the simulation's floor does not.
//! So the motion is carried forward at the belt's velocity (the root only; the joint
//! angles are untouched): exactly the overground walk the belt's frame sees.

use super::feet::{Feet, Side};
use crate::humanoid::{HumanoidError, Model, Motion};
use glam::Vec2;

/// A foot whose lowest sole corner is this close to the floor is standing or about to
/// (metres), as the contact test's height.
const LOW_M: f32 = 0.03;
/// Below this the floor is not moving: a belt slower than a slow walk is no treadmill
/// gait (m/s).
pub const MIN_BELT_M_S: f32 = 0.2;

/// The belt's surface velocity in the capture's floor plane (m/s): the median, over the
/// frames where a foot is low and moves no faster up or down than 0.1 m/s, of that foot's
/// horizontal velocity, component by component. A standing foot on a belt moves with it;
/// a swinging foot is rarely low and slow vertically at once, and the median leaves it
/// out. `None` when fewer than a quarter of the frames have a low foot, or the velocity
/// is under [`MIN_BELT_M_S`] (the floor stands still).
pub fn belt_velocity(model: &Model, motion: &Motion) -> Result<Option<Vec2>, HumanoidError> {
    let n = motion.len();
    if n < 3 {
        return Ok(None);
    }
    let feet = Feet::new(model)?;
    let t = model.fk_all(&motion.frames)?;
    let floor = feet.floor(&t);
    let rate = motion.frame_rate;
    let (mut vx, mut vy) = (Vec::new(), Vec::new());
    for f in 1..n - 1 {
        for side in [Side::Left, Side::Right] {
            if feet.lowest(&t[f], side) - floor > LOW_M {
                continue;
            }
            let v = (feet.sole_centre(&t[f + 1], side) - feet.sole_centre(&t[f - 1], side))
                * (rate / 2.0);
            if v.z.abs() < 0.1 && v.is_finite() {
                vx.push(v.x);
                vy.push(v.y);
            }
        }
    }
    if vx.len() < n / 4 {
        return Ok(None);
    }
    let median = |v: &mut Vec<f32>| {
        v.sort_by(f32::total_cmp);
        v[v.len() / 2]
    };
    let belt = Vec2::new(median(&mut vx), median(&mut vy));
    Ok((belt.length() >= MIN_BELT_M_S).then_some(belt))
}

/// The motion as the belt sees it: every frame's root moved by −`belt` × time (the belt
/// carries the standing foot along `belt`; in its frame the walker advances against it).
pub fn off_the_belt(motion: &Motion, belt: Vec2) -> Motion {
    let rate = motion.frame_rate;
    let mut out = motion.clone();
    for (f, pose) in out.frames.iter_mut().enumerate() {
        let d = -belt * (f as f32 / rate);
        pose.root_position.x += d.x;
        pose.root_position.y += d.y;
    }
    out
}
