//! The filter's last step, with local steps: a frame the passes leave outside is tried
//! alone. A pass moves every frame's waist at once, by a correction solved for all frames
//! together; where its answer leaves a few frames outside, its next steps are shortened
//! there, and the passes stop before those frames come in (CMU 131_01: twelve runs of the
//! filter from the same start end between 92 and 98.6 % inside, each with its own few
//! frames out). A frame the passes missed needs only its own waist moved, over a few
//! tenths of a second about it: under the cart-table relation `Δp = Δx − (z_c/g) Δẍ` a
//! bump of the waist towards the polygon moves that frame's ZMP the same way, by more than
//! the bump (its acceleration there is away from it), and moves its neighbours back a
//! little. So each such frame is tried with a few bumps; one is kept where the whole
//! motion, measured again, has no fewer frames inside, less excursion in all, and no frame
//! further out than the worst before. No bump is narrower than the ZMP's own smoothing
//! (0.04 s): a narrower one would be a jitter the measure blurs, bought with a larger
//! acceleration (with 0.02 s bumps of 1–6 mm, 131_01 came in one frame further).

use super::feet::{Feet, Side};
use super::params::BalanceParams;
use super::prepared::Prepared;
use super::stats::BalanceReport;
use super::support::Contact;
use super::zmp::{zmp_smoothed, ZmpTrack, G};
use super::{SupportPolygon, SynthesisError};
use crate::humanoid::{Model, Motion};
use glam::{Affine3A, DVec2, Vec3};

/// The bumps' widths (seconds, the Gaussian's standard deviation) and how many times the
/// cart-table estimate of the needed height each is tried at.
const WIDTHS_S: [f64; 3] = [0.04, 0.08, 0.16];
const SCALES: [f64; 3] = [1.0, 2.0, 4.0];

/// At most this many rounds over the frames left outside.
const ROUNDS: usize = 4;

/// Each frame's signed distance from its polygon (metres; −∞ where it has none), with the
/// count inside and the largest.
pub(super) fn score(
    track: &ZmpTrack,
    polygons: &[Option<SupportPolygon>],
) -> (usize, f64, Vec<f64>) {
    let (mut inside, mut worst) = (0usize, 0.0f64);
    let mut out = vec![f64::NEG_INFINITY; track.frames.len()];
    for ((z, q), o) in track.frames.iter().zip(polygons).zip(&mut out) {
        if let Some(q) = q {
            let d = q.signed_distance(DVec2::new(z.zmp.x, z.zmp.y));
            inside += usize::from(d <= 0.0);
            worst = worst.max(d);
            *o = d;
        }
    }
    (inside, worst, out)
}

/// What the last step did.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Polish {
    /// Waist bumps kept.
    pub bumps: usize,
    /// Supported frames inside before and after it.
    pub inside_before: usize,
    pub inside_after: usize,
    /// The largest bump kept (metres).
    pub max_bump_m: f64,
}

/// With local steps, the frames the best run left outside tried alone (see
/// [`super::polish`]); the report measured again where a bump was kept.
pub(super) fn last_step(
    model: &Model,
    input: &Motion,
    prep: &Prepared,
    p: &BalanceParams,
    best: &mut (Motion, BalanceReport),
) -> Result<(), SynthesisError> {
    if best.1.after.zmp_inside_fraction >= 1.0 {
        return Ok(());
    }
    let q = BalanceParams {
        margin: best.1.margin_m,
        ..*p
    };
    let support = Support {
        feet: &prep.feet,
        polygons: &prep.polygons,
        touching: &prep.touching,
        targets: &prep.foot_targets,
        reached: &prep.reached,
        bend: best.1.knee_bent_first_rad,
        limit: best.1.before.worst_outside_m + 1e-9,
    };
    let Some((motion, polish)) = polish(model, &best.0, &support, &q)? else {
        return Ok(());
    };
    let after = super::stats::stats(
        model,
        input,
        &motion,
        &prep.polygons,
        &prep.touching,
        &prep.foot_targets,
        &q,
    )?;
    // Measured whole, as the report measures it: kept only where that agrees.
    let was = &best.1.after;
    if after.zmp_inside_fraction < was.zmp_inside_fraction
        || after.worst_outside_m > was.worst_outside_m + 1e-9
    {
        return Ok(());
    }
    let r = &mut best.1;
    r.after = after;
    r.thrown_out = super::frames::thrown_out(&r.before.per_frame, &r.after.per_frame);
    r.polish = polish;
    best.0 = motion;
    Ok(())
}

/// A bump tried, measured.
struct Trial {
    inside: usize,
    worst: f64,
    excess: f64,
    motion: Motion,
    track: ZmpTrack,
    out: Vec<f64>,
    height: f64,
}

/// What [`polish`] needs of the filter's run.
pub(super) struct Support<'a> {
    pub feet: &'a Feet,
    pub polygons: &'a [Option<SupportPolygon>],
    pub touching: &'a [Contact],
    pub targets: &'a [[Affine3A; 2]],
    /// Per frame, how far the base's planted feet are from their targets (metres; see
    /// [`super::prepared::planted_miss`]).
    pub reached: &'a [f32],
    pub bend: Option<f32>,
    /// No frame may end further out than this (metres).
    pub limit: f64,
}

