//! The integration tests, one module per stage or concern, built as one binary: each test
//! binary links wgpu, rapier and SQLite, and as 24 binaries CI on two cores ran over its 30
//! minutes (BENCHMARKS.md, "The test build"). One module runs with
//! `cargo test --test suite MODULE::`.

mod common;

mod analysis;
mod archive;
mod association;
mod c3d;
mod cli;
mod decide;
mod export;
mod fk;
mod flags;
mod gltf_in;
mod leg_tasks;
mod live;
mod mocap;
mod model;
mod play;
mod plot;
mod rates;
mod render;
mod repeats;
mod set_down;
mod shaders;
mod simulation;
mod stereo;
mod synthesis;
mod tracking;
mod zmp;
