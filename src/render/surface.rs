//! The window's swap chain as a [`RenderTarget`], and the two things a window shows on top
//! of the stereo picture without a second pipeline: overlay images (the heads-up line, the
//! key list, the sync mark) copied straight into the frame, and a readback of the presented
//! frame (what the window shows, for checks). winit stays out of this module: the surface
//! is made by the caller from whatever window it has.

use super::target::{copy_to_buffer, padded_row_bytes, read_buffer, RenderTarget};
use super::{GpuContext, RenderError};
use crate::output::RgbaImage;

/// One acquired swap-chain image.
pub struct SurfaceTarget {
    pub texture: wgpu::SurfaceTexture,
    pub view: wgpu::TextureView,
}

impl SurfaceTarget {
    pub fn new(texture: wgpu::SurfaceTexture) -> SurfaceTarget {
        let view = texture.texture.create_view(&Default::default());
        SurfaceTarget { texture, view }
    }
}

impl RenderTarget for SurfaceTarget {
    fn view(&self) -> &wgpu::TextureView {
        &self.view
    }
    fn size(&self) -> (u32, u32) {
        (self.texture.texture.width(), self.texture.texture.height())
    }
    fn format(&self) -> wgpu::TextureFormat {
        self.texture.texture.format()
    }
}

/// Whether a format stores blue first (the byte order overlays must be uploaded in).
fn is_bgra(format: wgpu::TextureFormat) -> bool {
    matches!(
        format,
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    )
}

/// An image uploaded once (or whenever it changes) to be copied into frames.
pub struct Overlay {
    texture: wgpu::Texture,
    size: (u32, u32),
}

impl Overlay {
    /// Uploads `image` (RGBA, sRGB-encoded) in `format`'s byte order.
    pub fn new(ctx: &GpuContext, image: &RgbaImage, format: wgpu::TextureFormat) -> Overlay {
        let size = wgpu::Extent3d {
            width: image.width.max(1),
            height: image.height.max(1),
            depth_or_array_layers: 1,
        };
        let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("overlay"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let mut bytes = image.pixels.clone();
        if is_bgra(format) {
            for p in bytes.chunks_exact_mut(4) {
                p.swap(0, 2);
            }
        }
        ctx.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &bytes,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * image.width),
                rows_per_image: Some(image.height),
            },
            size,
        );
        Overlay {
            texture,
            size: (image.width, image.height),
        }
    }

    /// Records a copy of the overlay into `target` at (x, y), clipped to the target.
    pub fn copy_into(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::Texture,
        x: u32,
        y: u32,
    ) {
        let (tw, th) = (target.width(), target.height());
        if x >= tw || y >= th {
            return;
        }
        let (w, h) = (self.size.0.min(tw - x), self.size.1.min(th - y));
        encoder.copy_texture_to_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyTextureInfo {
                texture: target,
                mip_level: 0,
                origin: wgpu::Origin3d { x, y, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
    }
}

/// A buffer to read a presented frame back into.
pub struct FrameGrab {
    buffer: wgpu::Buffer,
    size: (u32, u32),
    format: wgpu::TextureFormat,
}

impl FrameGrab {
    /// Records the copy of `target` (which needs COPY_SRC usage) into a new buffer.
    pub fn record(
        ctx: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::Texture,
    ) -> FrameGrab {
        let (w, h) = (target.width(), target.height());
        let row = padded_row_bytes(w);
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame grab"),
            size: row as u64 * h as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        copy_to_buffer(encoder, target, &buffer, row);
        FrameGrab {
            buffer,
            size: (w, h),
            format: target.format(),
        }
    }

    /// After the submit: the frame as RGBA.
    pub fn read(self, ctx: &GpuContext) -> Result<RgbaImage, RenderError> {
        let (w, h) = self.size;
        let mut img = read_buffer(ctx, &self.buffer, w, h, padded_row_bytes(w))?;
        if is_bgra(self.format) {
            for p in img.pixels.chunks_exact_mut(4) {
                p.swap(0, 2);
            }
        }
        Ok(img)
    }
}
