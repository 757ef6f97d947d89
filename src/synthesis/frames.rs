//! Where the ZMP stays out, frame by frame. A fraction inside says how much of a motion a
//! robot can stand in, not why the rest cannot be: a researcher deciding whether to trust
//! the filter on a capture needs to see whether the frames left outside sit at a foot's
//! landing or lift-off (where a detector's threshold, a heel strike's impact or a toe-off
//! decides the polygon within a frame or two), a few millimetres out, or in the middle of a
//! stance, where the motion itself asks what the robot cannot give.

use super::support::Contact;
use glam::DVec2;
use serde::Serialize;
use std::fmt::Write;

/// A frame within this of a foot landing or lifting off counts as at a contact change
/// (seconds): three frames of a 30 Hz capture, about the ZMP smoothing's reach (±2σ).
pub const NEAR_CHANGE_S: f64 = 0.1;

/// A frame this close outside the polygon counts as only just out (metres): under the
/// filter's own margin, and under a capture's marker noise on a foot.
pub const JUST_OUT_M: f64 = 0.01;

/// A frame whose vertical ground reaction is under this fraction of the body's weight
/// counts as lightly loaded: in flight the floor carries nothing, standing it carries the
/// body, and between (pushing off, landing) the ZMP, moment over load, swings far for a
/// small moment. On twelve of the fourteen real files 99 % of the supported frames carry
/// more (the first percentile is 0.55–1.0 body weights); under it are 3.2 % of the
/// pirouette's and 1.8 % of the kata's.
pub const LIGHT_LOAD: f64 = 0.5;

/// One frame's ZMP against its support polygon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameZmp {
    pub zmp: DVec2,
    /// The vertical ground reaction as a fraction of the body's weight (see
    /// [`super::zmp::ZmpFrame::load`]).
    pub load: f64,
    /// Signed distance outside the polygon (metres, negative inside); `None` where no foot,
    /// knee or hand is on the floor.
    pub outside_m: Option<f64>,
    /// Outside, and over a foot on or near the floor that the contact test calls in the air
    /// (see [`super::unseen`]).
    pub over_a_foot_called_in_the_air: bool,
}

/// The supported frames whose ZMP is outside, by where they are.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct OutsideFrames {
    /// All supported frames with the ZMP outside the polygon.
    pub frames: usize,
    /// Of those, how many are within [`NEAR_CHANGE_S`] of a foot landing or lifting off.
    pub near_contact_change: usize,
    /// Of the rest (in the middle of a stance), how many are within [`JUST_OUT_M`].
    pub mid_stance_just_out: usize,
    /// The rest: in the middle of a stance, further out.
    pub mid_stance_far: usize,
    /// All supported frames (inside or out) within [`NEAR_CHANGE_S`] of a contact change:
    /// what share of the frames out would be there by chance. In a walk most frames are
    /// (the treadmill gait: 73 %); in a kata with long stances a third (CMU 135_02: 32 %).
    pub supported_near_contact_change: usize,
    /// Of all the frames outside (across the three kinds above), how many have the ZMP over
    /// a foot on or near the floor that the contact test calls in the air (see
    /// [`super::unseen`]): weight on a support the polygon does not count.
    pub over_a_foot_called_in_the_air: usize,
    /// Of all the frames outside, how many have the waist moved as far as the filter lets
    /// it ([`super::balance::BalanceParams::max_shift`]): the filter had no more room there.
    pub waist_at_its_limit: usize,
    /// Of all the frames outside, how many carry under [`LIGHT_LOAD`] of the body's weight.
    pub light_load: usize,
}

/// The frames a filter put outside that the input had inside: what the fraction inside
/// hides when a pass trades them for others (the worst frame's guard holds only the worst).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ThrownOut {
    pub frames: usize,
    /// The furthest of them outside (metres; 0 when none).
    pub worst_m: f64,
}

