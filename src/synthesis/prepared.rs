//! What every aim of the balance filter shares, computed once per motion: the input's
//! contacts, feet and support, and the robot's — its feet laid flat or re-planned as leg
//! tasks where asked, with the legs solved for them. The aims (see [`super::balance`]) then
//! differ only in how far inside the polygon they push the ZMP.

use super::balance::{filter_contacts, BalanceParams};
use super::feet::Feet;
use super::flat::{lay_flat, FlatSupport};
use super::support::{target_polygons, Contact};
use super::waist::Reach;
use super::{SupportPolygon, SynthesisError};
use crate::humanoid::{Model, Motion};
use std::collections::BTreeMap;

/// What every aim of the filter shares: the input's contacts, feet and support, and the
/// robot's (its feet laid flat where asked), computed once.
pub(super) struct Prepared {
    /// The contact test's contacts on the input, which its own figures are measured with.
    pub(super) input_touching: Vec<Contact>,
    /// The feet the filter keeps planted: the test's, and any set down (see
    /// [`super::setdown`]).
    pub(super) touching: Vec<Contact>,
    pub(super) feet: Feet,
    pub(super) reach: Reach,
    pub(super) input_feet: Vec<[glam::Affine3A; 2]>,
    /// The input's own support, from the feet it already has.
    pub(super) human: Vec<Option<SupportPolygon>>,
    pub(super) other_supports: BTreeMap<String, usize>,
    pub(super) foot_targets: Vec<[glam::Affine3A; 2]>,
    pub(super) flat: FlatSupport,
    /// The robot's support: its soles where the targets put them.
    pub(super) polygons: Vec<Option<SupportPolygon>>,
    /// With leg tasks: the input with its legs solved for the planned feet, which the
    /// passes start from.
    pub(super) base: Option<Motion>,
    /// Per frame, how far the base's planted feet are from their targets (metres): where
    /// the legs cannot lay a foot flat (an ankle at its limit in a deep kneel), a pass is
    /// held to that, not to reaching it.
    pub(super) reached: Vec<f32>,
    pub(super) tasks: Option<super::legtask::LegTasks>,
    /// Where still feet were set down on the floor.
    pub(super) set_down: super::setdown::SetDown,
}

/// How far a planted foot may miss its target in a pass (metres): 2 mm, or a millimetre
/// past what the base itself reached (`reached`, that frame's).
pub(super) fn planted_miss(reached: f32) -> f32 {
    0.002f32.max(reached + 0.001)
}

impl Prepared {
    pub(super) fn new(
        model: &Model,
        input: &Motion,
        p: &BalanceParams,
    ) -> Result<Prepared, SynthesisError> {
        // From the input, which the filter keeps the planted feet of.
        let input_touching = filter_contacts(model, input, p)?;
        let feet = Feet::new(model)?;
        let reach = Reach::new(model, &feet)?;
        let input_feet = feet.poses(model, input)?;
        let mut human = target_polygons(&feet, &input_feet, &input_touching);
        // Knees and hands on the floor support too (the input's; the filter keeps them
        // there only as nearly as the waist's shift lets it).
        let (extra, other_supports) = super::kneel::other_supports(model, input, p.contact_speed)?;
        super::kneel::add_supports(&mut human, &extra);
        // With local steps, a still foot hovering where the dancer's ZMP leans on it is set
        // down first, and a foot landing or lifting off where it leans on it is put down
        // sooner or lifted later (see [`super::landing`]); the filter works on that motion
        // with its own contacts (not with leg tasks, which plan every support on their own
        // floor).
        let mut set_down = super::setdown::SetDown::default();
        let mut lowered = None;
        if p.local_steps && !p.leg_tasks {
            let zmp = super::zmp::zmp_smoothed(model, input, p.zmp_smoothing_s)?;
            let zmp: Vec<(glam::DVec2, f64)> = zmp
                .frames
                .iter()
                .map(|z| (z.zmp.truncate(), z.load))
                .collect();
            let judged = super::setdown::Judged {
                touching: &input_touching,
                polygons: &human,
                zmp: &zmp,
                contact_height: p.contact_height,
                contact_speed: p.contact_speed,
            };
            let scene = super::setdown::Scene {
                model,
                feet: &feet,
                reach: &reach,
                input,
                original: &input_feet,
                judged: &judged,
            };
            (lowered, set_down) = super::setdown::set_down(scene)?;
        }
        let from = lowered.as_ref().unwrap_or(input);
        let (touching, mut foot_targets) = match &lowered {
            Some(m) => (filter_contacts(model, m, p)?, feet.poses(model, m)?),
            None => (input_touching.clone(), input_feet.clone()),
        };
        let mut tasks = None;
        let flat = if p.leg_tasks {
            let (flat, t) =
                super::legtask::plan(&feet, &mut foot_targets, &touching, input.frame_rate);
            tasks = Some(t);
            flat
        } else if p.flat_feet {
            lay_flat(&feet, &mut foot_targets, &touching, input.frame_rate)
        } else {
            FlatSupport::default()
        };
        let mut polygons = target_polygons(&feet, &foot_targets, &touching);
        super::kneel::add_supports(&mut polygons, &extra);
        let (base, reached) = if p.leg_tasks {
            let kneeling: Vec<bool> = extra.iter().map(|x| !x.is_empty()).collect();
            let (m, e) = super::legtask::solve_legs(
                model,
                &feet,
                from,
                &foot_targets,
                &touching,
                &kneeling,
                tasks.as_ref().map_or(0.0, |t| t.floor_m as f32),
            )?;
            if let Some(t) = tasks.as_mut() {
                for (a, b) in m.frames.iter().zip(&input.frames) {
                    let dz = (a.root_position.z - b.root_position.z) as f64;
                    t.waist_rise_max_m = t.waist_rise_max_m.max(dz);
                    t.waist_drop_max_m = t.waist_drop_max_m.max(-dz);
                }
                t.planted_missed_frames = e
                    .iter()
                    .filter(|&&x| x > super::legtask::PLANTED_MISS_M)
                    .count();
                t.planted_miss_max_m = e.iter().copied().fold(0.0f32, f32::max) as f64;
            }
            (Some(m), e)
        } else {
            (lowered, vec![0.0; input.len()])
        };
        Ok(Prepared {
            input_touching,
            touching,
            feet,
            reach,
            input_feet,
            human,
            other_supports,
            foot_targets,
            flat,
            polygons,
            base,
            reached,
            tasks,
            set_down,
        })
    }
}
