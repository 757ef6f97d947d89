//! Where the floor pushed the simulated robot, as a force plate under it would measure:
//! the centre of pressure and each foot's share of the vertical force, read from the contact
//! solver. odori's ZMP (computed from a motion's links) and its contact test (a foot low and
//! slow is on the floor) are estimates; on a robot that stands in the physics, the centre of
//! pressure is the ZMP, and the feet that carry force are the support. Checking the two
//! against rapier on real motions is evidence from an engine that does not share their code.

use super::world::FloorPush;
use super::SimulationError;
use crate::humanoid::{Model, Motion, Pose};
use crate::synthesis::balance::{filter_contacts, BalanceParams};
use crate::synthesis::feet::{Feet, Side};
use crate::synthesis::support::{feet_corners, support_polygon, Contact};
use crate::synthesis::zmp::{zmp_smoothed, G};
use glam::DVec2;
use serde::Serialize;

/// What the floor pushed in every frame (the leading frames before the start push nothing),
/// and the comparison of each frame from the start.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Pressed {
    pub frames: Vec<FramePressure>,
    pub checked: Vec<CheckedFrame>,
}

/// A foot carrying less than this share of the body's weight is not support (body weights).
pub const BEARS: f64 = 0.05;

/// How far outside a polygon of sole corners the centre of pressure may be and still be on
/// it (metres): the solver's contact points lie up to half a millimetre outside the sole's
/// box (measured: a robot tipping over a sole edge, CMU 131_01, 0.48 mm at most), and a
/// robot rolling over an edge has its centre of pressure on the edge.
pub const ON_EDGE_M: f64 = 1e-3;

/// What the floor pushed in one frame, averaged over the physics steps around it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FramePressure {
    /// The vertical force, body weights.
    pub load: f64,
    /// Where it acts (metres, the world's x and y); none where nothing touches.
    pub cop: Option<DVec2>,
    /// The feet's and every other link's shares, body weights.
    pub left: f64,
    pub right: f64,
    pub other: f64,
}

impl FramePressure {
    /// The mean of the steps' pushes, in body weights of `mass` kg.
    pub fn of(steps: &[FloorPush], feet: &Feet, mass: f64) -> FramePressure {
        if steps.is_empty() {
            return FramePressure::default();
        }
        let weight = mass * G * steps.len() as f64;
        let (mut total, mut moment) = (0.0, DVec2::ZERO);
        let (mut left, mut right) = (0.0, 0.0);
        for s in steps {
            total += s.per_link.iter().sum::<f64>();
            moment += s.moment;
            left += s.per_link.get(feet.link[0]).copied().unwrap_or(0.0);
            right += s.per_link.get(feet.link[1]).copied().unwrap_or(0.0);
        }
        FramePressure {
            load: total / weight,
            cop: (total > 0.0).then(|| moment / total),
            left: left / weight,
            right: right / weight,
            other: (total - left - right) / weight,
        }
    }

    /// The feet carrying at least [`BEARS`].
    pub fn bearing(&self) -> Contact {
        Contact {
            left: self.left >= BEARS,
            right: self.right >= BEARS,
        }
    }
}

/// odori's estimates on the simulated motion against the physics.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct PressureCheck {
    /// Frames judged: simulated, up to a fall, carrying over half the body's weight, and
    /// with the feet alone touching.
    pub frames: usize,
    /// The ZMP odori computes from the simulated links, unsmoothed, against the centre of
    /// pressure (mm): the ZMP's own error.
    pub zmp_error_median_mm: f64,
    pub zmp_error_p95_mm: f64,
    /// The same with the balance filter's smoothing (`zmp_smoothing_s`): what the filter
    /// judges a robot's motion by.
    pub smoothed_zmp_error_median_mm: f64,
    pub smoothed_zmp_error_p95_mm: f64,
    /// The contact test as the default filter and the simulation judge (a foot low and its
    /// sole centre slow), and with `--rolling-contacts` (or its lowest corner slow).
    pub centre_rule: RuleCheck,
    pub rolling_rule: RuleCheck,
    /// The centre of pressure inside the polygon of the feet that bear (a check of the
    /// reading itself: the floor cannot push outside what touches it).
    pub cop_inside_bearing_polygon: usize,
    /// Frames where the feet bear.
    pub bearing_supported: usize,
}

/// One contact rule against the feet that bear weight, over the judged frames.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct RuleCheck {
    /// Foot-frames where the rule and the physics agree on whether the foot is support, of
    /// `2 × frames`.
    pub agree: usize,
    /// Foot-frames the physics has carrying weight that the rule calls in the air.
    pub bearing_called_in_the_air: usize,
    /// …and called on the floor while carrying less than [`BEARS`].
    pub called_on_the_floor_unloaded: usize,
    /// Frames the rule calls supported, and of them those with the centre of pressure
    /// inside the polygon of the feet it calls on the floor (within [`ON_EDGE_M`]): what
    /// the ZMP target measures, on what a robot did.
    pub supported: usize,
    pub cop_inside: usize,
}

impl RuleCheck {
    fn add(&mut self, rule: Contact, bears: Contact, inside: impl Fn(Contact) -> bool) {
        for side in [Side::Left, Side::Right] {
            match (rule.on(side), bears.on(side)) {
                (a, b) if a == b => self.agree += 1,
                (false, true) => self.bearing_called_in_the_air += 1,
                _ => self.called_on_the_floor_unloaded += 1,
            }
        }
        if rule.left || rule.right {
            self.supported += 1;
            self.cop_inside += usize::from(inside(rule));
        }
    }
}

