//! The floor of the render benchmark: a minimal wgpu program drawing the same triangles
//! (the humanoid's and its shadow's, pre-transformed once) into the same side-by-side
//! image with the same multisampling and readback, but one flat colour and one draw call
//! per eye. What odori spends beyond this is its shading, per-frame uploads and draw calls.

use odori::render::scene::MeshLibrary;
use odori::render::{GpuContext, Scene, MSAA_SAMPLES};
use odori::stereo::{ImagePlan, StereoRig};
use std::time::Instant;
use wgpu::util::DeviceExt;

pub fn pairs_per_second(
    ctx: &GpuContext,
    library: &MeshLibrary,
    scene: &Scene,
    rig: &StereoRig,
    plan: &ImagePlan,
    frames: usize,
) -> anyhow::Result<f64> {
    let device = &ctx.device;
    // The same triangles odori draws, indexed as odori indexes them: each object's mesh in
    // the screen frame (culled), its shadow flattened onto the floor (not culled), and the
    // floor's two.
    let to_screen = glam::Mat4::from(scene.screen_from_world);
    let shadow = to_screen * scene.shadow_matrix(0.002);
    let mut verts: Vec<[f32; 3]> = Vec::new();
    let mut body: Vec<u32> = Vec::new();
    let mut flat: Vec<u32> = Vec::new();
    for (copy, m4) in [(0, to_screen), (1, shadow)] {
        for o in &scene.objects {
            let m = &library.meshes[o.mesh.0];
            let base = verts.len() as u32;
            let t = m4 * glam::Mat4::from(o.transform);
            verts.extend(
                m.positions
                    .iter()
                    .map(|&p| t.transform_point3(p.into()).to_array()),
            );
            let out = if copy == 0 { &mut body } else { &mut flat };
            out.extend(m.indices.iter().map(|&i| base + i as u32));
        }
    }
    let base = verts.len() as u32;
    verts.extend_from_slice(&[
        [-4.0, -0.9, -6.0],
        [4.0, -0.9, -6.0],
        [4.0, -0.9, 2.0],
        [-4.0, -0.9, 2.0],
    ]);
    flat.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    let vb = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&verts),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let n_body = body.len() as u32;
    let n_flat = flat.len() as u32;
    body.extend(flat);
    let ib = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&body),
        usage: wgpu::BufferUsages::INDEX,
    });
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("bench_floor.wgsl"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/bench_floor.wgsl").into()),
    });
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: None,
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: None,
        bind_group_layouts: &[Some(&bgl)],
        immediate_size: 0,
    });
    let make = |cull| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: None,
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 12,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3],
                })],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: cull,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: MSAA_SAMPLES,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(format.into())],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let pipeline = make(Some(wgpu::Face::Back));
    let unculled = make(None);
    let uniforms: Vec<wgpu::Buffer> = plan
        .views
        .iter()
        .map(|v| {
            let m = rig.camera(v.eye).view_proj();
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: None,
                contents: bytemuck::bytes_of(&m.to_cols_array()),
                usage: wgpu::BufferUsages::UNIFORM,
            })
        })
        .collect();
    let groups: Vec<wgpu::BindGroup> = uniforms
        .iter()
        .map(|u| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &bgl,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: u.as_entire_binding(),
                }],
            })
        })
        .collect();
    let size = wgpu::Extent3d {
        width: plan.width,
        height: plan.height,
        depth_or_array_layers: 1,
    };
    let tex = |format, samples, usage| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size,
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    let ra = wgpu::TextureUsages::RENDER_ATTACHMENT;
    let msaa = tex(format, MSAA_SAMPLES, ra).create_view(&Default::default());
    let depth =
        tex(wgpu::TextureFormat::Depth32Float, MSAA_SAMPLES, ra).create_view(&Default::default());
    let out = tex(format, 1, ra | wgpu::TextureUsages::COPY_SRC);
    let out_view = out.create_view(&Default::default());
    let row = odori::render::padded_row_bytes(plan.width);
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: row as u64 * plan.height as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut t0 = Instant::now();
    for i in 0..frames + 3 {
        if i == 3 {
            t0 = Instant::now();
        }
        let mut enc = device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &msaa,
                    depth_slice: None,
                    resolve_target: Some(&out_view),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Discard,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_vertex_buffer(0, vb.slice(..));
            pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
            for (v, g) in plan.views.iter().zip(&groups) {
                let r = v.viewport;
                pass.set_viewport(
                    r.x as f32,
                    r.y as f32,
                    r.width as f32,
                    r.height as f32,
                    0.0,
                    1.0,
                );
                pass.set_bind_group(0, g, &[]);
                pass.set_pipeline(&pipeline);
                pass.draw_indexed(0..n_body, 0, 0..1);
                pass.set_pipeline(&unculled);
                pass.draw_indexed(n_body..n_body + n_flat, 0, 0..1);
            }
        }
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &out,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(plan.height),
                },
            },
            size,
        );
        ctx.queue.submit([enc.finish()]);
        std::hint::black_box(odori::render::read_buffer(
            ctx,
            &readback,
            plan.width,
            plan.height,
            row,
        )?);
    }
    Ok(frames as f64 / t0.elapsed().as_secs_f64())
}
