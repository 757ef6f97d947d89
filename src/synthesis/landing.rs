//! A foot that lands a few milliseconds sooner, or lifts off a few later, than the contact
//! test says. The test calls a foot on the floor once it is within a few centimetres and
//! slower than a threshold, and a landing heel is still moving at the frame before: there
//! the dancer's ZMP is often over the landing foot already (its weight going onto it), and
//! at a lift-off still over the foot that has just left. On the repository's captures the
//! frames the filter leaves outside sit within a frame or two of such a change (CMU 85_02:
//! five of its nine, the ZMP over the foot the test calls in the air). No waist shift moves
//! the ZMP across a stride in a frame; a robot can put its foot down a frame sooner. So with
//! local steps, where the dancer's ZMP leans on a foot the frame or two before it lands (or
//! after it lifts off), that foot is held on the floor at its landing (lift-off) pose for
//! those frames, and its way in (out) is played a little faster to get there, over the same
//! [`BLEND_S`] as a set-down foot: held without it, the foot would stop dead a frame early.
//! Only a few frames each way ([`SOONER_S`]), and only where the ZMP leans on the foot:
//! a contact held longer everywhere (BENCHMARKS.md, "Where the frames left outside are")
//! made a foot skimming the floor in a hop's flight or a kata's slide a support its ZMP
//! never reaches.

use super::feet::{Feet, Side};
use super::flat::{blend, runs, BLEND_S};
use super::setdown::{leans, lowest, Judged, SetDown, SET_DOWN_M};
use glam::Affine3A;

/// The most a foot is put down sooner or lifted later (seconds): four frames at 120 Hz, one
/// at 30 Hz.
pub const SOONER_S: f32 = 0.034;

/// Moves `targets` (the feet per frame, left and right, from `original`) so each foot lands
/// sooner and lifts later where the ZMP leans on it (see the module doc), marking the
/// frames it moved in `moved` and counting them in `out`. Frames already in `moved` (a foot
/// set down) are left alone: a landing's way in starts after them, a lift-off's way out
/// ends before them.
pub(super) fn land_sooner(
    feet: &Feet,
    original: &[[Affine3A; 2]],
    targets: &mut [[Affine3A; 2]],
    moved: &mut [Vec<bool>; 2],
    judged: &Judged<'_>,
    rate: f32,
    out: &mut SetDown,
) {
    let n = original.len();
    let most = ((SOONER_S * rate).round() as usize).max(1);
    let half = ((BLEND_S * rate).round() as usize).max(1);
    for side in [Side::Left, Side::Right] {
        let i = side.index();
        let on: Vec<bool> = judged.touching.iter().map(|c| c.on(side)).collect();
        let spans = runs(&on);
        // Frames a foot in the air may be moved in: the gap between two contacts, split at
        // its middle between the lift-off before and the landing after.
        for (k, span) in spans.iter().enumerate() {
            let (a, b) = (span.start, span.end);
            let before = if k == 0 {
                0
            } else {
                (spans[k - 1].end + a) / 2
            };
            let after = spans.get(k + 1).map_or(n, |s| (b + s.start) / 2);
            let low = |g: usize| lowest(feet, &original[g][i], side) < SET_DOWN_M;
            // Landing: frames a−1, a−2, … while the ZMP leans on the foot as it lands.
            let planted = original[a][i];
            // Not into frames already moved (a still foot set down just before).
            let start = a.saturating_sub(half).max(before);
            let start = (start..a)
                .rev()
                .find(|&g| moved[i][g])
                .map_or(start, |g| g + 1);
            // At least a frame of the way in is left to play faster (none before the
            // motion's first frame).
            let room = if start == 0 {
                a
            } else {
                (a - start).saturating_sub(1)
            };
            let sooner = (1..=most.min(room))
                .take_while(|&d| low(a - d) && leans(feet, &planted, side, judged, a - d))
                .count();
            if sooner > 0 {
                let hold = a - sooner;
                for g in start..a {
                    targets[g][i] = if g >= hold {
                        planted
                    } else {
                        // Frame g shows the way in as it was at `t`, reaching the landing at
                        // `hold` instead of `a`.
                        let t = start as f32
                            + (g - start) as f32 * (a - start) as f32 / (hold - start) as f32;
                        at(original, i, t)
                    };
                    moved[i][g] = true;
                }
                out.landed_sooner[i] += 1;
                out.held_frames[i] += sooner;
                out.landing_frames[i] += a - start;
            }
            // Lift-off: frames b, b+1, … while the ZMP still leans on the foot just left.
            if b >= n {
                continue;
            }
            let planted = original[b - 1][i];
            let end = (b + half).min(after);
            let end = (b..end).find(|&g| moved[i][g]).unwrap_or(end);
            let room = if end == n {
                end - b
            } else {
                (end - b).saturating_sub(1)
            };
            let later = (0..most.min(room))
                .take_while(|&d| low(b + d) && leans(feet, &planted, side, judged, b + d))
                .count();
            if later == 0 {
                continue;
            }
            let hold = b + later;
            for g in b..end {
                targets[g][i] = if g < hold {
                    planted
                } else {
                    let t = b as f32 + (g - hold) as f32 * (end - b) as f32 / (end - hold) as f32;
                    at(original, i, t)
                };
                moved[i][g] = true;
            }
            out.lifted_later[i] += 1;
            out.held_frames[i] += later;
            out.landing_frames[i] += end - b;
        }
    }
}

/// Foot `i` at the fractional frame `t`, between the two frames about it.
fn at(poses: &[[Affine3A; 2]], i: usize, t: f32) -> Affine3A {
    let f = (t.floor().max(0.0) as usize).min(poses.len() - 1);
    let g = (f + 1).min(poses.len() - 1);
    blend(&poses[f][i], &poses[g][i], (t - f as f32).clamp(0.0, 1.0))
}
