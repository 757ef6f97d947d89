use std::path::PathBuf;

/// Where in a file something went wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// 1-based line of a text file.
    Line(usize),
    /// Byte offset of a binary file.
    Byte(u64),
    /// 0-based frame of the motion.
    Frame(usize),
    /// The file as a whole.
    File,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Byte(b) => write!(f, "byte {b}"),
            Location::Frame(k) => write!(f, "frame {k}"),
            Location::File => write!(f, "whole file"),
        }
    }
}

/// Every way a capture file can be unusable. The message always names the file, where in
/// it (line, byte offset or frame) and what is wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MocapError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: {at}: {what}")]
    Parse {
        file: PathBuf,
        at: Location,
        what: String,
    },
    #[error("{file}: unknown capture format (expected .bvh, .c3d, .csv, .glb or .gltf)")]
    UnknownFormat { file: PathBuf },
    #[error("{file}: cannot map the capture onto the humanoid: {what}")]
    Mapping { file: PathBuf, what: String },
}

impl MocapError {
    pub(crate) fn parse(file: &std::path::Path, at: Location, what: impl Into<String>) -> Self {
        MocapError::Parse {
            file: file.to_path_buf(),
            at,
            what: what.into(),
        }
    }
}
