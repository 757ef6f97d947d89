//! Proof by physics: the motion played on the humanoid as a rigid-body robot, the way
//! Choreonoid checks a robot motion — every joint position-controlled towards the motion's
//! angle, the waist free, the feet on a floor with friction — and watched for a fall. The
//! ZMP test of the balance filter is a model; this is the check that does not trust it.
//!
//! The engine is rapier3d (reduced-coordinate multibody, implicit joint motors, contacts
//! with friction), not an integrator of our own: what it says about a fall is then not
//! something odori can quietly agree with itself about. Masses, centres of mass and
//! inertias are the model's (as the balance filter uses), joints keep the model's limits,
//! and the gains and torque limits are [`Gains::for_joint`]'s, stated in the report.

pub mod choose;
pub mod pressure;
pub use pressure::Pressed;
pub mod track;
pub mod turn;
mod world;

use crate::humanoid::{HumanoidError, Model, Motion};
use crate::synthesis::balance::{filter_contacts, BalanceParams};
use crate::synthesis::feet::{Feet, Side};
use serde::Serialize;
use thiserror::Error;

/// What can stop a simulation.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimulationError {
    #[error("the motion has no frames")]
    EmptyMotion,
    #[error("the frame rate {0} is not a positive number")]
    FrameRate(f32),
    #[error("the physics engine refused the joint of link {link} (a cycle or a second parent)")]
    Joint { link: String },
    #[error("the simulation became unstable (not a number) at {time_s:.3} s")]
    Unstable { time_s: f64 },
    #[error("the earlier search's motion is not a tracked version of this one: {0}")]
    NotTracked(String),
    #[error("the earlier search's motion falls at {time_s:.2} s, before {at_s:.2} s where the search was to go on")]
    ResumeFell { time_s: f64, at_s: f64 },
    #[error(transparent)]
    Humanoid(#[from] HumanoidError),
    #[error(transparent)]
    Synthesis(#[from] crate::synthesis::SynthesisError),
}

/// A joint's position controller: torque = stiffness·(target − angle) + damping·(target
/// velocity − velocity), at most `max_torque`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gains {
    /// N·m/rad.
    pub stiffness: f32,
    /// N·m·s/rad.
    pub damping: f32,
    /// N·m.
    pub max_torque: f32,
}

impl Gains {
    /// The gains of a joint by its name: the legs and trunk stiff and strong (the torques
    /// of a 58 kg adult's hips, knees and ankles in a jump are 150–250 N·m), the arms less,
    /// neck and wrists least.
    pub fn for_joint(name: &str) -> Gains {
        let g = |stiffness, damping, max_torque| Gains {
            stiffness,
            damping,
            max_torque,
        };
        if name.contains("hip") || name.contains("knee") {
            g(4000.0, 80.0, 300.0)
        } else if name.contains("ankle") || name.contains("chest") {
            g(3000.0, 60.0, 250.0)
        } else if name.contains("neck") {
            g(300.0, 6.0, 40.0)
        } else if name.contains("shoulder") || name.contains("elbow") {
            g(600.0, 12.0, 100.0)
        } else {
            g(80.0, 1.5, 20.0)
        }
    }
}

/// The simulation's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimParams {
    /// Physics steps per second (rounded to whole steps per motion frame).
    pub step_hz: f64,
    /// The first pose is held this long before the motion starts, so the feet settle.
    pub settle_s: f64,
    /// Friction coefficient of the soles (and every other link) on the floor.
    pub friction: f32,
    /// It fell when the waist comes down to this fraction of its standing height above
    /// the floor (a crouch the motion asks for does not count: the limit is this fraction
    /// of the motion's own waist height where that is lower)…
    pub fall_height: f32,
    /// …or the trunk leans this far from upright, and this much further than the motion
    /// leans it (degrees).
    pub fall_tilt_deg: f32,
    pub fall_extra_tilt_deg: f32,
    /// After a fall the simulation goes on this long, then stops (seconds).
    pub after_fall_s: f64,
    /// Start from this frame on a floor at this height (metres) instead of finding them
    /// (see [`SimReport::start_frame`]): a tracked motion is replayed from where its
    /// search started, which its own corrected feet might not choose.
    pub start: Option<(usize, f32)>,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            step_hz: 1000.0,
            settle_s: 0.5,
            friction: 1.0,
            fall_height: 0.5,
            fall_tilt_deg: 60.0,
            fall_extra_tilt_deg: 30.0,
            after_fall_s: 1.0,
            start: None,
        }
    }
}

