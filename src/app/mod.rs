//! The desktop app: a winit window with egui panels around a 3D viewport that
//! the render crate draws offscreen, live plots, and a simulation running at
//! its own fixed rate.
//!
//! `gui --frames N` runs N frames with a scripted drag (deterministic: 1/60 s
//! of simulated time per frame), optionally saves the last frame as PNG, prints
//! the measured frame rate and exits.

mod colour_target;
mod confirm;
mod display;
mod editors;
mod field_map;
mod ghost;
mod gpu;
mod interaction;
mod keys;
mod layout;
#[cfg(test)]
mod layout_check;
mod lean_painter;
mod model;
pub mod offscreen;
pub mod options;
mod painter;
mod panels;
mod playback;
mod plot_line;
mod plot_signals;
mod plots;
mod present;
mod recording;
mod scale_bar;
mod script;
mod settings;
mod sim_driver;
mod style;
mod timeline_bar;
mod toasts;
mod toolbar;
mod ui_draws;
mod ui_frame;
#[cfg(test)]
mod ui_texts;
mod viewport;

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow};
use compliance_sim::{Scenario, Snapshot};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::window::{Window, WindowId};

use colour_target::ColourTarget;
use gpu::{Gpu, ImageStats, Readback};
use model::{Model, Msg};
use painter::UiPainter;
use panels::ViewportSlot;
use present::Acquired;
use script::{FRAME_DT_S, Script};
use ui_frame::PaintedUi;
use viewport::Viewport;

/// Background behind the panels: the panels are drawn without a fill of their
/// own (see [`style`]), so this is their colour, in gamma space like egui's.
const CLEAR: wgpu::Color = style::PANEL_BG;

/// What `compliance-display gui` (or no subcommand) was asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct GuiOptions {
    /// Run this many frames with a scripted drag, then exit.
    pub frames: Option<u64>,
    /// With `frames`: save the final frame here; otherwise where screenshots go.
    pub screenshot: Option<PathBuf>,
    /// Built-in name or TOML path (default `free`).
    pub scenario: Option<String>,
    /// Window size in physical pixels.
    pub size: (u32, u32),
    /// With `frames`: record the 3D view of the whole run into this file.
    pub record: Option<PathBuf>,
    /// A logged run (CSV) to open on the timeline instead of a live simulation.
    pub replay: Option<PathBuf>,
    /// A second logged run overlaid on the plots and as a ghost.
    pub compare: Option<PathBuf>,
    /// Neither restore nor save the persisted settings.
    pub no_restore: bool,
}

impl Default for GuiOptions {
    fn default() -> Self {
        Self {
            frames: None,
            screenshot: None,
            scenario: None,
            record: None,
            size: (1280, 720),
            replay: None,
            compare: None,
            no_restore: false,
        }
    }
}

/// Smallest window accepted (px): the side panels, plots and the 3D view
/// need this much (the window's minimum inner size); a window of 64 px
/// height ended in an X11 GetImage error.
pub const MIN_WINDOW_PX: (u32, u32) = (640, 400);

/// Opens the app and runs it until the window closes (or the scripted frames end).
pub fn run(mut opts: GuiOptions) -> Result<()> {
    let mut model = match &opts.replay {
        Some(csv) => {
            let run = compliance_sim::run::replay::LoggedRun::open(csv, opts.scenario.as_deref())?;
            let source = run.scenario.name.clone();
            let mut model = Model::new(run.scenario.clone(), &source);
            model.driver = sim_driver::SimDriver::from_log(run);
            model
        }
        None => {
            let source = opts.scenario.clone().unwrap_or_else(|| "free".into());
            let scenario = Scenario::load(&source).map_err(|e| anyhow!("{e}"))?;
            Model::new(scenario, &source)
        }
    };
    if let Some(saved) = settings_path(&opts)
        .as_deref()
        .and_then(settings::Settings::load_or_warn)
    {
        if opts.scenario.is_none()
            && opts.replay.is_none()
            && saved.last_scenario != model.scenario_source
        {
            model.load_scenario(&saved.last_scenario);
            if let Some(Msg::Error(e)) = model.messages.scenario.take() {
                crate::output::stdio::warning_line(&format!(
                    "the last scenario cannot be loaded; starting with {}: {e}",
                    model.scenario_source
                ));
            }
        }
        for w in model.restore(&saved) {
            crate::output::stdio::warning_line(&format!("settings file: {w}"));
        }
        // The saved window size, unless --size asked for another.
        if let Some(size) = model.window_px
            && opts.size == GuiOptions::default().size
        {
            opts.size = size;
        }
    }
    if let Some(csv) = &opts.compare {
        model.load_compare(&csv.display().to_string());
        if let Some(Msg::Error(e)) = &model.messages.output {
            anyhow::bail!("{e}");
        }
    }
    if let Some(p) = &opts.screenshot {
        let dir = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(std::path::Path::new("."));
        if !dir.is_dir() {
            anyhow::bail!("{}: folder {} does not exist", p.display(), dir.display());
        }
    }
    if opts.frames == Some(0) {
        anyhow::bail!("--frames must be at least 1");
    }
    let event_loop = display::event_loop()?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App::new(opts, model);
    event_loop
        .run_app(&mut app)
        .context("the window's event loop failed")?;
    app.outcome.unwrap_or(Ok(()))
}

