//! The field surface pipeline (`field.wgsl`): the colour-mapped stiffness
//! sheet, translucent, two-sided, with iso-lines.

use wgpu::util::DeviceExt;

use super::scene::Lighting;
use super::{DepthMode, colour_target, depth_state, multisample, sampler_entry, texture_entry};
use crate::field_mesh::{FieldMesh, FieldVertex};
use crate::{colormap, shaders};

/// How one pipeline of field.wgsl draws the sheet (its overridable constants).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldParams {
    /// x: opacity; y: iso-line darkening; z: emissive share; w: iso-line intervals.
    pub params: [f32; 4],
}

impl FieldParams {
    /// The visible sheet: 92 % opaque, so what lies behind shows through;
    /// mostly emissive so the colours stay true to the colour bar; a line
    /// every tenth of the range.
    pub const VISIBLE: FieldParams = FieldParams {
        params: [0.92, 0.22, 0.7, 10.0],
    };
    /// The parts hidden behind opaque geometry, drawn faintly over it (x-ray),
    /// so a sheet cutting through the platform stays readable.
    pub const HIDDEN: FieldParams = FieldParams {
        params: [0.3, 0.0, 0.8, 10.0],
    };

    /// The values of field.wgsl's own overridable constants.
    pub fn pipeline_constants(&self) -> [(&'static str, f64); 5] {
        let [opacity, darkening, emissive, intervals] = self.params.map(f64::from);
        [
            ("FIELD_OPACITY", opacity),
            ("FIELD_LINE_DARKENING", darkening),
            ("FIELD_EMISSIVE", emissive),
            ("FIELD_LINE_INTERVALS", intervals),
            ("LUT_SIZE", colormap::LUT_SIZE as f64),
        ]
    }
}

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32];

/// Pipelines (visible and hidden parts), the colour-map bind group, and the
/// uploaded surface.
#[derive(Debug)]
pub struct FieldPipeline {
    visible: wgpu::RenderPipeline,
    hidden: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    buffers: Option<(wgpu::Buffer, wgpu::Buffer, u32)>,
}

impl FieldPipeline {
    /// Builds the pipeline; group 0 is the scene, group 1 the colour map.
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        scene_layout: &wgpu::BindGroupLayout,
        lut_view: &wgpu::TextureView,
        lut_sampler: &wgpu::Sampler,
    ) -> Self {
        let module = shaders::module(device, "field.wgsl", shaders::FIELD_WGSL);
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("field layout"),
            entries: &[texture_entry(0), sampler_entry(1)],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("field bind group"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(lut_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(lut_sampler),
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("field pipeline layout"),
            bind_group_layouts: &[Some(scene_layout), Some(&layout)],
            immediate_size: 0,
        });
        let lighting = Lighting::studio().pipeline_constants(!format.is_srgb());
        let pipeline = |label: &str, depth: wgpu::DepthStencilState, params: &FieldParams| {
            let mut constants = lighting.clone();
            constants.extend(params.pipeline_constants());
            let compilation_options = wgpu::PipelineCompilationOptions {
                constants: &constants,
                ..Default::default()
            };
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: compilation_options.clone(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<FieldVertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &VERTEX_ATTRIBUTES,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(depth),
                multisample: multisample(sample_count),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options,
                    targets: &[colour_target(format, true)],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let hidden_depth = wgpu::DepthStencilState {
            depth_compare: Some(wgpu::CompareFunction::Greater),
            ..depth_state(DepthMode::TestOnly)
        };
        Self {
            visible: pipeline(
                "field visible",
                depth_state(DepthMode::TestOnly),
                &FieldParams::VISIBLE,
            ),
            hidden: pipeline("field hidden", hidden_depth, &FieldParams::HIDDEN),
            bind_group,
            buffers: None,
        }
    }

    /// Uploads a new surface (or clears it when the mesh is empty).
    pub fn upload(&mut self, device: &wgpu::Device, mesh: &FieldMesh) {
        if mesh.indices.is_empty() {
            self.buffers = None;
            return;
        }
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("field vertices"),
            contents: bytemuck::cast_slice(&mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("field indices"),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        self.buffers = Some((vertices, indices, mesh.indices.len() as u32));
    }

    /// Records the draws of the uploaded surface, if any: first its parts
    /// hidden behind opaque geometry (faint, when `hidden`), then its visible
    /// parts (when `visible`).
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        scene_bind_group: &wgpu::BindGroup,
        hidden: bool,
        visible: bool,
    ) {
        let Some((vertices, indices, count)) = &self.buffers else {
            return;
        };
        if !(hidden || visible) {
            return;
        }
        pass.set_bind_group(0, scene_bind_group, &[]);
        pass.set_bind_group(1, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        for (pipeline, on) in [(&self.hidden, hidden), (&self.visible, visible)] {
            if on {
                pass.set_pipeline(pipeline);
                pass.draw_indexed(0..*count, 0, 0..1);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders::check;

    #[test]
    fn every_constant_is_declared_in_the_shader() {
        let (module, _) = check::validated("field", shaders::FIELD_WGSL);
        for params in [FieldParams::VISIBLE, FieldParams::HIDDEN] {
            for (name, _) in params.pipeline_constants() {
                assert!(
                    module
                        .overrides
                        .iter()
                        .any(|(_, o)| o.name.as_deref() == Some(name)),
                    "{name} is not an override"
                );
            }
        }
    }

    #[test]
    fn vertex_layout_covers_the_struct() {
        let last = VERTEX_ATTRIBUTES.last().expect("attributes");
        assert_eq!(last.offset as usize + 4, std::mem::size_of::<FieldVertex>());
    }
}
