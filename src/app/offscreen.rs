//! The app without a window, for `serve`: the same [`Model`], the same UI
//! ([`super::ui_frame`]) and the same 3D view as the desktop window, drawn
//! into an offscreen texture and read back as an image per frame. Input
//! arrives as egui events (from the browser) instead of from winit.

use std::time::Instant;

use anyhow::{Result, anyhow};
use compliance_sim::{Scenario, Snapshot};

use super::colour_target::ColourTarget;
use super::gpu::Readback;
use super::model::Model;
use super::painter::UiPainter;
use super::panels::ViewportSlot;
use super::ui_frame::{self, FrameGpu, PaintedUi};
use super::viewport::{self, Viewport};

/// The format frames are drawn in: RGBA, so the read-back needs no swizzle.
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// What `/api/state` shows of the running session (units in the names).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AppState {
    /// Simulated time (s).
    pub t_s: f64,
    /// The hand pose: x, y, z (mm), then roll, pitch, yaw (rad).
    pub pose: [f64; 6],
    /// The operator's target in the world frame (mm), when coupled.
    pub target_mm: Option<[f64; 3]>,
    /// The fingertip's contact point in the world frame (mm).
    pub fingertip_mm: [f64; 3],
    /// True fingertip force (N).
    pub force_true_n: [f64; 3],
    /// Estimated fingertip force (N).
    pub force_est_n: [f64; 3],
    /// Model stiffness along the displayed axis (N/mm).
    pub k_model_n_per_mm: f64,
    /// Simulated seconds per wall second over the last rate window.
    pub real_time_factor: f64,
}

impl AppState {
    fn of(s: &Snapshot, real_time_factor: f64) -> Self {
        let mm = |v: [f32; 3]| v.map(|x| f64::from(x) * 1e3);
        let p = s.hand_pose;
        Self {
            t_s: s.time_s,
            pose: [p[0] * 1e3, p[1] * 1e3, p[2] * 1e3, p[3], p[4], p[5]],
            target_mm: s.target_world_m.map(mm),
            fingertip_mm: mm(s.fingertip_world_m),
            force_true_n: s.force_true_n.map(f64::from),
            force_est_n: s.force_est_n.map(f64::from),
            k_model_n_per_mm: f64::from(s.stiffness_model),
            real_time_factor,
        }
    }
}

/// The app drawn offscreen.
pub struct Offscreen {
    model: Model,
    device: wgpu::Device,
    queue: wgpu::Queue,
    ctx: egui::Context,
    painter: UiPainter,
    viewport: Viewport,
    target: ColourTarget,
    started: Instant,
    last_step: Option<Instant>,
    snapshot: Snapshot,
    /// When egui wants the next frame while the simulation is paused.
    next_repaint: Instant,
    /// The read-back buffer, kept from frame to frame.
    readback: Option<wgpu::Buffer>,
}

impl Offscreen {
    /// The app running `scenario` (built-in name or TOML path), drawing
    /// frames of `size_px` on `gpu`.
    pub fn open(scenario: &str, size_px: (u32, u32), gpu: compliance_render::Gpu) -> Result<Self> {
        let loaded = Scenario::load(scenario).map_err(|e| anyhow!("{e}"))?;
        let mut model = Model::new(loaded, scenario);
        let compliance_render::Gpu {
            adapter,
            device,
            queue,
            ..
        } = gpu;
        let ctx = egui::Context::default();
        super::style::install(&ctx);
        let mut painter = UiPainter::for_adapter(&adapter, &device, FORMAT)?;
        let viewport = Viewport::new(
            &device,
            &queue,
            &mut painter,
            FORMAT,
            (size_px.0 / 2, size_px.1 / 2),
            viewport::default_sample_count(&adapter),
        )?;
        let info = adapter.get_info();
        model.adapter = format!(
            "{} ({:?}, offscreen), {}",
            info.name,
            info.backend,
            painter.name()
        );
        let target = ColourTarget::new(&device, "served frame", size_px, FORMAT, FORMAT);
        let snapshot = model.driver.snapshot();
        Ok(Self {
            model,
            device,
            queue,
            ctx,
            painter,
            viewport,
            target,
            started: Instant::now(),
            last_step: None,
            snapshot,
            next_repaint: Instant::now(),
            readback: None,
        })
    }

