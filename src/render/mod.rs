//! The wgpu renderer: it turns a [`Scene`] (plain data: meshes by id with transforms, the
//! floor, the stage placement) into the pixels of an [`ImagePlan`](crate::stereo::ImagePlan)
//! on any [`RenderTarget`]. It sees a target, never a window, so tests draw through lavapipe
//! into a texture and the theatre player draws into a swap chain with the same code.
//! Pipelines and meshes are built once; per frame only object transforms and the eye
//! cameras are uploaded.

mod context;
pub mod headless;
mod pipeline;
mod renderer;
pub mod scene;
pub mod sequence;
pub mod surface;
mod target;
pub mod throughput;

pub use context::GpuContext;
pub use headless::{stage_for, Headless, HeadlessError};
pub use renderer::{Renderer, MSAA_SAMPLES};
pub use scene::{Floor, MeshId, Scene, SceneObject};
pub use target::{
    padded_row_bytes, read_buffer, Offscreen, RenderTarget, RgbaImage, TextureTarget,
};

/// What can fail on the GPU side. A missing adapter is an error, never a silent skip.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    #[error(
        "no GPU adapter found (backends tried: {backends}); on Debian/Ubuntu install \
             mesa-vulkan-drivers for the lavapipe software renderer"
    )]
    NoAdapter { backends: String },
    #[error("no adapter matches ODORI_ADAPTER={wanted:?}; available: {available}")]
    AdapterNotFound { wanted: String, available: String },
    #[error("the GPU device could not be created on {adapter}: {why}")]
    Device { adapter: String, why: String },
    #[error("reading the image back from the GPU failed: {0}")]
    Readback(String),
    #[error("the GPU did not finish within {seconds} s")]
    Timeout { seconds: u64 },
    #[error("GPU validation error: {0}")]
    Validation(String),
    #[error("scene: {0}")]
    Scene(String),
}