/// One frame of the comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckedFrame {
    pub frame: usize,
    /// odori's ZMP of the simulated links, unsmoothed and with the filter's smoothing.
    pub zmp: DVec2,
    pub smoothed_zmp: DVec2,
    /// The feet the contact test calls on the floor, by the centre's rule and rolling.
    pub test: Contact,
    pub rolling: Contact,
    /// How far the centre of pressure is outside the test's polygon and the bearing feet's
    /// (metres, negative inside; none where no foot is in it).
    pub outside_test: Option<f64>,
    pub outside_bearing: Option<f64>,
    /// Judged: loaded over half the body's weight, on the feet alone.
    pub judged: bool,
}

/// Compares, frame by frame from `first`, up to `last` (the fall's frame or the end).
pub fn check(
    model: &Model,
    simulated: &Motion,
    pressure: &[FramePressure],
    first: usize,
    last: usize,
) -> Result<(PressureCheck, Vec<CheckedFrame>), SimulationError> {
    let params = BalanceParams::default();
    let zmp = zmp_smoothed(model, simulated, params.zmp_smoothing_s)?;
    let exact = zmp_smoothed(model, simulated, 0.0)?;
    let contacts = filter_contacts(model, simulated, &params)?;
    let rolling = BalanceParams {
        rolling_contacts: true,
        ..params
    };
    let rolls = filter_contacts(model, simulated, &rolling)?;
    let mut c = PressureCheck::default();
    let (mut errors, mut smoothed) = (Vec::new(), Vec::new());
    let mut rows = Vec::new();
    for f in first..=last.min(simulated.len().saturating_sub(1)) {
        let (Some(p), Some(z), Some(e)) = (pressure.get(f), zmp.frames.get(f), exact.frames.get(f))
        else {
            break;
        };
        let t = model.fk(&simulated.frames[f])?;
        let (left, right) = feet_corners(model, &t)?;
        let (test, bears) = (contacts[f], p.bearing());
        let outside = |k: Contact| {
            let cop = p.cop?;
            (k.left || k.right).then(|| support_polygon(k, &left, &right).signed_distance(cop))
        };
        let judged = p.cop.is_some() && p.load >= 0.5 && p.other <= BEARS;
        rows.push(CheckedFrame {
            frame: f,
            zmp: e.zmp.truncate(),
            smoothed_zmp: z.zmp.truncate(),
            test,
            rolling: rolls[f],
            outside_test: outside(test),
            outside_bearing: outside(bears),
            judged,
        });
        let Some(cop) = p.cop.filter(|_| judged) else {
            continue;
        };
        c.frames += 1;
        errors.push((e.zmp.truncate() - cop).length() * 1e3);
        smoothed.push((z.zmp.truncate() - cop).length() * 1e3);
        let inside = |k: Contact| outside(k).is_some_and(|d| d <= ON_EDGE_M);
        c.centre_rule.add(test, bears, inside);
        c.rolling_rule.add(rolls[f], bears, inside);
        if bears.left || bears.right {
            c.bearing_supported += 1;
            c.cop_inside_bearing_polygon += usize::from(inside(bears));
        }
    }
    let at = |v: &mut Vec<f64>, q: f64| {
        v.sort_by(f64::total_cmp);
        v.get(((v.len() as f64 - 1.0) * q).round() as usize)
            .copied()
            .unwrap_or(0.0)
    };
    c.zmp_error_median_mm = at(&mut errors, 0.5);
    c.zmp_error_p95_mm = at(&mut errors, 0.95);
    c.smoothed_zmp_error_median_mm = at(&mut smoothed, 0.5);
    c.smoothed_zmp_error_p95_mm = at(&mut smoothed, 0.95);
    Ok((c, rows))
}

/// Where the floor pushed in each frame of what the robot did (`out`, the frames from
/// `judged.0` to `judged.1` simulated with `pushes`), and odori's estimates checked against it.
pub(super) fn measure(
    model: &Model,
    motion: &Motion,
    out: &[Pose],
    pushes: &[Vec<FloorPush>],
    judged: (usize, usize),
    floor: f32,
    feet: &Feet,
) -> Result<(Option<PressureCheck>, Pressed), SimulationError> {
    let (start, last) = judged;
    // A frame's pose ends one frame's steps and begins the next's: both are around it.
    let mass: f64 = model.links.iter().map(|l| l.mass as f64).sum();
    let mut pressed = vec![FramePressure::default(); start];
    for k in 0..pushes.len() {
        let around: Vec<FloorPush> = pushes[k..(k + 2).min(pushes.len())].concat();
        pressed.push(FramePressure::of(&around, feet, mass));
    }
    // The contact test judges heights above z = 0: the robot's, on its floor, shifted there.
    let mut on_zero = out.to_vec();
    for q in &mut on_zero {
        q.root_position.z -= floor;
    }
    let on_zero = Motion {
        name: motion.name.clone(),
        frame_rate: motion.frame_rate,
        frames: on_zero,
    };
    let (checked, rows) = check(model, &on_zero, &pressed, start, last)?;
    Ok((
        Some(checked),
        Pressed {
            frames: pressed,
            checked: rows,
        },
    ))
}
