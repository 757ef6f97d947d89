//! The archive (the paper's "searching" part): many captures in one embedded SQLite
//! database, each with its metadata and hash, its segments, labels and primitives from the
//! analysis stage, and the body-centred, mirrored end-effector trajectories that search by
//! example runs on. A researcher holds up a movement — a stretch of any capture, or a
//! primitive — and gets back where else it occurs, exactly: lower bounds and early
//! abandoning only skip work that cannot change the answer.
//!
//! No GPU, no window; the database is the only file it touches.

mod db;
mod error;
pub mod plot;
mod prepare;
pub mod search;
mod store;

pub use db::{Archive, SCHEMA_VERSION};
pub use error::ArchiveError;
pub use prepare::{
    prepare, prepare_recorded, query_trajectory, search_trajectory, sha256_hex, trajectories,
    Prepared, Trajectory, SEARCH_RATE,
};
pub use search::{Match, Query, SearchParams, SearchStats};
pub use store::{CaptureInfo, Stored};
