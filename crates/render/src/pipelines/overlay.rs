//! The 2D overlay pipeline (`overlay.wgsl`): panels, text and the colour bar
//! as pixel-space triangles.

use super::{
    DepthMode, colour_target, depth_state, multisample, sampler_entry, texture_entry,
    uniform_buffer, uniform_entry,
};
use std::ops::Range;

use crate::{colormap, shaders};

/// Mirror of WGSL `struct Overlay`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct OverlayUniforms {
    /// xy: viewport size (px); zw: unused.
    pub viewport: [f32; 4],
}

/// One overlay vertex.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct OverlayVertex {
    /// Position (px, origin top-left).
    pub pos_px: [f32; 2],
    /// Atlas coordinates (text) or colour-map position in `uv[0]` (bar).
    pub uv: [f32; 2],
    /// Linear rgb and opacity.
    pub colour: [f32; 4],
    /// 0 solid, 1 text, 2 colour map.
    pub mode: f32,
}

/// What an overlay quad shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuadMode {
    /// Flat colour.
    Solid = 0,
    /// Glyph coverage from the atlas times the colour.
    Text = 1,
    /// The colour map at `uv.x`.
    ColourMap = 2,
}

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Float32x4, 3 => Float32];

impl QuadMode {
    /// The mode stored in [`OverlayVertex::mode`] (anything unknown is solid).
    pub fn of(vertex: &OverlayVertex) -> Self {
        if vertex.mode > 1.5 {
            QuadMode::ColourMap
        } else if vertex.mode > 0.5 {
            QuadMode::Text
        } else {
            QuadMode::Solid
        }
    }

    /// The fragment entry point of overlay.wgsl that draws this mode.
    fn entry_point(self) -> &'static str {
        match self {
            QuadMode::Solid => "fs_solid",
            QuadMode::Text => "fs_text",
            QuadMode::ColourMap => "fs_colour_map",
        }
    }
}

/// Consecutive vertices of one mode, so the overlay is drawn in its own
/// order with one pipeline per run.
pub fn runs(vertices: &[OverlayVertex]) -> Vec<(QuadMode, Range<u32>)> {
    let mut out: Vec<(QuadMode, Range<u32>)> = Vec::new();
    for (i, v) in vertices.iter().enumerate() {
        let (mode, i) = (QuadMode::of(v), i as u32);
        match out.last_mut() {
            Some((m, r)) if *m == mode => r.end = i + 1,
            _ => out.push((mode, i..i + 1)),
        }
    }
    out
}

/// Pipelines (one per [`QuadMode`]), bind group (atlas + colour map), and a
/// growable vertex buffer.
#[derive(Debug)]
pub struct OverlayPipeline {
    pipelines: [(QuadMode, wgpu::RenderPipeline); 3],
    layout: wgpu::BindGroupLayout,
    uniforms: wgpu::Buffer,
    bind_group: Option<wgpu::BindGroup>,
    vertex_buffer: Option<wgpu::Buffer>,
    runs: Vec<(QuadMode, Range<u32>)>,
}

