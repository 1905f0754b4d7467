//! [`Model`]: everything the app knows apart from the GPU, and the actions the
//! panels trigger (load a scenario, apply a field or parameters, export CSV).

use std::path::Path;
use std::time::Instant;

use compliance_render::OrbitCamera;
use compliance_sim::Scenario;

use super::editors::{FieldForm, ParamsForm};
use super::interaction::Interaction;
use super::sim_driver::{OperatorInput, SimDriver};

/// A message shown under a control: information or a refusal.
#[derive(Debug, Clone, PartialEq)]
pub enum Msg {
    /// Went well.
    Info(String),
    /// Refused or failed (shown in red).
    Error(String),
}

/// An action that restarts the simulation and drops its timeline.
#[derive(Debug, Clone, PartialEq)]
pub enum Wipe {
    /// Restart the scenario from rest.
    Reset,
    /// Apply the controller and plant form, restart.
    ApplyParams,
    /// Load this scenario (built-in name or TOML path).
    LoadScenario(String),
}

/// The messages of each panel section.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Messages {
    /// Scenario picker.
    pub scenario: Option<Msg>,
    /// Field editor.
    pub field: Option<Msg>,
    /// Parameter editor.
    pub params: Option<Msg>,
    /// Screenshot and CSV export.
    pub output: Option<Msg>,
}

/// Frame timing, measured over half-second windows.
#[derive(Debug, Clone)]
pub struct FrameStats {
    /// Frames drawn so far.
    pub frames: u64,
    /// Smoothed frame time (ms).
    pub frame_ms: f64,
    /// Frames per second over the last window.
    pub fps: f64,
    last: Option<Instant>,
    window_start: Option<Instant>,
    window_frames: u32,
}

impl Default for FrameStats {
    fn default() -> Self {
        Self {
            frames: 0,
            frame_ms: 0.0,
            fps: 0.0,
            last: None,
            window_start: None,
            window_frames: 0,
        }
    }
}

impl FrameStats {
    /// Marks the start of a frame; returns the wall time since the previous one (s).
    pub fn tick(&mut self) -> f64 {
        let now = Instant::now();
        let dt = self
            .last
            .map_or(0.0, |l| now.duration_since(l).as_secs_f64());
        self.last = Some(now);
        self.frames += 1;
        if dt > 0.0 {
            let ms = dt * 1e3;
            self.frame_ms = if self.frame_ms == 0.0 {
                ms
            } else {
                0.9 * self.frame_ms + 0.1 * ms
            };
        }
        let start = *self.window_start.get_or_insert(now);
        self.window_frames += 1;
        let w = now.duration_since(start).as_secs_f64();
        if w >= 0.5 {
            self.fps = f64::from(self.window_frames) / w;
            self.window_start = Some(now);
            self.window_frames = 0;
        }
        dt
    }
}

/// The app's state apart from the GPU.
pub struct Model {
    /// The running simulation.
    pub driver: SimDriver,
    /// The name or path the scenario came from.
    pub scenario_source: String,
    /// The path typed into the "open file" field.
    pub scenario_path: String,
    /// The operator's hand.
    pub interaction: Interaction,
    /// The 3D camera (the iso view at start; keys 1-4 pick a view).
    pub camera: OrbitCamera,
    /// Field editor.
    pub field_form: FieldForm,
    /// Parameter editor.
    pub params_form: ParamsForm,
    /// Where "Export CSV" writes.
    pub csv_path: String,
    /// Folder screenshots go to.
    pub screenshot_dir: String,
    /// Messages per section.
    pub messages: Messages,
    /// Frame timing.
    pub stats: FrameStats,
    /// A screenshot was asked for (button or key); taken after this frame is drawn.
    pub screenshot_requested: bool,
    /// The adapter, for the status line.
    pub adapter: String,
    /// Resolution of the 3D view relative to its on-screen size (0.5..1).
    pub render_scale: f32,
    /// Whether the 3D view shows the HUD's numbers block (time, forces,
    /// stiffness), which the force and stiffness panels beside it repeat;
    /// recordings of the view always show it.
    pub hud_numbers: bool,
    /// Where the running scenario leaves the stable region (linearised loop).
    pub stability_warnings: Vec<String>,
    /// Where "Record" writes (.gif, .png for APNG, .mp4).
    pub record_path: String,
    /// The recording in progress.
    pub recording: Option<super::recording::AppRecording>,
    /// Record was clicked: start with the 3D view's size after this frame.
    pub record_start_requested: bool,
    /// The help overlay (? or F1) is open.
    pub show_help: bool,
    /// A second logged run drawn over the plots and as a ghost in the 3D view.
    pub compare: Option<compliance_sim::run::replay::LoggedRun>,
    /// The path typed into "compare with...".
    pub compare_path: String,
    /// Which panels are open and their sizes (see `layout.rs`).
    pub layout: super::layout::Layout,
    /// An action that wipes the timeline, waiting for the user's yes (see `confirm.rs`).
    pub pending_wipe: Option<Wipe>,
    /// The window's size (physical pixels) to save, or as restored.
    pub window_px: Option<(u32, u32)>,
    /// The plots' signal choice and freeze (see `plot_signals.rs`).
    pub plot_view: super::plot_signals::PlotView,
    /// The toasts over the 3D view (see `toasts.rs`).
    pub toasts: super::toasts::Toasts,
    /// Width over height of the 3D view as last laid out (for "fit view").
    pub view_aspect: f32,
}

