//! The repeats benchmark (issue 11): does a movement the dancer repeats read as a repeat?
//! A real snippet is laid end to end with copies of itself — unchanged, mirrored with the
//! humanoid's own mirror, played ×0.8 and ×1.25 as long — and with distractor snippets
//! from other captures, every join a short cross-fade. After analysis, each pair of copies
//! is scored frame by frame: the fraction of frames at which an effector carries the same
//! label in both (the opposite-side effector for a mirrored copy, the same phase for a
//! stretched one). Repeats should agree, distractors should not.
//!
//! Nothing here is tuned on its own output: the snippets are real capture, and the truth
//! (which frames are copies of which) comes from the construction, not from the analysis.

use super::library::Library;
use crate::humanoid::{mirror, HumanoidError, Model, Motion, Pose};
use glam::Vec3;

/// How a piece of the benchmark capture was made from the snippet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Variant {
    Same,
    Mirrored,
    /// Played `f` times as long.
    Stretched(f32),
    /// The `k`-th distractor.
    Distractor(usize),
}

/// One piece of the capture: frames `[start, start + len)` of the built motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    pub variant: Variant,
    pub start: usize,
    pub len: usize,
}

/// The built capture and where each piece lies in it.
#[derive(Debug, Clone)]
pub struct RepeatsCapture {
    pub motion: Motion,
    pub pieces: Vec<Piece>,
    /// Frames of each cross-fade (blended, belonging to neither piece).
    pub fade: usize,
}

/// Frame-level agreement of one kind of pair.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Agreement {
    /// Over every frame outside the cross-fades.
    pub frames: f64,
    /// Over the frames whose segment lies inside its piece in both copies: a segment that
    /// reaches across a join holds other movement too, so it is no copy of anything.
    pub inside: f64,
    /// The share of frames that are inside in that sense.
    pub inside_share: f64,
}

/// Agreement per kind of pair; `None` where no pair of that kind exists.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Scores {
    pub same: Option<Agreement>,
    pub mirrored: Option<Agreement>,
    pub stretched: Option<Agreement>,
    pub different: Option<Agreement>,
}

/// The order of pieces: every kind of repeat between distractors, the unchanged snippet
/// three times so that "same" is measured in different surroundings.
pub fn layout(distractors: usize) -> Vec<Variant> {
    let d = |k: usize| Variant::Distractor(k % distractors.max(1));
    let mut v = vec![
        Variant::Same,
        d(0),
        Variant::Same,
        Variant::Mirrored,
        d(1),
        Variant::Stretched(0.8),
        Variant::Same,
        Variant::Stretched(1.25),
        d(2),
    ];
    if distractors == 0 {
        v.retain(|x| !matches!(x, Variant::Distractor(_)));
    }
    v
}

/// The `seconds`-long window of `m` whose hands and feet move most (mean speed of the four
/// end effectors relative to the waist), searched every tenth of a second: a benchmark
/// snippet is a stretch of dancing, not of standing.
pub fn busiest_window(model: &Model, m: &Motion, seconds: f32) -> Result<Motion, HumanoidError> {
    let r = busiest_range(model, m, seconds)?;
    let rate = m.frame_rate;
    Ok(Motion {
        name: format!(
            "{} [{:.1}–{:.1} s]",
            m.name,
            r.start as f32 / rate,
            r.end as f32 / rate
        ),
        frame_rate: rate,
        frames: m.frames[r].to_vec(),
    })
}

/// The frames of [`busiest_window`].
pub fn busiest_range(
    model: &Model,
    m: &Motion,
    seconds: f32,
) -> Result<std::ops::Range<usize>, HumanoidError> {
    let rate = m.frame_rate;
    let n = ((seconds * rate).round() as usize).clamp(2, m.len().max(2));
    if m.len() <= n {
        return Ok(0..m.len());
    }
    let body = super::frames::to_body_frames(&super::frames::from_motion(model, m)?);
    let speed: Vec<f64> = (0..m.len() - 1)
        .map(|f| body.iter().map(|e| (e[f + 1] - e[f]).length()).sum())
        .collect();
    let mut prefix = vec![0.0];
    for s in &speed {
        prefix.push(prefix.last().unwrap() + s);
    }
    let step = ((rate / 10.0).round() as usize).max(1);
    let best = (0..m.len() - n)
        .step_by(step)
        .max_by(|&a, &b| {
            let (sa, sb) = (prefix[a + n - 1] - prefix[a], prefix[b + n - 1] - prefix[b]);
            sa.total_cmp(&sb).then(b.cmp(&a))
        })
        .unwrap_or(0);
    Ok(best..best + n)
}