/// A fall: when, and what gave it away.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fall {
    /// Seconds into the motion (the settling time not counted).
    pub time_s: f64,
    pub frame: usize,
    pub reason: String,
}

/// What the simulation found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimReport {
    pub motion: String,
    pub frames: usize,
    pub duration_s: f64,
    pub params: SimParams,
    pub step_hz: f64,
    /// Every joint's gains, by name.
    pub gains: Vec<(String, Gains)>,
    pub fell: bool,
    pub fall: Option<Fall>,
    /// The frame the simulation starts from: leading frames that jump to the next by more
    /// than [`START_JUMP`] in one frame are skipped (CMU's cgspeed BVH files begin with a
    /// T-pose frame before the take), and then frames until the planted soles fit the
    /// floor (see `standing_start`, at most [`START_WINDOW_S`]).
    pub start_frame: usize,
    /// The floor's height (metres, in the motion's frame): under the planted soles at the
    /// start frame.
    pub floor_m: f64,
    /// How far the robot leaned and moved while it settled in the start pose (zero where
    /// it started moving).
    pub settle: Settle,
    /// Frames simulated (fewer than `frames` after a fall).
    pub simulated_frames: usize,
    /// The largest horizontal drift of a foot while the motion has it planted (metres), up
    /// to the fall: after it the robot is going down.
    pub foot_slip_max_m: f64,
    /// Joint angle against the motion's, over all joints and the frames up to the fall
    /// (degrees).
    pub tracking_rms_deg: f64,
    pub tracking_max_deg: f64,
    pub tracking_worst_joint: String,
    /// The waist's horizontal distance from where the motion has it at the end, or when
    /// the robot fell (metres).
    pub waist_drift_m: f64,
    /// How far the waist turned while the robot was up, in the motion and on the robot.
    pub turn: turn::Turn,
    /// Where the waist went on the floor over the same frames (see [`turn::travel`]; the
    /// time of the furthest is the motion's, as the fall's is).
    pub travel: turn::Travel,
    /// odori's ZMP and contact tests on what the robot did, against where the floor pushed
    /// it (see [`pressure`]); measured by [`simulate_pressed`] only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pressure: Option<pressure::PressureCheck>,
    pub seconds: f64,
}

pub use crate::humanoid::START_JUMP;

/// A waist faster than this in the start frame (m/s) starts the robot moving, not
/// settled.
pub const MOVING_START: f32 = 0.15;

/// How far into the motion the simulation may look for a pose to start from (seconds).
pub const START_WINDOW_S: f64 = 1.0;

/// The frame the robot starts standing in: of the first [`START_WINDOW_S`] (after the
/// leading cut frames), the earliest whose planted soles fit one flat floor nearly as well
/// as the best does (within 2 mm of corner height spread). A pose where one planted sole
/// is tilted or lower than the other cannot be stood in: the robot settles on two sole
/// edges, tilted, and the tilt stays with it for the rest of the motion (CMU 01_01's first
/// frames after its T-pose, a right sole 5° off level and 1 cm low: the robot fell at
/// 1.5 s standing still; from a fitting frame it stands until the first hop).
fn standing_start(
    feet: &Feet,
    reference: &[crate::humanoid::LinkTransforms],
    planted: &[crate::synthesis::support::Contact],
    first: usize,
    rate: f64,
) -> usize {
    let n = reference.len().min(planted.len());
    let last = (first + (START_WINDOW_S * rate).round() as usize).min(n);
    let spread = |f: usize| {
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for side in [Side::Left, Side::Right] {
            if planted[f].on(side) {
                let i = side.index();
                for &c in &feet.corners[i] {
                    let z = reference[f].point(feet.link[i], c).z;
                    lo = lo.min(z);
                    hi = hi.max(z);
                }
            }
        }
        // A foot not planted whose sole is below the planted ones starts inside the floor,
        // and the floor throws the robot off it: it counts as spread.
        let below = [Side::Left, Side::Right]
            .into_iter()
            .filter(|&s| !planted[f].on(s))
            .map(|s| (lo - feet.lowest(&reference[f], s)).max(0.0))
            .fold(0.0, f32::max);
        (hi - lo).is_finite().then_some(hi - lo + below)
    };
    let spreads: Vec<(usize, f32)> = (first..last)
        .filter_map(|f| spread(f).map(|s| (f, s)))
        .collect();
    let best = spreads.iter().map(|x| x.1).fold(f32::INFINITY, f32::min);
    spreads
        .iter()
        .find(|x| x.1 <= best + 0.002)
        .map_or(first, |x| x.0)
}

