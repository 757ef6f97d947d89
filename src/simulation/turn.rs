//! "Stood" says the robot did not fall, not that it danced. A robot whose feet slide can stay
//! upright while it turns less than the dancer, or not at all, and its fall test and joint
//! errors would not show it: the joints follow the motion's angles relative to a waist that
//! has turned elsewhere. The waist's heading, unwrapped over the frames the robot was up,
//! says how much of the motion's turning the robot did. A robot can also turn with the
//! dance and still travel where the dancer turned on one spot; the waist's path on the floor,
//! and how far it got from the dancer's, says how much stage the replay needs.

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

/// Where the waist went on the floor while the robot was up (metres): the length of its
/// horizontal path in the motion and on the robot, and the robot's waist furthest from the
/// motion's at the same frame, with when (seconds from the first frame given).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Travel {
    pub motion_path_m: f64,
    pub robot_path_m: f64,
    pub furthest_m: f64,
    pub furthest_at_s: f64,
}

/// [`Travel`] of `robot` against `motion`, paired frame by frame (the shorter sets the
/// length), at `rate` frames per second.
pub fn travel(motion: &[Pose], robot: &[Pose], rate: f64) -> Travel {
    let n = motion.len().min(robot.len());
    let (motion, robot) = (&motion[..n], &robot[..n]);
    let path = |frames: &[Pose]| -> f64 {
        frames
            .windows(2)
            .map(|w| {
                (w[1].root_position - w[0].root_position)
                    .truncate()
                    .length() as f64
            })
            .sum()
    };
    let (mut furthest_m, mut at) = (0.0f64, 0usize);
    for (f, (m, r)) in motion.iter().zip(robot).enumerate() {
        let d = (r.root_position - m.root_position).truncate().length() as f64;
        if d > furthest_m {
            (furthest_m, at) = (d, f);
        }
    }
    Travel {
        motion_path_m: path(motion),
        robot_path_m: path(robot),
        furthest_m,
        furthest_at_s: at as f64 / rate.max(f64::MIN_POSITIVE),
    }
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
    fn a_robot_that_walks_off_while_the_dancer_stays_is_measured_from_the_dancer() {
        // The dancer sways ±5 cm on one spot; the robot goes 10 mm a frame along y.
        let at = |x: f32, y: f32| {
            let mut p = Pose::rest();
            p.root_position = Vec3::new(x, y, 0.8 + 0.01 * x);
            p
        };
        let motion: Vec<Pose> = (0..101)
            .map(|i| at(if i % 2 == 0 { 0.05 } else { -0.05 }, 0.0))
            .collect();
        let robot: Vec<Pose> = (0..101).map(|i| at(0.05, 0.01 * i as f32)).collect();
        let t = travel(&motion, &robot, 50.0);
        assert!((t.motion_path_m - 10.0).abs() < 1e-4, "{t:?}");
        assert!((t.robot_path_m - 1.0).abs() < 1e-4, "{t:?}");
        // Furthest at the last frame, 1 m along y (frame 99 is 0.99 m along and 0.1 m across:
        // 0.995 m), 2 s in.
        assert!((t.furthest_m - 1.0).abs() < 1e-4, "{t:?}");
        assert!((t.furthest_at_s - 2.0).abs() < 1e-9, "{t:?}");
        // The shorter of the two sets the length; nothing at all is nothing.
        let short = travel(&motion[..3], &robot, 50.0);
        assert!((short.robot_path_m - 0.02).abs() < 1e-5, "{short:?}");
        assert_eq!(travel(&[], &robot, 50.0).furthest_m, 0.0);
    }

    #[test]
    fn a_waist_on_its_side_has_no_heading_and_adds_nothing() {
        let frames = [turned(0.0, 0.0), turned(30.0, 90.0), turned(50.0, 0.0)];
        assert!((heading_change(&frames) - 50.0).abs() < 1e-3);
        assert_eq!(heading_change(&[] as &[Pose]), 0.0);
    }
}
