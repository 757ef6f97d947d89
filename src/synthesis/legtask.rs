//! Leg tasks (the authors' follow-up work on dancing robots): a robot does not copy a
//! human's feet, it performs the feet's *tasks*. A foot on the floor stands — one pose,
//! flat, still, for the whole support — and a foot in the air steps from where it stood to
//! where it will stand. A human's foot rolls over the heel as it lands and over the toes as
//! it pushes off, and slides a little on a turn; a rigid sole copying those angles bears
//! weight on an edge and pushes the body where the capture did not go. `--flat-feet` lays
//! tilted feet flat where they are; this re-plans them.
//!
//! Each support is one pose: level, facing the foot's mean heading over the support, its
//! sole centre where the capture's sole centre was on average while the sole was nearly
//! level (the whole support where it never was), on one floor for the whole motion (the
//! robot has one), except a toe behind a kneel, which keeps the capture's foot. A swing
//! keeps the capture's own foot path, offset by its supports' corrections (the support's
//! pose against the capture's foot at lift-off, and at landing) along the minimum-jerk
//! profile, so the foot leaves and lands exactly on its supports; a swing foot is kept
//! above the floor. Before the first support and after the last, the correction of the
//! nearest support is held.
//!
//! The legs are then solved for those feet ([`solve_legs`]). Where a flat foot is out of a
//! leg's reach, the waist moves (down for a stretched leg, up for an ankle at its limit in
//! a crouch), spread over time so the change adds no jerk, and the rise no faster than a
//! quarter of gravity bends it (see `heights`); a robot squats less deep on flat feet than
//! a human does on rolling ones. A planted leg is solved so that its foot reaches its
//! support where it can ([`place_planted`]): what the plan's ZMP is measured on is where
//! the feet are.

use super::feet::{Feet, Side};
use super::flat::{tilt_deg, FlatSupport};
use super::minjerk;
use super::support::Contact;
use glam::{Affine3A, Quat, Vec3};

/// A sole within this of level counts towards where a support stands (degrees).
const LEVEL_FOR_PLACE_DEG: f32 = 8.0;

/// A support whose foot is tilted more than this in most of its frames stands on its toes
/// with a knee down or pointing, not on its sole: it keeps the capture's foot (degrees).
const KNEELING_TILT_DEG: f32 = 30.0;

/// One support: frames `[start, end)` and the pose the foot holds through it (none: the
/// capture's own foot, a toe behind a kneel).
#[derive(Debug, Clone, Copy)]
struct Stand {
    start: usize,
    end: usize,
    pose: Option<Affine3A>,
}

/// The runs of frames in which `side` is planted.
fn supports(touching: &[Contact], side: Side) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut f = 0;
    while f < touching.len() {
        if !touching[f].on(side) {
            f += 1;
            continue;
        }
        let end = (f..touching.len())
            .find(|&g| !touching[g].on(side))
            .unwrap_or(touching.len());
        out.push((f, end));
        f = end;
    }
    out
}

/// The pose a support holds: flat on the floor, the mean heading, the mean sole centre of
/// its nearly level frames.
fn stand_pose(feet: &Feet, side: Side, frames: &[Affine3A], floor: f32) -> Affine3A {
    let i = side.index();
    let level: Vec<&Affine3A> = frames
        .iter()
        .filter(|t| tilt_deg(t) <= LEVEL_FOR_PLACE_DEG)
        .collect();
    let used: Vec<&Affine3A> = if level.is_empty() {
        frames.iter().collect()
    } else {
        level
    };
    let (mut centre, mut forward) = (Vec3::ZERO, Vec3::ZERO);
    for t in &used {
        centre += t.transform_point3(feet.sole[i]);
        let x = t.transform_vector3(Vec3::X);
        forward += Vec3::new(x.x, x.y, 0.0).normalize_or(Vec3::X);
    }
    centre /= used.len().max(1) as f32;
    let q = Quat::from_rotation_z(crate::humanoid::heading::of_direction(forward));
    feet.foot_with_sole_at(side, q, Vec3::new(centre.x, centre.y, floor))
}