/// Where the settings are read and written: the user's config folder,
/// `None` for scripted runs (`--frames`) and `--no-restore`.
fn settings_path(opts: &GuiOptions) -> Option<PathBuf> {
    if opts.frames.is_some() || opts.no_restore {
        return None;
    }
    settings::default_path()
}

/// The window and everything that draws into it.
struct Running {
    window: Arc<Window>,
    gpu: Gpu,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    painter: UiPainter,
    viewport: Viewport,
}

/// Wall time spent per stage, summed over a scripted run.
#[derive(Debug, Default)]
struct Profile {
    sim_s: f64,
    ui_s: f64,
    /// Presenting the previous frame (waits for the GPU to finish it) and
    /// acquiring the next surface texture.
    present_s: f64,
    /// Recording the 3D view and the UI into a command encoder.
    encode_s: f64,
    submit_s: f64,
}

/// Longest wait between two frames while paused.
pub(crate) const IDLE_REPAINT: Duration = Duration::from_secs(1);

/// Frames left out of the steady-state frame rate (shader compilation, first layout).
const WARM_UP_FRAMES: u64 = 10;

/// A scripted run also reports the frame rate of its last this many frames
/// (5 s of simulated time: with a long run, the plots' whole window is full).
const LAST_FRAMES: u64 = 300;

struct App {
    opts: GuiOptions,
    model: Model,
    running: Option<Running>,
    outcome: Option<Result<()>>,
    script: Option<Script>,
    frame_index: u64,
    script_pressed: bool,
    last_viewport_rect: Option<egui::Rect>,
    started: Option<Instant>,
    warm_start: Option<Instant>,
    /// When the last [`LAST_FRAMES`] frames of a scripted run began.
    last_frames_start: Option<Instant>,
    /// When the next frame is due where presenting does not pace the frames
    /// (see `Presenter::frame_interval`).
    next_frame_due: Option<Instant>,
    profile: Profile,
    /// When egui wants the next frame while paused.
    next_repaint: Option<Instant>,
    /// Set by Ctrl-C, SIGTERM or SIGHUP: the next frame ends the app (a
    /// recording in progress is abandoned, leaving no file).
    interrupted: Arc<std::sync::atomic::AtomicBool>,
}

impl App {
    fn new(opts: GuiOptions, model: Model) -> Self {
        let script = opts.frames.map(Script::new);
        Self {
            opts,
            model,
            running: None,
            outcome: None,
            script,
            frame_index: 0,
            script_pressed: false,
            last_viewport_rect: None,
            started: None,
            warm_start: None,
            last_frames_start: None,
            next_frame_due: None,
            profile: Profile::default(),
            next_repaint: None,
            interrupted: crate::output::interrupt::catch_interrupts(),
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.outcome = Some(Err(e));
        event_loop.exit();
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<Running> {
        let (w, h) = self.opts.size;
        let attrs = Window::default_attributes()
            .with_title("Compliance display — pneumatic Stewart platform")
            .with_inner_size(PhysicalSize::new(w, h))
            .with_min_inner_size(PhysicalSize::new(MIN_WINDOW_PX.0, MIN_WINDOW_PX.1));
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .context("cannot open a window")?,
        );
        let gpu = Gpu::new(
            window.clone(),
            event_loop.owned_display_handle(),
            self.script.is_none(),
        )?;
        let egui_ctx = egui::Context::default();
        style::install(&egui_ctx);
        let max_side = gpu.device.limits().max_texture_dimension_2d as usize;
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            window.theme(),
            Some(max_side),
        );
        let mut painter =
            UiPainter::for_adapter(&gpu.adapter, &gpu.device, gpu.presenter.format())?;
        let viewport = Viewport::new(
            &gpu.device,
            &gpu.queue,
            &mut painter,
            gpu.presenter.format(),
            (w / 2, h / 2),
            viewport::default_sample_count(&gpu.adapter),
        )?;
        if let Some(v) = std::env::var("COMPLIANCE_RENDER_SCALE")
            .ok()
            .and_then(|v| v.parse::<f32>().ok())
        {
            self.model.render_scale = v.clamp(0.25, 1.0);
        }
        self.model.adapter = format!("{}, {}", gpu.adapter_summary(), painter.name());
        Ok(Running {
            window,
            gpu,
            egui_ctx,
            egui_state,
            painter,
            viewport,
        })
    }

