//! The plain values the capture readers produce: a skeletal clip (a joint hierarchy with
//! per-frame channels, as BVH stores it) and a marker clip (named 3-D points per frame with
//! their gaps). Both are already in odori's units and axes (metres, Z up); what was
//! converted is listed in `conversions`.

use glam::{Mat3, Quat, Vec3};
use std::path::PathBuf;

/// A BVH channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation,
}

impl Channel {
    pub fn name(self) -> &'static str {
        match self {
            Channel::Xposition => "Xposition",
            Channel::Yposition => "Yposition",
            Channel::Zposition => "Zposition",
            Channel::Xrotation => "Xrotation",
            Channel::Yrotation => "Yrotation",
            Channel::Zrotation => "Zrotation",
        }
    }

    pub fn parse(s: &str) -> Option<Channel> {
        Some(match s.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Xposition,
            "yposition" => Channel::Yposition,
            "zposition" => Channel::Zposition,
            "xrotation" => Channel::Xrotation,
            "yrotation" => Channel::Yrotation,
            "zrotation" => Channel::Zrotation,
            _ => return None,
        })
    }
}

/// One joint of a skeletal clip. Offsets are in the file's units and axes; the clip's
/// `to_metres` and `axes` say how to convert.
#[derive(Debug, Clone, PartialEq)]
pub struct SkelJoint {
    pub name: String,
    pub parent: Option<usize>,
    pub offset: [f64; 3],
    pub channels: Vec<Channel>,
    /// Offset of the End Site below this joint, if any.
    pub end_site: Option<[f64; 3]>,
    /// Index of this joint's first channel in a frame's values.
    pub first_channel: usize,
}

/// How a file's axes map onto odori's (x forward, y left, z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axes(pub Mat3);

impl Axes {
    /// BVH's usual convention: Y up, the performer facing +Z.
    pub fn y_up() -> Axes {
        Axes(Mat3::from_cols(Vec3::Y, Vec3::Z, Vec3::X))
    }
    pub fn z_up() -> Axes {
        Axes(Mat3::IDENTITY)
    }
}

/// A skeletal capture (BVH).
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonClip {
    pub source: PathBuf,
    pub joints: Vec<SkelJoint>,
    /// Seconds per frame.
    pub frame_time: f64,
    /// Channel values per frame, in file units (positions) and degrees (rotations).
    pub frames: Vec<Vec<f64>>,
    /// The frame count the file declared (may differ from `frames.len()`).
    pub declared_frames: u64,
    /// File length unit → metres.
    pub to_metres: f64,
    /// File axes → odori axes.
    pub axes: Axes,
    /// What was converted on load, for `odori info`.
    pub conversions: Vec<String>,
    /// Problems that did not stop the load.
    pub warnings: Vec<String>,
}

impl SkeletonClip {
    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    pub fn frame_rate(&self) -> f64 {
        1.0 / self.frame_time
    }

    /// Index of a joint by exact name.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// World positions (metres, odori axes) of every joint, and of every End Site (as a
    /// second list indexed by joint, `None` without one), at `frame`.
    pub fn positions(&self, frame: usize) -> (Vec<Vec3>, Vec<Option<Vec3>>) {
        let values = &self.frames[frame];
        let m = self.axes.0;
        let s = self.to_metres as f32;
        let mut rot: Vec<Quat> = Vec::with_capacity(self.joints.len());
        let mut pos: Vec<Vec3> = Vec::with_capacity(self.joints.len());
        let mut ends = Vec::with_capacity(self.joints.len());
        for j in &self.joints {
            let mut t = v3(j.offset);
            let mut q = Quat::IDENTITY;
            for (k, c) in j.channels.iter().enumerate() {
                let v = values[j.first_channel + k] as f32;
                match c {
                    Channel::Xposition => t.x += v,
                    Channel::Yposition => t.y += v,
                    Channel::Zposition => t.z += v,
                    Channel::Xrotation => q *= Quat::from_rotation_x(v.to_radians()),
                    Channel::Yrotation => q *= Quat::from_rotation_y(v.to_radians()),
                    Channel::Zrotation => q *= Quat::from_rotation_z(v.to_radians()),
                }
            }
            let (pq, pp) = match j.parent {
                Some(p) => (rot[p], pos[p]),
                None => (Quat::IDENTITY, Vec3::ZERO),
            };
            let g = pq * q;
            let p = pp + pq * t;
            ends.push(j.end_site.map(|e| m * ((p + g * v3(e)) * s)));
            rot.push(g);
            pos.push(p);
        }
        (pos.into_iter().map(|p| m * (p * s)).collect(), ends)
    }
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

/// A gap: a marker missing for `len` frames from `start`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Gap {
    pub marker: usize,
    pub start: usize,
    pub len: usize,
}

/// What a labelled point of a marker file is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointKind {
    /// A physical or virtual marker position.
    Marker,
    /// A model output stored as a point (angles, forces, moments, powers).
    ModelOutput,
}

/// A marker capture (C3D or CSV), gaps filled, in metres and odori axes.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerClip {
    pub source: PathBuf,
    pub labels: Vec<String>,
    pub kinds: Vec<PointKind>,
    pub frame_rate: f64,
    /// Positions per frame per marker, gaps filled (see `gaps` and `fill_method`).
    pub frames: Vec<Vec<Vec3>>,
    /// Whether each sample was measured (false: filled).
    pub measured: Vec<Vec<bool>>,
    pub gaps: Vec<Gap>,
    /// Markers with no measured sample at all (their positions are meaningless).
    pub never_seen: Vec<usize>,
    pub fill_method: &'static str,
    /// Mean reconstruction residual per marker (file units converted to metres), if stored.
    pub residuals: Option<Vec<f32>>,
    pub conversions: Vec<String>,
    pub warnings: Vec<String>,
}

impl MarkerClip {
    pub fn marker(&self, name: &str) -> Option<usize> {
        self.labels
            .iter()
            .position(|l| l.eq_ignore_ascii_case(name))
    }

    pub fn marker_count(&self) -> usize {
        self.kinds
            .iter()
            .filter(|k| **k == PointKind::Marker)
            .count()
    }
}