/// Compares the filter's output (`after`) with its input (`before`), frame by frame.
pub fn thrown_out(before: &[FrameZmp], after: &[FrameZmp]) -> ThrownOut {
    let mut t = ThrownOut::default();
    for (b, a) in before.iter().zip(after) {
        if let (Some(b), Some(a)) = (b.outside_m, a.outside_m) {
            if b <= 0.0 && a > 0.0 {
                t.frames += 1;
                t.worst_m = t.worst_m.max(a);
            }
        }
    }
    t
}

/// How many frames `f` is from the nearest of the `sorted` frames (`None` when there are
/// none).
pub(super) fn to_nearest(sorted: &[usize], f: usize) -> Option<usize> {
    let i = sorted.partition_point(|&c| c < f);
    [i.checked_sub(1), Some(i)]
        .into_iter()
        .flatten()
        .filter_map(|j| sorted.get(j))
        .map(|&c| c.abs_diff(f))
        .min()
}

/// Per frame: seconds to the nearest frame where either foot's contact changes (`None` when
/// it never does).
pub fn to_contact_change(contacts: &[Contact], rate: f64) -> Vec<Option<f64>> {
    let changes: Vec<usize> = (1..contacts.len())
        .filter(|&f| contacts[f] != contacts[f - 1])
        .collect();
    (0..contacts.len())
        .map(|f| to_nearest(&changes, f).map(|d| d as f64 / rate))
        .collect()
}

/// Sorts the frames outside by where they are.
pub fn outside_frames(per_frame: &[FrameZmp], contacts: &[Contact], rate: f64) -> OutsideFrames {
    let near = to_contact_change(contacts, rate);
    let mut o = OutsideFrames::default();
    for (f, z) in per_frame.iter().enumerate() {
        let close = near.get(f).copied().flatten();
        let close = close.is_some_and(|s| s <= NEAR_CHANGE_S + 1e-9);
        o.supported_near_contact_change += usize::from(close && z.outside_m.is_some());
        let Some(d) = z.outside_m.filter(|&d| d > 0.0) else {
            continue;
        };
        o.frames += 1;
        o.light_load += usize::from(z.load < LIGHT_LOAD);
        if close {
            o.near_contact_change += 1;
        } else if d <= JUST_OUT_M {
            o.mid_stance_just_out += 1;
        } else {
            o.mid_stance_far += 1;
        }
    }
    o
}