/// Each joint's velocity from angles `a` to the next frame's `b` at `rate` frames/s.
fn joint_velocity(a: &[f32], b: &[f32], rate: f64) -> Vec<f32> {
    a.iter()
        .zip(b)
        .map(|(x, y)| (y - x) * rate as f32)
        .collect()
}

/// How far the robot went while it settled in the start pose: a frame of a performer who
/// is moving can be a pose no one stands still in, and the robot then starts the motion
/// already leaning (CMU 01_01's C3D: 5.5° and 100 mm in the half second).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Settle {
    /// The waist's turn away from the start pose's (degrees).
    pub lean_deg: f64,
    /// The waist's horizontal move (metres).
    pub moved_m: f64,
}

/// What a run knows before its first frame: the motion's own links, contacts, the frame the
/// robot starts from and the floor it stands on. The tracking search stages the input once
/// and plays corrected angles against it.
pub(crate) struct Stage {
    pub feet: Feet,
    pub reference: Vec<crate::humanoid::LinkTransforms>,
    pub planted: Vec<crate::synthesis::support::Contact>,
    pub start: usize,
    pub floor: f32,
    /// The waist's height above the floor standing upright.
    pub standing: f32,
    pub rate: f64,
    pub substeps: usize,
    pub dt: f64,
    chest: usize,
}

impl Stage {
    pub fn new(model: &Model, motion: &Motion, p: &SimParams) -> Result<Stage, SimulationError> {
        if motion.is_empty() {
            return Err(SimulationError::EmptyMotion);
        }
        if !(motion.frame_rate.is_finite() && motion.frame_rate > 0.0) {
            return Err(SimulationError::FrameRate(motion.frame_rate));
        }
        let feet = Feet::new(model)?;
        let reference = model.fk_all(&motion.frames)?;
        let planted = filter_contacts(model, motion, &BalanceParams::default())?;
        let start = match p.start {
            Some((f, _)) => f.min(motion.len() - 1),
            None => standing_start(
                &feet,
                &reference,
                &planted,
                motion.first_continuous_frame(),
                motion.frame_rate as f64,
            ),
        };
        // The floor is where the robot's planted soles are at the start, so it starts standing
        // on it rather than dropping onto it or standing in it. Not the motion's usual floor
        // (the 10th percentile of its lowest sole corners): a rigid sole's toes dip below the
        // floor a human's bent toes stand on (kneeling, a push-off), and that floor lay 12 cm
        // under test_mocapbank's standing feet, so the robot was dropped from 12 cm. A start
        // with no foot planted takes the usual floor.
        let floor = match p.start {
            Some((_, z)) => z,
            None => [Side::Left, Side::Right]
                .into_iter()
                .filter(|&s| planted[start].on(s))
                .map(|s| feet.lowest(&reference[start], s))
                .reduce(f32::min)
                .unwrap_or_else(|| feet.floor(&reference)),
        };
        let rate = motion.frame_rate as f64;
        let substeps = (p.step_hz / rate).round().max(1.0) as usize;
        Ok(Stage {
            feet,
            reference,
            planted,
            start,
            floor,
            standing: model.links[0].offset.z,
            rate,
            substeps,
            dt: 1.0 / (rate * substeps as f64),
            chest: model.link_index("chest_roll").unwrap_or(0),
        })
    }

    /// The robot in the start frame: settled on it where the motion starts at rest; a clip
    /// cut mid-stride starts moving as the motion does (held still in a stride, the robot
    /// stands on one leg with none of the walk's momentum, and falls over where the walker
    /// would not).
    pub fn robot(
        &self,
        model: &Model,
        motion: &Motion,
        p: &SimParams,
    ) -> Result<(world::RobotWorld, Settle), SimulationError> {
        let start = self.start;
        let mut settle = Settle::default();
        let rate = self.rate;
        let mut w =
            world::RobotWorld::new(model, &motion.frames[start], self.floor, p, self.dt as f32)?;
        let hold = &motion.frames[start];
        let still = vec![0.0; hold.angles.len()];
        let after = &motion.frames[(start + 1).min(motion.len() - 1)];
        let waist_speed = (after.root_position - hold.root_position) * rate as f32;
        if waist_speed.length() > MOVING_START {
            let joints = joint_velocity(&hold.angles, &after.angles, rate);
            let turn = crate::synthesis::minjerk::angular_velocity(
                hold.root_orientation,
                after.root_orientation,
                1.0 / rate,
            );
            w.set_velocities(waist_speed, turn, &joints);
        } else {
            for _ in 0..(p.settle_s / self.dt).round() as usize {
                w.drive(&hold.angles, &still);
                w.step();
            }
            let q = w.pose();
            settle = Settle {
                lean_deg: q
                    .root_orientation
                    .angle_between(hold.root_orientation)
                    .to_degrees() as f64,
                moved_m: (q.root_position - hold.root_position).truncate().length() as f64,
            };
        }
        Ok((w, settle))
    }