    /// The adapter and painter, as the app's status line shows them.
    pub fn adapter(&self) -> &str {
        &self.model.adapter
    }

    /// Advances the simulation by the wall time since the last step, with
    /// the operator input the UI set (as the window does each frame).
    pub fn advance(&mut self) {
        let now = Instant::now();
        let dt = self
            .last_step
            .map_or(0.0, |l| now.duration_since(l).as_secs_f64());
        self.last_step = Some(now);
        let m = &mut self.model;
        m.stats.tick();
        m.driver.apply_input(&m.operator_input());
        m.driver.advance(dt, false);
        self.snapshot = m.driver.snapshot();
    }

    /// The state `/api/state` shows, as of the last step.
    pub fn state(&self) -> AppState {
        AppState::of(&self.snapshot, self.model.driver.rates().real_time_factor)
    }

    /// Whether a frame would show anything new without input: the
    /// simulation runs, or egui asked to repaint (an animation, a toast,
    /// at least once a second while paused, as the window does).
    pub fn wants_frame(&self) -> bool {
        !self.model.driver.is_idle() || Instant::now() >= self.next_repaint
    }

    /// Lays out the UI with `events` (points are pixels) and draws the frame.
    pub fn frame(&mut self, events: Vec<egui::Event>) -> Result<image::RgbaImage> {
        let size = self.target.size;
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(size.0 as f32, size.1 as f32),
            )),
            time: Some(self.started.elapsed().as_secs_f64()),
            events,
            focused: true,
            max_texture_side: Some(self.device.limits().max_texture_dimension_2d as usize),
            ..Default::default()
        };
        let m = &mut self.model;
        let mut slot = ViewportSlot {
            texture_id: self.viewport.texture_id,
            size_px: self.viewport.size(),
            wanted_px: self.viewport.size(),
            rect: None,
        };
        let full = ui_frame::layout(&self.ctx, raw, m, &self.snapshot, &mut slot);
        let delay = full
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map_or(super::IDLE_REPAINT, |v| {
                v.repaint_delay.min(super::IDLE_REPAINT)
            });
        self.next_repaint = Instant::now() + delay;
        if m.recording.is_none() {
            self.viewport.ensure_size(
                &self.device,
                &mut self.painter,
                slot.wanted_px,
                m.render_scale >= 0.999,
            );
        }
        if std::mem::take(&mut m.record_start_requested) {
            m.start_recording(self.viewport.size());
        }
        let ppp = full.pixels_per_point;
        let jobs = self.ctx.tessellate(full.shapes, ppp);
        ui_frame::upload_textures(
            &mut self.painter,
            &self.device,
            &self.queue,
            &full.textures_delta,
        );
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("served frame"),
            });
        let g = FrameGpu {
            device: &self.device,
            queue: &self.queue,
            viewport: &mut self.viewport,
            painter: &mut self.painter,
        };
        let mut commands = ui_frame::encode(
            g,
            &mut encoder,
            m,
            &self.snapshot,
            PaintedUi { jobs: &jobs, ppp },
            &self.target.texture,
            &self.target.render_view,
            size,
            super::CLEAR,
        );
        let recorded = match m.recording {
            Some(_) => Some(Readback::record(
                &self.device,
                &mut encoder,
                self.viewport.texture(),
            )?),
            None => None,
        };
        let readback = Readback::record_reusing(
            &self.device,
            &mut encoder,
            &self.target.texture,
            &mut self.readback,
        )?;
        commands.push(encoder.finish());
        self.queue.submit(commands);
        for id in &full.textures_delta.free {
            self.painter.free_texture(id);
        }
        if let Some(rb) = recorded {
            match rb.finish(&self.device) {
                Ok(img) => m.record_frame(img),
                Err(e) => {
                    m.recording = None;
                    log::error!("recording stopped: {e:#}");
                }
            }
        }
        readback.finish(&self.device)
    }
}