impl Model {
    /// A model running `scenario` (loaded from `source`).
    pub fn new(scenario: Scenario, source: &str) -> Self {
        let mut driver = SimDriver::new(scenario.clone());
        let camera = compliance_render::View::Iso.camera(&driver.sim.snapshot());
        Self {
            field_form: FieldForm::from_field(&scenario.field),
            params_form: ParamsForm::from_scenario(&scenario),
            driver,
            scenario_source: source.to_string(),
            scenario_path: String::new(),
            interaction: Interaction::default(),
            camera,
            csv_path: "history.csv".into(),
            screenshot_dir: default_output_folder(),
            messages: Messages::default(),
            stats: FrameStats::default(),
            screenshot_requested: false,
            adapter: String::new(),
            render_scale: 1.0,
            hud_numbers: false,
            stability_warnings: Vec::new(),
            record_path: "recording.gif".into(),
            recording: None,
            record_start_requested: false,
            show_help: false,
            compare: None,
            compare_path: String::new(),
            layout: Default::default(),
            view_aspect: 16.0 / 9.0,
            toasts: Default::default(),
            plot_view: Default::default(),
            window_px: None,
            pending_wipe: None,
        }
        .with_stability_checked()
    }

    /// Recomputes [`Model::stability_warnings`] for the running scenario and field.
    pub fn check_stability(&mut self) {
        let mut s = self.driver.sim.scenario.clone();
        s.field = self.driver.sim.field().clone();
        self.stability_warnings = compliance_sim::study::stability::scenario_warnings(&s);
        // The renderable range of the axes the scenario uses (issue 27).
        self.stability_warnings
            .extend(compliance_sim::study::zwidth::range_warnings(
                &s,
                compliance_sim::study::stability::FINGER_STIFFNESS_N_PER_M,
            ));
    }

    fn with_stability_checked(mut self) -> Self {
        self.check_stability();
        self
    }

    /// The operator input the UI sets now.
    pub fn operator_input(&self) -> OperatorInput {
        OperatorInput {
            target_m: self.interaction.target_m,
            press_n: self.interaction.press_n,
            twist_n_m: self.interaction.twist_n_m,
        }
    }

    /// Loads a built-in by name or a TOML file by path; on error keeps the
    /// current simulation and shows why.
    pub fn load_scenario(&mut self, name_or_path: &str) {
        let name = name_or_path.trim();
        if name.is_empty() {
            self.messages.scenario = Some(Msg::Error("type a TOML file path first".into()));
            return;
        }
        match Scenario::load(name) {
            Ok(s) => {
                self.field_form = FieldForm::from_field(&s.field);
                self.params_form = ParamsForm::from_scenario(&s);
                self.messages = Messages {
                    scenario: Some(Msg::Info(format!("loaded {}", s.name))),
                    ..Messages::default()
                };
                self.interaction.target_m = None;
                self.driver.log_only = false;
                self.driver.rebuild(s);
                self.scenario_source = name.to_string();
                self.check_stability();
            }
            Err(e) => self.messages.scenario = Some(Msg::Error(e.to_string())),
        }
    }

    /// The refusal of an edit while a stored tick is shown (the session is
    /// not forked: go live first), `None` when live.
    pub fn refuse_edit_when_scrubbed(&self) -> Option<Msg> {
        let d = &self.driver;
        if d.log_only {
            return Some(Msg::Error(
                "refused: a logged run is shown; load a scenario to edit a live one".into(),
            ));
        }
        d.is_replaying().then(|| {
            Msg::Error(format!(
                "refused: scrubbed back to t = {:.2} s; press Live (End) first, edits apply to the live run",
                d.shown_time_s()
            ))
        })
    }