/// `motion` with waist bumps at the frames left outside (see the module doc), or `None`
/// where none was kept.
pub(super) fn polish(
    model: &Model,
    motion: &Motion,
    s: &Support<'_>,
    p: &BalanceParams,
) -> Result<Option<(Motion, Polish)>, SynthesisError> {
    let rate = motion.frame_rate as f64;
    let n = motion.len();
    let mut track = zmp_smoothed(model, motion, p.zmp_smoothing_s)?;
    let (inside0, mut worst, mut out) = score(&track, s.polygons);
    let mut inside = inside0;
    let excess = |out: &[f64]| out.iter().map(|d| d.max(0.0)).sum::<f64>();
    let mut motion = motion.clone();
    let mut bumps = 0;
    let mut max_bump_m = 0.0f64;
    // How far a bump reaches, and how far the ZMP of a changed frame spreads (the
    // smoothing and the differences), in frames.
    let reach = |w: f64| (3.0 * w * rate).ceil() as usize;
    let spread = reach(p.zmp_smoothing_s) + 3;
    for _ in 0..ROUNDS {
        let mut kept = false;
        let frames: Vec<usize> = (0..n).filter(|&f| out[f] > 0.0).collect();
        for f in frames {
            if out[f] <= 0.0 {
                continue;
            }
            let Some(q) = &s.polygons[f] else { continue };
            let z = track.frames[f].zmp.truncate();
            let inner = q.shrink(p.margin).unwrap_or_else(|| q.clone());
            let need = inner.closest_point(z) - z;
            if need.length() < 1e-6 {
                continue;
            }
            let k = track.frames[f].com.z.max(0.1) / G;
            let mut best: Option<Trial> = None;
            for w in WIDTHS_S {
                let gain = 1.0 + k / (w * w);
                let r = reach(w);
                let (a, b) = (f.saturating_sub(r), (f + r + 1).min(n));
                // The ZMP again over the frames a bump can reach, from a piece of the
                // motion around them (its own ends far enough away).
                let (lo, hi) = (a.saturating_sub(2 * spread), (b + 2 * spread).min(n));
                let piece = |m: &Motion| Motion {
                    name: String::new(),
                    frame_rate: m.frame_rate,
                    frames: m.frames[lo..hi].to_vec(),
                };
                let old = zmp_smoothed(model, &piece(&motion), p.zmp_smoothing_s)?;
                for scale in SCALES {
                    let height = need * (scale / gain);
                    let Some(tried) = bumped(model, &motion, s, a..b, f, w, height)? else {
                        continue;
                    };
                    let new = zmp_smoothed(model, &piece(&tried), p.zmp_smoothing_s)?;
                    let mut t = track.clone();
                    for g in a.saturating_sub(spread)..(b + spread).min(n) {
                        let (o, m) = (&old.frames[g - lo], &new.frames[g - lo]);
                        t.frames[g].zmp += m.zmp - o.zmp;
                    }
                    let (i, wst, o) = score(&t, s.polygons);
                    let e = excess(&o);
                    let better = i > inside || (i == inside && e < excess(&out) - 1e-5);
                    let best_so_far = best
                        .as_ref()
                        .is_none_or(|bb| i > bb.inside || (i == bb.inside && e < bb.excess));
                    if better && wst <= worst.max(0.0) + 1e-9 && wst <= s.limit && best_so_far {
                        best = Some(Trial {
                            inside: i,
                            worst: wst,
                            excess: e,
                            motion: tried,
                            track: t,
                            out: o,
                            height: height.length(),
                        });
                    }
                }
            }
            if let Some(t) = best {
                (inside, worst, motion, track, out) = (t.inside, t.worst, t.motion, t.track, t.out);
                bumps += 1;
                max_bump_m = max_bump_m.max(t.height);
                kept = true;
            }
        }
        if !kept {
            break;
        }
    }
    Ok((bumps > 0).then_some((
        motion,
        Polish {
            bumps,
            inside_before: inside0,
            inside_after: inside,
            max_bump_m,
        },
    )))
}

/// `motion` with its waist moved by `height` times a Gaussian of width `w` seconds about
/// frame `f` over `frames`, the planted legs placed again; `None` where one cannot reach.
fn bumped(
    model: &Model,
    motion: &Motion,
    s: &Support<'_>,
    frames: std::ops::Range<usize>,
    f: usize,
    w: f64,
    height: DVec2,
) -> Result<Option<Motion>, SynthesisError> {
    let rate = motion.frame_rate as f64;
    let mut out = motion.clone();
    for g in frames {
        let t = (g as f64 - f as f64) / rate;
        let d = height * (-0.5 * (t / w).powi(2)).exp();
        let pose = &mut out.frames[g];
        pose.root_position += Vec3::new(d.x as f32, d.y as f32, 0.0);
        let c = s.touching[g];
        let planted = [c.on(Side::Left), c.on(Side::Right)];
        if planted.iter().any(|&x| x) {
            let miss = super::prepared::planted_miss(s.reached[g]);
            let e = s
                .feet
                .place_planted_feet(model, pose, planted, &s.targets[g], s.bend, miss)?;
            if e >= miss {
                return Ok(None);
            }
        }
    }
    Ok(Some(out))
}
