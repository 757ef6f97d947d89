//! Where images go: the [`RenderTarget`] abstraction (a texture now, a swap chain later)
//! and offscreen readback with the row padding wgpu requires, correct for any width.

use super::{GpuContext, RenderError, Renderer};
use crate::render::Scene;
use crate::stereo::{ImagePlan, StereoRig};

/// Something the renderer can draw into.
pub trait RenderTarget {
    fn view(&self) -> &wgpu::TextureView;
    fn size(&self) -> (u32, u32);
    fn format(&self) -> wgpu::TextureFormat;
}

/// A texture that can be drawn into and copied out.
pub struct TextureTarget {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    size: (u32, u32),
}

impl TextureTarget {
    pub fn new(ctx: &GpuContext, width: u32, height: u32, format: wgpu::TextureFormat) -> Self {
        let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("output"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        TextureTarget {
            texture,
            view,
            size: (width, height),
        }
    }
}

impl RenderTarget for TextureTarget {
    fn view(&self) -> &wgpu::TextureView {
        &self.view
    }
    fn size(&self) -> (u32, u32) {
        self.size
    }
    fn format(&self) -> wgpu::TextureFormat {
        self.texture.format()
    }
}

pub use crate::output::RgbaImage;

/// Bytes per row of a texture-to-buffer copy: wgpu needs a multiple of 256.
pub fn padded_row_bytes(width: u32) -> u32 {
    let unpadded = 4 * width;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    unpadded.div_ceil(align) * align
}

/// Renders images offscreen and reads them back, reusing its texture and buffer while the
/// size stays the same.
#[derive(Default)]
pub struct Offscreen {
    target: Option<TextureTarget>,
    readback: Option<wgpu::Buffer>,
}

impl Offscreen {
    /// Draws one output image and returns its pixels.
    pub fn render(
        &mut self,
        ctx: &GpuContext,
        renderer: &mut Renderer,
        plan: &ImagePlan,
        scene: &Scene,
        rig: &StereoRig,
    ) -> Result<RgbaImage, RenderError> {
        let (w, h) = (plan.width, plan.height);
        let row = padded_row_bytes(w);
        let size = row as u64 * h as u64;
        if self.target.as_ref().map(|t| t.size()) != Some((w, h)) {
            self.target = Some(TextureTarget::new(ctx, w, h, renderer.format()));
            self.readback = Some(ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        let target = self.target.as_ref().expect("just created");
        let buffer = self.readback.as_ref().expect("just created");
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        renderer.render(ctx, target, plan, scene, rig, |enc| {
            copy_to_buffer(enc, &target.texture, buffer, row);
        })?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Validation(e.to_string()));
        }
        read_buffer(ctx, buffer, w, h, row)
    }
}

/// Records the copy of a whole texture into a buffer with `row` bytes per row.
pub fn copy_to_buffer(
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    buffer: &wgpu::Buffer,
    row: u32,
) {
    let (w, h) = (texture.width(), texture.height());
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
}

/// Maps a readback buffer and strips the row padding.
pub fn read_buffer(
    ctx: &GpuContext,
    buffer: &wgpu::Buffer,
    w: u32,
    h: u32,
    row: u32,
) -> Result<RgbaImage, RenderError> {
    let slice = buffer.slice(..row as u64 * h as u64);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.wait()?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let mut pixels = Vec::with_capacity((4 * w * h) as usize);
    {
        let data = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        for r in 0..h as usize {
            let start = r * row as usize;
            pixels.extend_from_slice(&data[start..start + 4 * w as usize]);
        }
    }
    buffer.unmap();
    Ok(RgbaImage {
        width: w,
        height: h,
        pixels,
    })
}