    /// What is saved for the next start (see `settings.rs`).
    pub fn settings(&self) -> super::settings::Settings {
        use super::settings::{CameraSettings, LayoutSettings, Settings, VERSION};
        let [setup, readouts, plots] = self.layout.wish.sizes_pt.unwrap_or([0.0; 3]);
        Settings {
            version: VERSION,
            camera: CameraSettings::from(&self.camera),
            layout: LayoutSettings {
                setup_width_pt: setup,
                readouts_width_pt: readouts,
                plots_height_pt: plots,
                render_scale: self.render_scale,
                hud_numbers: self.hud_numbers,
                window_px: self.window_px.map(|(w, h)| [w, h]),
                speed: self.driver.speed,
            },
            last_scenario: self.scenario_source.clone(),
            output_folder: self.screenshot_dir.clone(),
        }
    }

    /// Applies saved settings (the scenario is the caller's: it is loaded first).
    /// Returns a warning for each saved value out of range (dropped or clamped).
    pub fn restore(&mut self, s: &super::settings::Settings) -> Vec<String> {
        let mut warnings = Vec::new();
        if let Some(mut c) = s.camera.camera() {
            // A camera saved before the limits existed may be lost: brought back.
            c.keep_in_scene();
            self.camera = c;
        }
        let l = &s.layout;
        let sizes = [l.setup_width_pt, l.readouts_width_pt, l.plots_height_pt];
        if sizes
            .iter()
            .all(|v| v.is_finite() && *v > 10.0 && *v < 5000.0)
        {
            // Clamped against the window every frame (`layout::fit`).
            self.layout.wish.sizes_pt = Some(sizes);
        } else {
            warnings.push(format!(
                "layout panel sizes {} pt ignored: each must lie in (10, 5000)",
                sizes
                    .map(|v| compliance_sim::text::num(v as f64))
                    .join(", ")
            ));
        }
        if l.render_scale.is_finite() {
            self.render_scale = l.render_scale.clamp(0.5, 1.0);
        }
        if !(0.5..=1.0).contains(&l.render_scale) {
            warnings.push(format!(
                "layout.render_scale {} out of 0.5..1 (now {})",
                compliance_sim::text::num(l.render_scale as f64),
                self.render_scale
            ));
        }
        self.hud_numbers = l.hud_numbers;
        if let Some([w, h]) = l.window_px {
            // Within what the window allows and a large monitor holds.
            self.window_px = Some((w.clamp(640, 7680), h.clamp(400, 4320)));
        }
        if !self.driver.log_only {
            self.driver.set_speed(l.speed);
        }
        if !s.output_folder.trim().is_empty() {
            self.screenshot_dir = s.output_folder.clone();
        }
        warnings
    }

    /// Loads the logged run at `path` (drawn with the running scenario when
    /// the file's name is not a built-in's) to compare with; on error keeps
    /// the current one and shows why.
    pub fn load_compare(&mut self, path: &str) {
        let path = Path::new(path.trim());
        let scenario = compliance_sim::run::replay::scenario_for(path, None)
            .unwrap_or_else(|_| self.driver.sim.scenario.clone());
        match compliance_sim::run::replay::LoggedRun::load(path, scenario) {
            Ok(run) => {
                self.messages.output = Some(Msg::Info(format!(
                    "comparing with {} ({} rows)",
                    path.display(),
                    run.timeline.len()
                )));
                self.compare = Some(run);
            }
            Err(e) => self.messages.output = Some(Msg::Error(e.to_string())),
        }
    }

    /// Validates the field form and, if it passes, shows the new field.
    pub fn apply_field(&mut self) {
        if let Some(m) = self.refuse_edit_when_scrubbed() {
            self.messages.field = Some(m);
            return;
        }
        // The field form's own checks, then the scenario files' ranges.
        let checked = self.field_form.to_field().and_then(|f| {
            let mut s = self.driver.sim.scenario.clone();
            s.field = f.clone();
            compliance_sim::scenario::edited::check_edited(&s, "the field")
                .map(|()| f)
                .map_err(|e| format!("{}: {}", e.key, e.reason))
        });
        match checked {
            Ok(f) => {
                self.driver.sim.set_field(f);
                self.messages.field = Some(Msg::Info("field applied".into()));
                self.check_stability();
            }
            Err(e) => self.messages.field = Some(Msg::Error(format!("refused: {e}"))),
        }
    }

