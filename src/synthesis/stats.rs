//! How balanced a motion is, as the balance filter reports it before and after: the ZMP
//! against the support polygon (the feet's whole soles, and the corners that touch), what
//! the joints and the waist gave for it, and whether the planted feet stayed put; and the
//! report that carries both with what the filter did.

use super::balance::BalanceParams;
use super::feet::{Feet, Side};
use super::flat::FlatSupport;
use super::frames::{outside_frames, FrameZmp, OutsideFrames, ThrownOut};
use super::support::Contact;
use super::zmp::zmp_smoothed;
use super::{SupportPolygon, SynthesisError};
use crate::humanoid::{Model, Motion};
use glam::DVec2;
use serde::Serialize;
use std::collections::BTreeMap;

/// What the filter did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BalanceReport {
    pub motion: String,
    pub margin_m: f64,
    pub passes: usize,
    pub seconds: f64,
    /// The input's figures, on the support polygon of its own feet.
    pub before: BalanceStats,
    /// The output's, on the robot's support polygon (the flat soles where feet were laid
    /// flat).
    pub after: BalanceStats,
    /// Where feet were laid flat for the robot.
    pub flat_support: FlatSupport,
    /// Where still feet hovering over the floor were set down on it (see
    /// [`super::setdown`]).
    pub set_down: super::setdown::SetDown,
    /// With leg tasks: the supports, the floor, and how the waist and feet changed.
    pub leg_tasks: Option<super::legtask::LegTasks>,
    /// With leg tasks: how balanced the plan itself is (the legs solved for the flat
    /// supports, before any pass), against the limit every pass is held to. A plan whose
    /// worst frame is past the limit is why leg tasks can return the input.
    pub leg_task_plan: Option<PlanZmp>,
    /// Knees and hands on the floor, and in how many frames: their points are part of
    /// those frames' support polygons (see [`super::kneel`]).
    pub other_supports: BTreeMap<String, usize>,
    /// True when no pass kept every frame's excursion within the input's worst (with feet
    /// laid flat: its worst on the sole corners that touch), so the input is returned as
    /// it was.
    pub returned_input: bool,
    /// The step was shortened only where a pass went wrong (`--local-steps`).
    pub local_steps: bool,
    /// A foot rolling over a corner was counted as touching (`--rolling-contacts`; never
    /// with leg tasks).
    pub rolling_contacts: bool,
    /// With local steps: how far the answer's passes bent a planted leg's knee before they
    /// placed its foot again where the solver had missed it (radians; see
    /// [`super::feet::UNBEND_KNEE`]); none where the answer placed its legs as the one-step
    /// filter does.
    pub knee_bent_first_rad: Option<f32>,
    /// With local steps: whether the answer's passes raised or lowered the waist where a
    /// planted leg missed its foot (see `Legs::lift` in [`super::balance`]).
    pub waist_height_to_reach: bool,
    /// Supported frames the input had inside and the output has outside, and how far.
    pub thrown_out: ThrownOut,
    /// With local steps: the frames the passes left outside, tried alone (see
    /// [`super::polish`]).
    pub polish: super::polish::Polish,
    /// The capture's still feet near the floor, and how many the contact height leaves in
    /// the air (see [`super::still`]).
    pub still_feet: super::still::StillFeet,
    /// The feet's contacts the filter judged (for the frame table; see [`super::frames`]).
    #[serde(skip)]
    pub contacts: Vec<Contact>,
}

/// The leg-task plan's ZMP on the robot's support, before any pass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanZmp {
    pub zmp_inside_fraction: f64,
    pub worst_outside_m: f64,
    /// The worst excursion a pass may have to be kept: the input's (metres).
    pub limit_m: f64,
}

