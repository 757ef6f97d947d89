//! A new dance from a sequence of primitive names (SPEC §3): each primitive of the library
//! becomes a motion, each is placed so its support foot lands where the previous one's is,
//! and a join fills the seam. The result is one continuous motion of the humanoid, every
//! piece standing on the floor its capture stood on.

use super::clip::{primitive_motion, Placement};
use super::feet::Feet;
use super::join::{
    align, choose_support, seam_frames, seam_heights, transition, JoinParams, JoinReport,
};
use super::SynthesisError;
use crate::analysis::library::Library;
use crate::humanoid::{Model, Motion};

/// Where each primitive landed in the composed motion.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Piece {
    pub name: String,
    /// Frames `[start, end)` of the output that are the primitive itself.
    pub start: usize,
    pub end: usize,
}

/// A join between two pieces: its inserted frames are `[start, end)`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Join {
    pub start: usize,
    pub end: usize,
    #[serde(flatten)]
    pub report: JoinReport,
}

/// The composed dance.
#[derive(Debug, Clone, PartialEq)]
pub struct Composition {
    pub motion: Motion,
    pub pieces: Vec<Piece>,
    pub joins: Vec<Join>,
}

/// Splits a sequence like `"P2 P0, P2"` into names.
pub fn parse_sequence(text: &str) -> Vec<String> {
    text.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

/// Composes `sequence` (repeated `loops` times) from `library` (named `library_name` in
/// messages).
pub fn compose(
    model: &Model,
    library: &Library,
    library_name: &str,
    sequence: &[String],
    loops: usize,
    params: &JoinParams,
) -> Result<Composition, SynthesisError> {
    if sequence.is_empty() {
        return Err(SynthesisError::EmptySequence);
    }
    if loops == 0 {
        return Err(SynthesisError::ZeroLoop);
    }
    if library.primitives.is_empty() {
        return Err(SynthesisError::NoPrimitives {
            library: library_name.into(),
        });
    }
    let mut clips = Vec::new();
    for name in sequence {
        let p = library
            .primitives
            .iter()
            .find(|p| p.name.eq_ignore_ascii_case(name))
            .ok_or_else(|| SynthesisError::UnknownPrimitive {
                name: name.clone(),
                library: library_name.into(),
                known: library
                    .primitives
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(" "),
            })?;
        clips.push(primitive_motion(p, library_name)?);
    }
    let rate = clips[0].frame_rate;
    let feet = Feet::new(model)?;
    // The floor the library's capture stood on, which every primitive keeps.
    let all = model.fk_all(clips.iter().flat_map(|c| c.frames.iter()))?;
    let floor = feet.floor(&all);
    drop(all);
    let window = seam_frames(rate);
    let mut out: Vec<crate::humanoid::Pose> = Vec::new();
    let mut pieces: Vec<Piece> = Vec::new();
    let mut joins = Vec::new();
    for clip in (0..loops).flat_map(|_| clips.iter()) {
        if let Some(last) = pieces.last() {
            let a = &out[last.start..last.end];
            let head = &clip.frames[..clip.frames.len().min(window)];
            let tail = &a[a.len().saturating_sub(window)..];
            let ta = model.fk_all(tail)?;
            let tb = model.fk_all(head)?;
            let (a_last, b_first) = (ta.last().expect("frames"), &tb[0]);
            let support = choose_support(&feet, &ta, &tb, rate, floor).ok_or_else(|| {
                let h = seam_heights(&feet, a_last, b_first, floor);
                SynthesisError::NoSupport {
                    join: joins.len() + 1,
                    from: last.name.clone(),
                    to: clip.name.clone(),
                    left: h[0],
                    right: h[1],
                }
            })?;
            let placement = align(&feet, a_last, b_first, support);
            let b: Vec<_> = clip.frames.iter().map(|x| placement.apply(x)).collect();
            let (frames, report) = transition(model, &feet, a, &b, support, rate, params)?;
            let start = out.len();
            out.extend(frames);
            joins.push(Join {
                start,
                end: out.len(),
                report,
            });
            let start = out.len();
            out.extend(b);
            pieces.push(Piece {
                name: clip.name.clone(),
                start,
                end: out.len(),
            });
        } else {
            let b: Vec<_> = clip
                .frames
                .iter()
                .map(|x| Placement::IDENTITY.apply(x))
                .collect();
            out.extend(b);
            pieces.push(Piece {
                name: clip.name.clone(),
                start: 0,
                end: out.len(),
            });
        }
    }
    Ok(Composition {
        motion: Motion {
            name: sequence.join(" "),
            frame_rate: rate,
            frames: out,
        },
        pieces,
        joins,
    })
}