/// A frame of something that can be laid end to end: a humanoid pose, or a capture's
/// landmarks.
pub trait Blend: Clone {
    /// The frame a fraction `w` of the way to `other`.
    fn blend(&self, other: &Self, w: f32) -> Self;
    /// Where the body stands (its waist).
    fn anchor(&self) -> Vec3;
    /// Moves the whole body by `d`.
    fn shift(&mut self, d: Vec3);
}

impl Blend for Pose {
    fn blend(&self, other: &Self, w: f32) -> Self {
        self.lerp(other, w)
    }
    fn anchor(&self) -> Vec3 {
        self.root_position
    }
    fn shift(&mut self, d: Vec3) {
        self.root_position += d;
    }
}

/// `n` frames, frame k interpolated at source frame `at(k)` (clamped; see
/// [`crate::humanoid::retime_frames`]).
pub fn retime<T: Blend>(frames: &[T], n: usize, at: impl Fn(usize) -> f32) -> Vec<T> {
    crate::humanoid::retime_frames(frames, n, at, T::blend)
}

/// The pieces of [`layout`], end to end: `snippet` as it is, `mirrored` (its mirror
/// image), stretched copies, and `distractors` (at the snippet's rate), each join a
/// cross-fade of `fade` frames, each piece moved on the floor to start where the previous
/// one stood, so the waist never jumps.
pub fn lay_out<T: Blend>(
    snippet: &[T],
    mirrored: &[T],
    distractors: &[Vec<T>],
    fade: usize,
) -> (Vec<T>, Vec<Piece>) {
    let stretched = |f: f32| {
        let n = ((snippet.len().max(1) - 1) as f32 * f).round() as usize + 1;
        retime(snippet, n, |k| k as f32 / f)
    };
    let mut frames: Vec<T> = Vec::new();
    let mut pieces = Vec::new();
    for variant in layout(distractors.len()) {
        let mut piece = match variant {
            Variant::Same => snippet.to_vec(),
            Variant::Mirrored => mirrored.to_vec(),
            Variant::Stretched(f) => stretched(f),
            Variant::Distractor(k) => distractors[k].clone(),
        };
        // The join: this piece's first `fade` frames blend with the last `fade` frames so
        // far, the piece shifted to start where that blend starts.
        let overlap = if frames.is_empty() {
            0
        } else {
            fade.min(frames.len()).min(piece.len() / 2)
        };
        let start = frames.len() - overlap;
        if let (Some(first), Some(at)) = (piece.first(), frames.get(start)) {
            let d = (at.anchor() - first.anchor()).with_z(0.0);
            piece.iter_mut().for_each(|p| p.shift(d));
        }
        for (j, p) in piece.iter().enumerate() {
            if j < overlap {
                let w = (j + 1) as f32 / (overlap + 1) as f32;
                frames[start + j] = frames[start + j].blend(p, w);
            } else {
                frames.push(p.clone());
            }
        }
        pieces.push(Piece {
            variant,
            start,
            len: piece.len(),
        });
    }
    (frames, pieces)
}

/// Lays the pieces of [`layout`] end to end ([`lay_out`]), joined by cross-fades of
/// `fade_s` seconds, mirrored with the humanoid's own mirror. Distractors are resampled to
/// the snippet's rate.
pub fn build(
    model: &Model,
    snippet: &Motion,
    distractors: &[Motion],
    fade_s: f32,
) -> Result<RepeatsCapture, HumanoidError> {
    let rate = snippet.frame_rate;
    let fade = (fade_s * rate).round() as usize;
    let mirrored = mirror::mirror(model, snippet)?;
    let others: Vec<Vec<Pose>> = distractors
        .iter()
        .map(|d| d.resampled(rate).frames)
        .collect();
    let (frames, pieces) = lay_out(&snippet.frames, &mirrored.frames, &others, fade);
    Ok(RepeatsCapture {
        motion: Motion {
            name: format!("repeats of {}", snippet.name),
            frame_rate: rate,
            frames,
        },
        pieces,
        fade,
    })
}

/// A frame's label and the frames `[start, end)` of its segment.
type FrameLabel = Option<(String, usize, usize)>;