/// How balanced a motion is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BalanceStats {
    pub frames: usize,
    /// Frames with at least one foot on the floor.
    pub supported_frames: usize,
    /// Frames with nothing on the floor by the contact test whose vertical ground reaction
    /// is still over [`super::frames::LIGHT_LOAD`] of the body's weight: the floor carries
    /// the body there (a foot pivoting or sliding, on its toes), so the fraction inside,
    /// counted over the supported frames, leaves out frames a robot must stand in. In
    /// flight it is near zero; within the ZMP smoothing's reach of a landing it is between.
    pub unsupported_loaded: usize,
    /// Of the supported frames, the fraction whose ZMP is inside the support polygon.
    pub zmp_inside_fraction: f64,
    /// The supported frames outside, by where they are (see [`super::frames`]).
    pub outside: OutsideFrames,
    /// Of the supported frames, the fraction inside with the margin.
    pub zmp_inside_margin_fraction: f64,
    /// The largest distance of the ZMP outside the polygon (metres; 0 when always inside).
    pub worst_outside_m: f64,
    /// The same two against the soles' corners that touch the floor, not the whole soles of
    /// the feet in contact: a heel or a toe raised is not support (see [`super::touch`]).
    pub zmp_inside_touching_fraction: f64,
    pub worst_outside_touching_m: f64,
    /// Change of each joint against the input (degrees).
    pub joint_change: BTreeMap<String, JointChange>,
    /// RMS and maximum change over all joints and frames (degrees).
    pub rms_change_deg: f64,
    pub max_change_deg: f64,
    /// Horizontal waist shift against the input (metres).
    pub waist_shift_rms_m: f64,
    pub waist_shift_max_m: f64,
    /// Largest distance of a planted foot's sole centre from where the input has it (metres).
    pub foot_slip_max_m: f64,
    /// Each frame's ZMP and its distance outside the polygon (the frame table's columns).
    #[serde(skip)]
    pub per_frame: Vec<FrameZmp>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointChange {
    pub rms_deg: f64,
    pub max_deg: f64,
}

/// A waist this close to the filter's largest shift counts as at its limit (metres): the
/// shift is scaled down to the limit, so in float it lands within a hair of it.
const WAIST_LIMIT_SLACK_M: f64 = 0.001;

