//! The one frame both shells of the app draw: the desktop window
//! ([`super::run`]) and the browser stream ([`super::offscreen`]). Laying out
//! the whole UI, uploading egui's textures, and recording the 3D view and the
//! UI into a target texture live here once, so the two shells cannot drift
//! apart.

use compliance_sim::Snapshot;

use super::model::Model;
use super::painter::UiPainter;
use super::panels::ViewportSlot;
use super::viewport::Viewport;
use super::{confirm, keys, panels};

/// Lays out the app's whole UI for one frame from `raw`: shortcuts, panels,
/// the help overlay and the confirmation dialog.
pub fn layout(
    ctx: &egui::Context,
    raw: egui::RawInput,
    m: &mut Model,
    snapshot: &Snapshot,
    slot: &mut ViewportSlot,
) -> egui::FullOutput {
    ctx.run_ui(raw, |ui| {
        keys::shortcuts(ui, m, snapshot);
        panels::build(ui, m, snapshot, slot);
        keys::help_overlay(ui.ctx(), m);
        confirm::dialog(ui.ctx(), m);
    })
}

/// Uploads the textures egui set this frame (fonts, images).
pub fn upload_textures(
    painter: &mut UiPainter,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    delta: &egui::TexturesDelta,
) {
    for (id, deltas) in &delta.set {
        for d in deltas {
            painter.update_texture(device, queue, *id, d);
        }
    }
}

/// This frame's tessellated UI.
#[derive(Clone, Copy)]
pub struct PaintedUi<'a> {
    /// The meshes.
    pub jobs: &'a [egui::ClippedPrimitive],
    /// Pixels per point.
    pub ppp: f32,
}

/// The GPU objects one frame is recorded with.
pub struct FrameGpu<'a> {
    /// The device.
    pub device: &'a wgpu::Device,
    /// Its queue.
    pub queue: &'a wgpu::Queue,
    /// The 3D view's renderer and texture.
    pub viewport: &'a mut Viewport,
    /// The UI's painter.
    pub painter: &'a mut UiPainter,
}

/// Records the 3D view of `snapshot` and the UI `ui` (painted over `clear`)
/// into `encoder`, drawing into `target` (`size_px`) through `view`. Returns
/// the painter's command buffers, to submit before `encoder`'s.
#[allow(clippy::too_many_arguments)]
pub fn encode(
    g: FrameGpu<'_>,
    encoder: &mut wgpu::CommandEncoder,
    m: &Model,
    snapshot: &Snapshot,
    ui: PaintedUi<'_>,
    target: &wgpu::Texture,
    view: &wgpu::TextureView,
    size_px: (u32, u32),
    clear: wgpu::Color,
) -> Vec<wgpu::CommandBuffer> {
    // The numbers block is drawn in the 3D view when asked for, and always
    // into recordings (which have no panels beside them).
    // The map inset likewise: the app shows the map in its readouts panel.
    let hud = compliance_render::hud::HudParts {
        status_box: m.hud_numbers || m.recording.is_some(),
        map_inset: m.recording.is_some(),
    };
    if let Err(e) = g
        .viewport
        .encode(g.device, g.queue, encoder, snapshot, &m.camera, hud)
    {
        log::error!("{e:#}");
    }
    let size = [size_px.0, size_px.1];
    let commands = g
        .painter
        .prepare(g.device, g.queue, encoder, ui.jobs, size, ui.ppp);
    g.painter
        .paint(encoder, target, view, clear, ui.jobs, size, ui.ppp);
    commands
}
