//! Paints egui's output with wgpu.
//!
//! Two painters behind one enum: egui-wgpu's own renderer, and a lean one with
//! a branch-free fragment shader. egui-wgpu's shader carries a second,
//! "predictable filtering" path (four texel loads with integer modulo wrap
//! arithmetic) behind a uniform branch; Mesa's lavapipe (llvmpipe) 22.x runs both
//! sides of such branches for every fragment, which costs ~250 ms per 1280x720
//! frame on a 2-core machine. The lean painter draws the same meshes with one
//! texture sample and is the default; `COMPLIANCE_PAINTER=egui-wgpu` selects
//! egui-wgpu's.

use std::collections::HashMap;

use anyhow::{Result, bail};
use egui::epaint::{ImageDelta, Primitive, textures::TextureFilter, textures::TextureWrapMode};
use egui::{ClippedPrimitive, TextureId, TextureOptions};
use wgpu::util::DeviceExt;

const SHADER: &str = r#"
struct Locals { screen_size_points: vec2<f32>, _pad: vec2<f32> };
@group(0) @binding(0) var<uniform> locals: Locals;
@group(1) @binding(0) var tex: texture_2d<f32>;
@group(1) @binding(1) var samp: sampler;

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) colour: vec4<f32>,
};

@vertex
fn vs_main(@location(0) pos: vec2<f32>, @location(1) uv: vec2<f32>, @location(2) colour: vec4<f32>) -> VsOut {
    var out: VsOut;
    out.position = vec4<f32>(
        2.0 * pos.x / locals.screen_size_points.x - 1.0,
        1.0 - 2.0 * pos.y / locals.screen_size_points.y,
        0.0,
        1.0,
    );
    out.uv = uv;
    out.colour = colour;
    return out;
}

// Gamma-space colours and textures into a non-sRGB target, premultiplied alpha.
@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return in.colour * textureSample(tex, samp, in.uv);
}
"#;

/// Bytes per vertex: position (2 f32), uv (2 f32), colour (4 u8).
const VERTEX_BYTES: usize = 20;

/// Which painter to use.
#[allow(clippy::large_enum_variant)] // one long-lived instance per window
pub enum UiPainter {
    /// The lean painter of this module.
    Lean(LeanPainter),
    /// egui-wgpu's renderer.
    EguiWgpu(egui_wgpu::Renderer),
}

impl UiPainter {
    /// The painter chosen by `COMPLIANCE_PAINTER` (`lean`, the default, or `egui-wgpu`).
    pub fn from_env(device: &wgpu::Device, format: wgpu::TextureFormat) -> Result<Self> {
        match std::env::var("COMPLIANCE_PAINTER").as_deref() {
            Err(_) | Ok("") | Ok("lean") => Ok(Self::Lean(LeanPainter::new(device, format)?)),
            Ok("egui-wgpu") => Ok(Self::EguiWgpu(egui_wgpu::Renderer::new(
                device,
                format,
                egui_wgpu::RendererOptions {
                    dithering: false,
                    ..Default::default()
                },
            ))),
            Ok(other) => bail!("COMPLIANCE_PAINTER={other:?}: use `lean` or `egui-wgpu`"),
        }
    }