/// Measures `motion` against `input` (the same motion before filtering); planted feet are
/// measured against `targets`, where the filter was to keep them.
pub fn stats(
    model: &Model,
    input: &Motion,
    motion: &Motion,
    polygons: &[Option<SupportPolygon>],
    touching: &[Contact],
    targets: &[[glam::Affine3A; 2]],
    p: &BalanceParams,
) -> Result<BalanceStats, SynthesisError> {
    let margin = p.margin;
    let track = zmp_smoothed(model, motion, p.zmp_smoothing_s)?;
    let (mut supported, mut inside, mut inside_margin, mut worst) =
        (0usize, 0usize, 0usize, 0.0f64);
    let mut unsupported_loaded = 0usize;
    let mut per_frame = Vec::with_capacity(motion.len());
    for (f, poly) in track.frames.iter().zip(polygons) {
        let zmp = DVec2::new(f.zmp.x, f.zmp.y);
        let d = poly.as_ref().map(|q| q.signed_distance(zmp));
        per_frame.push(FrameZmp {
            zmp,
            load: f.load,
            outside_m: d,
            over_a_foot_called_in_the_air: false,
        });
        let Some(d) = d else {
            unsupported_loaded += usize::from(f.load > super::frames::LIGHT_LOAD);
            continue;
        };
        supported += 1;
        if d <= 0.0 {
            inside += 1;
        }
        if d <= -margin {
            inside_margin += 1;
        }
        worst = worst.max(d);
    }
    let (touch_inside, touch_worst) = super::touch::inside_touching(
        model,
        motion,
        touching,
        &polygons.iter().map(Option::is_some).collect::<Vec<_>>(),
        &track
            .frames
            .iter()
            .map(|f| f.zmp.truncate())
            .collect::<Vec<_>>(),
        p.contact_speed,
    )?;
    let feet = Feet::new(model)?;
    let mut joint_change = BTreeMap::new();
    let n = motion.len().max(1) as f64;
    let (mut all_sq, mut all_max) = (0.0f64, 0.0f64);
    for (j, joint) in model.joints.iter().enumerate() {
        let (mut sq, mut mx) = (0.0f64, 0.0f64);
        for (a, b) in input.frames.iter().zip(&motion.frames) {
            let d = ((b.angles[j] - a.angles[j]) as f64).to_degrees().abs();
            sq += d * d;
            mx = mx.max(d);
        }
        all_sq += sq;
        all_max = all_max.max(mx);
        joint_change.insert(
            joint.name.clone(),
            JointChange {
                rms_deg: (sq / n).sqrt(),
                max_deg: mx,
            },
        );
    }
    let (mut shift_sq, mut shift_max, mut slip) = (0.0f64, 0.0f64, 0.0f64);
    let mut outside = outside_frames(&per_frame, touching, motion.frame_rate as f64);
    let over = super::unseen::over_feet_called_in_the_air(
        model,
        motion,
        &per_frame,
        polygons,
        touching,
        p.contact_height,
    )?;
    outside.over_a_foot_called_in_the_air = over.iter().filter(|&&o| o).count();
    for (z, o) in per_frame.iter_mut().zip(over) {
        z.over_a_foot_called_in_the_air = o;
    }
    for (((f, (a, b)), c), t) in input
        .frames
        .iter()
        .zip(&motion.frames)
        .enumerate()
        .zip(touching)
        .zip(targets)
    {
        let d = (b.root_position - a.root_position).truncate().length() as f64;
        shift_sq += d * d;
        shift_max = shift_max.max(d);
        let out = per_frame
            .get(f)
            .is_some_and(|z| z.outside_m.is_some_and(|d| d > 0.0));
        outside.waist_at_its_limit += usize::from(out && d >= p.max_shift - WAIST_LIMIT_SLACK_M);
        let planted: Vec<Side> = [(Side::Left, c.left), (Side::Right, c.right)]
            .iter()
            .filter(|x| x.1)
            .map(|x| x.0)
            .collect();
        if !planted.is_empty() {
            let tb = model.fk(b)?;
            for side in planted {
                let i = side.index();
                let d = (t[i].transform_point3(feet.sole[i]) - feet.sole_centre(&tb, side)).length()
                    as f64;
                slip = slip.max(d);
            }
        }
    }
    Ok(BalanceStats {
        frames: motion.len(),
        supported_frames: supported,
        unsupported_loaded,
        zmp_inside_fraction: inside as f64 / supported.max(1) as f64,
        outside,
        zmp_inside_margin_fraction: inside_margin as f64 / supported.max(1) as f64,
        worst_outside_m: worst.max(0.0),
        zmp_inside_touching_fraction: touch_inside,
        worst_outside_touching_m: touch_worst,
        joint_change,
        rms_change_deg: (all_sq / (n * model.joints.len().max(1) as f64)).sqrt(),
        max_change_deg: all_max,
        waist_shift_rms_m: (shift_sq / n).sqrt(),
        waist_shift_max_m: shift_max,
        foot_slip_max_m: slip,
        per_frame,
    })
}

/// A motion's figures as the filter would measure it before changing it (its own feet, its
/// own support), with the contacts it judged: what `balance --physics` reports per frame
/// when it hands the input over unchanged.
pub fn unfiltered(
    model: &Model,
    motion: &Motion,
    p: &BalanceParams,
) -> Result<(BalanceStats, Vec<Contact>), SynthesisError> {
    let contacts = super::balance::filter_contacts(model, motion, p)?;
    let polygons = super::balance::support_polygons(model, motion, &contacts, p)?;
    let targets = Feet::new(model)?.poses(model, motion)?;
    let s = stats(model, motion, motion, &polygons, &contacts, &targets, p)?;
    Ok((s, contacts))
}