/// The floor the supports stand on: the median height of the lowest sole corner of the
/// planted, nearly level feet (one floor for the whole motion, as the robot has; within
/// the contact test's 3 cm of z = 0, where contact is judged). A standing trial's feet
/// then keep their height, and the legs their angles.
fn floor_of(feet: &Feet, targets: &[[Affine3A; 2]], touching: &[Contact]) -> f32 {
    let mut z: Vec<f32> = Vec::new();
    for (t, c) in targets.iter().zip(touching) {
        for side in [Side::Left, Side::Right] {
            let foot = &t[side.index()];
            if c.on(side) && tilt_deg(foot) <= LEVEL_FOR_PLACE_DEG {
                let low = feet.corners[side.index()]
                    .iter()
                    .map(|&p| foot.transform_point3(p).z)
                    .fold(f32::INFINITY, f32::min);
                z.push(low);
            }
        }
    }
    if z.is_empty() {
        return 0.0;
    }
    z.sort_by(f32::total_cmp);
    z[z.len() / 2].clamp(-0.03, 0.03)
}

/// Near lift-off and landing, a swing foot takes its support's correction; in between,
/// for a swing longer than twice this, it is the capture's own foot (seconds). Carried
/// through a long swing, a push-off's 35° of tilt taken out at lift-off turned a hop's
/// feet in the air past what an ankle reaches.
const SWING_BLEND_S: f32 = 0.15;

/// What the leg tasks changed, for the report.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct LegTasks {
    /// Supports per foot (left, right), each stood on one flat, still sole…
    pub supports: [usize; 2],
    /// …except these, a toe behind a kneel, kept as captured.
    pub kept_as_captured: [usize; 2],
    /// The one floor the supports stand on (metres, in the motion's frame).
    pub floor_m: f64,
    /// The most the waist went up (an ankle at its limit) and down (a leg at its reach)
    /// against the input (metres).
    pub waist_rise_max_m: f64,
    pub waist_drop_max_m: f64,
    /// Frames in which a planted foot is further than 2 mm from its flat pose (its leg
    /// cannot reach it there), and the largest such distance (metres).
    pub planted_missed_frames: usize,
    pub planted_miss_max_m: f64,
}

/// The correction that takes the capture's foot `from` to `to`: a turn (applied to the
/// foot's orientation) and a shift of the sole centre.
#[derive(Debug, Clone, Copy)]
struct Correction {
    turn: Quat,
    shift: Vec3,
}

fn correction(feet: &Feet, side: Side, from: &Affine3A, to: &Affine3A) -> Correction {
    let i = side.index();
    let (_, qa, _) = from.to_scale_rotation_translation();
    let (_, qb, _) = to.to_scale_rotation_translation();
    Correction {
        turn: (qb * qa.inverse()).normalize(),
        shift: to.transform_point3(feet.sole[i]) - from.transform_point3(feet.sole[i]),
    }
}

fn corrected(feet: &Feet, side: Side, foot: &Affine3A, c: Correction) -> Affine3A {
    let i = side.index();
    let (_, q, _) = foot.to_scale_rotation_translation();
    let centre = foot.transform_point3(feet.sole[i]) + c.shift;
    feet.foot_with_sole_at(side, (c.turn * q).normalize(), centre)
}

fn blend(a: Correction, b: Correction, s: f32) -> Correction {
    let tb = if a.turn.dot(b.turn) < 0.0 {
        -b.turn
    } else {
        b.turn
    };
    Correction {
        turn: a.turn.slerp(tb, s).normalize(),
        shift: a.shift.lerp(b.shift, s),
    }
}

