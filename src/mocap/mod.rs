//! Capture files in (SPEC §1): skeletal motion (BVH) and marker motion (C3D, CSV), read into
//! plain clips in metres with Z up, with every conversion recorded and every gap reported.
//! No GPU, no window; a bad file is an error naming the file, the line, byte or frame, and
//! the problem — never a panic.

pub mod bvh;
pub mod c3d;
pub mod c3d_format;
mod clip;
pub mod csv;
mod error;
pub mod gltf;
pub mod mapping;
mod marker_map;
pub mod marker_sets;
pub mod markers;
pub mod units;
pub mod upright;

pub use clip::{Axes, Channel, Gap, MarkerClip, PointKind, SkelJoint, SkeletonClip};
pub use error::{Location, MocapError};

use std::path::Path;

/// A capture of either kind.
#[derive(Debug, Clone, PartialEq)]
pub enum Capture {
    Skeleton(SkeletonClip),
    Markers(MarkerClip),
}

impl Capture {
    pub fn frames(&self) -> usize {
        match self {
            Capture::Skeleton(c) => c.frames.len(),
            Capture::Markers(c) => c.frames.len(),
        }
    }

    pub fn frame_rate(&self) -> f64 {
        match self {
            Capture::Skeleton(c) => c.frame_rate(),
            Capture::Markers(c) => c.frame_rate,
        }
    }

    pub fn source(&self) -> &Path {
        match self {
            Capture::Skeleton(c) => &c.source,
            Capture::Markers(c) => &c.source,
        }
    }
}

/// Reads a capture file, choosing the reader by extension (or content, for C3D).
pub fn load(path: &Path) -> Result<Capture, MocapError> {
    let bytes = read_file(path)?;
    load_bytes(&bytes, path)
}

/// As [`load`], from bytes already read; `path` names the file and gives the extension.
pub fn load_bytes(bytes: &[u8], path: &Path) -> Result<Capture, MocapError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "bvh" => bvh::parse(bytes, path).map(Capture::Skeleton),
        "c3d" => c3d::parse(bytes, path).map(Capture::Markers),
        "csv" => csv::parse(bytes, path).map(Capture::Markers),
        "glb" | "gltf" => gltf::parse(bytes, path).map(Capture::Skeleton),
        _ if bytes.starts_with(b"glTF") => gltf::parse(bytes, path).map(Capture::Skeleton),
        _ if bytes.len() >= 512 && bytes[1] == 0x50 => {
            c3d::parse(bytes, path).map(Capture::Markers)
        }
        _ if bytes.starts_with(b"HIERARCHY") => bvh::parse(bytes, path).map(Capture::Skeleton),
        _ => Err(MocapError::UnknownFormat {
            file: path.to_path_buf(),
        }),
    }
}

/// Reads a whole file; the error names it.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, MocapError> {
    std::fs::read(path).map_err(|source| MocapError::Io {
        file: path.to_path_buf(),
        source,
    })
}
