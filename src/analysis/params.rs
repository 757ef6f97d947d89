//! The analysis parameters, their units and defaults, checked before anything runs (a bad
//! value is an error naming the parameter and why), so a library records exactly what it
//! was made with.

use super::AnalysisError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Local cost of the DP matching.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DtwCost {
    /// The paper's: S accumulates the Euclidean distance ‖a − b‖ of matched points.
    Euclidean,
    /// S accumulates ‖a − b‖², and D is the square root of the total (dtaidistance's form).
    SquaredSqrt,
}

/// What p(N) is measured in for association (SPEC §2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AssociationMeasure {
    /// The fraction of the clip's frames N's occurrences cover where they move: every
    /// effector's segments tile the same frames, so frames are a common unit.
    #[default]
    Frames,
    /// The fraction of the effector's moving segments inside N's occurrences.
    Segments,
}

/// Which body's points are segmented and labelled (SPEC §2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Body {
    /// The retargeted humanoid's palms and soles: every capture at one size and with one
    /// skeleton.
    #[default]
    Humanoid,
    /// The performer's own wrists and ankles, before retargeting.
    Capture,
}

/// Everything the analysis can be tuned by. Lengths in metres, times in seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnalysisParams {
    /// σ of the Gaussian smoothing of positions, seconds.
    pub sigma_s: f64,
    /// Shortest minimum segment, seconds.
    pub min_segment_s: f64,
    /// A speed minimum cuts only if it is at most (1 − this) × the lower of the speed peaks
    /// on either side (0..1).
    pub min_speed_drop: f64,
    /// A stretch whose peak speed stays below this (m/s) is at rest and is not cut. A floor:
    /// a capture whose own jitter is faster is cut at its jitter's speed
    /// ([`super::segment::capture_rest_speed`]).
    pub rest_speed: f64,
    pub dtw_cost: DtwCost,
    /// Segment trajectories are resampled to this rate (Hz) before DP matching: the shape of
    /// a movement needs no more, and the cost falls with the square of the rate.
    pub dtw_rate_hz: f64,
    /// …or finer where the effector moves fast: a segment gets at least one sample per this
    /// many metres of its path (m). Two samplings of one fast stroke at different tempi
    /// fall at different points of the path, up to half a spacing apart; that error must
    /// stay well under `label_threshold` or a repeat played slower reads as another
    /// movement.
    #[serde(default = "default_dtw_spacing_m")]
    pub dtw_spacing_m: f64,
    /// Two segments share a label when their DTW distance, divided by the sum of their
    /// lengths in frames, is below this (metres per matched sample).
    pub label_threshold: f64,
    /// Segments whose durations differ by more than this factor never share a label (their
    /// distance is infinite): DP matching would otherwise let a long still stretch absorb a
    /// short movement that starts or ends at the same place.
    pub max_duration_ratio: f64,
    /// Fewest occurrences of a label sequence to be frequent.
    pub min_support: usize,
    /// Longest label sequence searched, in segments.
    pub max_sequence: usize,
    /// Cross-effector association needs p(A∩B) / (p(A) p(B)) at least this.
    pub association_threshold: f64,
    /// What p(N) is measured in.
    #[serde(default)]
    pub association_measure: AssociationMeasure,
    /// The user's cut for each ambiguity, as numbered by `odori analyze --explain` (`A3`):
    /// 1 keeps its first alternative (the default), 2 its second. SPEC §2.6 leaves the cut
    /// to the user; the library records what was decided.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub decisions: BTreeMap<String, u8>,
    /// Cut on the motion's own clock ([`super::tempo`]): a phrase repeated slower is cut as
    /// the original. On by default; a library written before the clock existed was cut in
    /// real time and reads back with `false`.
    #[serde(default)]
    pub tempo: bool,
    /// Set by the analysis to the body it segmented and labelled.
    #[serde(default)]
    pub body: Body,
}

/// 6 cm: a sampling falls on average a quarter spacing (1.5 cm, half the label threshold)
/// from another sampling of the same path. A library written before the parameter existed
/// was sampled in time only; it reads back with this value.
fn default_dtw_spacing_m() -> f64 {
    0.06
}