    /// Short name for the status line.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Lean(_) => "lean painter",
            Self::EguiWgpu(_) => "egui-wgpu painter",
        }
    }

    /// Makes `view` (an `Rgba8Unorm` view holding gamma-encoded, opaque colours)
    /// usable as an egui image, sampled with `filter`.
    pub fn register_native_texture(
        &mut self,
        device: &wgpu::Device,
        view: &wgpu::TextureView,
        filter: wgpu::FilterMode,
    ) -> TextureId {
        match self {
            Self::Lean(p) => p.register_native_texture(device, view, filter),
            Self::EguiWgpu(r) => r.register_native_texture(device, view, filter),
        }
    }

    /// Points the existing `id` at a new `view` (or a new `filter`).
    pub fn update_native_texture(
        &mut self,
        device: &wgpu::Device,
        view: &wgpu::TextureView,
        filter: wgpu::FilterMode,
        id: TextureId,
    ) {
        match self {
            Self::Lean(p) => p.update_native_texture(device, view, filter, id),
            Self::EguiWgpu(r) => r.update_egui_texture_from_wgpu_texture(device, view, filter, id),
        }
    }

    /// Applies one texture update from egui.
    pub fn update_texture(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        id: TextureId,
        delta: &ImageDelta,
    ) {
        match self {
            Self::Lean(p) => p.update_texture(device, queue, id, delta),
            Self::EguiWgpu(r) => r.update_texture(device, queue, id, delta),
        }
    }

    /// Frees a texture egui no longer needs.
    pub fn free_texture(&mut self, id: &TextureId) {
        match self {
            Self::Lean(p) => p.free_texture(id),
            Self::EguiWgpu(r) => r.free_texture(id),
        }
    }

    /// Uploads this frame's meshes (once per frame, before any [`Self::paint`]).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        jobs: &[ClippedPrimitive],
        size_px: [u32; 2],
        ppp: f32,
    ) -> Vec<wgpu::CommandBuffer> {
        match self {
            Self::Lean(p) => {
                p.prepare(device, queue, jobs, size_px, ppp);
                Vec::new()
            }
            Self::EguiWgpu(r) => {
                let screen = egui_wgpu::ScreenDescriptor {
                    size_in_pixels: size_px,
                    pixels_per_point: ppp,
                };
                r.update_buffers(device, queue, encoder, jobs, &screen)
            }
        }
    }

    /// Clears `view` to `clear` and paints the prepared frame into it.
    pub fn paint(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        clear: wgpu::Color,
        jobs: &[ClippedPrimitive],
        size_px: [u32; 2],
        ppp: f32,
    ) {
        let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("egui"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let mut pass = pass.forget_lifetime();
        match self {
            Self::Lean(p) => p.paint(&mut pass, jobs, size_px, ppp),
            Self::EguiWgpu(r) => {
                let screen = egui_wgpu::ScreenDescriptor {
                    size_in_pixels: size_px,
                    pixels_per_point: ppp,
                };
                r.render(&mut pass, jobs, &screen);
            }
        }
    }
}

struct GpuTexture {
    /// `None` for native (user) textures, which the app owns.
    texture: Option<wgpu::Texture>,
    /// Drawn without blending (native textures).
    opaque: bool,
    options: TextureOptions,
    bind_group: wgpu::BindGroup,
}

/// A minimal egui painter: one pipeline, one texture sample per fragment.
pub struct LeanPainter {
    pipeline: wgpu::RenderPipeline,
    opaque: wgpu::RenderPipeline,
    locals: wgpu::Buffer,
    locals_group: wgpu::BindGroup,
    texture_layout: wgpu::BindGroupLayout,
    samplers: HashMap<TextureOptions, wgpu::Sampler>,
    textures: HashMap<TextureId, GpuTexture>,
    next_user_id: u64,
    vertices: Option<wgpu::Buffer>,
    indices: Option<wgpu::Buffer>,
    /// Per mesh primitive: (first index, index count, base vertex).
    draws: Vec<(u32, u32, i32)>,
}

