//! The long-lived renderer: pipelines, the mesh library on the GPU, and the per-frame
//! buffers. `encode` records one output image of an [`ImagePlan`] into a target view.

use super::pipeline::{CameraGpu, ObjectGpu, Pipelines, Vertex, CAMERA_STRIDE, DEPTH_FORMAT};
use super::scene::Scene;
use super::{GpuContext, RenderError, RenderTarget};
use crate::humanoid::geometry::TriMesh;
use crate::stereo::{ImagePlan, StereoRig};
use glam::{Mat3, Mat4, Vec3};
use wgpu::util::DeviceExt;

/// Multisampling of every pass (lavapipe supports 4).
pub const MSAA_SAMPLES: u32 = 4;

struct MeshRange {
    first_index: u32,
    index_count: u32,
    base_vertex: i32,
}

struct Attachments {
    size: (u32, u32),
    colour: wgpu::TextureView,
    depth: wgpu::TextureView,
    /// Single-sample resolve texture, used only for anaglyph compositing.
    scratch: Option<(wgpu::TextureView, wgpu::BindGroup)>,
}

pub struct Renderer {
    format: wgpu::TextureFormat,
    pipelines: Pipelines,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    meshes: Vec<MeshRange>,
    cameras: wgpu::Buffer,
    objects: wgpu::Buffer,
    object_capacity: usize,
    bind_group: wgpu::BindGroup,
    attachments: Vec<Attachments>,
    /// Triangles drawn by the last `encode` (for benchmarks).
    pub last_triangles: u64,
}

const MAX_VIEWS: u64 = 2;

