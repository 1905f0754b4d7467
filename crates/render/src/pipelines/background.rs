//! The background gradient pipeline (`background.wgsl`).

use super::{DepthMode, colour_target, depth_state, multisample, uniform_buffer, uniform_entry};
use crate::colormap::srgb_hex;
use crate::shaders;

/// Mirror of WGSL `struct Background`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct BackgroundUniforms {
    /// Linear colour at the top of the image.
    pub top: [f32; 4],
    /// Linear colour at the bottom of the image.
    pub bottom: [f32; 4],
    /// x: vignette strength; yzw: unused.
    pub options: [f32; 4],
}

impl BackgroundUniforms {
    /// A cool studio gradient, light at the top, slate at the bottom.
    pub fn studio() -> Self {
        Self {
            top: srgb_hex(0x5d6f86, 1.0),
            bottom: srgb_hex(0x1b2029, 1.0),
            options: [0.9, 0.0, 0.0, 0.0],
        }
    }
}

/// Draws one full-screen triangle, first and without depth test: on
/// llvmpipe that is cheaper than drawing it last behind the geometry, as a
/// depth-tested pixel costs about as much as this shader.
#[derive(Debug)]
pub struct BackgroundPipeline {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
}

impl BackgroundPipeline {
    /// Builds the pipeline for `format` with `sample_count` samples.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, sample_count: u32) -> Self {
        let module = shaders::module(device, "background.wgsl", shaders::BACKGROUND_WGSL);
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("background layout"),
            entries: &[uniform_entry(0)],
        });
        let uniforms = BackgroundUniforms::studio();
        let buffer = uniform_buffer(device, "background uniforms", &uniforms);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("background bind group"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("background pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let constants = [("ENCODE_SRGB", if format.is_srgb() { 0.0 } else { 1.0 })];
        let compilation_options = wgpu::PipelineCompilationOptions {
            constants: &constants,
            ..Default::default()
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("background"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: compilation_options.clone(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(depth_state(DepthMode::Ignore)),
            multisample: multisample(sample_count),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options,
                targets: &[colour_target(format, false)],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self {
            pipeline,
            bind_group,
        }
    }

    /// Records the draw.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders::check;

    #[test]
    fn size_matches_wgsl() {
        assert_eq!(
            check::struct_size(shaders::BACKGROUND_WGSL, "Background") as usize,
            std::mem::size_of::<BackgroundUniforms>()
        );
    }
}