    /// One frame: advance the simulation, lay out the UI, draw, present.
    fn frame(&mut self, event_loop: &ActiveEventLoop) {
        let Some(r) = self.running.as_mut() else {
            return;
        };
        if crate::output::interrupt::is_set(&self.interrupted) {
            let was_recording = self.model.recording.take().is_some();
            let e = anyhow!(
                "interrupted after {} frames{}",
                self.frame_index,
                if was_recording {
                    "; the recording was abandoned, nothing written"
                } else {
                    ""
                }
            );
            self.fail(event_loop, e);
            return;
        }
        let started = *self.started.get_or_insert_with(Instant::now);
        let m = &mut self.model;
        let wall_dt = m.stats.tick();
        let recording = m.recording.is_some();
        let dt = if recording {
            // Recordings advance by fixed simulated time per frame.
            1.0 / f64::from(recording::APP_RECORD_FPS)
        } else if self.script.is_some() {
            FRAME_DT_S
        } else {
            wall_dt
        };
        if let Some(s) = &self.script {
            m.interaction.press_n = s.press_n;
        }
        let t0 = Instant::now();
        if self.frame_index == WARM_UP_FRAMES {
            self.warm_start = Some(t0);
        }
        if let Some(s) = &self.script
            && s.frames >= LAST_FRAMES + WARM_UP_FRAMES
            && self.frame_index == s.frames - LAST_FRAMES
        {
            self.last_frames_start = Some(t0);
        }
        m.driver.apply_input(&m.operator_input());
        m.driver.advance(dt, self.script.is_some() || recording);
        let snapshot = m.driver.snapshot();
        self.profile.sim_s += t0.elapsed().as_secs_f64();
        let t1 = Instant::now();

        let mut raw = r.egui_state.take_egui_input(&r.window);
        if let Some(s) = &self.script {
            let events = s.events(
                self.frame_index,
                self.script_pressed,
                self.last_viewport_rect,
                r.viewport.size(),
                &m.camera,
                &snapshot,
            );
            self.script_pressed |= events
                .iter()
                .any(|e| matches!(e, egui::Event::PointerButton { pressed: true, .. }));
            raw.events.extend(events);
            raw.time = Some(self.frame_index as f64 * FRAME_DT_S);
        }
        let mut slot = ViewportSlot {
            texture_id: r.viewport.texture_id,
            size_px: r.viewport.size(),
            wanted_px: r.viewport.size(),
            rect: None,
        };
        let full = ui_frame::layout(&r.egui_ctx, raw, m, &snapshot, &mut slot);
        self.last_viewport_rect = slot.rect;
        let delay = full
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map_or(IDLE_REPAINT, |v| v.repaint_delay.min(IDLE_REPAINT));
        self.next_repaint = Some(Instant::now() + delay);
        r.egui_state
            .handle_platform_output(&r.window, full.platform_output);
        // The 3D view keeps its size while recording (frames of one size).
        if m.recording.is_none() {
            r.viewport.ensure_size(
                &r.gpu.device,
                &mut r.painter,
                slot.wanted_px,
                m.render_scale >= 0.999,
            );
        }
        if self.frame_index == 0
            && self.script.is_some()
            && let Some(path) = &self.opts.record
        {
            m.record_path = path.display().to_string();
            m.record_start_requested = true;
        }
        if std::mem::take(&mut m.record_start_requested) {
            m.start_recording(r.viewport.size());
        }

        let last_scripted = self
            .script
            .is_some_and(|s| self.frame_index + 1 >= s.frames);
        let capture_to = if last_scripted {
            self.opts.screenshot.clone()
        } else if std::mem::take(&mut m.screenshot_requested) {
            Some(
                self.opts
                    .screenshot
                    .clone()
                    .unwrap_or_else(|| m.next_screenshot_path()),
            )
        } else {
            None
        };

        let ppp = full.pixels_per_point;
        let jobs = r.egui_ctx.tessellate(full.shapes, ppp);
        ui_frame::upload_textures(
            &mut r.painter,
            &r.gpu.device,
            &r.gpu.queue,
            &full.textures_delta,
        );
        self.profile.ui_s += t1.elapsed().as_secs_f64();
        let ui = PaintedUi { jobs: &jobs, ppp };
        let drawn = draw(
            r,
            m,
            &snapshot,
            ui,
            capture_to.as_deref(),
            &mut self.profile,
        );
        for id in &full.textures_delta.free {
            r.painter.free_texture(id);
        }
        self.frame_index += 1;

        match drawn {
            Err(e) if self.script.is_some() => self.fail(event_loop, e),
            Err(e) => log::error!("frame failed: {e:#}"),
            Ok(false) if last_scripted => {} // not presented: the next frame captures
            Ok(_) if last_scripted => {
                if self.model.recording.is_some() {
                    self.model.stop_recording();
                    if let Some(Msg::Info(t)) = &self.model.messages.output {
                        println!("gui: {t}");
                    }
                }
                let wall = started.elapsed().as_secs_f64();
                let (w, h) = r.gpu.presenter.size_px();
                let n = self.frame_index;
                let fps = n as f64 / wall.max(1e-9);
                println!(
                    "gui: {n} frames in {wall:.2} s = {fps:.1} fps ({w}x{h}, {})",
                    self.model.adapter
                );
                if let Some(ws) = self.warm_start.filter(|_| n > WARM_UP_FRAMES) {
                    let warm_n = n - WARM_UP_FRAMES;
                    let warm = ws.elapsed().as_secs_f64().max(1e-9);
                    println!(
                        "gui: after {WARM_UP_FRAMES} warm-up frames: {:.1} fps",
                        warm_n as f64 / warm
                    );
                }
                if let Some(t) = self.last_frames_start {
                    let secs = t.elapsed().as_secs_f64().max(1e-9);
                    println!(
                        "gui: last {LAST_FRAMES} frames: {:.1} fps (sim t = {:.1}..{:.1} s)",
                        LAST_FRAMES as f64 / secs,
                        snapshot.time_s - LAST_FRAMES as f64 * FRAME_DT_S,
                        snapshot.time_s
                    );
                }
                let p = &self.profile;
                let per = |x: f64| x * 1e3 / n as f64;
                println!(
                    "gui: per frame: sim {:.2} ms, UI {:.2} ms, present previous + acquire {:.2} ms, encode {:.2} ms, submit {:.2} ms",
                    per(p.sim_s),
                    per(p.ui_s),
                    per(p.present_s),
                    per(p.encode_s),
                    per(p.submit_s)
                );
                print_state(&self.model, &snapshot);
                if let Some(path) = &self.opts.screenshot
                    && let Err(e) = check_window_shows(r, path)
                {
                    self.fail(event_loop, e);
                    return;
                }
                self.outcome = Some(Ok(()));
                event_loop.exit();
            }
            Ok(_) => {}
        }
        if let Some(Msg::Error(e)) = &self.model.messages.output
            && self.script.is_some()
        {
            let e = anyhow!("{e}");
            self.fail(event_loop, e);
        }
    }
}

