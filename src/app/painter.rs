//! Paints egui's output with wgpu.
//!
//! Two painters behind one enum: egui-wgpu's own renderer, and the lean one of
//! [`super::lean_painter`] with branch-free fragment shaders. egui-wgpu's shader carries a second,
//! "predictable filtering" path (four texel loads with integer modulo wrap
//! arithmetic) behind a uniform branch; Mesa's lavapipe (llvmpipe) 22.x runs both
//! sides of such branches for every fragment, which costs ~250 ms per 1280x720
//! frame on a 2-core machine. The lean painter draws the same meshes with at
//! most one texture sample per fragment.
//!
//! A reason for software adapters only: on a GPU the app uses egui-wgpu's
//! painter, which upstream maintains, and on a CPU adapter the lean one, as
//! the presenter picks the wgpu surface on GPUs and softbuffer on CPUs
//! ([`PainterChoice::choose`]); `COMPLIANCE_PAINTER=lean` or `egui-wgpu`
//! overrides. (Measured again with egui-wgpu 0.37 on llvmpipe, Mesa 22.3.6,
//! 2 cores, `gui --frames 120` at 1280x720 under Xvfb: about 22 fps with
//! egui-wgpu's painter against 45 to 60 fps with the lean one, so less than
//! the ~250 ms above, but still the slower one there.)

use anyhow::{Result, bail};
use egui::epaint::ImageDelta;
use egui::{ClippedPrimitive, TextureId};

use super::lean_painter::LeanPainter;

/// Which painter draws the UI.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PainterChoice {
    /// The lean painter ([`super::lean_painter`]).
    Lean,
    /// egui-wgpu's renderer.
    EguiWgpu,
}

impl PainterChoice {
    /// The painter for an adapter of type `device_type`: `env` (the value of
    /// `COMPLIANCE_PAINTER`, `lean` or `egui-wgpu`) when set and not empty,
    /// otherwise the lean painter on a CPU adapter (software rasterisers such
    /// as llvmpipe) and egui-wgpu's on every other type.
    pub fn choose(device_type: wgpu::DeviceType, env: Option<&str>) -> Result<Self> {
        match env {
            Some("lean") => Ok(Self::Lean),
            Some("egui-wgpu") => Ok(Self::EguiWgpu),
            None | Some("") if device_type == wgpu::DeviceType::Cpu => Ok(Self::Lean),
            None | Some("") => Ok(Self::EguiWgpu),
            Some(other) => bail!("COMPLIANCE_PAINTER={other:?}: use `lean` or `egui-wgpu`"),
        }
    }
}

/// Which painter to use.
#[allow(clippy::large_enum_variant)] // one long-lived instance per window
pub enum UiPainter {
    /// The lean painter (`lean_painter`).
    Lean(LeanPainter),
    /// egui-wgpu's renderer.
    EguiWgpu(egui_wgpu::Renderer),
}

impl UiPainter {
    /// The painter for `adapter` ([`PainterChoice::choose`], reading
    /// `COMPLIANCE_PAINTER`), drawing into `format`.
    pub fn for_adapter(
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
    ) -> Result<Self> {
        let env = std::env::var("COMPLIANCE_PAINTER").ok();
        let choice = PainterChoice::choose(adapter.get_info().device_type, env.as_deref())?;
        Self::new(choice, device, format)
    }

    /// The painter `choice`, drawing into `format`.
    pub fn new(
        choice: PainterChoice,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
    ) -> Result<Self> {
        Ok(match choice {
            PainterChoice::Lean => Self::Lean(LeanPainter::new(device, format)?),
            PainterChoice::EguiWgpu => Self::EguiWgpu(egui_wgpu::Renderer::new(
                device,
                format,
                egui_wgpu::RendererOptions {
                    dithering: false,
                    ..Default::default()
                },
            )),
        })
    }

    /// Short name for the status line.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Lean(_) => "lean painter",
            Self::EguiWgpu(_) => "egui-wgpu painter",
        }
    }

    /// Makes `texture`, sampled through `view` (a non-sRGB view holding
    /// gamma-encoded, opaque colours), usable as an egui image, sampled with
    /// `filter`. The lean painter copies it instead where it is shown pixel
    /// for pixel.
    pub fn register_native_texture(
        &mut self,
        device: &wgpu::Device,
        texture: &wgpu::Texture,
        view: &wgpu::TextureView,
        filter: wgpu::FilterMode,
    ) -> TextureId {
        match self {
            Self::Lean(p) => p.register_native_texture(device, texture, view, filter),
            Self::EguiWgpu(r) => r.register_native_texture(device, view, filter),
        }
    }

    /// Points the existing `id` at a new texture (or a new `filter`).
    pub fn update_native_texture(
        &mut self,
        device: &wgpu::Device,
        texture: &wgpu::Texture,
        view: &wgpu::TextureView,
        filter: wgpu::FilterMode,
        id: TextureId,
    ) {
        match self {
            Self::Lean(p) => p.update_native_texture(device, texture, view, filter, id),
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

    /// Clears `target` (drawn through `view`) to `clear` and paints the
    /// prepared frame into it.
    #[allow(clippy::too_many_arguments)] // egui-wgpu needs the screen description, the lean painter the texture
    pub fn paint(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::Texture,
        view: &wgpu::TextureView,
        clear: wgpu::Color,
        jobs: &[ClippedPrimitive],
        size_px: [u32; 2],
        ppp: f32,
    ) {
        match self {
            Self::Lean(p) => p.paint(encoder, target, view, clear),
            Self::EguiWgpu(r) => {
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
                let screen = egui_wgpu::ScreenDescriptor {
                    size_in_pixels: size_px,
                    pixels_per_point: ppp,
                };
                r.render(&mut pass.forget_lifetime(), jobs, &screen);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::PainterChoice::{self, EguiWgpu, Lean};
    use wgpu::DeviceType::*;

    #[test]
    fn the_painter_follows_the_adapter_type_unless_overridden() {
        let choose = |t, env| PainterChoice::choose(t, env).unwrap();
        for unset in [None, Some("")] {
            assert_eq!(choose(Cpu, unset), Lean);
            for gpu in [DiscreteGpu, IntegratedGpu, VirtualGpu, Other] {
                assert_eq!(choose(gpu, unset), EguiWgpu, "{gpu:?}");
            }
        }
        for t in [Cpu, DiscreteGpu, IntegratedGpu, VirtualGpu, Other] {
            assert_eq!(choose(t, Some("lean")), Lean, "{t:?}");
            assert_eq!(choose(t, Some("egui-wgpu")), EguiWgpu, "{t:?}");
        }
        let err = PainterChoice::choose(DiscreteGpu, Some("egui")).unwrap_err();
        assert!(
            err.to_string().contains("use `lean` or `egui-wgpu`"),
            "{err}"
        );
    }
}