    /// Validates the parameter form and, if it passes, restarts the simulation with it.
    pub fn apply_params(&mut self) {
        if let Some(m) = self.refuse_edit_when_scrubbed() {
            self.messages.params = Some(m);
            return;
        }
        let mut current = self.driver.sim.scenario.clone();
        current.field = self.driver.sim.field().clone();
        match self.params_form.apply_to(&current) {
            Ok(s) => {
                self.driver.rebuild(s);
                self.messages.params = Some(Msg::Info("applied; simulation restarted".into()));
                self.check_stability();
            }
            Err(e) => self.messages.params = Some(Msg::Error(format!("refused: {e}"))),
        }
    }

    /// Writes the recorded history to [`Model::csv_path`] (atomically).
    pub fn export_csv(&mut self) {
        let path = Path::new(self.csv_path.trim());
        let result = (|| -> anyhow::Result<usize> {
            if path.as_os_str().is_empty() {
                anyhow::bail!("type a file name first");
            }
            let samples = self.driver.history_vec();
            let mut f = crate::output::AtomicFile::create(path)?;
            crate::output::csv::write_samples(f.writer(), &samples)?;
            f.commit()?;
            Ok(samples.len())
        })();
        self.messages.output = Some(match result {
            Ok(n) => Msg::Info(format!("wrote {n} rows to {}", shown_path(path))),
            Err(e) => Msg::Error(format!("CSV export failed: {e:#}")),
        });
    }

    /// Starts recording frames of `size` into [`Model::record_path`].
    pub fn start_recording(&mut self, size: (u32, u32)) {
        let path = std::path::PathBuf::from(self.record_path.trim());
        match super::recording::AppRecording::start(&path, size) {
            Ok(r) => {
                self.messages.output = Some(Msg::Info(format!(
                    "recording {}x{} at {} frames/s of simulated time into {}",
                    size.0,
                    size.1,
                    super::recording::APP_RECORD_FPS,
                    path.display()
                )));
                self.recording = Some(r);
            }
            Err(e) => self.messages.output = Some(Msg::Error(format!("cannot record: {e:#}"))),
        }
    }

    /// Stops the recording and finishes its file.
    pub fn stop_recording(&mut self) {
        if let Some(r) = self.recording.take() {
            self.messages.output = Some(match r.stop() {
                Ok(done) => Msg::Info(format!(
                    "wrote {} frames ({:.1} MB) to {}",
                    done.frames,
                    done.bytes as f64 / 1e6,
                    shown_path(&done.path)
                )),
                Err(e) => Msg::Error(format!("recording failed: {e:#}")),
            });
        }
    }

    /// Adds a frame to the recording; any error stops it with a message.
    pub fn record_frame(&mut self, image: image::RgbaImage) {
        if let Some(r) = self.recording.as_mut()
            && let Err(e) = r.push(image)
        {
            self.recording = None;
            self.messages.output = Some(Msg::Error(format!("recording stopped: {e:#}")));
        }
    }

    /// The folder screenshots go to ([`Model::screenshot_dir`], "." when empty).
    pub fn screenshot_folder(&self) -> &str {
        match self.screenshot_dir.trim() {
            "" => ".",
            d => d,
        }
    }

    /// A fresh screenshot file name in [`Model::screenshot_dir`].
    pub fn next_screenshot_path(&self) -> std::path::PathBuf {
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let dir = self.screenshot_folder();
        // Best effort: a folder that cannot be made shows as the save's error.
        let _ = std::fs::create_dir_all(dir);
        Path::new(dir).join(format!(
            "compliance-display-{secs}-{}.png",
            self.stats.frames
        ))
    }
}

/// Where screenshots go by default: the user's pictures folder's
/// `compliance-display`, or the working folder where there is none.
fn default_output_folder() -> String {
    directories::UserDirs::new()
        .and_then(|u| u.picture_dir().map(|p| p.join("compliance-display")))
        .map_or_else(|| ".".into(), |p| p.display().to_string())
}