/// Draws the scene and the UI into the next surface texture and presents it;
/// `capture_to` also saves the frame as PNG. Returns whether a frame was presented.
fn draw(
    r: &mut Running,
    m: &mut Model,
    snapshot: &Snapshot,
    ui: PaintedUi<'_>,
    capture_to: Option<&std::path::Path>,
    profile: &mut Profile,
) -> Result<bool> {
    let PaintedUi { jobs, ppp } = ui;
    let t0 = Instant::now();
    let acquired = r.gpu.presenter.acquire(&r.gpu.device);
    let t_acquired = Instant::now();
    profile.present_s += (t_acquired - t0).as_secs_f64();
    let frame = match acquired {
        Acquired::Frame(f) => f,
        Acquired::Skip => return Ok(false),
    };
    let (device, queue) = (&r.gpu.device, &r.gpu.queue);
    let view = frame
        .texture
        .create_view(&wgpu::TextureViewDescriptor::default());
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("app frame"),
    });
    let size = r.gpu.presenter.size_px();
    let size_px = [size.0, size.1];
    let format = r.gpu.presenter.format();
    let g = ui_frame::FrameGpu {
        device,
        queue,
        viewport: &mut r.viewport,
        painter: &mut r.painter,
    };
    let mut commands = ui_frame::encode(
        g,
        &mut encoder,
        m,
        snapshot,
        ui,
        &frame.texture,
        &view,
        size,
        CLEAR,
    );
    let recorded = match m.recording {
        Some(_) => Some(Readback::record(
            device,
            &mut encoder,
            r.viewport.texture(),
        )?),
        None => None,
    };
    let copy_src = r.gpu.presenter.frames_copy_src();
    let readback = match capture_to {
        None => None,
        Some(_) if copy_src => Some(Readback::record(device, &mut encoder, &frame.texture)?),
        Some(_) => {
            // The surface cannot be copied from: draw the same UI into a texture that can.
            let target = ColourTarget::new(device, "capture", size, format, format);
            r.painter.paint(
                &mut encoder,
                &target.texture,
                &target.render_view,
                CLEAR,
                jobs,
                size_px,
                ppp,
            );
            Some(Readback::record(device, &mut encoder, &target.texture)?)
        }
    };
    r.gpu.presenter.finish(&frame, &mut encoder);
    commands.push(encoder.finish());
    let t1 = Instant::now();
    profile.encode_s += (t1 - t_acquired).as_secs_f64();
    let index = queue.submit(commands);
    let t2 = Instant::now();
    profile.submit_s += (t2 - t1).as_secs_f64();
    // Presented later (see `Presenter::submitted`): the GPU draws this one
    // while the CPU lays out the next.
    r.gpu.presenter.submitted(device, frame, index);
    profile.present_s += t2.elapsed().as_secs_f64();
    let device = &r.gpu.device;
    if let Some(rb) = recorded {
        match rb.finish(device) {
            Ok(img) => m.record_frame(img),
            Err(e) => {
                m.recording = None;
                m.messages.output = Some(Msg::Error(format!("recording stopped: {e:#}")));
            }
        }
    }
    if let (Some(rb), Some(path)) = (readback, capture_to) {
        let result = rb.finish(device).and_then(|img| {
            let stats = ImageStats::of(&img);
            gpu::save_png(&img, path)?;
            Ok((img.dimensions(), stats))
        });
        m.messages.output = Some(match result {
            Ok(((w, h), st)) => {
                println!(
                    "screenshot: {} ({w}x{h} {}, {} colours, luma mean {:.1} std {:.1})",
                    path.display(),
                    if copy_src {
                        "read back from the frame"
                    } else {
                        "drawn again offscreen"
                    },
                    st.distinct_colours,
                    st.luma_mean,
                    st.luma_std
                );
                if st.looks_rendered() {
                    Msg::Info(format!("saved {}", model::shown_path(path)))
                } else {
                    Msg::Error(format!(
                        "{}: the frame looks blank ({} colours)",
                        path.display(),
                        st.distinct_colours
                    ))
                }
            }
            Err(e) => Msg::Error(format!("screenshot failed: {e:#}")),
        });
    }
    Ok(true)
}