/// Re-plans the feet of `targets` (per frame, left and right foot poses) as leg tasks:
/// every support one flat, still pose on the floor, every swing the capture's path carried
/// from one support to the next. Returns what it changed (frames per foot whose pose
/// moved by over a millimetre or a tenth of a degree, and the largest tilt taken out of a
/// planted foot).
pub fn plan(
    feet: &Feet,
    targets: &mut [[Affine3A; 2]],
    touching: &[Contact],
    rate: f32,
) -> (FlatSupport, LegTasks) {
    let n = targets.len().min(touching.len());
    let mut out = FlatSupport::default();
    let floor = floor_of(feet, &targets[..n], &touching[..n]);
    let mut tasks = LegTasks {
        floor_m: floor as f64,
        ..LegTasks::default()
    };
    let blend_frames = (SWING_BLEND_S * rate).max(1.0);
    for side in [Side::Left, Side::Right] {
        let i = side.index();
        let stands: Vec<Stand> = supports(&touching[..n], side)
            .into_iter()
            .map(|(start, end)| {
                let frames: Vec<Affine3A> = (start..end).map(|f| targets[f][i]).collect();
                let mut tilts: Vec<f32> = frames.iter().map(tilt_deg).collect();
                tilts.sort_by(f32::total_cmp);
                let kneeling = tilts[tilts.len() / 2] > KNEELING_TILT_DEG;
                Stand {
                    start,
                    end,
                    pose: (!kneeling).then(|| stand_pose(feet, side, &frames, floor)),
                }
            })
            .collect();
        tasks.supports[i] = stands.len();
        tasks.kept_as_captured[i] = stands.iter().filter(|s| s.pose.is_none()).count();
        if stands.is_empty() {
            continue;
        }
        let original: Vec<Affine3A> = (0..n).map(|f| targets[f][i]).collect();
        // The correction each support asks for where the foot lands and where it leaves.
        let none = Correction {
            turn: Quat::IDENTITY,
            shift: Vec3::ZERO,
        };
        let landing = |s: &Stand| {
            s.pose.map_or(none, |pose| {
                correction(feet, side, &original[s.start], &pose)
            })
        };
        let leaving = |s: &Stand| {
            s.pose.map_or(none, |pose| {
                correction(feet, side, &original[s.end - 1], &pose)
            })
        };
        for f in 0..n {
            let next = stands.iter().position(|s| s.end > f);
            let new = match next {
                Some(k) if stands[k].start <= f => match stands[k].pose {
                    Some(pose) => {
                        out.max_tilt_deg = out.max_tilt_deg.max(tilt_deg(&original[f]) as f64);
                        pose
                    }
                    None => original[f],
                },
                Some(0) => corrected(feet, side, &original[f], landing(&stands[0])),
                Some(k) => {
                    let (a, b) = (&stands[k - 1], &stands[k]);
                    let (lift, land) = (a.end - 1, b.start);
                    let long = (land - lift) as f32 > 2.0 * blend_frames;
                    let c = if long {
                        let after = minjerk::s(((f - lift) as f32 / blend_frames) as f64) as f32;
                        let before = minjerk::s(((land - f) as f32 / blend_frames) as f64) as f32;
                        if f - lift <= land - f {
                            blend(leaving(a), none, after)
                        } else {
                            blend(landing(b), none, before)
                        }
                    } else {
                        let t = (f - lift) as f64 / (land - lift) as f64;
                        blend(leaving(a), landing(b), minjerk::s(t) as f32)
                    };
                    corrected(feet, side, &original[f], c)
                }
                None => corrected(feet, side, &original[f], leaving(&stands[stands.len() - 1])),
            };
            // A foot in the air stays above the floor the supports stand on, and no lower
            // than the capture's floor (z = 0, where contact is judged) where that is
            // higher. Kept above z = 0 alone, the pirouette's free foot swept 17 mm under its
            // supports' floor after the turns (the search on the physics stuck there at
            // 3.13 s); kept only above the supports' floor, test_mocapbank's swings (its
            // supports 4.9 mm under z = 0) lost that much clearance and its robot fell at
            // 6.13 s instead of 12.6 s.
            let low = feet.corners[i]
                .iter()
                .map(|&c| new.transform_point3(c).z)
                .fold(f32::INFINITY, f32::min);
            let clear = floor.max(0.0);
            let new = if !touching[f].on(side) && low < clear {
                Affine3A::from_translation(Vec3::Z * (clear - low)) * new
            } else {
                new
            };
            let moved = (new.translation - original[f].translation).length() > 1e-3
                || tilt_deg(&(new * original[f].inverse())) > 0.1;
            out.frames[i] += usize::from(moved);
            targets[f][i] = new;
        }
    }
    (out, tasks)
}

