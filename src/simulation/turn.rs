//! "Stood" says the robot did not fall, not that it danced. A robot whose feet slide can stay
//! upright while it turns less than the dancer, or not at all, and its fall test and joint
//! errors would not show it: the joints follow the motion's angles relative to a waist that
//! has turned elsewhere. The waist's heading, unwrapped over the frames the robot was up,
//! says how much of the motion's turning the robot did.

use crate::humanoid::Pose;
use glam::Vec3;
use serde::Serialize;

/// How far the waist turned about the vertical while the robot was up (degrees,
/// counter-clockwise seen from above positive), in the motion and on the robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Turn {
    pub motion_deg: f64,
    pub robot_deg: f64,
}

/// The unwrapped change of the waist's heading over `frames`: the angle of its x axis
/// projected on the floor, followed frame to frame (a step of over half a turn between two
/// frames is read the short way). Frames whose x axis is within about 6° of vertical (the
/// waist lying on its side) have no heading and are skipped.
pub fn heading_change<'a>(frames: impl IntoIterator<Item = &'a Pose>) -> f64 {
    let mut total = 0.0f64;
    let mut last: Option<f64> = None;
    for pose in frames {
        let x = pose.root_orientation * Vec3::X;
        if x.truncate().length() < 0.1 {
            continue;
        }
        let heading = (x.y as f64).atan2(x.x as f64);
        if let Some(prev) = last {
            let step = heading - prev;
            let tau = std::f64::consts::TAU;
            total += (step + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI;
        }
        last = Some(heading);
    }
    total.to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    fn turned(yaw_deg: f32, tilt_deg: f32) -> Pose {
        let mut p = Pose::rest();
        p.root_orientation = Quat::from_rotation_z(yaw_deg.to_radians())
            * Quat::from_rotation_y(tilt_deg.to_radians());
        p
    }

    #[test]
    fn two_turns_and_a_bit_are_counted_past_the_half_turn() {
        // 10° a frame for 79 frames: 790°, through ±180° four times.
        let frames: Vec<Pose> = (0..80).map(|i| turned(10.0 * i as f32, 0.0)).collect();
        assert!((heading_change(&frames) - 790.0).abs() < 1e-3);
        // The other way, with the waist pitched 40° forward all along.
        let frames: Vec<Pose> = (0..80).map(|i| turned(-10.0 * i as f32, 40.0)).collect();
        assert!((heading_change(&frames) + 790.0).abs() < 1e-3);
        // Rocking ±20° without turning round.
        let frames: Vec<Pose> = (0..80)
            .map(|i| turned(20.0 * (i as f32 * 0.3).sin(), 0.0))
            .collect();
        let end = 20.0 * (79.0f64 * 0.3).sin();
        assert!((heading_change(&frames) - end).abs() < 1e-3);
    }

    #[test]
    fn a_waist_on_its_side_has_no_heading_and_adds_nothing() {
        let frames = [turned(0.0, 0.0), turned(30.0, 90.0), turned(50.0, 0.0)];
        assert!((heading_change(&frames) - 50.0).abs() < 1e-3);
        assert_eq!(heading_change(&[] as &[Pose]), 0.0);
    }
}