/// The frame table `odori balance --frames` writes: per frame, the feet on the floor, the
/// ZMP and its distance outside the polygon before and after (millimetres, negative inside,
/// empty where nothing supports), the time to the nearest contact change, before and after
/// whether a frame outside is over a foot the contact test calls in the air (1 or 0), and
/// the vertical ground reaction before and after (body weights).
pub fn frames_csv(
    before: &[FrameZmp],
    after: &[FrameZmp],
    contacts: &[Contact],
    rate: f64,
) -> String {
    let near = to_contact_change(contacts, rate);
    let mut s = String::from(
        "frame,time_s,left_on_floor,right_on_floor,zmp_x_before_m,zmp_y_before_m,outside_before_mm,zmp_x_after_m,zmp_y_after_m,outside_after_mm,to_contact_change_s,over_a_foot_in_the_air_before,over_a_foot_in_the_air_after,load_before,load_after\n",
    );
    let mm = |d: Option<f64>| d.map_or(String::new(), |d| format!("{:.2}", 1000.0 * d));
    for (f, ((b, a), c)) in before.iter().zip(after).zip(contacts).enumerate() {
        let _ = writeln!(
            s,
            "{f},{:.4},{},{},{:.4},{:.4},{},{:.4},{:.4},{},{},{},{},{:.3},{:.3}",
            f as f64 / rate,
            u8::from(c.left),
            u8::from(c.right),
            b.zmp.x,
            b.zmp.y,
            mm(b.outside_m),
            a.zmp.x,
            a.zmp.y,
            mm(a.outside_m),
            near[f].map_or(String::new(), |t| format!("{t:.4}")),
            u8::from(b.over_a_foot_called_in_the_air),
            u8::from(a.over_a_foot_called_in_the_air),
            b.load,
            a.load
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(left: bool, right: bool) -> Contact {
        Contact { left, right }
    }

    fn z(outside_m: Option<f64>) -> FrameZmp {
        FrameZmp {
            zmp: DVec2::ZERO,
            load: 1.0,
            outside_m,
            over_a_foot_called_in_the_air: false,
        }
    }

    #[test]
    fn the_time_to_a_contact_change_counts_from_the_frame_that_changes() {
        // 10 frames/s; the right foot lands at frame 3 and the left lifts at frame 7.
        let contacts: Vec<Contact> = (0..10).map(|f| c(f < 7, f >= 3)).collect();
        let t = to_contact_change(&contacts, 10.0);
        let want = [0.3, 0.2, 0.1, 0.0, 0.1, 0.2, 0.1, 0.0, 0.1, 0.2];
        for (f, w) in want.iter().enumerate() {
            assert!((t[f].unwrap() - w).abs() < 1e-12, "frame {f}: {:?}", t[f]);
        }
        assert_eq!(to_contact_change(&[c(true, false); 4], 10.0), [None; 4]);
    }

    #[test]
    fn frames_outside_are_sorted_by_where_they_are() {
        // 10 frames/s, one change at frame 5: frames 4–6 are near it.
        let contacts: Vec<Contact> = (0..12).map(|f| c(true, f >= 5)).collect();
        let d = [
            Some(0.2),   // 0: mid stance, far
            Some(0.005), // 1: mid stance, just out
            Some(-0.02), // 2: inside
            None,        // 3: unsupported
            Some(0.3),   // 4: near the change
            Some(0.001), // 5: near the change
            Some(0.0),   // 6: on the edge counts as inside
            Some(0.01),  // 7: just out (the bound is inclusive)
            Some(0.011), // 8: far, and carrying a tenth of the weight
            Some(-1.0),
            Some(-1.0),
            Some(-1.0),
        ];
        let mut per: Vec<FrameZmp> = d.iter().map(|&x| z(x)).collect();
        per[8].load = 0.1;
        // Light, but inside: not counted.
        per[9].load = 0.1;
        let o = outside_frames(&per, &contacts, 10.0);
        assert_eq!(
            o,
            OutsideFrames {
                frames: 6,
                near_contact_change: 2,
                mid_stance_just_out: 2,
                mid_stance_far: 2,
                // Frames 4, 5 and 6 (3 has no support).
                supported_near_contact_change: 3,
                light_load: 1,
                ..Default::default()
            }
        );
    }

    #[test]
    fn a_frame_is_thrown_out_when_the_input_had_it_inside() {
        let before = [
            z(Some(-0.01)),
            z(Some(0.0)),
            z(Some(0.02)),
            z(None),
            z(Some(-0.3)),
        ];
        let after = [
            z(Some(0.004)),
            z(Some(0.05)),
            z(Some(0.03)),
            z(Some(0.9)),
            z(Some(-0.2)),
        ];
        let t = thrown_out(&before, &after);
        assert_eq!(t.frames, 2);
        assert!((t.worst_m - 0.05).abs() < 1e-12);
        assert_eq!(thrown_out(&after, &after), ThrownOut::default());
    }

    #[test]
    fn the_frame_table_has_a_row_per_frame_and_leaves_unsupported_distances_empty() {
        let contacts = [c(true, false), c(false, false)];
        let before = [z(Some(0.0123)), z(None)];
        let mut after = [z(Some(-0.004)), z(None)];
        after[1].over_a_foot_called_in_the_air = true;
        after[0].load = 0.25;
        let t = frames_csv(&before, &after, &contacts, 100.0);
        let rows: Vec<&str> = t.lines().collect();
        assert_eq!(rows.len(), 3);
        assert_eq!(
            rows[1],
            "0,0.0000,1,0,0.0000,0.0000,12.30,0.0000,0.0000,-4.00,0.0100,0,0,1.000,0.250"
        );
        assert_eq!(
            rows[2],
            "1,0.0100,0,0,0.0000,0.0000,,0.0000,0.0000,,0.0000,0,1,1.000,1.000"
        );
    }
}
