//! A long capture costs this machine minutes of search per second of motion: a search
//! that got stuck late, or was stopped, goes on from its file instead of starting again.
//! What is kept must be the earlier file's targets themselves: rebuilt from offsets they
//! round in the last bit, and a robot at the edge of falling parts from its search on that.

use crate::humanoid::Motion;
use crate::simulation::SimulationError;

/// An earlier search's motion to go on from (`odori simulate --track-resume`): its offsets
/// up to `at_s` are kept, and the search starts again there, with its own settings. A
/// search that got stuck late (or was stopped) need not be run again from the start: a
/// long capture costs this machine minutes per second of motion.
#[derive(Debug, Clone, Copy)]
pub struct Resume<'a> {
    /// The earlier search's output (`--track`) for the same motion.
    pub tracked: &'a Motion,
    /// Seconds into the motion; the knot at or before it is where the search goes on.
    pub at_s: f64,
}

/// The offsets an earlier search added to `motion`, at its knots up to frame `upto`: the
/// tracked angles less the motion's (the motion's root is untouched by a search, which
/// tells a tracked version of this motion from another).
pub(super) fn earlier_knots(
    motion: &Motion,
    tracked: &Motion,
    s0: usize,
    w: usize,
    upto: usize,
) -> Result<Vec<Vec<f32>>, SimulationError> {
    if tracked.len() != motion.len() {
        return Err(SimulationError::NotTracked(format!(
            "it has {} frames, this motion {}",
            tracked.len(),
            motion.len()
        )));
    }
    for (f, (x, y)) in tracked.frames.iter().zip(&motion.frames).enumerate() {
        let off = (x.root_position - y.root_position).length();
        if off.is_nan() || off >= 1e-4 || x.angles.len() != y.angles.len() {
            return Err(SimulationError::NotTracked(format!(
                "frame {f}'s waist is {off:.4} m from this motion's"
            )));
        }
    }
    let knots = (0..=(upto.saturating_sub(s0) / w))
        .map(|i| {
            let f = s0 + i * w;
            tracked.frames[f]
                .angles
                .iter()
                .zip(&motion.frames[f].angles)
                .map(|(x, y)| x - y)
                .collect()
        })
        .collect();
    Ok(knots)
}