impl LeanPainter {
    /// A painter drawing into `format` targets (non-sRGB expected; sRGB works but is darker-correct only for opaque colours).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Result<Self> {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lean egui"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let locals = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lean egui locals"),
            contents: &[0u8; 16],
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let locals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lean egui locals"),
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
        let locals_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lean egui locals"),
            layout: &locals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: locals.as_entire_binding(),
            }],
        });
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lean egui texture"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lean egui"),
            bind_group_layouts: &[Some(&locals_layout), Some(&texture_layout)],
            immediate_size: 0,
        });
        let make = |blend: Option<wgpu::BlendState>, label: &str| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: VERTEX_BYTES as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Unorm8x4],
                })],
            },
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
        };
        // Premultiplied alpha, as egui-wgpu blends.
        let premultiplied = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
        };
        let pipeline = make(Some(premultiplied), "lean egui");
        // Native textures (the 3D view) are opaque: no blending, which a
        // software rasteriser pays for on every pixel.
        let opaque = make(None, "lean egui opaque");
        Ok(Self {
            pipeline,
            opaque,
            locals,
            locals_group,
            texture_layout,
            samplers: HashMap::new(),
            textures: HashMap::new(),
            next_user_id: 0,
            vertices: None,
            indices: None,
            draws: Vec::new(),
        })
    }

    fn bind_group(
        &mut self,
        device: &wgpu::Device,
        view: &wgpu::TextureView,
        options: TextureOptions,
    ) -> wgpu::BindGroup {
        let sampler = self.samplers.entry(options).or_insert_with(|| {
            let filter = |f: TextureFilter| match f {
                TextureFilter::Nearest => wgpu::FilterMode::Nearest,
                TextureFilter::Linear => wgpu::FilterMode::Linear,
            };
            let address = match options.wrap_mode {
                TextureWrapMode::ClampToEdge => wgpu::AddressMode::ClampToEdge,
                TextureWrapMode::Repeat => wgpu::AddressMode::Repeat,
                TextureWrapMode::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
            };
            device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("lean egui sampler"),
                mag_filter: filter(options.magnification),
                min_filter: filter(options.minification),
                address_mode_u: address,
                address_mode_v: address,
                ..Default::default()
            })
        });
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lean egui texture"),
            layout: &self.texture_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(sampler),
                },
            ],
        })
    }

    fn register_native_texture(
        &mut self,
        device: &wgpu::Device,
        view: &wgpu::TextureView,
        filter: wgpu::FilterMode,
    ) -> TextureId {
        let id = TextureId::User(self.next_user_id);
        self.next_user_id += 1;
        self.update_native_texture(device, view, filter, id);
        id
    }

    fn update_native_texture(
        &mut self,
        device: &wgpu::Device,
        view: &wgpu::TextureView,
        filter: wgpu::FilterMode,
        id: TextureId,
    ) {
        let options = match filter {
            wgpu::FilterMode::Nearest => TextureOptions::NEAREST,
            wgpu::FilterMode::Linear => TextureOptions::LINEAR,
        };
        let bind_group = self.bind_group(device, view, options);
        self.textures.insert(
            id,
            GpuTexture {
                texture: None,
                opaque: true,
                options,
                bind_group,
            },
        );
    }

    fn update_texture(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        id: TextureId,
        delta: &ImageDelta,
    ) {
        let egui::ImageData::Color(image) = &delta.image;
        let [w, h] = image.size;
        let (w, h) = (w as u32, h as u32);
        if w == 0 || h == 0 {
            return;
        }
        let existing = self
            .textures
            .get(&id)
            .and_then(|t| t.texture.clone().map(|tex| (tex, t.options)));
        let (texture, origin) = match (delta.pos, existing) {
            (Some(pos), Some((tex, old_options))) => {
                if old_options != delta.options {
                    let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
                    let bind_group = self.bind_group(device, &view, delta.options);
                    self.textures.insert(
                        id,
                        GpuTexture {
                            texture: Some(tex.clone()),
                            opaque: false,
                            options: delta.options,
                            bind_group,
                        },
                    );
                }
                (
                    tex,
                    wgpu::Origin3d {
                        x: pos[0] as u32,
                        y: pos[1] as u32,
                        z: 0,
                    },
                )
            }
            (Some(_), None) => {
                log::warn!("egui updated texture {id:?} before creating it; ignored");
                return;
            }
            (None, _) => {
                let tex = device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("egui texture"),
                    size: wgpu::Extent3d {
                        width: w,
                        height: h,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                    view_formats: &[],
                });
                let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
                let bind_group = self.bind_group(device, &view, delta.options);
                self.textures.insert(
                    id,
                    GpuTexture {
                        texture: Some(tex.clone()),
                        opaque: false,
                        options: delta.options,
                        bind_group,
                    },
                );
                (tex, wgpu::Origin3d::ZERO)
            }
        };
        let mut bytes = Vec::with_capacity(image.pixels.len() * 4);
        for c in &image.pixels {
            bytes.extend_from_slice(&c.to_array());
        }
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin,
                aspect: wgpu::TextureAspect::All,
            },
            &bytes,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * w),
                rows_per_image: Some(h),
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
    }

    fn free_texture(&mut self, id: &TextureId) {
        if let Some(GpuTexture {
            texture: Some(tex), ..
        }) = self.textures.remove(id)
        {
            tex.destroy();
        }
    }

    fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        jobs: &[ClippedPrimitive],
        size_px: [u32; 2],
        ppp: f32,
    ) {
        let size_points = [size_px[0] as f32 / ppp, size_px[1] as f32 / ppp];
        let mut locals = Vec::with_capacity(16);
        for v in [size_points[0], size_points[1], 0.0, 0.0] {
            locals.extend_from_slice(&v.to_le_bytes());
        }
        queue.write_buffer(&self.locals, 0, &locals);

        let mut vbytes: Vec<u8> = Vec::new();
        let mut ibytes: Vec<u8> = Vec::new();
        self.draws.clear();
        let mut base_vertex = 0i32;
        for job in jobs {
            let Primitive::Mesh(mesh) = &job.primitive else {
                self.draws.push((0, 0, 0));
                continue;
            };
            let first = (ibytes.len() / 4) as u32;
            for v in &mesh.vertices {
                for f in [v.pos.x, v.pos.y, v.uv.x, v.uv.y] {
                    vbytes.extend_from_slice(&f.to_le_bytes());
                }
                vbytes.extend_from_slice(&v.color.to_array());
            }
            for i in &mesh.indices {
                ibytes.extend_from_slice(&i.to_le_bytes());
            }
            self.draws
                .push((first, mesh.indices.len() as u32, base_vertex));
            base_vertex += mesh.vertices.len() as i32;
        }
        let upload = |buf: &mut Option<wgpu::Buffer>,
                      bytes: &[u8],
                      usage: wgpu::BufferUsages,
                      label: &str| {
            if bytes.is_empty() {
                return;
            }
            let len = bytes.len().next_multiple_of(4) as u64;
            if buf.as_ref().is_none_or(|b| b.size() < len) {
                *buf = Some(device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: len.next_power_of_two().max(64 * 1024),
                    usage: usage | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }));
            }
            if let Some(b) = buf {
                queue.write_buffer(b, 0, bytes);
            }
        };
        upload(
            &mut self.vertices,
            &vbytes,
            wgpu::BufferUsages::VERTEX,
            "lean egui vertices",
        );
        upload(
            &mut self.indices,
            &ibytes,
            wgpu::BufferUsages::INDEX,
            "lean egui indices",
        );
    }

    fn paint(
        &self,
        pass: &mut wgpu::RenderPass<'static>,
        jobs: &[ClippedPrimitive],
        size_px: [u32; 2],
        ppp: f32,
    ) {
        let (Some(vertices), Some(indices)) = (&self.vertices, &self.indices) else {
            return;
        };
        let mut opaque = false;
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.locals_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        for (job, &(first, count, base)) in jobs.iter().zip(&self.draws) {
            if count == 0 {
                continue;
            }
            let Primitive::Mesh(mesh) = &job.primitive else {
                continue;
            };
            let Some(tex) = self.textures.get(&mesh.texture_id) else {
                continue;
            };
            let c = job.clip_rect;
            let x0 = ((c.min.x * ppp).round().max(0.0) as u32).min(size_px[0]);
            let y0 = ((c.min.y * ppp).round().max(0.0) as u32).min(size_px[1]);
            let x1 = ((c.max.x * ppp).round().max(0.0) as u32).clamp(x0, size_px[0]);
            let y1 = ((c.max.y * ppp).round().max(0.0) as u32).clamp(y0, size_px[1]);
            if x1 == x0 || y1 == y0 {
                continue;
            }
            pass.set_scissor_rect(x0, y0, x1 - x0, y1 - y0);
            if tex.opaque != opaque {
                opaque = tex.opaque;
                pass.set_pipeline(if opaque { &self.opaque } else { &self.pipeline });
            }
            pass.set_bind_group(1, &tex.bind_group, &[]);
            pass.draw_indexed(first..first + count, base, 0..1);
        }
    }
}