/// Each effector's label at every frame of the capture.
fn frame_labels(lib: &Library, frames: usize) -> Vec<(String, Vec<FrameLabel>)> {
    lib.effectors
        .iter()
        .map(|(name, ea)| {
            let mut at = vec![None; frames];
            for s in &ea.segments {
                for slot in at
                    .iter_mut()
                    .take(s.span.end_frame.min(frames))
                    .skip(s.span.start_frame)
                {
                    *slot = Some((s.label.clone(), s.span.start_frame, s.span.end_frame));
                }
            }
            (name.clone(), at)
        })
        .collect()
}

/// The effector on the other side (`left_hand` ↔ `right_hand`).
fn other_side(name: &str) -> String {
    if let Some(r) = name.strip_prefix("left_") {
        format!("right_{r}")
    } else if let Some(r) = name.strip_prefix("right_") {
        format!("left_{r}")
    } else {
        name.to_string()
    }
}

/// Scores the analysis of a built capture. Frames inside a cross-fade are left out of
/// both pieces; a stretched piece is compared at the same phase of the movement.
pub fn score(lib: &Library, cap: &RepeatsCapture) -> Scores {
    let labels = frame_labels(lib, cap.motion.len());
    let by_name: std::collections::BTreeMap<&str, &Vec<FrameLabel>> =
        labels.iter().map(|(n, l)| (n.as_str(), l)).collect();
    let f = cap.fade;
    // Per kind: (agreeing, frames, agreeing inside, frames inside).
    let mut tally = [[0usize; 4]; 4];
    let within = |l: &FrameLabel, p: &Piece| {
        l.as_ref()
            .is_some_and(|(_, a, b)| *a >= p.start && *b <= p.start + p.len)
    };
    for (ia, a) in cap.pieces.iter().enumerate() {
        if a.variant != Variant::Same {
            continue;
        }
        for (ib, b) in cap.pieces.iter().enumerate() {
            let (kind, scale, mirrored) = match b.variant {
                Variant::Same if ib > ia => (0, 1.0, false),
                Variant::Same => continue,
                Variant::Mirrored => (1, 1.0, true),
                Variant::Stretched(s) => (2, s, false),
                Variant::Distractor(_) => (3, 1.0, false),
            };
            for (name, la) in &labels {
                let other = if mirrored {
                    other_side(name)
                } else {
                    name.clone()
                };
                let Some(lb) = by_name.get(other.as_str()) else {
                    continue;
                };
                for j in f..a.len.saturating_sub(f) {
                    let k = (j as f32 * scale).round() as usize;
                    if k < f || k + f >= b.len {
                        continue;
                    }
                    let (x, y) = (&la[a.start + j], &lb[b.start + k]);
                    if x.is_none() && y.is_none() {
                        continue;
                    }
                    let same = x.as_ref().map(|l| &l.0) == y.as_ref().map(|l| &l.0);
                    let t = &mut tally[kind];
                    t[0] += same as usize;
                    t[1] += 1;
                    if within(x, a) && within(y, b) {
                        t[2] += same as usize;
                        t[3] += 1;
                    }
                }
            }
        }
    }
    let ratio = |t: [usize; 4]| {
        (t[1] > 0).then(|| Agreement {
            frames: t[0] as f64 / t[1] as f64,
            inside: t[2] as f64 / t[3].max(1) as f64,
            inside_share: t[3] as f64 / t[1] as f64,
        })
    };
    Scores {
        same: ratio(tally[0]),
        mirrored: ratio(tally[1]),
        stretched: ratio(tally[2]),
        different: ratio(tally[3]),
    }
}

/// Builds the capture for `snippet` (whose capture recorded the effectors marked true),
/// analyses it under `params` and scores it.
pub fn measure(
    model: &Model,
    snippet: &Motion,
    recorded: [bool; 4],
    distractors: &[Motion],
    params: &super::params::AnalysisParams,
) -> Result<Scores, super::AnalysisError> {
    let cap = build(model, snippet, distractors, FADE_S)?;
    let lib = super::analyze_recorded(
        model,
        &cap.motion,
        &snippet.name,
        &[],
        params.clone(),
        recorded,
    )?;
    Ok(score(&lib, &cap))
}

/// Seconds of each benchmark snippet and of each cross-fade.
pub const SNIPPET_S: f32 = 3.0;
pub const FADE_S: f32 = 0.15;
