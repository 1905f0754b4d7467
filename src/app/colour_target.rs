//! [`ColourTarget`]: an offscreen colour texture with a view to render into
//! and one to sample through. Used by the viewport, the presenter and
//! captures; depends on nothing else in the app.

/// An offscreen colour texture with its render and sample views.
pub struct ColourTarget {
    /// The texture.
    pub texture: wgpu::Texture,
    /// View to render into (the texture's own format).
    pub render_view: wgpu::TextureView,
    /// View for sampling (`sample_format`).
    pub sample_view: wgpu::TextureView,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl ColourTarget {
    /// A `width` x `height` texture of `format`, sampled as `sample_format`.
    pub fn new(
        device: &wgpu::Device,
        label: &str,
        (width, height): (u32, u32),
        format: wgpu::TextureFormat,
        sample_format: wgpu::TextureFormat,
    ) -> Self {
        let (width, height) = (width.max(1), height.max(1));
        let view_formats: &[wgpu::TextureFormat] = if sample_format == format {
            &[]
        } else {
            &[sample_format]
        };
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::COPY_DST,
            view_formats,
        });
        let render_view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let sample_view = texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(sample_format),
            ..Default::default()
        });
        Self {
            texture,
            render_view,
            sample_view,
            size: (width, height),
        }
    }
}
