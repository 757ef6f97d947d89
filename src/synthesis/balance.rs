//! The balance filter (SPEC §4): change a motion so its ZMP stays inside the support polygon
//! by a margin, mainly by moving the waist horizontally — the approach humanoid tools take
//! (Nishiwaki-style ZMP compensation, as in Choreonoid's balancer) — while the feet stay
//! exactly where the dance put them and every joint stays in its limits.
//!
//! Each pass computes the multi-body ZMP, the correction Δp that would bring every
//! supported frame's ZMP inside the shrunk polygon, and the waist shift Δx whose effect on
//! the ZMP is that correction under the cart-table relation `Δp = Δx − (z_c/g) Δẍ`: a
//! tridiagonal system over the frames, solved exactly. The legs are then solved again so
//! the feet keep their poses, and the next pass measures what the full body really did.
//! Frames with no foot on the floor (a hop's flight) have no support polygon: they ask for
//! no correction and are counted separately.

use super::feet::Side;
use super::flat::FlatSupport;
pub use super::params::{BalanceParams, ZMP_SMOOTHING_S};
use super::prepared::Prepared;
pub use super::stats::{stats, BalanceReport, BalanceStats, JointChange};
use super::support::{
    contacts_with, feet_corners, steady_contacts, steady_contacts_left_to_right, support_polygon,
    Contact,
};
use super::waist::solve_compensation;
use super::zmp::{zmp_smoothed, G};
use super::{SupportPolygon, SynthesisError};
use crate::humanoid::{Model, Motion};
use glam::{DVec2, Vec3};

/// Over-relaxation of each pass's waist correction: the legs and arms carry part of the
/// mass the waist shift does not move, so a pass achieves less than it asks for.
const GAIN: f64 = 1.6;

/// The feet's contacts as the filter judges them (see [`steady_contacts`]; without local
/// steps, as the proofs were searched, [`steady_contacts_left_to_right`]).
pub fn filter_contacts(
    model: &Model,
    motion: &Motion,
    p: &BalanceParams,
) -> Result<Vec<Contact>, SynthesisError> {
    let raw = contacts_with(model, motion, p.contact_height, p.contact_speed, p.rolls())?;
    let steady = if p.local_steps {
        steady_contacts
    } else {
        steady_contacts_left_to_right
    };
    Ok(steady(&raw, motion.frame_rate, p.contact_min_s))
}

/// Per frame: the support polygon of the feet `contacts` says touch and of the knees and
/// hands on the floor (as the filter judges them with `p`), or none.
pub fn support_polygons(
    model: &Model,
    motion: &Motion,
    contacts: &[Contact],
    p: &BalanceParams,
) -> Result<Vec<Option<SupportPolygon>>, SynthesisError> {
    let mut polygons = motion
        .frames
        .iter()
        .zip(contacts.iter().copied())
        .map(|(pose, c)| {
            if !c.left && !c.right {
                return Ok(None);
            }
            let (l, r) = feet_corners(model, &model.fk(pose)?)?;
            Ok(Some(support_polygon(c, &l, &r)))
        })
        .collect::<Result<Vec<_>, SynthesisError>>()?;
    let (extra, _) = super::kneel::other_supports(model, motion, p.contact_speed)?;
    super::kneel::add_supports(&mut polygons, &extra);
    Ok(polygons)
}