    /// One motion frame on the robot: the targets move from `here` to `next` substep by
    /// substep, at the frame's joint velocity.
    pub fn play(&self, w: &mut world::RobotWorld, here: &[f32], next: &[f32]) {
        self.play_watching(w, here, next, |_| {});
    }

    /// As [`Stage::play`], calling `watch` after every physics step.
    pub fn play_watching(
        &self,
        w: &mut world::RobotWorld,
        here: &[f32],
        next: &[f32],
        mut watch: impl FnMut(&world::RobotWorld),
    ) {
        w.renew();
        let velocity = joint_velocity(here, next, self.rate);
        let mut target = here.to_vec();
        for k in 0..self.substeps {
            let a = k as f32 / self.substeps as f32;
            for ((t, x), y) in target.iter_mut().zip(here).zip(next) {
                *t = x + (y - x) * a;
            }
            w.drive(&target, &velocity);
            w.step();
            watch(w);
        }
    }

    /// Whether the robot, at links `t` with its waist `height` above the floor, has fallen
    /// where the motion wants its waist at `wanted_z` and its links at `rf`.
    pub fn fallen(
        &self,
        p: &SimParams,
        t: &crate::humanoid::LinkTransforms,
        height: f32,
        wanted_z: f32,
        rf: &crate::humanoid::LinkTransforms,
    ) -> Option<String> {
        let tilt = |t: &crate::humanoid::LinkTransforms| {
            let up = t.0[self.chest].transform_vector3(glam::Vec3::Z);
            up.z.clamp(-1.0, 1.0).acos().to_degrees()
        };
        let low = p.fall_height * self.standing.min(wanted_z - self.floor);
        let (lean, own) = (tilt(t), tilt(rf));
        if height < low {
            Some(format!(
                "the waist is {height:.2} m above the floor (limit {low:.2} m)"
            ))
        } else if lean > p.fall_tilt_deg && lean > own + p.fall_extra_tilt_deg {
            Some(format!(
                "the trunk leans {lean:.0}° from upright, the motion {own:.0}° (limits {}°, +{}°)",
                p.fall_tilt_deg, p.fall_extra_tilt_deg
            ))
        } else {
            None
        }
    }
}

/// Plays `motion` on the simulated humanoid; returns what it did (as a motion at the same
/// frame rate, frames until the simulation stopped) and the report.
pub fn simulate(
    model: &Model,
    motion: &Motion,
    p: &SimParams,
    progress: &dyn Fn(usize, usize),
) -> Result<(Motion, SimReport), SimulationError> {
    run(model, motion, p, progress, false).map(|(m, r, _)| (m, r))
}

/// As [`simulate`], with what the floor pushed in every frame of what the robot did (the
/// leading frames before the start push nothing).
pub fn simulate_pressed(
    model: &Model,
    motion: &Motion,
    p: &SimParams,
    progress: &dyn Fn(usize, usize),
) -> Result<(Motion, SimReport, Pressed), SimulationError> {
    run(model, motion, p, progress, true)
}