impl Renderer {
    /// Builds pipelines for `format` and uploads `meshes` once.
    pub fn new(ctx: &GpuContext, meshes: &[TriMesh], format: wgpu::TextureFormat) -> Renderer {
        let device = &ctx.device;
        let pipelines = Pipelines::new(device, format, MSAA_SAMPLES);
        let mut verts: Vec<Vertex> = Vec::new();
        let mut idx: Vec<u16> = Vec::new();
        let mut ranges = Vec::new();
        for m in meshes {
            ranges.push(MeshRange {
                first_index: idx.len() as u32,
                index_count: m.indices.len() as u32,
                base_vertex: verts.len() as i32,
            });
            verts.extend(m.positions.iter().zip(&m.normals).map(|(&p, &n)| Vertex {
                position: p,
                normal: n,
            }));
            idx.extend_from_slice(&m.indices);
        }
        if idx.len() % 2 == 1 {
            idx.push(0); // buffer sizes must be a multiple of 4 bytes
        }
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vertices"),
            contents: bytemuck::cast_slice(&verts),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("indices"),
            contents: bytemuck::cast_slice(&idx),
            usage: wgpu::BufferUsages::INDEX,
        });
        let cameras = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("cameras"),
            size: CAMERA_STRIDE * MAX_VIEWS,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let object_capacity = 64;
        let objects = Self::object_buffer(device, object_capacity);
        let bind_group = Self::bind(device, &pipelines.layout, &cameras, &objects);
        Renderer {
            format,
            pipelines,
            vertices,
            indices,
            meshes: ranges,
            cameras,
            objects,
            object_capacity,
            bind_group,
            attachments: Vec::new(),
            last_triangles: 0,
        }
    }

    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    fn object_buffer(device: &wgpu::Device, n: usize) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("objects"),
            size: (n * std::mem::size_of::<ObjectGpu>()) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    fn bind(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        cameras: &wgpu::Buffer,
        objects: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: cameras,
                        offset: 0,
                        size: wgpu::BufferSize::new(std::mem::size_of::<CameraGpu>() as u64),
                    }),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: objects.as_entire_binding(),
                },
            ],
        })
    }

    fn attachments(&mut self, device: &wgpu::Device, size: (u32, u32), scratch: bool) -> usize {
        if let Some(i) = self
            .attachments
            .iter()
            .position(|a| a.size == size && a.scratch.is_some() == scratch)
        {
            return i;
        }
        let tex = |label, format, samples, usage| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size.0,
                        height: size.1,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        let ra = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let colour = tex("msaa colour", self.format, MSAA_SAMPLES, ra);
        let depth = tex("depth", DEPTH_FORMAT, MSAA_SAMPLES, ra);
        let scratch = scratch.then(|| {
            let view = tex(
                "anaglyph scratch",
                self.format,
                1,
                ra | wgpu::TextureUsages::TEXTURE_BINDING,
            );
            let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("composite"),
                layout: &self.pipelines.composite_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                }],
            });
            (view, bg)
        });
        // Keep a few sizes (one per layout in use); drop the oldest beyond that.
        if self.attachments.len() >= 4 {
            self.attachments.remove(0);
        }
        self.attachments.push(Attachments {
            size,
            colour,
            depth,
            scratch,
        });
        self.attachments.len() - 1
    }

    /// Draws one output image into `target` and submits it; `after` may append commands
    /// (a readback copy) to the same submission. The target must be `plan.width × plan.height`.
    pub fn render(
        &mut self,
        ctx: &GpuContext,
        target: &dyn RenderTarget,
        plan: &ImagePlan,
        scene: &Scene,
        rig: &StereoRig,
        after: impl FnOnce(&mut wgpu::CommandEncoder),
    ) -> Result<wgpu::SubmissionIndex, RenderError> {
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        self.encode(ctx, &mut encoder, target, plan, scene, rig)?;
        after(&mut encoder);
        Ok(ctx.queue.submit([encoder.finish()]))
    }

    /// Uploads the scene's objects and the eyes' cameras, and records the draw of one
    /// output image. The uploads take effect at the next submit, so an encoder must be
    /// submitted before `encode` is called again.
    pub fn encode(
        &mut self,
        ctx: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        target: &dyn RenderTarget,
        plan: &ImagePlan,
        scene: &Scene,
        rig: &StereoRig,
    ) -> Result<(), RenderError> {
        if target.size() != (plan.width, plan.height) {
            return Err(RenderError::Scene(format!(
                "target is {:?} but the image plan is {}x{}",
                target.size(),
                plan.width,
                plan.height
            )));
        }
        if target.format() != self.format {
            return Err(RenderError::Scene(format!(
                "target format {:?} differs from the renderer's {:?}",
                target.format(),
                self.format
            )));
        }
        if plan.views.len() as u64 > MAX_VIEWS {
            return Err(RenderError::Scene(
                "more than two views in one image".into(),
            ));
        }
        if let Some(o) = scene.objects.iter().find(|o| o.mesh.0 >= self.meshes.len()) {
            return Err(RenderError::Scene(format!(
                "mesh id {} is not in the library",
                o.mesh.0
            )));
        }
        self.upload(ctx, plan, scene, rig);
        let draw_size = if plan.anaglyph {
            (plan.width * 2, plan.height)
        } else {
            target.size()
        };
        let ai = self.attachments(&ctx.device, draw_size, plan.anaglyph);
        let att = &self.attachments[ai];
        let resolve = match &att.scratch {
            Some((view, _)) => view,
            None => target.view(),
        };
        let bg = scene.background;
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &att.colour,
                    depth_slice: None,
                    resolve_target: Some(resolve),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: bg[0] as f64,
                            g: bg[1] as f64,
                            b: bg[2] as f64,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Discard,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &att.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0),
                        store: wgpu::StoreOp::Discard,
                    }),
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let mut triangles = 0u64;
            for (i, view) in plan.views.iter().enumerate() {
                let v = view.viewport;
                pass.set_viewport(
                    v.x as f32,
                    v.y as f32,
                    v.width as f32,
                    v.height as f32,
                    0.0,
                    1.0,
                );
                pass.set_scissor_rect(v.x, v.y, v.width, v.height);
                pass.set_bind_group(0, &self.bind_group, &[(i as u64 * CAMERA_STRIDE) as u32]);
                if scene.floor.is_some() {
                    pass.set_pipeline(&self.pipelines.floor);
                    pass.draw(0..6, 0..1);
                    triangles += 2;
                }
                pass.set_pipeline(&self.pipelines.mesh);
                pass.set_vertex_buffer(0, self.vertices.slice(..));
                pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint16);
                for (k, o) in scene.objects.iter().enumerate() {
                    let m = &self.meshes[o.mesh.0];
                    let range = m.first_index..m.first_index + m.index_count;
                    pass.draw_indexed(range, m.base_vertex, k as u32..k as u32 + 1);
                    triangles += m.index_count as u64 / 3;
                }
                if scene.floor.is_some() && scene.shadow_opacity > 0.0 {
                    pass.set_pipeline(&self.pipelines.shadow);
                    pass.set_stencil_reference(0);
                    for (k, o) in scene
                        .objects
                        .iter()
                        .enumerate()
                        .filter(|(_, o)| o.casts_shadow)
                    {
                        let m = &self.meshes[o.mesh.0];
                        let range = m.first_index..m.first_index + m.index_count;
                        pass.draw_indexed(range, m.base_vertex, k as u32..k as u32 + 1);
                        triangles += m.index_count as u64 / 3;
                    }
                }
            }
            self.last_triangles = triangles;
        }
        if let Some((_, composite)) = &att.scratch {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("anaglyph"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target.view(),
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipelines.anaglyph);
            pass.set_bind_group(0, composite, &[]);
            pass.draw(0..3, 0..1);
        }
        Ok(())
    }

    fn upload(&mut self, ctx: &GpuContext, plan: &ImagePlan, scene: &Scene, rig: &StereoRig) {
        let n = scene.objects.len().max(1);
        if n > self.object_capacity {
            self.object_capacity = n.next_power_of_two();
            self.objects = Self::object_buffer(&ctx.device, self.object_capacity);
            self.bind_group = Self::bind(
                &ctx.device,
                &self.pipelines.layout,
                &self.cameras,
                &self.objects,
            );
        }
        let objects: Vec<ObjectGpu> = scene
            .objects
            .iter()
            .map(|o| {
                let m = Mat4::from(o.transform);
                let nm = Mat3::from(o.transform.matrix3).inverse().transpose();
                let c = |v: Vec3| [v.x, v.y, v.z, 0.0];
                ObjectGpu {
                    model: m.to_cols_array_2d(),
                    n0: c(nm.x_axis),
                    n1: c(nm.y_axis),
                    n2: c(nm.z_axis),
                    colour: o.colour,
                    flags: [o.unlit as u32, 0, 0, 0],
                }
            })
            .collect();
        if !objects.is_empty() {
            ctx.queue
                .write_buffer(&self.objects, 0, bytemuck::cast_slice(&objects));
        }
        let floor = scene.floor.map_or([0.0; 4], |f| {
            [f.centre.x, f.centre.y, f.half_size, f.spacing]
        });
        let screen_from_world = Mat4::from(scene.screen_from_world).to_cols_array_2d();
        let shadow = scene.shadow_matrix(0.002).to_cols_array_2d();
        let key = scene.key_light.normalize();
        let fill = Vec3::new(0.7, 0.1, 0.6).normalize();
        for (i, view) in plan.views.iter().enumerate() {
            let cam = rig.camera(view.eye);
            let g = CameraGpu {
                view_proj: cam.view_proj().to_cols_array_2d(),
                screen_from_world,
                shadow,
                key: [key.x, key.y, key.z, 0.85],
                fill: [fill.x, fill.y, fill.z, 0.3],
                sky: [0.20, 0.21, 0.24, 0.0],
                ground: [0.07, 0.06, 0.06, 0.0],
                floor,
                background: [
                    scene.background[0],
                    scene.background[1],
                    scene.background[2],
                    scene.shadow_opacity,
                ],
            };
            ctx.queue.write_buffer(
                &self.cameras,
                i as u64 * CAMERA_STRIDE,
                bytemuck::bytes_of(&g),
            );
        }
    }
}
