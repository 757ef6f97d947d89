//! How far each frame's waist follows a pass of the balance filter. A pass that throws one
//! frame past the input's worst (a fast waist whose own acceleration carries the ZMP out)
//! is undone; with one step for the whole motion, the retry shortens every frame's step,
//! and a walk with one bad heel strike in every stride ends with no pass kept at all. Kept
//! per frame, the retry shortens the step only around the frames that went wrong, with a
//! Gaussian taper so the waist path the steps shape stays as smooth as the correction.

/// How widely a local shortening tapers off (seconds, one standard deviation). The taper's
/// own curvature moves the waist: over 0.1 s it threw frames further out than the pass it
/// shortened (on every real file of the repository, 0.3 s kept the most frames inside; 0.05,
/// 0.1, 0.5 and 1 s were tried).
pub(super) const TAPER_S: f64 = 0.3;

/// A step shorter than this does nothing worth a pass: the filter stops when every step is,
/// and with local steps a frame whose step is keeps its pose from the best pass (its legs
/// are not solved again: that alone moved mac_walk1's second frame 9 mm further out than
/// the input's worst, and the walk kept no correction anywhere).
pub(super) const SHORTEST: f64 = 0.05;

/// The step of every frame (a multiple of the pass's correction).
#[derive(Debug, Clone)]
pub(super) struct Steps {
    gains: Vec<f64>,
    /// Taper of a local shortening (frames, one standard deviation); `None`: one step for
    /// the whole motion.
    sigma: Option<f64>,
}

impl Steps {
    /// `frames` steps of `gain`; local ones (tapered over [`TAPER_S`]) when `local`.
    pub fn new(frames: usize, gain: f64, local: bool, frame_rate: f64) -> Steps {
        Steps {
            gains: vec![gain; frames],
            sigma: local.then_some((TAPER_S * frame_rate).max(1.0)),
        }
    }

    /// Frame `f`'s step.
    pub fn at(&self, f: usize) -> f64 {
        self.gains[f]
    }

    /// The longest step left: the filter stops when it is too short to matter.
    pub fn longest(&self) -> f64 {
        self.gains.iter().copied().fold(0.0, f64::max)
    }

    /// With local steps: frame `f`'s step has been shortened to nothing.
    pub fn settled(&self, f: usize) -> bool {
        self.sigma.is_some() && self.gains[f] < SHORTEST
    }

    /// Halve the step around the frames marked `wrong`; every step where none is marked or
    /// the steps are not local.
    pub fn shorten(&mut self, wrong: &[bool]) {
        let marked: Vec<usize> = (0..wrong.len()).filter(|&f| wrong[f]).collect();
        let Some(sigma) = self.sigma.filter(|_| !marked.is_empty()) else {
            self.gains.iter_mut().for_each(|g| *g *= 0.5);
            return;
        };
        // The nearest marked frame sets each frame's shortening (marked frames are sorted).
        let reach = (4.0 * sigma).ceil() as usize;
        for (f, g) in self.gains.iter_mut().enumerate() {
            let near = super::frames::to_nearest(&marked, f).unwrap_or(usize::MAX);
            if near <= reach {
                let x = near as f64 / sigma;
                *g *= 1.0 - 0.5 * (-0.5 * x * x).exp();
            }
        }
    }
}

/// What went wrong in a pass whose worst frame is `worst` (metres outside, per frame in
/// `out`; the best pass's in `best`): the frames past `limit`, or where none is, the frames
/// the best had inside that this pass put outside.
pub(super) fn wrong_frames(out: &[f64], best: &[f64], worst: f64, limit: f64) -> Vec<bool> {
    let past = worst > limit;
    out.iter()
        .zip(best)
        .map(|(&d, &was)| {
            if past {
                d > limit
            } else {
                d > 0.0 && was <= 0.0
            }
        })
        .collect()
}

/// How many times a frame's share of a pass is halved before the frame keeps its pose.
const HALVINGS: usize = 4;