fn run(
    model: &Model,
    motion: &Motion,
    p: &SimParams,
    progress: &dyn Fn(usize, usize),
    press: bool,
) -> Result<(Motion, SimReport, Pressed), SimulationError> {
    let started = std::time::Instant::now();
    let stage = Stage::new(model, motion, p)?;
    let (mut w, settle) = stage.robot(model, motion, p)?;
    let (start, floor, rate) = (stage.start, stage.floor, stage.rate);
    let (feet, reference, planted) = (&stage.feet, &stage.reference, &stage.planted);
    let n = motion.len();
    let mut out = Vec::with_capacity(n);
    let mut fall: Option<Fall> = None;
    let (mut sq, mut count, mut worst, mut worst_joint) = (0.0f64, 0usize, 0.0f64, 0usize);
    let mut anchor: [Option<glam::Vec2>; 2] = [None, None];
    let mut slip = 0.0f64;
    let mut stop_at = n;
    // The last frame measured: the fall's, or the last.
    let mut upright = start;
    let mut pushes: Vec<Vec<world::FloorPush>> = Vec::with_capacity(n);
    for f in start..n {
        if f >= stop_at {
            break;
        }
        progress(f, n);
        let next = &motion.frames[(f + 1).min(n - 1)];
        let here = &motion.frames[f].angles;
        if press {
            let mut steps = Vec::with_capacity(stage.substeps);
            stage.play_watching(&mut w, here, &next.angles, |w| steps.push(w.floor_push()));
            pushes.push(steps);
        } else {
            stage.play(&mut w, here, &next.angles);
        }
        let pose = w.pose();
        if !pose.root_position.is_finite() || pose.angles.iter().any(|a| !a.is_finite()) {
            return Err(SimulationError::Unstable {
                time_s: f as f64 / rate,
            });
        }
        let t = model.fk(&pose)?;
        // The frame's pose is the one the motion asks for at the end of the frame.
        let wanted = next;
        // Measured up to the fall: after it the robot is going down, and its feet slide.
        if fall.is_some() {
            out.push(pose);
            continue;
        }
        upright = out.len() + start;
        for (j, (a, b)) in pose.angles.iter().zip(&wanted.angles).enumerate() {
            let d = ((a - b) as f64).to_degrees().abs();
            sq += d * d;
            count += 1;
            if d > worst {
                worst = d;
                worst_joint = j;
            }
        }
        for side in [Side::Left, Side::Right] {
            let i = side.index();
            let on = planted[f].on(side);
            let at = feet.sole_centre(&t, side).truncate();
            match (on, anchor[i]) {
                (true, None) => anchor[i] = Some(at),
                (true, Some(a)) => slip = slip.max((at - a).length() as f64),
                (false, _) => anchor[i] = None,
            }
        }
        let rf = &reference[(f + 1).min(n - 1)];
        let height = pose.root_position.z - floor;
        let reason = stage.fallen(p, &t, height, wanted.root_position.z, rf);
        if let Some(reason) = reason {
            fall = Some(Fall {
                time_s: (f + 1) as f64 / rate,
                frame: f,
                reason,
            });
            stop_at = (f + 1 + (p.after_fall_s * rate).round() as usize).min(n);
        }
        out.push(pose);
    }
    progress(n, n);
    // Skipped leading frames show the robot as it started.
    if let Some(first) = out.first().cloned() {
        out.splice(0..0, std::iter::repeat_n(first, start));
    }
    let last = upright.min(out.len().saturating_sub(1));
    let waist_drift = (out[last].root_position - motion.frames[(last + 1).min(n - 1)].root_position)
        .truncate()
        .length() as f64;
    // The robot's frame f ends where the motion's frame f + 1 is (when the robot stands to
    // the end, its last frame has no motion frame after it and is left out).
    let dancer = &motion.frames[(start + 1).min(n - 1)..=(last + 1).min(n - 1)];
    let robot = &out[start.min(last)..=last][..dancer.len()];
    let turn = turn::Turn {
        motion_deg: turn::heading_change(dancer),
        robot_deg: turn::heading_change(robot),
    };
    let mut travel = turn::travel(dancer, robot, rate);
    // On the motion's clock, as the fall's time is.
    travel.furthest_at_s += (start.min(last) + 1) as f64 / rate;
    let step_hz = rate * stage.substeps as f64;
    let (checked, pressed) = if press {
        pressure::measure(model, motion, &out, &pushes, (start, last), floor, feet)?
    } else {
        (None, Pressed::default())
    };
    let report = SimReport {
        motion: motion.name.clone(),
        frames: n,
        duration_s: n as f64 / rate,
        params: *p,
        step_hz,
        gains: model
            .joints
            .iter()
            .map(|j| (j.name.clone(), Gains::for_joint(&j.name)))
            .collect(),
        fell: fall.is_some(),
        fall,
        start_frame: start,
        floor_m: floor as f64,
        settle,
        simulated_frames: out.len() - start,
        foot_slip_max_m: slip,
        tracking_rms_deg: (sq / count.max(1) as f64).sqrt(),
        tracking_max_deg: worst,
        tracking_worst_joint: model.joints[worst_joint].name.clone(),
        waist_drift_m: waist_drift,
        turn,
        travel,
        pressure: checked,
        seconds: started.elapsed().as_secs_f64(),
    };
    Ok((
        Motion {
            name: format!("{} (simulated)", motion.name),
            frame_rate: motion.frame_rate,
            frames: out,
        },
        report,
        pressed,
    ))
}
