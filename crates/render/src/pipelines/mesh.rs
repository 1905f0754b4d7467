//! The instanced lit mesh pipeline (`mesh.wgsl`): every solid part of the
//! device is a unit [`Shape`](crate::scene::mesh::Shape) placed by an [`Instance`].

use super::scene::Lighting;
use super::{DepthMode, colour_target, depth_state, multisample};
use crate::scene::mesh::Vertex;
use crate::shaders;

// Also at their path from before they moved to `scene::instance`.
pub use crate::scene::instance::{Instance, Material};

/// Vertex attributes of the mesh vertex buffer.
const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];

/// The opaque and translucent variants of the mesh pipeline.
#[derive(Debug)]
pub struct MeshPipeline {
    /// Depth-tested and written, no blending, back faces culled.
    pub opaque: wgpu::RenderPipeline,
    /// Alpha-blended, depth-tested but not written, back faces culled.
    pub translucent: wgpu::RenderPipeline,
}

impl MeshPipeline {
    /// Builds both variants; `scene_layout` is bind group 0.
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        scene_layout: &wgpu::BindGroupLayout,
    ) -> Self {
        let module = shaders::module(device, "mesh.wgsl", shaders::MESH_WGSL);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mesh pipeline layout"),
            bind_group_layouts: &[Some(scene_layout)],
            immediate_size: 0,
        });
        let buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &VERTEX_ATTRIBUTES,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Instance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &Instance::ATTRIBUTES,
            }),
        ];
        let constants = Lighting::studio().pipeline_constants(!format.is_srgb());
        let compilation_options = || wgpu::PipelineCompilationOptions {
            constants: &constants,
            ..Default::default()
        };
        let make = |label: &str, translucent: bool| {
            let (vs, fs) = if translucent {
                ("vs_translucent", "fs_translucent")
            } else {
                ("vs_opaque", "fs_opaque")
            };
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vs),
                    compilation_options: compilation_options(),
                    buffers: &buffers,
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: Some(wgpu::Face::Back),
                    ..Default::default()
                },
                depth_stencil: Some(depth_state(if translucent {
                    DepthMode::TestOnly
                } else {
                    DepthMode::TestWrite
                })),
                multisample: multisample(sample_count),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fs),
                    compilation_options: compilation_options(),
                    targets: &[colour_target(format, translucent)],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        Self {
            opaque: make("mesh opaque", false),
            translucent: make("mesh translucent", true),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instance_layout_covers_the_struct() {
        let last = Instance::ATTRIBUTES.last().expect("attributes");
        assert_eq!(last.offset as usize + 16, std::mem::size_of::<Instance>());
        // The WGSL instance input has exactly these locations.
        let (module, _) = crate::shaders::check::validated("mesh", shaders::MESH_WGSL);
        let ty = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some("InstanceIn"))
            .expect("InstanceIn");
        match &ty.1.inner {
            naga::TypeInner::Struct { members, .. } => {
                assert_eq!(members.len(), Instance::ATTRIBUTES.len())
            }
            other => panic!("InstanceIn is {other:?}"),
        }
    }
}
