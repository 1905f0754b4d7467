//! The renderer's own attachments: the depth buffer and, with MSAA, the
//! multisampled colour buffer that resolves into the caller's view.

use crate::pipelines::DEPTH_FORMAT;

/// Depth and (optional) multisampled colour textures of one size.
#[derive(Debug)]
pub struct Targets {
    /// Width (px).
    pub width: u32,
    /// Height (px).
    pub height: u32,
    /// Depth attachment.
    pub depth: wgpu::TextureView,
    /// Multisampled colour attachment; `None` when rendering single-sampled.
    pub msaa_colour: Option<wgpu::TextureView>,
}

impl Targets {
    /// Creates the attachments for `width` x `height`.
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        width: u32,
        height: u32,
    ) -> Self {
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let make = |label: &str, format: wgpu::TextureFormat| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size,
                    mip_level_count: 1,
                    sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        let depth = make("depth", DEPTH_FORMAT);
        let msaa_colour = (sample_count > 1).then(|| make("msaa colour", format));
        Self {
            width,
            height,
            depth,
            msaa_colour,
        }
    }

    /// True when these attachments fit `width` x `height`.
    pub fn fits(&self, width: u32, height: u32) -> bool {
        self.width == width && self.height == height
    }
}