/// The balanced motion and what changed. The filter aims the ZMP `p.margin` inside the
/// polygon; where that leaves supported frames outside, it aims again at twice and at half
/// the margin, with local steps also at four times (up to [`MAX_AIM_M`]) and every aim
/// twice, with a missed planted leg placed again from a bent knee and without (see
/// [`super::feet::UNBEND_KNEE`]); it keeps the answer with the most frames inside, then the
/// smallest worst excursion, then the smallest joint change (`margin_m` and
/// `knee_bent_first_rad` in the report say which won); with local steps the frames that
/// answer leaves outside are then tried alone ([`super::polish`]). The aim is a means, not the goal:
/// how far a pass overshoots depends on the motion (the treadmill gait: 98.84 % at 1 cm,
/// 99.25 % at 0.5 cm; the composed dance of BENCHMARKS.md: 94.2 % at 1 cm, 99.7 % at 2 cm).
pub fn balance(
    model: &Model,
    input: &Motion,
    p: &BalanceParams,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Motion, BalanceReport), SynthesisError> {
    if input.is_empty() {
        return Err(SynthesisError::EmptyMotion);
    }
    let started = std::time::Instant::now();
    let prep = Prepared::new(model, input, p)?;
    // With local steps each aim runs with a planted leg the solver misses placed again
    // from a bent knee, and as before (see [`super::feet::UNBEND_KNEE`]); and, last (an
    // answer as good as an earlier one does not replace it), from a bent knee with the
    // waist raised or lowered where that leg misses (see [`Legs::lift`]).
    let bent = Some(super::feet::UNBEND_KNEE);
    let runs: &[(Option<f32>, bool)] = if !p.local_steps {
        &[(None, false)]
    } else if p.leg_tasks {
        &[(bent, false), (None, false)]
    } else {
        &[(bent, false), (None, false), (bent, true)]
    };
    let legs: Vec<Legs> = runs
        .iter()
        .map(|&(bend, lift)| Legs { bend, lift })
        .collect();
    let run = |margin: f64, legs: Legs| {
        let q = BalanceParams { margin, ..*p };
        balance_aiming(model, input, &prep, &q, legs, progress)
    };
    let mut best = run(p.margin, legs[0])?;
    if best.1.after.zmp_inside_fraction < 1.0 {
        // The other aims are independent: run side by side. With local steps also at four
        // times the margin (see [`WIDEST_AIM_WITH_LOCAL_STEPS`]).
        let mut times = vec![1.0, 2.0, 0.5];
        if p.local_steps {
            times.push(WIDEST_AIM_WITH_LOCAL_STEPS);
        }
        let others: Vec<(f64, Legs)> = legs
            .iter()
            .flat_map(|&b| times.iter().map(move |&k| (k, b)))
            .skip(1)
            .map(|(k, b)| (k * p.margin, b))
            .filter(|&(m, _)| m > 1e-4 && m <= MAX_AIM_M)
            .collect();
        use rayon::prelude::*;
        let others: Vec<_> = others
            .par_iter()
            .map(|&(m, b)| run(m, b))
            .collect::<Result<_, _>>()?;
        let key = |s: &BalanceStats| (-s.zmp_inside_fraction, s.worst_outside_m, s.rms_change_deg);
        for other in others {
            if key(&other.1.after).partial_cmp(&key(&best.1.after))
                == Some(std::cmp::Ordering::Less)
            {
                best = other;
            }
        }
    }
    if p.local_steps && !p.leg_tasks && !prep.flat.any() && !best.1.returned_input {
        super::polish::last_step(model, input, &prep, p, &mut best)?;
    }
    best.1.still_feet = super::still::still_feet(model, input, p.contact_height)?;
    best.1.seconds = started.elapsed().as_secs_f64();
    Ok(best)
}

/// With `local_steps` the filter also aims at this many times the margin (within
/// [`MAX_AIM_M`]). Aiming 4 cm inside where 1 cm was asked, CMU 135_02 (held out) keeps
/// 99.32 % of its frames inside against 98.81 % at the best of the other three aims, and six
/// other files gain 0.7–3 points (BENCHMARKS.md). Only with local steps: the one-step
/// filters are what `--physics` judges and the proofs were searched from, and with this aim
/// five of their hand-overs would change; local steps are where the filter improves until
/// those proofs are searched again.
pub const WIDEST_AIM_WITH_LOCAL_STEPS: f64 = 4.0;

/// The largest margin the filter aims at when it tries again (metres).
pub const MAX_AIM_M: f64 = 0.05;

/// How a run places the planted legs the solver misses.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Legs {
    /// Placed again from the knee bent this much more (radians).
    bend: Option<f32>,
    /// The waist raised or lowered where a planted leg still misses its foot at a pass's
    /// whole step (see [`super::heights::to_reach`]).
    lift: bool,
}

