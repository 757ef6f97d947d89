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

#[cfg(test)]
mod tests {
    use super::{wrong_frames, Steps};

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
}
