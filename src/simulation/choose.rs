//! The balance filter's figures come from the ZMP model, and the model can be wrong about
//! the robot. Through the default filter CMU 85_02's robot falls at 0.97 s, where the capture
//! as it was stands until 1.65 s, while the ZMP is inside more often (77 → 88 %). Leg tasks
//! take 01_01 from 2.50 s to 3.20 s, and CMU 131_01's walk from 1.25 s to 2.24 s, but fall
//! sooner than the capture on the EVaRT walk (0.57 s against 1.10 s). No one filter is
//! right for every motion. So `odori balance --physics` lets the simulation judge: every
//! filter odori has runs, and each result and the input itself are played on the
//! simulated robot. The one that stays up longest is handed over, and the input itself
//! where no filter does better. A robot engineer does the same by hand before a motion goes
//! to the robot.

use super::{simulate, SimParams, SimulationError};
use crate::humanoid::{Model, Motion};
use crate::synthesis::balance::{balance, BalanceParams, BalanceReport};
use serde::Serialize;

/// Fall times this close (seconds) are a tie; a tie goes to the motion whose ZMP is inside
/// more often, then to the smaller change.
pub const TIE_S: f64 = 0.05;

/// The filters tried, by the name the report gives them.
pub const FILTERS: [&str; 4] = ["input", "default", "flat_feet", "leg_tasks"];

/// One motion played on the robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trial {
    /// One of [`FILTERS`].
    pub filter: &'static str,
    /// When the robot fell (seconds into the motion), or `None`: it stood to the end.
    pub fell_at_s: Option<f64>,
    /// How long it stood: the fall's time, or the whole motion.
    pub stood_s: f64,
    /// ZMP inside the support polygon, of the supported frames (the filter's own measure).
    pub zmp_inside_fraction: f64,
    pub rms_change_deg: f64,
}

/// What the simulation chose.
#[derive(Debug, Clone)]
pub struct Judged {
    pub motion: Motion,
    /// The chosen filter's report; `None` where the input is handed over.
    pub report: Option<BalanceReport>,
    pub trials: Vec<Trial>,
    /// Index into `trials`.
    pub chosen: usize,
}

/// Runs every filter on `input` (with `base`'s margin and contact speed), simulates each
/// result and the input with `sim`, and keeps the one that stands longest. `progress` is
/// told which filter is being run or played.
pub fn balance_by_physics(
    model: &Model,
    input: &Motion,
    base: &BalanceParams,
    sim: &SimParams,
    progress: &dyn Fn(&str),
) -> Result<Judged, SimulationError> {
    // The second after a fall shows the robot going down; the judge needs only when.
    let sim = &SimParams {
        after_fall_s: 0.0,
        ..*sim
    };
    let mut trials = Vec::with_capacity(FILTERS.len());
    let mut results: Vec<(Motion, Option<BalanceReport>)> = Vec::with_capacity(FILTERS.len());
    for filter in FILTERS {
        let (motion, report) = match filter {
            "input" => (input.clone(), None),
            _ => {
                progress(filter);
                let p = BalanceParams {
                    flat_feet: filter == "flat_feet",
                    leg_tasks: filter == "leg_tasks",
                    ..*base
                };
                let (m, r) = balance(model, input, &p, &|_, _| {})?;
                (m, Some(r))
            }
        };
        progress(&format!("{filter} on the robot"));
        let (_, played) = simulate(model, &motion, sim, &|_, _| {})?;
        let fell_at_s = played.fall.as_ref().map(|f| f.time_s);
        trials.push(Trial {
            filter,
            fell_at_s,
            stood_s: fell_at_s.unwrap_or(played.duration_s),
            zmp_inside_fraction: report
                .as_ref()
                .map_or(f64::NAN, |r| r.after.zmp_inside_fraction),
            rms_change_deg: report.as_ref().map_or(0.0, |r| r.after.rms_change_deg),
        });
        results.push((motion, report));
    }
    // The input's ZMP figure is the filters' "before" (each measures it the same way).
    if let Some(r) = results.iter().find_map(|(_, r)| r.as_ref()) {
        trials[0].zmp_inside_fraction = r.before.zmp_inside_fraction;
    }
    let chosen = choose(&trials);
    let (motion, report) = results.swap_remove(chosen);
    Ok(Judged {
        motion,
        report,
        trials,
        chosen,
    })
}

/// The longest standing; among those within [`TIE_S`] of it, the ZMP inside most often,
/// then the smallest change.
pub fn choose(trials: &[Trial]) -> usize {
    let best = trials.iter().map(|t| t.stood_s).fold(f64::MIN, f64::max);
    let key = |t: &Trial| (t.zmp_inside_fraction, -t.rms_change_deg);
    let mut chosen: Option<usize> = None;
    for (i, t) in trials.iter().enumerate() {
        if t.stood_s < best - TIE_S {
            continue;
        }
        // Strictly better only: of equals the earlier stays (the input before a filter
        // that returned it).
        if chosen.is_none_or(|c| key(t) > key(&trials[c])) {
            chosen = Some(i);
        }
    }
    chosen.unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(filter: &'static str, stood_s: f64, inside: f64, rms: f64) -> Trial {
        Trial {
            filter,
            fell_at_s: Some(stood_s),
            stood_s,
            zmp_inside_fraction: inside,
            rms_change_deg: rms,
        }
    }

    #[test]
    fn the_longest_standing_wins_and_a_tie_goes_to_the_zmp_then_the_smaller_change() {
        let t = [
            trial("input", 1.39, 0.62, 0.0),
            trial("default", 1.38, 0.99, 1.7),
            trial("flat_feet", 1.10, 1.0, 2.0),
            trial("leg_tasks", 1.39, 0.62, 0.0),
        ];
        // 1.38 s ties 1.39 s; the default filter has the ZMP inside most often.
        assert_eq!(choose(&t), 1);
        let t = [
            trial("input", 2.52, 0.78, 0.0),
            trial("default", 1.14, 0.84, 2.4),
            trial("flat_feet", 1.5, 0.9, 3.0),
            trial("leg_tasks", 2.52, 0.78, 0.0),
        ];
        // Leg tasks returned the input: the same motion, no change; the input wins.
        assert_eq!(choose(&t), 0);
        let t = [
            trial("input", 2.47, 0.96, 0.0),
            trial("default", 2.50, 1.0, 0.4),
            trial("flat_feet", 2.0, 1.0, 1.0),
            trial("leg_tasks", 3.80, 1.0, 3.3),
        ];
        assert_eq!(choose(&t), 3);
    }
}
