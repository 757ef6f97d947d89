#![doc = include_str!("../README.md")]

pub mod analysis;
pub mod archive;
pub mod humanoid;
pub mod live;
pub mod minjerk;
pub mod mocap;
pub mod output;
pub mod picture;
pub mod pipeline;
pub mod playback;
pub mod render;
pub mod session;
pub mod simulation;
pub mod stereo;
pub mod synthesis;
