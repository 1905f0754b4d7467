//! The 3D viewport: the render crate draws the snapshot into an offscreen
//! texture (the same path as a headless PNG), which egui shows as an image.

use anyhow::{Context, Result};
use compliance_render::hud::HudParts;
use compliance_render::{OrbitCamera, Renderer};
use compliance_sim::Snapshot;

use super::colour_target::ColourTarget;
use super::gpu::viewport_formats;
use super::painter::UiPainter;

/// MSAA samples of the scene: 4 on a GPU, 1 on a software rasteriser such as
/// lavapipe (where 4x costs about four times the frame time); `COMPLIANCE_MSAA`
/// (1 or 4) overrides.
pub fn default_sample_count(adapter: &wgpu::Adapter) -> u32 {
    match compliance_render::gpu::msaa_from_env() {
        Some(n) => n,
        _ if adapter.get_info().device_type == wgpu::DeviceType::Cpu => 1,
        _ => 4,
    }
}

/// The offscreen scene and its egui texture.
pub struct Viewport {
    renderer: Renderer,
    target: ColourTarget,
    /// The egui texture showing the offscreen target.
    pub texture_id: egui::TextureId,
    filter: wgpu::FilterMode,
    /// Texture and sample-view formats (see [`viewport_formats`]).
    formats: (wgpu::TextureFormat, wgpu::TextureFormat),
    /// What the target shows now: snapshot, camera, status block.
    shown: Option<(Snapshot, OrbitCamera, HudParts)>,
}

impl Viewport {
    /// Creates the scene renderer and a first target of `size` pixels, for a
    /// window whose surface has `surface_format`.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        painter: &mut UiPainter,
        surface_format: wgpu::TextureFormat,
        size: (u32, u32),
        sample_count: u32,
    ) -> Result<Self> {
        let formats = viewport_formats(surface_format);
        let mut renderer = Renderer::new(device, queue, formats.0, sample_count)
            .context("cannot set up the 3D renderer")?;
        // The view the mouse turns: a floor grid keeps the scale and the ground readable.
        renderer.set_ground_grid(true);
        let target = ColourTarget::new(device, "viewport", size, formats.0, formats.1);
        let filter = wgpu::FilterMode::Linear;
        let texture_id =
            painter.register_native_texture(device, &target.texture, &target.sample_view, filter);
        Ok(Self {
            renderer,
            target,
            texture_id,
            filter,
            formats,
            shown: None,
        })
    }

    /// Current size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.target.size
    }

    /// The offscreen texture the scene is drawn into (for recording).
    pub fn texture(&self) -> &wgpu::Texture {
        &self.target.texture
    }

    /// Resizes the offscreen target (re-pointing the egui texture at it) when
    /// `size` differs from the current one. `pixel_exact`: the texture is shown
    /// at its own size, so nearest sampling is exact (and cheaper than linear on
    /// a software rasteriser); otherwise it is filtered.
    pub fn ensure_size(
        &mut self,
        device: &wgpu::Device,
        painter: &mut UiPainter,
        size: (u32, u32),
        pixel_exact: bool,
    ) {
        let max = device.limits().max_texture_dimension_2d;
        let size = (size.0.clamp(1, max), size.1.clamp(1, max));
        let filter = if pixel_exact {
            wgpu::FilterMode::Nearest
        } else {
            wgpu::FilterMode::Linear
        };
        if size == self.target.size && filter == self.filter {
            return;
        }
        if size != self.target.size {
            self.target =
                ColourTarget::new(device, "viewport", size, self.formats.0, self.formats.1);
        }
        self.filter = filter;
        self.shown = None;
        painter.update_native_texture(
            device,
            &self.target.texture,
            &self.target.sample_view,
            filter,
            self.texture_id,
        );
    }

    /// Records the scene of `snapshot` into `encoder`, with the HUD's parts
    /// `hud` (status block, map inset), unless the target already shows exactly that
    /// (paused and untouched). Returns whether it drew.
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        snapshot: &Snapshot,
        camera: &OrbitCamera,
        hud: HudParts,
    ) -> Result<bool> {
        if self
            .shown
            .as_ref()
            .is_some_and(|(s, c, b)| c == camera && s == snapshot && *b == hud)
        {
            return Ok(false);
        }
        let (w, h) = self.target.size;
        self.shown = None;
        self.renderer.set_status_box(hud.status_box);
        self.renderer.set_map_inset(hud.map_inset);
        self.renderer
            .encode(
                device,
                queue,
                encoder,
                snapshot,
                camera,
                &self.target.render_view,
                w,
                h,
            )
            .context("drawing the 3D view failed")?;
        self.shown = Some((snapshot.clone(), *camera, hud));
        Ok(true)
    }
}