/// Checks that the window shows the frame saved to `screenshot` (where the
/// window can be read back: the softbuffer path), and says so in the log.
fn check_window_shows(r: &mut Running, screenshot: &std::path::Path) -> Result<()> {
    r.gpu.presenter.present_pending(&r.gpu.device);
    let Some(window) = r.gpu.presenter.window_pixels() else {
        return Ok(());
    };
    let window = window?;
    let frame = image::open(screenshot)
        .with_context(|| format!("{}: cannot read the screenshot back", screenshot.display()))?
        .to_rgba8();
    let differing = present::differing_pixels(&window, &frame);
    if differing > 0 {
        anyhow::bail!(
            "the window does not show the captured frame: {differing} of {} pixels differ",
            window.len()
        );
    }
    println!(
        "window: shows the captured frame ({} pixels read back from the display, 0 differ)",
        window.len()
    );
    Ok(())
}

/// The end state of a scripted run, for the log.
fn print_state(m: &Model, s: &Snapshot) {
    let mm = |v: f64| v * 1e3;
    let target = m.interaction.target_m.map_or("none".to_string(), |t| {
        format!("({:.2}, {:.2}) mm", mm(t[0]), mm(t[1]))
    });
    println!(
        "sim: t = {:.2} s, {} ticks; target {target}; fingertip ({:.2}, {:.2}, {:.2}) mm; F_z true {:.3} N, est {:.3} N{}",
        s.time_s,
        m.driver.sim.ticks(),
        mm(s.hand_pose[0]),
        mm(s.hand_pose[1]),
        mm(s.hand_pose[2]),
        s.force_true_n[2],
        s.force_est_n[2],
        if m.driver.capped_frames > 0 {
            format!("; tick cap hit in {} frames", m.driver.capped_frames)
        } else {
            String::new()
        }
    );
    println!(
        "sim: history hash {:016x} (equal across runs: deterministic)",
        history_hash(m.driver.history())
    );
}