/// Solves every frame at the largest share of its pass (1, ½, ¼, ⅛) that `at` accepts,
/// else keeps it (`keep`). With `together`, a frame held short holds its neighbours
/// to its share too, less so further away (over [`TAPER_S`]): a frame kept while
/// those beside it move is a step in the waist path, and at 120 frames/s a 10 mm step
/// threw CMU 01_01's ZMP 430 mm out on leg tasks (a planted foot at the end of a support
/// that its leg cannot lay flat held seven frames still).
pub(super) fn solve_shares<P, E>(
    frames: usize,
    rate: f64,
    together: bool,
    at: impl Fn(usize, f32) -> Result<Option<P>, E> + Sync,
    keep: impl Fn(usize) -> P + Sync,
) -> Result<Vec<P>, E>
where
    P: Send,
    E: Send,
{
    use rayon::prelude::*;
    let largest = |f: usize, from: f32| -> Result<(f32, P), E> {
        let mut s = from;
        for _ in 0..HALVINGS {
            if let Some(pose) = at(f, s)? {
                return Ok((s, pose));
            }
            s *= 0.5;
        }
        Ok((0.0, keep(f)))
    };
    let first: Vec<(f32, P)> = (0..frames)
        .into_par_iter()
        .map(|f| largest(f, 1.0))
        .collect::<Result<_, E>>()?;
    if !together || first.iter().all(|x| x.0 >= 1.0) {
        return Ok(first.into_iter().map(|x| x.1).collect());
    }
    // Each held frame's share rises back to the whole pass over TAPER_S by a smoothstep
    // (its curvature bounded: a Gaussian over 0.05 s still threw that ZMP 240 mm out).
    let reach = (TAPER_S * rate).max(1.0);
    let span = reach.ceil() as usize;
    let shares: Vec<f32> = (0..frames)
        .map(|f| {
            let lo = f.saturating_sub(span);
            let hi = (f + span + 1).min(frames);
            (lo..hi)
                .map(|g| {
                    let x = (f.abs_diff(g) as f64 / reach).min(1.0);
                    let rise = (x * x * (3.0 - 2.0 * x)) as f32;
                    first[g].0 + (1.0 - first[g].0) * rise
                })
                .fold(1.0, f32::min)
        })
        .collect();
    first
        .into_par_iter()
        .enumerate()
        .map(|(f, (s, pose))| {
            let share = shares[f].min(s);
            if share >= s - 1e-3 {
                return Ok(pose);
            }
            Ok(largest(f, share)?.1)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{solve_shares, wrong_frames, Steps, TAPER_S};

    #[test]
    fn a_local_shortening_halves_the_wrong_frame_and_leaves_far_frames_alone() {
        // 100 frames/s: the taper is 30 frames, and reaches 120.
        let mut s = Steps::new(400, 1.6, true, 100.0);
        let mut wrong = vec![false; 400];
        wrong[100] = true;
        s.shorten(&wrong);
        assert!((s.at(100) - 0.8).abs() < 1e-12);
        assert!(s.at(130) > 0.8 && s.at(130) < 1.6);
        assert_eq!(s.at(300), 1.6);
        assert_eq!(s.longest(), 1.6);
        // The steps change smoothly: the taper's steepest slope is 0.8·e^(−½)/30 per frame.
        for f in 1..400 {
            assert!((s.at(f) - s.at(f - 1)).abs() < 0.017, "{f}");
        }
        // Five more halvings (1.6/64 = 0.025) and the wrong frame's step is spent.
        assert!(!s.settled(100));
        for _ in 0..5 {
            s.shorten(&wrong);
        }
        assert!(s.settled(100) && !s.settled(300));
    }

    #[test]
    fn one_step_for_the_motion_halves_everywhere() {
        let mut s = Steps::new(10, 1.6, false, 100.0);
        let mut wrong = vec![false; 10];
        wrong[3] = true;
        s.shorten(&wrong);
        assert!((0..10).all(|f| (s.at(f) - 0.8).abs() < 1e-12));
        for _ in 0..6 {
            s.shorten(&wrong);
        }
        assert!((0..10).all(|f| !s.settled(f)));
        let mut l = Steps::new(10, 1.6, true, 100.0);
        l.shorten(&[false; 10]);
        assert!((0..10).all(|f| (l.at(f) - 0.8).abs() < 1e-12));
    }

    #[test]
    fn the_wrong_frames_are_those_past_the_limit_else_those_lost() {
        let best = [-0.01, 0.05, -0.02, 0.3];
        let past = wrong_frames(&[0.02, 0.4, -0.01, 0.1], &best, 0.4, 0.35);
        assert_eq!(past, [false, true, false, false]);
        let lost = wrong_frames(&[0.02, 0.1, -0.01, 0.1], &best, 0.1, 0.35);
        assert_eq!(lost, [true, false, false, false]);
    }

    #[test]
    fn a_frame_held_still_holds_its_neighbours_back_smoothly() {
        // 100 frames/s; frames 200..205 accept no share of the pass, the rest all of it.
        let at = |f: usize, s: f32| -> Result<Option<f32>, ()> {
            Ok((!(200..205).contains(&f)).then_some(s))
        };
        let alone = solve_shares(400, 100.0, false, at, |_| 0.0).unwrap();
        assert!(alone[199] == 1.0 && alone[202] == 0.0);
        let together = solve_shares(400, 100.0, true, at, |_| 0.0).unwrap();
        assert!((200..205).all(|f| together[f] == 0.0));
        let reach = (TAPER_S * 100.0) as usize;
        assert_eq!(together[204 + reach + 1], 1.0);
        assert_eq!(together[200 - reach - 1], 1.0);
        // A neighbour's share is the smoothstep of its distance to the held frames, whose
        // steepest slope is 1.5 / reach per frame.
        for f in (170usize..200).chain(205..235) {
            let d = f.abs_diff(if f < 200 { 200 } else { 204 }) as f32 / reach as f32;
            let d = d.min(1.0);
            let taper = d * d * (3.0 - 2.0 * d);
            assert!(
                (together[f] - taper).abs() < 1e-5,
                "{f}: {} {taper}",
                together[f]
            );
            assert!((together[f] - together[f - 1]).abs() <= 1.5 / reach as f32 + 1e-5);
        }
        assert!(together[190] < 1.0 && together[214] < 1.0);
    }
}
