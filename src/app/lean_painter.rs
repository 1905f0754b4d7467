//! A minimal egui painter for software rasterisers (the default; see
//! [`super::painter`]). Three things keep its per-pixel cost low on llvmpipe:
//!
//! - one texture sample per fragment and no branches (egui-wgpu's shader has a
//!   second filtering path behind a uniform branch, which llvmpipe runs too);
//! - large solid fills (panel and widget backgrounds, which egui draws with
//!   the font atlas's white texel) go through a fragment stage that samples
//!   nothing;
//! - a native texture shown pixel for pixel (the 3D view) is copied into the
//!   target between two render passes instead of being sampled.
//!
//! Every one of these gives the same pixels as sampling would: the white
//! texel multiplies by exactly 1, and a copy of a texture shown at its own
//! size is what nearest sampling at pixel centres reads.

use std::collections::HashMap;

use anyhow::Result;
use egui::epaint::{ImageDelta, Primitive, textures::TextureFilter, textures::TextureWrapMode};
use egui::{ClippedPrimitive, TextureId, TextureOptions};

use super::ui_draws::{Draw, DrawKind, plan_blit, scissor_px, solid_runs};
use wgpu::util::DeviceExt;

/// Bytes per vertex: position (2 f32), uv (2 f32), colour (4 u8).
const VERTEX_BYTES: usize = 20;

/// The uniform block `Locals` of `shaders/ui.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct UiLocals {
    /// Target size in egui points.
    pub screen_size_points: [f32; 2],
    /// Padding to 16 bytes.
    pub pad: [f32; 2],
}

struct GpuTexture {
    /// `None` for native (app-owned) textures.
    texture: Option<wgpu::Texture>,
    /// Native textures: the texture itself, for copying into the target.
    blit_source: Option<wgpu::Texture>,
    /// Drawn without blending (native textures are opaque).
    opaque: bool,
    options: TextureOptions,
    bind_group: wgpu::BindGroup,
}

/// The lean painter.
pub struct LeanPainter {
    textured: wgpu::RenderPipeline,
    solid: wgpu::RenderPipeline,
    opaque: wgpu::RenderPipeline,
    locals: wgpu::Buffer,
    locals_group: wgpu::BindGroup,
    texture_layout: wgpu::BindGroupLayout,
    samplers: HashMap<TextureOptions, wgpu::Sampler>,
    textures: HashMap<TextureId, GpuTexture>,
    next_user_id: u64,
    vertices: Option<wgpu::Buffer>,
    indices: Option<wgpu::Buffer>,
    draws: Vec<Draw>,
    /// Solid runs and blits on (the default); off, every mesh is sampled, as a
    /// reference for the tests.
    fast_paths: bool,
}