impl Default for AnalysisParams {
    fn default() -> Self {
        AnalysisParams {
            sigma_s: 0.06,
            min_segment_s: 0.2,
            min_speed_drop: 0.2,
            rest_speed: 0.15,
            dtw_cost: DtwCost::Euclidean,
            dtw_rate_hz: 30.0,
            dtw_spacing_m: default_dtw_spacing_m(),
            label_threshold: 0.03,
            max_duration_ratio: 2.0,
            min_support: 2,
            max_sequence: 6,
            association_threshold: 3.0,
            association_measure: AssociationMeasure::Frames,
            decisions: BTreeMap::new(),
            tempo: true,
            body: Body::Humanoid,
        }
    }
}

impl AnalysisParams {
    /// Checks every value; the error names the first bad one.
    pub fn check(self) -> Result<AnalysisParams, AnalysisError> {
        let bad = |name: &'static str, value: f64, why: &'static str| {
            Err(AnalysisError::BadParameter { name, value, why })
        };
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.sigma_s) || self.sigma_s > 1.0 {
            return bad("sigma_s", self.sigma_s, "must be in (0, 1] seconds");
        }
        if !pos(self.min_segment_s) || self.min_segment_s > 10.0 {
            return bad(
                "min_segment_s",
                self.min_segment_s,
                "must be in (0, 10] seconds",
            );
        }
        if !(self.min_speed_drop.is_finite() && (0.0..1.0).contains(&self.min_speed_drop)) {
            return bad("min_speed_drop", self.min_speed_drop, "must be in [0, 1)");
        }
        if !(self.rest_speed.is_finite() && self.rest_speed >= 0.0) {
            return bad("rest_speed", self.rest_speed, "must be a speed ≥ 0 m/s");
        }
        if !pos(self.dtw_rate_hz) || self.dtw_rate_hz > 1000.0 {
            return bad("dtw_rate_hz", self.dtw_rate_hz, "must be in (0, 1000] Hz");
        }
        if !pos(self.dtw_spacing_m) {
            return bad(
                "dtw_spacing_m",
                self.dtw_spacing_m,
                "must be a positive distance in metres",
            );
        }
        if !pos(self.label_threshold) {
            return bad(
                "label_threshold",
                self.label_threshold,
                "must be a positive distance in metres",
            );
        }
        if !(self.max_duration_ratio.is_finite() && self.max_duration_ratio >= 1.0) {
            return bad(
                "max_duration_ratio",
                self.max_duration_ratio,
                "must be at least 1",
            );
        }
        if self.min_support < 2 {
            return bad(
                "min_support",
                self.min_support as f64,
                "must be at least 2 occurrences",
            );
        }
        if !(2..=32).contains(&self.max_sequence) {
            return bad(
                "max_sequence",
                self.max_sequence as f64,
                "must be 2..=32 segments",
            );
        }
        if !pos(self.association_threshold) {
            return bad(
                "association_threshold",
                self.association_threshold,
                "must be positive",
            );
        }
        for (id, &choice) in &self.decisions {
            let numbered = id
                .strip_prefix('A')
                .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
            if !numbered {
                return Err(AnalysisError::BadDecision {
                    id: id.clone(),
                    why: "an ambiguity is named A1, A2… as `odori analyze --explain` numbers them"
                        .into(),
                });
            }
            if !(1..=2).contains(&choice) {
                return Err(AnalysisError::BadDecision {
                    id: id.clone(),
                    why: format!("{choice} is no alternative: choose 1 or 2"),
                });
            }
        }
        Ok(self)
    }

    /// The decisions from `A3=2,A5=1`.
    pub fn parse_decisions(list: &str) -> Result<BTreeMap<String, u8>, AnalysisError> {
        let mut out = BTreeMap::new();
        for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let bad = |why: &str| AnalysisError::BadDecision {
                id: item.into(),
                why: why.into(),
            };
            let (id, choice) = item
                .split_once('=')
                .ok_or_else(|| bad("write it as A3=2 (the ambiguity, then 1 or 2)"))?;
            let choice: u8 = choice
                .trim()
                .parse()
                .map_err(|_| bad("the alternative is a number, 1 or 2"))?;
            out.insert(id.trim().to_string(), choice);
        }
        Ok(out)
    }

    pub fn sigma_s(mut self, v: f64) -> Self {
        self.sigma_s = v;
        self
    }

    pub fn label_threshold(mut self, v: f64) -> Self {
        self.label_threshold = v;
        self
    }

    pub fn dtw_cost(mut self, v: DtwCost) -> Self {
        self.dtw_cost = v;
        self
    }
}
