//! The primitive library: what `odori analyze` writes and `odori synth` reads back. A
//! documented, versioned JSON (see README, "The library file"); every field is a plain
//! value so other tools can read it without odori.

use super::params::AnalysisParams;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The format name in every library file.
pub const FORMAT: &str = "odori-library";
/// Bumped whenever a field changes meaning; readers refuse other versions.
pub const VERSION: u32 = 2;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Library {
    pub format: String,
    pub version: u32,
    pub source: Source,
    pub params: AnalysisParams,
    /// Keys `left_hand`, `right_hand`, `left_foot`, `right_foot`.
    pub effectors: BTreeMap<String, EffectorAnalysis>,
    pub labels: Vec<LabelInfo>,
    pub primitives: Vec<Primitive>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Source {
    pub file: String,
    /// SHA-256 of the file's bytes, hex.
    pub sha256: String,
    pub frames: usize,
    pub frame_rate: f64,
}

/// An interval of the clip: frames `[start_frame, end_frame)`, seconds likewise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Span {
    pub start_frame: usize,
    pub end_frame: usize,
    pub start_s: f64,
    pub end_s: f64,
}

impl Span {
    pub fn new(start: usize, end: usize, rate: f64) -> Span {
        Span {
            start_frame: start,
            end_frame: end,
            start_s: start as f64 / rate,
            end_s: end as f64 / rate,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    #[serde(flatten)]
    pub span: Span,
    pub label: String,
    /// Normalised DTW distance to its label's centre (the medoid segment), metres.
    pub distance: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sequence {
    pub labels: Vec<String>,
    pub support: usize,
    /// 0 for top-level; larger is lower in the hierarchy.
    pub level: usize,
    pub registered: bool,
    pub rule: String,
    pub occurrences: Vec<Span>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ambiguity {
    /// `A1`, `A2`…, numbered over the effectors in order: what `--decide` names.
    #[serde(default)]
    pub id: String,
    pub a: Vec<String>,
    pub b: Vec<String>,
    pub at: Span,
    pub kept: Vec<String>,
    /// Whether `kept` is the user's decision rather than the default (the more frequent).
    #[serde(default)]
    pub decided: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EffectorAnalysis {
    /// False when the capture has no markers or joints for this end effector (a lower-body
    /// gait capture's hands): it then has no segments, rather than a rest pose labelled as
    /// if it had been performed.
    #[serde(default = "recorded_default")]
    pub recorded: bool,
    pub segments: Vec<Segment>,
    pub sequences: Vec<Sequence>,
    pub ambiguities: Vec<Ambiguity>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabelInfo {
    /// `H0, H1…` for hand labels, `F0…` for foot labels.
    pub name: String,
    pub count: usize,
    /// Where its centre (medoid) segment is: effector and segment index.
    pub centre_effector: String,
    pub centre_segment: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Member {
    pub effector: String,
    pub labels: Vec<String>,
}

/// The averaged trajectory of a primitive, at the source's frame rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Average {
    pub frame_rate: f64,
    /// Body-frame positions of each effector, metres, per frame.
    pub effectors: BTreeMap<String, Vec<[f64; 3]>>,
    /// The humanoid's 31 joint angles per frame, radians.
    pub angles: Vec<Vec<f64>>,
    /// The waist relative to where the primitive starts, in the starting heading's frame:
    /// forward, left, up (metres) and the turn about the vertical (radians), per frame.
    pub root: Vec<[f64; 4]>,
    /// The waist's height above the floor per frame (metres).
    pub root_height: Vec<f64>,
    /// The waist's lean: its orientation with the heading (the turn about the vertical)
    /// taken out, as a unit quaternion `[x, y, z, w]` per frame. Version 2.
    pub root_tilt: Vec<[f64; 4]>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Primitive {
    pub name: String,
    pub members: Vec<Member>,
    pub occurrences: Vec<Span>,
    pub average: Average,
}

impl Library {
    /// Reads a library file, refusing other formats and versions.
    pub fn from_json(text: &str, file: &std::path::Path) -> Result<Library, super::AnalysisError> {
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| super::AnalysisError::Library {
                file: file.to_path_buf(),
                what: format!("line {}: {e}", e.line()),
            })?;
        if v["format"] != FORMAT {
            return Err(super::AnalysisError::Library {
                file: file.to_path_buf(),
                what: format!("not an {FORMAT} file"),
            });
        }
        if v["version"] != VERSION {
            return Err(super::AnalysisError::Library {
                file: file.to_path_buf(),
                what: format!(
                    "library version {} (this odori reads version {VERSION}); re-run odori analyze",
                    v["version"]
                ),
            });
        }
        serde_json::from_value(v).map_err(|e| super::AnalysisError::Library {
            file: file.to_path_buf(),
            what: e.to_string(),
        })
    }
}

fn recorded_default() -> bool {
    true
}