/// One run of the filter, aiming `p.margin` inside; a planted leg the solver misses is
/// placed again as `legs` says.
fn balance_aiming(
    model: &Model,
    input: &Motion,
    prep: &Prepared,
    p: &BalanceParams,
    legs: Legs,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Motion, BalanceReport), SynthesisError> {
    let started = std::time::Instant::now();
    let bend = legs.bend;
    let Prepared {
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
    } = prep;
    let base = base.as_ref().unwrap_or(input);
    let shrunk: Vec<Option<SupportPolygon>> = polygons
        .iter()
        .map(|q| {
            q.as_ref()
                .map(|q| q.shrink(p.margin).unwrap_or_else(|| q.clone()))
        })
        .collect();
    let before = stats(model, input, input, human, input_touching, input_feet, p)?;
    let dt = 1.0 / input.frame_rate as f64;
    let mut motion = base.clone();
    let mut passes = 0;
    // Where the limits stop the waist, passes can make things worse: the best motion seen
    // whose worst frame is no further outside than the input's worst is the answer. With
    // feet laid flat the input itself is not what the robot can stand in, so only passes
    // (whose legs are solved for the flat feet) count.
    // With feet laid flat, a foot its leg cannot lay flat (an ankle at its limit) still
    // stands on an edge: the worst frame is also taken on the corners that really touch,
    // so the report's "what touches" never exceeds the input's either (the pirouette's
    // leg tasks were kept 417 mm out against the input's 413, mac_walk1's 424 against 410).
    let supported_mask: Vec<bool> = polygons.iter().map(Option::is_some).collect();
    let score = |motion: &Motion, track: &super::ZmpTrack| -> Result<_, SynthesisError> {
        let (inside, mut worst, out) = super::polish::score(track, polygons);
        if flat.any() {
            let zmp: Vec<DVec2> = track.frames.iter().map(|f| f.zmp.truncate()).collect();
            let (_, touching_worst) = super::touch::inside_touching(
                model,
                motion,
                touching,
                &supported_mask,
                &zmp,
                p.contact_speed,
            )?;
            worst = worst.max(touching_worst);
        }
        Ok((inside, worst, out))
    };
    // The worst frame is measured against what the input asks of a robot: on the whole
    // soles, or — with feet laid flat, where the input's own tilted soles are what the
    // robot cannot stand on — on the sole corners of the input that touch the floor. Held
    // to the whole soles' worst, laying test_mocapbank's 5–7° tilted feet flat could never
    // be kept (one kneeling frame 56 mm out), and its robot fell at 0.6 s for it.
    let limit = if flat.any() {
        before.worst_outside_touching_m.max(before.worst_outside_m)
    } else {
        before.worst_outside_m
    } + 1e-9;
    let mut best: Option<(usize, f64, Motion, Vec<f64>)> = None;
    let mut stale = 0;
    let supported = polygons.iter().filter(|q| q.is_some()).count();
    // A pass that does not improve on the best (fewer frames inside, or its worst frame past
    // the limit: the waist moved so fast that its own acceleration throws the ZMP out) is
    // undone and the step halved (everywhere, or with `local_steps` around the frames that
    // went wrong): a backtracking line search on the waist correction.
    let rate = input.frame_rate as f64;
    let mut steps = super::steps::Steps::new(motion.len(), GAIN, p.local_steps, rate);
    let mut plan = None;
    // With `legs.lift`: the frames whose planted legs missed at a pass's whole step, and
    // the waist height each was last found to need.
    use std::sync::atomic::{AtomicBool, Ordering::Relaxed};
    let missed: Vec<AtomicBool> = (0..motion.len()).map(|_| AtomicBool::new(false)).collect();
    let mut heights = vec![0.0f32; motion.len()];
    for pass in 0..=p.iterations {
        progress(pass, p.iterations);
        let mut track = zmp_smoothed(model, &motion, p.zmp_smoothing_s)?;
        let (inside, worst, out) = score(&motion, &track)?;
        if pass == 0 && p.leg_tasks {
            plan = Some(super::stats::PlanZmp {
                zmp_inside_fraction: inside as f64 / supported.max(1) as f64,
                worst_outside_m: worst,
                limit_m: limit,
            });
        }
        let counts = pass > 0 || !flat.any() || p.leg_tasks;
        let better = best
            .as_ref()
            .is_none_or(|b| inside > b.0 || (inside == b.0 && worst < b.1));
        if counts && worst <= limit && better {
            best = Some((inside, worst, motion.clone(), out));
            stale = 0;
        } else {
            stale += 1;
            if counts {
                if let Some(b) = &best {
                    let wrong = super::steps::wrong_frames(&out, &b.3, worst, limit);
                    motion = b.2.clone();
                    track = zmp_smoothed(model, &motion, p.zmp_smoothing_s)?;
                    steps.shorten(&wrong);
                } else if set_down.any() && pass > 0 {
                    // No pass kept yet, the set-down motion itself past the limit: undo to
                    // it and shorten the steps where this pass went past.
                    let wrong: Vec<bool> = out.iter().map(|&d| d > limit).collect();
                    motion = base.clone();
                    track = zmp_smoothed(model, &motion, p.zmp_smoothing_s)?;
                    steps.shorten(&wrong);
                }
            }
        }
        // Done when every supported frame is inside, or nothing improved for a while.
        if pass == p.iterations
            || stale >= 8
            || steps.longest() < super::steps::SHORTEST
            || best.as_ref().is_some_and(|b| b.0 == supported)
        {
            break;
        }
        let mut need = false;
        let (mut dx, mut dy) = (vec![0.0; motion.len()], vec![0.0; motion.len()]);
        for (f, poly) in shrunk.iter().enumerate() {
            let Some(poly) = poly else { continue };
            let z = DVec2::new(track.frames[f].zmp.x, track.frames[f].zmp.y);
            let target = poly.closest_point(z);
            let d = target - z;
            if d.length() > 1e-4 {
                need = true;
            }
            dx[f] = d.x;
            dy[f] = d.y;
        }
        // With flat feet the legs must be solved for them at least once.
        if !need && counts {
            break;
        }
        passes += 1;
        let k: Vec<f64> = track
            .frames
            .iter()
            .map(|f| f.com.z.max(0.1) / (G * dt * dt))
            .collect();
        let (sx, sy) = (solve_compensation(&k, &dx), solve_compensation(&k, &dy));
        // The shifted waists, then how far each must come down for planted legs that would
        // otherwise over-stretch — spread smoothly over time so it adds no jerk of its own.
        let shifted: Vec<Vec3> = (0..motion.len())
            .map(|f| {
                let current = motion.frames[f].root_position;
                let mut shift = (current - base.frames[f].root_position)
                    .truncate()
                    .as_dvec2()
                    + DVec2::new(sx[f], sy[f]) * steps.at(f);
                if shift.length() > p.max_shift {
                    shift *= p.max_shift / shift.length();
                }
                let at = base.frames[f].root_position;
                Vec3::new(at.x + shift.x as f32, at.y + shift.y as f32, at.z)
            })
            .collect();
        let need: Vec<f32> = (0..motion.len())
            .map(|f| {
                let mut pose = base.frames[f].clone();
                pose.root_position = shifted[f];
                let c = touching[f];
                [(Side::Left, c.left), (Side::Right, c.right)]
                    .iter()
                    .filter(|x| x.1)
                    .map(|x| reach.drop(&pose, x.0, &foot_targets[f][x.0.index()]))
                    .fold(0.0, f32::max)
            })
            .collect();
        let window = (0.1 * input.frame_rate).round() as usize;
        let held: Vec<glam::DVec3> = (0..need.len())
            .map(|f| {
                let lo = f.saturating_sub(window);
                let hi = (f + window + 1).min(need.len());
                glam::DVec3::new(
                    need[lo..hi].iter().copied().fold(0.0, f32::max) as f64,
                    0.0,
                    0.0,
                )
            })
            .collect();
        let drop = crate::analysis::smooth::gaussian(&held, 0.05, input.frame_rate as f64);
        // A foot on the floor stays where it is; a foot in the air moves with the waist
        // (its leg keeps its angles). `at(f, s)` tries the waist a fraction `s` of the way
        // from this pass's start to where the pass wants it.
        let wanted: Vec<Vec3> = (0..motion.len())
            .map(|f| shifted[f] - Vec3::Z * (drop[f].x as f32 * 1.02))
            .collect();
        let miss_at = |f: usize| super::prepared::planted_miss(reached[f]);
        let wanted = if legs.lift {
            let reaches = |f: usize, dz: f32| -> Result<bool, SynthesisError> {
                let (c, miss) = (touching[f], miss_at(f));
                if !(c.left || c.right) || steps.settled(f) {
                    return Ok(true);
                }
                let mut pose = motion.frames[f].clone();
                pose.root_position = wanted[f] + Vec3::Z * dz;
                let planted = [c.left, c.right];
                let targets = &foot_targets[f];
                let e = feet.place_planted_feet(model, &mut pose, planted, targets, bend, miss)?;
                Ok(e < miss)
            };
            let search: Vec<bool> = missed.iter().map(|m| m.swap(false, Relaxed)).collect();
            heights = super::heights::to_reach(&heights, &search, reaches)?;
            let lift = super::heights::spread_signed(&heights, input.frame_rate);
            wanted
                .iter()
                .zip(&lift)
                .map(|(w, l)| *w + Vec3::Z * *l)
                .collect()
        } else {
            wanted
        };
        // `carried`: with leg tasks, where the frame's legs put the feet at the start of
        // this pass (a foot in the air is carried with the waist from there).
        let at = |f: usize,
                  s: f32,
                  carried: Option<&[glam::Affine3A; 2]>|
         -> Result<Option<crate::humanoid::Pose>, SynthesisError> {
            let start = &motion.frames[f];
            let mut pose = start.clone();
            pose.root_position = start.root_position.lerp(wanted[f], s);
            let reference = pose.angles.clone();
            let c = touching[f];
            let mut worst = 0.0f32;
            if let Some(t) = tasks {
                for side in [Side::Left, Side::Right].into_iter().filter(|&s| c.on(s)) {
                    let target = foot_targets[f][side.index()];
                    let bend = bend.unwrap_or(0.0);
                    let e = super::legtask::place_planted(
                        model, feet, &mut pose, side, target, &reference, bend,
                    )?;
                    worst = worst.max(e);
                    if e > super::legtask::PLANTED_MISS_M {
                        let floor = t.floor_m as f32;
                        super::legtask::lift_out_of_floor(
                            model, feet, &mut pose, side, floor, &reference,
                        )?;
                    }
                }
            } else {
                let (planted, targets) = ([c.left, c.right], &foot_targets[f]);
                worst =
                    feet.place_planted_feet(model, &mut pose, planted, targets, bend, miss_at(f))?;
            }
            if worst >= miss_at(f) {
                if s >= 1.0 {
                    missed[f].store(true, Relaxed);
                }
                return Ok(None);
            }
            // The legs are independent: those in the air are placed once the planted ones
            // are known to reach.
            if let Some(carried) = carried {
                let shift =
                    glam::Affine3A::from_translation(pose.root_position - start.root_position);
                for side in [Side::Left, Side::Right] {
                    if !c.on(side) {
                        let i = side.index();
                        let target = foot_targets[f][i];
                        super::legtask::place_swing(
                            model,
                            feet,
                            &mut pose,
                            side,
                            target,
                            shift * carried[i],
                        )?;
                    }
                }
            }
            Ok(Some(pose))
        };
        // Where a planted foot cannot be reached (the leg would have to stretch), the step
        // is halved until it can. (The jump this can leave in the waist path shows in the
        // next pass's ZMP; a pass that makes things worse is undone above.)
        // With leg tasks, where each frame's legs put the feet at the start of this pass.
        let carried: Vec<Option<[glam::Affine3A; 2]>> = if p.leg_tasks {
            use rayon::prelude::*;
            motion
                .frames
                .par_iter()
                .map(|pose| {
                    let t = model.fk(pose)?;
                    Ok(Some([
                        feet.pose(&t, Side::Left),
                        feet.pose(&t, Side::Right),
                    ]))
                })
                .collect::<Result<_, SynthesisError>>()?
        } else {
            vec![None; motion.len()]
        };
        // With leg tasks a frame whose planted foot cannot lie flat can take no share of a
        // pass, and its neighbours are held back with it. Without, every frame is solved
        // alone as before: the default filter's outputs, which the proofs in the repository
        // were searched from, stay what they were.
        let solved = super::steps::solve_shares(
            motion.len(),
            rate,
            p.leg_tasks,
            |f, s| {
                if steps.settled(f) {
                    return Ok(Some(motion.frames[f].clone()));
                }
                at(f, s, carried[f].as_ref())
            },
            |f| motion.frames[f].clone(),
        )?;
        motion.frames = solved;
    }
    let returned_input = best.is_none();
    let (motion, flat, polygons, targets, touching, set_down) = match best {
        Some(b) => (
            b.2,
            flat.clone(),
            polygons,
            foot_targets,
            touching,
            *set_down,
        ),
        None => (
            input.clone(),
            FlatSupport::default(),
            human,
            input_feet,
            input_touching,
            Default::default(),
        ),
    };
    progress(p.iterations, p.iterations);
    let after = stats(model, input, &motion, polygons, touching, targets, p)?;
    let thrown_out = super::frames::thrown_out(&before.per_frame, &after.per_frame);
    Ok((
        motion,
        BalanceReport {
            motion: input.name.clone(),
            margin_m: p.margin,
            passes,
            seconds: started.elapsed().as_secs_f64(),
            before,
            after,
            flat_support: flat,
            set_down,
            leg_tasks: if returned_input { None } else { tasks.clone() },
            leg_task_plan: plan,
            other_supports: other_supports.clone(),
            returned_input,
            local_steps: p.local_steps,
            rolling_contacts: p.rolls(),
            knee_bent_first_rad: bend,
            waist_height_to_reach: legs.lift,
            thrown_out,
            polish: Default::default(),
            // Of the input, the same for every aim: counted once, in `balance`.
            still_feet: Default::default(),
            contacts: touching.clone(),
        },
    ))
}
