//! The renderer's own attachments: the depth buffer and, with MSAA, the
//! multisampled colour buffer that resolves into the caller's view; without
//! MSAA, a copy of the background to start frames from.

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
    /// The background alone (single-sampled only), drawn once and copied
    /// into every frame's target: a copy costs a software rasteriser a small
    /// part of shading the full-screen gradient again.
    pub background: Option<wgpu::Texture>,
    /// True once `background` holds the drawn background.
    pub background_drawn: bool,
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
        let background = (sample_count == 1).then(|| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some("background"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        });
        Self {
            width,
            height,
            depth,
            msaa_colour,
            background,
            background_drawn: false,
        }
    }

    /// The background copy, when it can start a frame drawn into `target`:
    /// a single-sampled 2D texture of this size and a format that differs
    /// at most in sRGB-ness, copyable into.
    pub fn background_for(&self, target: &wgpu::Texture) -> Option<&wgpu::Texture> {
        let background = self.background.as_ref()?;
        let size = target.size();
        let fits = size.width == self.width
            && size.height == self.height
            && size.depth_or_array_layers == 1
            && target.dimension() == wgpu::TextureDimension::D2
            && target.mip_level_count() == 1
            && target.sample_count() == 1
            && target.usage().contains(wgpu::TextureUsages::COPY_DST)
            && target.format().remove_srgb_suffix() == background.format().remove_srgb_suffix();
        fits.then_some(background)
    }

    /// True when these attachments fit `width` x `height`.
    pub fn fits(&self, width: u32, height: u32) -> bool {
        self.width == width && self.height == height
    }
}
