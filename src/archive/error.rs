use std::path::PathBuf;
use thiserror::Error;

/// What can go wrong with an archive.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ArchiveError {
    #[error("{}: no archive here (create one with `odori archive init {}`)", dir.display(), dir.display())]
    Missing { dir: PathBuf },
    #[error("{}: already an archive", dir.display())]
    Exists { dir: PathBuf },
    #[error("{}: not an odori archive: {what}", file.display())]
    Foreign { file: PathBuf, what: String },
    #[error("{}: archive schema version {found}, newer than this odori reads ({supported}); use a newer odori", file.display())]
    TooNew {
        file: PathBuf,
        found: i64,
        supported: i64,
    },
    #[error("{}: {source}", file.display())]
    Sql {
        file: PathBuf,
        #[source]
        source: rusqlite::Error,
    },
    #[error("{}: cannot create the folder: {source}", dir.display())]
    Io {
        dir: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{name}: already in the archive as {existing} (same SHA-256)")]
    Duplicate { name: String, existing: String },
    #[error("no capture named {name} in the archive (it has: {known})")]
    UnknownCapture { name: String, known: String },
    #[error("the archive is empty: add captures with `odori archive add DIR FILES…`")]
    Empty,
    #[error("the archive has no {kind} trajectories to search")]
    NothingToSearch { kind: String },
    #[error("the query is {samples} samples at {rate} Hz: at least {needed} are needed (give a longer --frames range)")]
    QueryTooShort {
        samples: usize,
        needed: usize,
        rate: f64,
    },
    #[error("{what}")]
    Query { what: String },
    #[error("capture {name}: stored data is damaged: {what}")]
    Damaged { name: String, what: String },
    #[error(transparent)]
    Analysis(#[from] crate::analysis::AnalysisError),
    #[error(transparent)]
    Humanoid(#[from] crate::humanoid::HumanoidError),
}
