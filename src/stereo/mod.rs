//! Stereo geometry for a flat projection screen (SPEC §4, "Stereo CG"): the physical screen,
//! the viewer, two parallel eye cameras with off-axis frusta (never toe-in, which would give
//! vertical parallax at the screen's corners), where the stage sits relative to the screen,
//! and how the two eyes' images are laid out in the output. Pure geometry: no GPU here, so
//! the formulas are tested exactly and the renderer only consumes matrices and viewports.

mod camera;
pub mod layout;
mod placement;

pub use camera::{Eye, EyeCamera, ParallaxReport, StereoRig};
pub use layout::{ImagePlan, Layout, View, Viewport};
pub use placement::StagePlacement;

/// Errors of stereo set-up: each names the parameter and the value.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum StereoError {
    #[error("{name} must be {rule}, got {value}")]
    BadParameter {
        name: &'static str,
        value: f32,
        rule: &'static str,
    },
    #[error("unknown layout {0:?} (expected one of: {names})", names = Layout::names())]
    UnknownLayout(String),
    #[error("image size {width}x{height}: {why}")]
    BadSize {
        width: u32,
        height: u32,
        why: &'static str,
    },
}