/// FNV-1a over the bits of every recorded sample.
fn history_hash(history: &std::collections::VecDeque<compliance_sim::Sample>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for s in history {
        let values = std::iter::once(s.t_s)
            .chain(s.pose)
            .chain(s.force_true_n)
            .chain(s.force_est_n)
            .chain(s.torque_true_n_m)
            .chain(s.torque_est_n_m)
            .chain([
                s.k_model_n_per_mm,
                s.k_realized_true_n_per_mm,
                s.k_realized_est_n_per_mm,
            ]);
        for v in values {
            for b in v.to_bits().to_le_bytes() {
                h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    h
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        match self.open(event_loop) {
            Ok(r) => {
                r.window.request_redraw();
                self.running = Some(r);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(r) = self.running.as_mut() else {
            return;
        };
        if r.egui_state.on_window_event(&r.window, &event).repaint {
            self.next_repaint = Some(Instant::now());
        }
        match event {
            WindowEvent::CloseRequested => {
                if self.outcome.is_none() && self.script.is_some() {
                    self.outcome = Some(Err(anyhow!(
                        "the window was closed before the scripted frames ended"
                    )));
                }
                let size = r.window.inner_size();
                self.model.window_px = Some((size.width, size.height));
                if let Some(path) = settings_path(&self.opts)
                    && let Err(e) = self.model.settings().save(&path)
                {
                    eprintln!("warning: cannot save settings to {}: {e:#}", path.display());
                }
                event_loop.exit();
            }
            WindowEvent::Resized(size) => {
                r.gpu
                    .presenter
                    .resize(&r.gpu.device, size.width, size.height);
                r.window.request_redraw();
            }
            WindowEvent::RedrawRequested => self.frame(event_loop),
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(r) = self.running.as_mut() else {
            return;
        };
        let now = Instant::now();
        let size = r.window.inner_size();
        if size.width == 0 || size.height == 0 || r.window.is_minimized() == Some(true) {
            // Minimised: nothing to draw, but the simulation keeps its clock.
            r.gpu.presenter.present_pending(&r.gpu.device);
            event_loop.set_control_flow(ControlFlow::WaitUntil(now + Duration::from_millis(100)));
            r.window.request_redraw();
        } else if self.script.is_none() && self.model.driver.is_idle() {
            // Paused: draw only when egui asks (input, animations), at least once a second.
            let due = self.next_repaint.unwrap_or(now + IDLE_REPAINT);
            if due <= now {
                r.window.request_redraw();
            } else {
                // No frame follows at once to present this one.
                r.gpu.presenter.present_pending(&r.gpu.device);
            }
            event_loop
                .set_control_flow(ControlFlow::WaitUntil(due.max(now).min(now + IDLE_REPAINT)));
        } else {
            // Running: the next frame at once, or when the display wants it
            // where presenting does not wait for the display (softbuffer).
            let due = match r.gpu.presenter.frame_interval() {
                None => now,
                Some(interval) => {
                    let due = self.next_frame_due.unwrap_or(now);
                    if due <= now {
                        // On the beat, or a beat later when a frame ran long.
                        let next = due + interval;
                        self.next_frame_due = Some(if next > now { next } else { now + interval });
                    }
                    due
                }
            };
            if due <= now {
                event_loop.set_control_flow(ControlFlow::Poll);
                r.window.request_redraw();
            } else {
                // Shown now rather than a beat later: the wait has the slack.
                r.gpu.presenter.present_pending(&r.gpu.device);
                event_loop.set_control_flow(ControlFlow::WaitUntil(due));
            }
        }
    }
}