/// `path` as the user can find it again: absolute where it can be made so.
pub fn shown_path(path: &Path) -> String {
    std::path::absolute(path)
        .unwrap_or_else(|_| path.to_path_buf())
        .display()
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Model {
        Model::new(Scenario::load("free").expect("built-in"), "free")
    }

    #[test]
    fn bad_scenario_keeps_the_running_one() {
        let mut m = model();
        m.driver.advance(0.5, true);
        let ticks = m.driver.sim.ticks();
        m.load_scenario("/no/such/file.toml");
        assert!(matches!(m.messages.scenario, Some(Msg::Error(_))));
        assert_eq!(m.driver.sim.ticks(), ticks);
        m.load_scenario("fig8");
        assert!(matches!(m.messages.scenario, Some(Msg::Info(_))));
        assert_eq!(m.driver.sim.scenario.name, "fig8");
    }

    #[test]
    fn a_field_outside_the_stable_region_warns() {
        let mut m = model();
        assert!(
            m.stability_warnings.is_empty(),
            "{:?}",
            m.stability_warnings
        );
        m.field_form.base_n_per_mm[2] = 0.05; // K_z 0.05 N/mm against a 1 N/mm finger
        m.apply_field();
        assert!(
            matches!(m.messages.field, Some(Msg::Info(_))),
            "valid, so applied"
        );
        assert!(
            m.stability_warnings.iter().any(|w| w.contains("K_z")),
            "{:?}",
            m.stability_warnings
        );
    }

    #[test]
    fn edits_are_refused_while_scrubbed_back() {
        let mut m = model();
        m.driver.advance(1.0, true);
        m.driver.seek_time(0.2);
        let before = m.driver.sim.field().clone();
        m.field_form.base_n_per_mm[2] = 2.0;
        m.apply_field();
        assert!(
            matches!(&m.messages.field, Some(Msg::Error(e)) if e.contains("scrubbed back to t = 0.20 s")),
            "{:?}",
            m.messages.field
        );
        assert_eq!(*m.driver.sim.field(), before);
        m.apply_params();
        assert!(matches!(m.messages.params, Some(Msg::Error(_))));
        m.driver.go_live();
        m.apply_field();
        assert!(matches!(m.messages.field, Some(Msg::Info(_))));
    }

    #[test]
    fn the_colour_bar_spans_the_fields_real_extremes() {
        // fig7 with a second bump as the editor adds it, apart from the
        // first: the peak stays near base + one amplitude, not the sum.
        let mut m = Model::new(Scenario::load("fig7").expect("built-in"), "fig7");
        let mut second = m.field_form.bumps[0].clone();
        second.centre_mm = [0.0, 10.0, 0.0];
        m.field_form.bumps.push(second);
        m.apply_field();
        assert!(
            matches!(m.messages.field, Some(Msg::Info(_))),
            "{:?}",
            m.messages.field
        );
        let g = m.driver.snapshot().field;
        // The field's real extremes over the map, sampled 10x finer than the grid.
        let field = m.driver.sim.field().clone();
        let (ua, va, n) = (0, 1, 2); // fig7's plane xy
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let steps = 640;
        for i in 0..=steps {
            for j in 0..=steps {
                let mut p = [0.0; 3];
                let f = |r: [f32; 2], k: usize| {
                    f64::from(r[0]) + f64::from(r[1] - r[0]) * k as f64 / steps as f64
                };
                p[ua] = f(g.u_range_m, i);
                p[va] = f(g.v_range_m, j);
                p[n] = f64::from(g.offset_m);
                let k = field.felt_at(g.axis, &p.into()) * 1e-3;
                lo = lo.min(k);
                hi = hi.max(k);
            }
        }
        assert!(
            (f64::from(g.max) - hi).abs() < 1e-3,
            "bar max {} vs field {hi}",
            g.max
        );
        assert!(
            (f64::from(g.min) - lo).abs() < 1e-3,
            "bar min {} vs field {lo}",
            g.min
        );
        // The sum of the amplitudes would be 0.5 + 2 x 1.0 = 2.5 N/mm.
        let (_, sum) = field.felt_range(g.axis);
        assert!(
            f64::from(g.max) < 0.8 * sum * 1e-3,
            "{} vs {}",
            g.max,
            sum * 1e-3
        );
    }

    #[test]
    fn refused_field_is_not_applied() {
        let mut m = model();
        let before = m.driver.sim.field().clone();
        m.field_form.base_n_per_mm[0] = f64::NAN;
        m.apply_field();
        assert!(matches!(m.messages.field, Some(Msg::Error(_))));
        assert_eq!(*m.driver.sim.field(), before);
    }

    #[test]
    fn csv_export_writes_rows() {
        let dir = tempfile::tempdir().expect("temp dir");
        let mut m = model();
        m.driver.advance(0.2, true);
        m.csv_path = dir.path().join("h.csv").display().to_string();
        m.export_csv();
        assert!(
            matches!(m.messages.output, Some(Msg::Info(_))),
            "{:?}",
            m.messages.output
        );
        let text = std::fs::read_to_string(dir.path().join("h.csv")).expect("written");
        assert!(text.starts_with("t_s,"));
        assert!(text.lines().count() > 10);
        m.csv_path = dir.path().join("missing/h.csv").display().to_string();
        m.export_csv();
        assert!(matches!(m.messages.output, Some(Msg::Error(_))));
    }
}