impl OverlayPipeline {
    /// Builds the pipeline; call [`Self::bind`] before drawing.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, sample_count: u32) -> Self {
        let module = shaders::module(device, "overlay.wgsl", shaders::OVERLAY_WGSL);
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("overlay layout"),
            entries: &[
                uniform_entry(0),
                texture_entry(1),
                sampler_entry(2),
                texture_entry(3),
                sampler_entry(4),
            ],
        });
        let uniforms = uniform_buffer(
            device,
            "overlay uniforms",
            &OverlayUniforms {
                viewport: [1.0, 1.0, 0.0, 0.0],
            },
        );
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("overlay pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let constants = [
            ("ENCODE_SRGB", if format.is_srgb() { 0.0 } else { 1.0 }),
            ("LUT_SIZE", colormap::LUT_SIZE as f64),
        ];
        let compilation_options = wgpu::PipelineCompilationOptions {
            constants: &constants,
            ..Default::default()
        };
        let pipeline = |mode: QuadMode| {
            let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(mode.entry_point()),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: compilation_options.clone(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<OverlayVertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &VERTEX_ATTRIBUTES,
                    })],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(depth_state(DepthMode::Ignore)),
                multisample: multisample(sample_count),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(mode.entry_point()),
                    compilation_options: compilation_options.clone(),
                    targets: &[colour_target(format, true)],
                }),
                multiview_mask: None,
                cache: None,
            });
            (mode, pipeline)
        };
        Self {
            pipelines: [
                pipeline(QuadMode::Solid),
                pipeline(QuadMode::Text),
                pipeline(QuadMode::ColourMap),
            ],
            layout,
            uniforms,
            bind_group: None,
            vertex_buffer: None,
            runs: Vec::new(),
        }
    }

    /// (Re)binds the glyph atlas and the colour map.
    pub fn bind(
        &mut self,
        device: &wgpu::Device,
        atlas: &wgpu::TextureView,
        atlas_sampler: &wgpu::Sampler,
        lut: &wgpu::TextureView,
        lut_sampler: &wgpu::Sampler,
    ) {
        self.bind_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("overlay bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(atlas),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(atlas_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(lut),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(lut_sampler),
                },
            ],
        }));
    }

    /// Uploads this frame's triangles for a `width` x `height` viewport.
    pub fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        vertices: &[OverlayVertex],
        width: u32,
        height: u32,
    ) {
        let u = OverlayUniforms {
            viewport: [width as f32, height as f32, 0.0, 0.0],
        };
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&u));
        self.runs = runs(vertices);
        if vertices.is_empty() {
            return;
        }
        let bytes: &[u8] = bytemuck::cast_slice(vertices);
        let big_enough = self
            .vertex_buffer
            .as_ref()
            .is_some_and(|b| b.size() >= bytes.len() as u64);
        if !big_enough {
            self.vertex_buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("overlay vertices"),
                size: (bytes.len() as u64).next_power_of_two().max(4096),
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        if let Some(buffer) = &self.vertex_buffer {
            queue.write_buffer(buffer, 0, bytes);
        }
    }

    /// Records the draw of the uploaded triangles.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        let (Some(bind_group), Some(buffer)) = (&self.bind_group, &self.vertex_buffer) else {
            return;
        };
        if self.runs.is_empty() {
            return;
        }
        pass.set_bind_group(0, bind_group, &[]);
        pass.set_vertex_buffer(0, buffer.slice(..));
        for (mode, range) in &self.runs {
            if let Some((_, pipeline)) = self.pipelines.iter().find(|(m, _)| m == mode) {
                pass.set_pipeline(pipeline);
                pass.draw(range.clone(), 0..1);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders::check;

    #[test]
    fn size_matches_wgsl() {
        assert_eq!(
            check::struct_size(shaders::OVERLAY_WGSL, "Overlay") as usize,
            std::mem::size_of::<OverlayUniforms>()
        );
    }

    #[test]
    fn runs_keep_the_order_and_cover_every_vertex() {
        let v = |mode: QuadMode| OverlayVertex {
            pos_px: [0.0; 2],
            uv: [0.0; 2],
            colour: [1.0; 4],
            mode: mode as u32 as f32,
        };
        use QuadMode::*;
        let vertices: Vec<_> = [Solid, Solid, Text, Text, Text, ColourMap, Solid]
            .map(v)
            .to_vec();
        assert_eq!(
            runs(&vertices),
            [
                (Solid, 0..2),
                (Text, 2..5),
                (ColourMap, 5..6),
                (Solid, 6..7)
            ]
        );
        assert!(runs(&[]).is_empty());
    }

    #[test]
    fn vertex_layout_covers_the_struct() {
        let last = VERTEX_ATTRIBUTES.last().expect("attributes");
        assert_eq!(
            last.offset as usize + 4,
            std::mem::size_of::<OverlayVertex>()
        );
    }
}