/// Places the leg of a foot in the air at `target`, or, where the leg cannot reach it
/// (a push-off's tilt taken out past the ankle's limit), as near it as it reaches on the
/// way from `carried` (the foot where the leg's own angles put it): a least-squares leg
/// sent past its reach lands at the other end of its joints' range, and a hop's feet
/// turned over in the air.
pub fn place_swing(
    model: &crate::humanoid::Model,
    feet: &Feet,
    pose: &mut crate::humanoid::Pose,
    side: Side,
    target: Affine3A,
    carried: Affine3A,
) -> Result<(), crate::humanoid::HumanoidError> {
    let reference = pose.angles.clone();
    for k in [1.0f32, 0.75, 0.5, 0.25] {
        let goal = super::flat::blend(&carried, &target, k);
        let mut trial = pose.clone();
        if feet.place_carefully(model, &mut trial, side, goal, Some(&reference))? <= SWING_MISS_M {
            *pose = trial;
            return Ok(());
        }
    }
    Ok(())
}

/// A planted foot whose leg cannot lay it flat (CMU 05_02's free foot closing in behind
/// after the turns: the ankle at its limit) is left tilted where the leg put it, and there
/// its lowest corner went up to 57 mm into the floor, which throws a robot. It is lifted to
/// stand on that corner, as a dancer's foot behind stands on its toes; the report still
/// counts the miss of the flat pose.
pub fn lift_out_of_floor(
    model: &crate::humanoid::Model,
    feet: &Feet,
    pose: &mut crate::humanoid::Pose,
    side: Side,
    floor: f32,
    reference: &[f32],
) -> Result<(), crate::humanoid::HumanoidError> {
    let lowest = |pose: &crate::humanoid::Pose| -> Result<(Affine3A, f32), _> {
        let t = model.fk(pose)?;
        Ok::<_, crate::humanoid::HumanoidError>((feet.pose(&t, side), feet.lowest(&t, side)))
    };
    // The leg may not reach the foot lifted straight up (the ankle is at its limit): each
    // try is kept where it brings the foot nearer the floor, and the next starts from it.
    for _ in 0..3 {
        let (got, low) = lowest(pose)?;
        if low >= floor - 0.001 {
            break;
        }
        let goal = Affine3A::from_translation(Vec3::Z * (floor - low)) * got;
        let mut trial = pose.clone();
        feet.place_carefully(model, &mut trial, side, goal, Some(reference))?;
        if lowest(&trial)?.1 > low + 0.001 {
            *pose = trial;
        } else {
            break;
        }
    }
    Ok(())
}

/// Places a planted leg at `target`; where the undamped solver misses by more than
/// [`PLANTED_MISS_M`], the careful one (bounded steps, best pose kept) tries from the same
/// start (with the knee bent `bend` more: the balance filter's local steps) and the
/// nearer answer is kept. Near the end of a leg's reach the undamped step
/// lands at the other end of a joint's range and stays there: in the plans of six held-out
/// captures a planted foot ended 0.6–1.4 m from its target (a hip pitch 161° off in one
/// frame), and those frames threw the plan's ZMP metres out.
pub fn place_planted(
    model: &crate::humanoid::Model,
    feet: &Feet,
    pose: &mut crate::humanoid::Pose,
    side: Side,
    target: Affine3A,
    reference: &[f32],
    bend: f32,
) -> Result<f32, crate::humanoid::HumanoidError> {
    feet.place_or_retry(
        model,
        pose,
        side,
        target,
        Some(reference),
        PLANTED_MISS_M,
        bend,
    )
}

/// A planted foot this far from its target (metres) is one its leg did not reach.
pub(super) const PLANTED_MISS_M: f32 = 0.002;

/// How far a foot in the air may miss its target before its leg aims nearer (metres).
const SWING_MISS_M: f32 = 0.005;