impl LeanPainter {
    /// A painter drawing into `format` targets (non-sRGB expected, as egui blends in gamma space).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Result<Self> {
        let module =
            compliance_render::shaders::module(device, "ui", compliance_render::shaders::UI_WGSL);
        let locals = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lean egui locals"),
            contents: bytemuck::bytes_of(&<UiLocals as bytemuck::Zeroable>::zeroed()),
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
                compliance_render::pipelines::texture_entry(0),
                compliance_render::pipelines::sampler_entry(1),
            ],
        });
        let textured_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lean egui textured"),
            bind_group_layouts: &[Some(&locals_layout), Some(&texture_layout)],
            immediate_size: 0,
        });
        let solid_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lean egui solid"),
            bind_group_layouts: &[Some(&locals_layout)],
            immediate_size: 0,
        });
        let make = |layout: &wgpu::PipelineLayout,
                    fragment: &str,
                    blend: Option<wgpu::BlendState>,
                    label: &str| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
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
                primitive: wgpu::PrimitiveState {
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fragment),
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
        let textured = make(
            &textured_layout,
            "fs_textured",
            Some(premultiplied),
            "lean egui textured",
        );
        let solid = make(
            &solid_layout,
            "fs_solid",
            Some(premultiplied),
            "lean egui solid",
        );
        // Native textures (the 3D view) are opaque: no blending, which a
        // software rasteriser pays for on every pixel.
        let opaque = make(&textured_layout, "fs_textured", None, "lean egui opaque");
        Ok(Self {
            textured,
            solid,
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
            fast_paths: true,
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

    /// Registers an app-owned, opaque texture (`view` samples gamma-encoded texels).
    pub fn register_native_texture(
        &mut self,
        device: &wgpu::Device,
        texture: &wgpu::Texture,
        view: &wgpu::TextureView,
        filter: wgpu::FilterMode,
    ) -> TextureId {
        let id = TextureId::User(self.next_user_id);
        self.next_user_id += 1;
        self.update_native_texture(device, texture, view, filter, id);
        id
    }

    /// Points `id` at a new native texture (or a new filter).
    pub fn update_native_texture(
        &mut self,
        device: &wgpu::Device,
        texture: &wgpu::Texture,
        view: &wgpu::TextureView,
        filter: wgpu::FilterMode,
        id: TextureId,
    ) {
        let options = match filter {
            wgpu::FilterMode::Nearest => TextureOptions::NEAREST,
            wgpu::FilterMode::Linear => TextureOptions::LINEAR,
        };
        let bind_group = self.bind_group(device, view, options);
        let blit_source = texture
            .usage()
            .contains(wgpu::TextureUsages::COPY_SRC)
            .then(|| texture.clone());
        self.textures.insert(
            id,
            GpuTexture {
                texture: None,
                blit_source,
                opaque: true,
                options,
                bind_group,
            },
        );
    }

    /// Applies one texture update from egui.
    pub fn update_texture(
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
                    self.textures
                        .insert(id, managed(tex.clone(), delta.options, bind_group));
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
                self.textures
                    .insert(id, managed(tex.clone(), delta.options, bind_group));
                (tex, wgpu::Origin3d::ZERO)
            }
        };
        let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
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

    /// Frees a texture egui no longer needs.
    pub fn free_texture(&mut self, id: &TextureId) {
        if let Some(GpuTexture {
            texture: Some(tex), ..
        }) = self.textures.remove(id)
        {
            tex.destroy();
        }
    }

    /// Turns the solid runs and blits off (`false`) or on: a reference path
    /// that samples every mesh.
    #[cfg(test)]
    pub fn set_fast_paths(&mut self, on: bool) {
        self.fast_paths = on;
    }

    /// Uploads this frame's meshes and plans its draws.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        jobs: &[ClippedPrimitive],
        size_px: [u32; 2],
        ppp: f32,
    ) {
        let locals = UiLocals {
            screen_size_points: [size_px[0] as f32 / ppp, size_px[1] as f32 / ppp],
            pad: [0.0; 2],
        };
        queue.write_buffer(&self.locals, 0, bytemuck::bytes_of(&locals));

        let mut vbytes: Vec<u8> = Vec::new();
        let mut ibytes: Vec<u8> = Vec::new();
        self.draws.clear();
        let mut base_vertex = 0i32;
        for job in jobs {
            let Primitive::Mesh(mesh) = &job.primitive else {
                continue;
            };
            let Some(scissor) = scissor_px(job.clip_rect, size_px, ppp) else {
                continue;
            };
            let first_index = (ibytes.len() / 4) as u32;
            for v in &mesh.vertices {
                for f in [v.pos.x, v.pos.y, v.uv.x, v.uv.y] {
                    vbytes.extend_from_slice(&f.to_le_bytes());
                }
                vbytes.extend_from_slice(&v.color.to_array());
            }
            for i in &mesh.indices {
                ibytes.extend_from_slice(&i.to_le_bytes());
            }
            let blit_size = self
                .textures
                .get(&mesh.texture_id)
                .and_then(|t| t.blit_source.as_ref())
                .map(|t| [t.width(), t.height()]);
            let whole = Draw {
                kind: DrawKind::Textured(mesh.texture_id),
                first_index,
                index_count: mesh.indices.len() as u32,
                base_vertex,
                scissor,
            };
            if !self.fast_paths {
                self.draws.push(whole);
            } else if let Some(kind) = blit_size.and_then(|s| plan_blit(mesh, s, scissor, ppp)) {
                self.draws.push(Draw { kind, ..whole });
            } else if mesh.texture_id == TextureId::default() {
                // The font atlas: its texel at WHITE_UV is opaque white.
                for (solid, start, count) in solid_runs(mesh, ppp) {
                    let kind = if solid {
                        DrawKind::Solid
                    } else {
                        DrawKind::Textured(mesh.texture_id)
                    };
                    self.draws.push(Draw {
                        kind,
                        first_index: first_index + start,
                        index_count: count,
                        ..whole
                    });
                }
            } else {
                self.draws.push(whole);
            }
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

    /// Draws the prepared frame into `target` (through `view`), clearing it
    /// to `clear` first. Blits become copies when `target` can be copied
    /// into; each copy splits the frame into one more render pass.
    pub fn paint(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::Texture,
        view: &wgpu::TextureView,
        clear: wgpu::Color,
    ) {
        let can_copy_into =
            target.usage().contains(wgpu::TextureUsages::COPY_DST) && target.sample_count() == 1;
        let mut load = wgpu::LoadOp::Clear(clear);
        let mut k = 0;
        loop {
            let mut pass = begin_pass(encoder, view, load);
            let stopped_at =
                self.paint_until_copy(&mut pass, &self.draws[k..], can_copy_into, target.format());
            drop(pass);
            let Some(n) = stopped_at else {
                break;
            };
            let draw = self.draws[k + n];
            if let DrawKind::Blit {
                texture,
                src_origin,
                dst_origin,
                size,
            } = draw.kind
                && let Some(src) = self
                    .textures
                    .get(&texture)
                    .and_then(|t| t.blit_source.as_ref())
            {
                encoder.copy_texture_to_texture(
                    wgpu::TexelCopyTextureInfo {
                        texture: src,
                        mip_level: 0,
                        origin: wgpu::Origin3d {
                            x: src_origin[0],
                            y: src_origin[1],
                            z: 0,
                        },
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::TexelCopyTextureInfo {
                        texture: target,
                        mip_level: 0,
                        origin: wgpu::Origin3d {
                            x: dst_origin[0],
                            y: dst_origin[1],
                            z: 0,
                        },
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::Extent3d {
                        width: size[0],
                        height: size[1],
                        depth_or_array_layers: 1,
                    },
                );
            }
            k += n + 1;
            load = wgpu::LoadOp::Load;
        }
    }

    /// Records `draws` into `pass` up to the first blit that is to be a copy
    /// (returned as its index in `draws`); `None` when all were drawn.
    fn paint_until_copy(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        draws: &[Draw],
        can_copy_into: bool,
        target_format: wgpu::TextureFormat,
    ) -> Option<usize> {
        let (Some(vertices), Some(indices)) = (&self.vertices, &self.indices) else {
            return None;
        };
        pass.set_bind_group(0, &self.locals_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        // wgpu records every set_pipeline, so consecutive draws of one kind share one.
        let mut current: Option<Pipeline> = None;
        let mut set_pipeline = |pass: &mut wgpu::RenderPass<'_>, p: Pipeline| {
            if current != Some(p) {
                current = Some(p);
                pass.set_pipeline(match p {
                    Pipeline::Solid => &self.solid,
                    Pipeline::Textured => &self.textured,
                    Pipeline::Opaque => &self.opaque,
                });
            }
        };
        for (n, draw) in draws.iter().enumerate() {
            let texture_id = match draw.kind {
                DrawKind::Solid => None,
                DrawKind::Textured(id) => Some(id),
                DrawKind::Blit { texture, .. } => {
                    let copyable = can_copy_into
                        && self
                            .textures
                            .get(&texture)
                            .and_then(|t| t.blit_source.as_ref())
                            .is_some_and(|src| {
                                src.format().remove_srgb_suffix()
                                    == target_format.remove_srgb_suffix()
                            });
                    if copyable {
                        return Some(n);
                    }
                    Some(texture)
                }
            };
            let [x, y, w, h] = draw.scissor;
            pass.set_scissor_rect(x, y, w, h);
            match texture_id {
                None => set_pipeline(pass, Pipeline::Solid),
                Some(id) => {
                    let Some(tex) = self.textures.get(&id) else {
                        continue;
                    };
                    set_pipeline(
                        pass,
                        if tex.opaque {
                            Pipeline::Opaque
                        } else {
                            Pipeline::Textured
                        },
                    );
                    pass.set_bind_group(1, &tex.bind_group, &[]);
                }
            }
            let first = draw.first_index;
            pass.draw_indexed(first..first + draw.index_count, draw.base_vertex, 0..1);
        }
        None
    }
}

/// The painter's three pipelines.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Pipeline {
    Solid,
    Textured,
    Opaque,
}

fn managed(
    texture: wgpu::Texture,
    options: TextureOptions,
    bind_group: wgpu::BindGroup,
) -> GpuTexture {
    GpuTexture {
        texture: Some(texture),
        blit_source: None,
        opaque: false,
        options,
        bind_group,
    }
}

fn begin_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("egui"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::Color32;
    use egui::{Pos2, Rect, pos2, vec2};

    #[test]
    fn locals_match_the_wgsl_block() {
        let module = naga::front::wgsl::parse_str(compliance_render::shaders::UI_WGSL)
            .expect("ui.wgsl parses");
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        let (handle, _) = module
            .types
            .iter()
            .find(|(_, ty)| ty.name.as_deref() == Some("Locals"))
            .expect("struct Locals");
        assert_eq!(
            layouter[handle].size as usize,
            std::mem::size_of::<UiLocals>()
        );
    }

    /// Paints a real egui frame (panels, text, buttons, a plot-like line and
    /// the 3D-view image) with the fast paths and without, on the GPU, and
    /// requires the same bytes: the solid runs multiply by exactly 1 where
    /// sampling would, and the copy puts each texel where nearest sampling
    /// at pixel centres would.
    #[test]
    fn fast_paths_paint_the_same_pixels_as_sampling_everything() {
        let gpu = match compliance_render::Gpu::headless() {
            Ok(gpu) => gpu,
            Err(e) => {
                if !std::env::var("ALLOW_NO_GPU").is_ok_and(|v| v == "1") {
                    panic!("no GPU adapter ({e}); set ALLOW_NO_GPU=1 to skip the GPU tests");
                }
                eprintln!("WARNING: lean painter GPU test SKIPPED: no adapter ({e})");
                return;
            }
        };
        let (device, queue) = (&gpu.device, &gpu.queue);
        let format = wgpu::TextureFormat::Bgra8Unorm;
        let (w, h) = (480u32, 320u32);
        // The "3D view": a texture with a distinct value in every texel.
        let (view_w, view_h) = (200u32, 150u32);
        let image = super::super::colour_target::ColourTarget::new(
            device,
            "test view",
            (view_w, view_h),
            wgpu::TextureFormat::Bgra8UnormSrgb,
            wgpu::TextureFormat::Bgra8Unorm,
        );
        let texels: Vec<u8> = (0..view_w * view_h)
            .flat_map(|i| {
                [
                    (i % 251) as u8,
                    (i / 7 % 253) as u8,
                    (i * 13 % 255) as u8,
                    255,
                ]
            })
            .collect();
        queue.write_texture(
            image.texture.as_image_copy(),
            &texels,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * view_w),
                rows_per_image: Some(view_h),
            },
            image.texture.size(),
        );

        let ctx = egui::Context::default();
        super::super::style::install(&ctx);
        let mut painter = LeanPainter::new(device, format).expect("painter");
        let texture_id = painter.register_native_texture(
            device,
            &image.texture,
            &image.sample_view,
            wgpu::FilterMode::Nearest,
        );
        let raw = egui::RawInput {
            screen_rect: Some(Rect::from_min_size(Pos2::ZERO, vec2(w as f32, h as f32))),
            ..Default::default()
        };
        let mut jobs = Vec::new();
        let mut deltas = Vec::new();
        for _ in 0..2 {
            // The second pass lays out with the fonts of the first.
            let full = ctx.run_ui(raw.clone(), |ui| {
                egui::Panel::left("left").show(ui, |ui| {
                    ui.heading("Stiffness field");
                    let _ = ui.button("● Record");
                    ui.label("K_z 0.50 N/mm · ×1.00");
                    ui.separator();
                    let mut v = 0.5;
                    ui.add(egui::Slider::new(&mut v, 0.0..=1.0));
                });
                egui::CentralPanel::default().show(ui, |ui| {
                    let rect = Rect::from_min_size(
                        ui.min_rect().min.round(),
                        vec2(view_w as f32, view_h as f32),
                    );
                    ui.painter().image(
                        texture_id,
                        rect,
                        Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0)),
                        Color32::WHITE,
                    );
                    ui.painter().rect_filled(
                        Rect::from_min_size(
                            rect.left_bottom() + vec2(5.0, -30.0),
                            vec2(120.0, 24.0),
                        ),
                        3.0,
                        Color32::from_black_alpha(140),
                    );
                    ui.painter().line_segment(
                        [rect.left_top(), rect.right_bottom() + vec2(40.0, 60.0)],
                        egui::Stroke::new(1.5, Color32::LIGHT_BLUE),
                    );
                });
            });
            deltas.extend(full.textures_delta.set.clone());
            jobs = ctx.tessellate(full.shapes, full.pixels_per_point);
        }
        for (id, list) in &deltas {
            for delta in list {
                painter.update_texture(device, queue, *id, delta);
            }
        }
        let mut paint = |fast: bool| {
            painter.set_fast_paths(fast);
            painter.prepare(device, queue, &jobs, [w, h], 1.0);
            let target = super::super::colour_target::ColourTarget::new(
                device,
                "test target",
                (w, h),
                format,
                format,
            );
            let mut encoder = device.create_command_encoder(&Default::default());
            painter.paint(
                &mut encoder,
                &target.texture,
                &target.render_view,
                wgpu::Color::BLACK,
            );
            let readback =
                super::super::gpu::Readback::record(device, &mut encoder, &target.texture)
                    .expect("readback");
            queue.submit([encoder.finish()]);
            (
                readback.finish(device).expect("image"),
                painter.draws.clone(),
            )
        };
        let (reference, plain_draws) = paint(false);
        let (fast, fast_draws) = paint(true);
        assert!(
            fast_draws
                .iter()
                .any(|d| matches!(d.kind, DrawKind::Blit { .. })),
            "the image was not copied"
        );
        assert!(
            fast_draws.iter().any(|d| d.kind == DrawKind::Solid),
            "no solid run"
        );
        assert!(
            plain_draws
                .iter()
                .all(|d| matches!(d.kind, DrawKind::Textured(_)))
        );
        let stats = super::super::gpu::ImageStats::of(&reference);
        assert!(stats.looks_rendered(), "blank reference frame: {stats:?}");
        let differing = reference
            .pixels()
            .zip(fast.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            differing, 0,
            "{differing} pixels differ between the fast and the plain paths"
        );
    }
}
