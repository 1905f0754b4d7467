//! Paints egui's output with wgpu.
//!
//! Two painters behind one enum: egui-wgpu's own renderer, and the lean one of
//! [`super::lean_painter`] with branch-free fragment shaders. egui-wgpu's shader carries a second,
//! "predictable filtering" path (four texel loads with integer modulo wrap
//! arithmetic) behind a uniform branch; Mesa's lavapipe (llvmpipe) 22.x runs both
//! sides of such branches for every fragment, which costs ~250 ms per 1280x720
//! frame on a 2-core machine. The lean painter draws the same meshes with at
//! most one texture sample per fragment and is the default; `COMPLIANCE_PAINTER=egui-wgpu` selects
//! egui-wgpu's.

use anyhow::{Result, bail};
use egui::epaint::ImageDelta;
use egui::{ClippedPrimitive, TextureId};

use super::lean_painter::LeanPainter;

/// Which painter to use.
#[allow(clippy::large_enum_variant)] // one long-lived instance per window
pub enum UiPainter {
    /// The lean painter (`lean_painter`).
    Lean(LeanPainter),
    /// egui-wgpu's renderer.
    EguiWgpu(egui_wgpu::Renderer),
}

impl UiPainter {
    /// The painter chosen by `COMPLIANCE_PAINTER` (`lean`, the default, or `egui-wgpu`).
    pub fn from_env(device: &wgpu::Device, format: wgpu::TextureFormat) -> Result<Self> {
        match std::env::var("COMPLIANCE_PAINTER").as_deref() {
            Err(_) | Ok("") | Ok("lean") => Ok(Self::Lean(LeanPainter::new(device, format)?)),
            Ok("egui-wgpu") => Ok(Self::EguiWgpu(egui_wgpu::Renderer::new(
                device,
                format,
                egui_wgpu::RendererOptions {
                    dithering: false,
                    ..Default::default()
                },
            ))),
            Ok(other) => bail!("COMPLIANCE_PAINTER={other:?}: use `lean` or `egui-wgpu`"),
        }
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