/// A planted leg may stretch to this fraction of its reach before the waist comes down:
/// a standing dancer's straight knee stays straight (at the balance filter's 99 % a
/// standing trial's knees bent by 11°).
const REACH: f32 = 0.998;

/// The largest rise of the waist tried where a planted foot cannot lie flat (metres).
const MAX_RISE_M: f32 = 0.2;

/// How fast the waist's rise may bend (m/s²): about a quarter of gravity, so that the
/// floor's push on the robot stays within a quarter of its weight of the weight itself.
/// Spread over 0.1 s as the waist's drop is, the rise at a push-off (a heel the plan keeps
/// flat, 0.2 m up and down again within 0.2 s) accelerated the waist down at twice
/// gravity, and threw CMU 131_01's plan 3.7 m out. With the bound the plans of 131_01,
/// 85_02 and 85_12 keep passes; the same bound on the waist's lowering was tried and kept
/// fewer frames inside on four of those files (BENCHMARKS.md, "Leg tasks: the plan's feet
/// and waist").
const RISE_ACCEL: f32 = 2.5;

/// The motion with its legs solved for the planned feet `targets`: the waist comes down
/// where a planted leg could not reach its foot, and goes up where a planted foot could
/// not lie flat under it (an ankle at its limit in a deep crouch: a robot squats less deep
/// on flat feet than a human on rolling ones, except where `kneeling` says a knee or a hand
/// is on the floor), both smoothly; then both legs are placed,
/// planted or not. Returns the motion and, per frame, the largest remaining distance of a
/// planted foot from its target (metres).
pub fn solve_legs(
    model: &crate::humanoid::Model,
    feet: &Feet,
    motion: &crate::humanoid::Motion,
    targets: &[[Affine3A; 2]],
    touching: &[Contact],
    kneeling: &[bool],
    floor: f32,
) -> Result<(crate::humanoid::Motion, Vec<f32>), super::SynthesisError> {
    use crate::humanoid::Pose;
    use rayon::prelude::*;
    let reach = super::waist::Reach::new(model, feet)?;
    let n = motion.len();
    let rate = motion.frame_rate;
    let need: Vec<f32> = (0..n)
        .map(|f| {
            [Side::Left, Side::Right]
                .into_iter()
                .filter(|&s| touching[f].on(s))
                .map(|s| reach.drop_within(&motion.frames[f], s, &targets[f][s.index()], REACH))
                .fold(0.0, f32::max)
        })
        .collect();
    let drop = super::heights::spread(&need, rate);
    let captured = feet.poses(model, motion)?;
    // The frame's pose with its waist `dz` up and the legs placed; the planted feet's
    // largest miss.
    let place =
        |f: usize, dz: f32, planted_only: bool| -> Result<(Pose, f32), super::SynthesisError> {
            let mut pose = motion.frames[f].clone();
            pose.root_position.z += dz;
            let reference = pose.angles.clone();
            let mut worst = 0.0f32;
            for side in [Side::Left, Side::Right] {
                let target = targets[f][side.index()];
                if touching[f].on(side) {
                    let e = place_planted(model, feet, &mut pose, side, target, &reference, 0.0)?;
                    worst = worst.max(e);
                    // Only in the pose kept: the waist's search reads the miss alone.
                    if e > PLANTED_MISS_M && !planted_only {
                        lift_out_of_floor(model, feet, &mut pose, side, floor, &reference)?;
                    }
                } else if !planted_only {
                    let carried =
                        Affine3A::from_translation(Vec3::Z * dz) * captured[f][side.index()];
                    place_swing(model, feet, &mut pose, side, target, carried)?;
                }
            }
            Ok((pose, worst))
        };
    const STEP: f32 = 0.01;
    let rise: Vec<f32> = (0..n)
        .into_par_iter()
        .map(|f| {
            let down = -1.02 * drop[f];
            // A knee or a hand on the floor holds the waist where it is.
            if kneeling.get(f).copied().unwrap_or(false) {
                return Ok(0.0);
            }
            let (_, first) = place(f, down, true)?;
            if first <= PLANTED_MISS_M {
                return Ok(0.0);
            }
            let (mut best, mut at) = (first, 0.0);
            let mut r = STEP;
            while r <= MAX_RISE_M + 1e-6 {
                let (_, e) = place(f, down + r, true)?;
                if e < best - 1e-4 {
                    (best, at) = (e, r);
                }
                if e <= PLANTED_MISS_M {
                    break;
                }
                r += STEP;
            }
            Ok(at)
        })
        .collect::<Result<_, super::SynthesisError>>()?;
    let rise = super::heights::bounded(&rise, RISE_ACCEL, rate);
    // The rise is spread over time, into frames whose legs stretch (a hop's take-off after
    // its crouch): there the waist comes down again, so a planted leg still reaches.
    let need: Vec<f32> = (0..n)
        .map(|f| {
            let mut pose = motion.frames[f].clone();
            pose.root_position.z += rise[f];
            [Side::Left, Side::Right]
                .into_iter()
                .filter(|&s| touching[f].on(s))
                .map(|s| reach.drop_within(&pose, s, &targets[f][s.index()], REACH))
                .fold(0.0, f32::max)
        })
        .collect();
    let lower = super::heights::spread(&need, rate);
    let solved: Vec<(Pose, f32)> = (0..n)
        .into_par_iter()
        .map(|f| place(f, rise[f] - 1.02 * lower[f], false))
        .collect::<Result<_, super::SynthesisError>>()?;
    let (frames, errors) = solved.into_iter().unzip();
    Ok((
        crate::humanoid::Motion {
            name: motion.name.clone(),
            frame_rate: motion.frame_rate,
            frames,
        },
        errors,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::Model;

    /// A foot that lands on its heel, rolls flat and pushes off on its toes, sliding 3 cm
    /// on the way, stands still and flat for the whole support, and its swing starts and
    /// ends on the supports.
    #[test]
    fn a_rolling_support_becomes_one_flat_still_pose() {
        let model = Model::builtin().unwrap();
        let feet = Feet::new(&model).unwrap();
        let n = 60;
        let mut targets: Vec<[Affine3A; 2]> = (0..n)
            .map(|f| {
                let t = f as f32 / (n - 1) as f32;
                let pitch = (t - 0.5) * 0.6; // heel strike to push-off
                let q = Quat::from_rotation_y(pitch);
                let centre = Vec3::new(0.03 * t, 0.1, 0.01);
                let left = feet.foot_with_sole_at(Side::Left, q, centre);
                let right =
                    feet.foot_with_sole_at(Side::Right, Quat::IDENTITY, Vec3::new(0.0, -0.1, 0.3));
                [left, right]
            })
            .collect();
        let touching: Vec<Contact> = (0..n)
            .map(|f| Contact {
                left: (10..50).contains(&f),
                right: false,
            })
            .collect();
        let (changed, tasks) = plan(&feet, &mut targets, &touching, 30.0);
        assert_eq!(tasks.supports, [1, 0]);
        assert!(changed.frames[0] >= 40, "{changed:?}");
        let stand = targets[10][0];
        for t in &targets[10..50] {
            assert!((t[0].translation - stand.translation).length() < 1e-6);
            assert!(tilt_deg(&t[0]) < 0.01, "{}", tilt_deg(&t[0]));
        }
        // Flat, on the floor the level frames stood on (their lowest corners, 1 cm up
        // and lower where tilted): one height for every corner, within the contact test's
        // 3 cm of z = 0.
        let z: Vec<f32> = feet.corners[0]
            .iter()
            .map(|&c| stand.transform_point3(c).z)
            .collect();
        let (lo, hi) = z
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        assert!(hi - lo < 1e-5 && lo.abs() < 0.03, "{z:?}");
        // The swing frames next to the support are close to it: no jump.
        assert!((targets[9][0].translation - stand.translation).length() < 0.02);
        assert!((targets[50][0].translation - stand.translation).length() < 0.02);
        // The right foot never planted: unchanged.
        assert_eq!(changed.frames[1], 0);
    }
}
