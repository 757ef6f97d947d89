//! A procedural motion: a short, seamless, dance-like loop of the humanoid (pliés with
//! waving arms, a swaying torso and a turn of the upper body), generated from joint angles
//! with the waist height solved so the lower foot sole stays on the floor. It needs no
//! capture file and no retargeting, so the renderer's golden images and benchmarks use it
//! (the built-in default of `odori render` is the CMU dance, see `pipeline::default_dance`).

use super::model::Model;
use super::motion::{Motion, Pose};
use super::HumanoidError;
use glam::{Quat, Vec3};
use std::f32::consts::TAU;

/// Frames per second of the built-in dance.
pub const FRAME_RATE: f32 = 30.0;
/// Length of the loop in seconds.
pub const DURATION: f32 = 4.0;

/// The built-in dance on `model`.
pub fn procedural_dance(model: &Model) -> Result<Motion, HumanoidError> {
    let n = (FRAME_RATE * DURATION).round() as usize;
    let idx = |name: &str| model.joint_index(name);
    let j = Indices {
        hip_yaw: [idx("left_hip_yaw")?, idx("right_hip_yaw")?],
        hip_roll: [idx("left_hip_roll")?, idx("right_hip_roll")?],
        hip_pitch: [idx("left_hip_pitch")?, idx("right_hip_pitch")?],
        knee: [idx("left_knee_pitch")?, idx("right_knee_pitch")?],
        ankle_pitch: [idx("left_ankle_pitch")?, idx("right_ankle_pitch")?],
        ankle_roll: [idx("left_ankle_roll")?, idx("right_ankle_roll")?],
        sh_pitch: [idx("left_shoulder_pitch")?, idx("right_shoulder_pitch")?],
        sh_roll: [idx("left_shoulder_roll")?, idx("right_shoulder_roll")?],
        sh_yaw: [idx("left_shoulder_yaw")?, idx("right_shoulder_yaw")?],
        elbow: [idx("left_elbow_pitch")?, idx("right_elbow_pitch")?],
        wrist_pitch: [idx("left_wrist_pitch")?, idx("right_wrist_pitch")?],
        chest: [idx("chest_yaw")?, idx("chest_pitch")?, idx("chest_roll")?],
        neck: [idx("neck_yaw")?, idx("neck_pitch")?],
    };
    let feet: Vec<_> = model
        .end_effectors
        .iter()
        .filter(|e| e.name.ends_with("_foot"))
        .map(|e| (e.link, e.point))
        .collect();
    let mut frames = Vec::with_capacity(n);
    for f in 0..n {
        let t = f as f32 / FRAME_RATE;
        let mut pose = dance_pose(&j, model.dof(), t);
        model.clamp_angles(&mut pose.angles)?;
        // Put the lower sole on the floor.
        let links = model.fk(&pose)?;
        let lowest = feet
            .iter()
            .map(|&(l, p)| links.point(l, p).z)
            .fold(f32::INFINITY, f32::min);
        pose.root_position.z -= lowest;
        frames.push(pose);
    }
    Ok(Motion {
        name: "built-in dance".into(),
        frame_rate: FRAME_RATE,
        frames,
    })
}

struct Indices {
    hip_yaw: [usize; 2],
    hip_roll: [usize; 2],
    hip_pitch: [usize; 2],
    knee: [usize; 2],
    ankle_pitch: [usize; 2],
    ankle_roll: [usize; 2],
    sh_pitch: [usize; 2],
    sh_roll: [usize; 2],
    sh_yaw: [usize; 2],
    elbow: [usize; 2],
    wrist_pitch: [usize; 2],
    chest: [usize; 3],
    neck: [usize; 2],
}

fn dance_pose(j: &Indices, dof: usize, t: f32) -> Pose {
    // Beat phase: two beats a second-pair, the whole loop is two bars of DURATION.
    let beat = TAU * t / 2.0;
    let bar = TAU * t / DURATION;
    let mut a = vec![0.0f32; dof];
    // Pliés: knees bend, hips and ankles share the bend so feet stay flat and the
    // trunk upright.
    let bend = 0.25 + 0.25 * (1.0 - (2.0 * beat).cos());
    // Side sway of the waist over planted feet: the legs tilt as a parallelogram.
    let sway = 0.06 * beat.sin();
    let tilt = (sway / 0.8).asin();
    // The upper body turns about the vertical; the waist turns a little, the feet not.
    let turn = 0.35 * bar.sin();
    for s in 0..2 {
        a[j.knee[s]] = bend;
        a[j.hip_pitch[s]] = -bend / 2.0;
        a[j.ankle_pitch[s]] = -bend / 2.0;
        a[j.hip_roll[s]] = -tilt;
        a[j.ankle_roll[s]] = tilt;
        a[j.hip_yaw[s]] = -0.5 * turn;
    }
    // Arms: alternating waves, opened sideways and swung forward.
    for (s, sign) in [(0usize, 1.0f32), (1, -1.0)] {
        let phase = beat + if s == 0 { 0.0 } else { std::f32::consts::PI };
        let lift = 0.5 + 0.5 * phase.sin();
        a[j.sh_roll[s]] = sign * (0.25 + 1.3 * lift);
        a[j.sh_pitch[s]] = -0.5 * (phase + 0.6).sin() - 0.2;
        a[j.sh_yaw[s]] = sign * 0.3 * phase.cos();
        a[j.elbow[s]] = -0.35 - 0.6 * (0.5 + 0.5 * (phase + 1.2).cos());
        a[j.wrist_pitch[s]] = 0.3 * (phase * 2.0).sin();
    }
    a[j.chest[0]] = 0.5 * turn;
    a[j.chest[1]] = 0.08 + 0.05 * (2.0 * beat).sin();
    a[j.chest[2]] = 0.12 * beat.sin();
    a[j.neck[0]] = -0.4 * turn + 0.2 * beat.sin();
    a[j.neck[1]] = 0.1 * (2.0 * beat).cos();
    Pose {
        root_position: Vec3::new(0.0, sway, super::design::WAIST_HEIGHT),
        root_orientation: Quat::from_rotation_z(0.5 * turn),
        angles: a,
    }
}
