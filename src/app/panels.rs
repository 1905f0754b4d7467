//! The egui layout: run controls on top, scenario and editors on the left,
//! readouts and outputs on the right, plots at the bottom, the 3D viewport in
//! the centre.

use compliance_sim::{Scenario, Snapshot};
use egui::{Color32, RichText, Ui};

use super::interaction::PRESS_RANGE_N;
use super::model::{Model, Msg};
use super::plots;
use super::sim_driver::SPEED_RANGE;

/// Red of refusals and faults.
pub const ERROR_RED: Color32 = Color32::from_rgb(255, 110, 100);
/// Green of confirmations.
const INFO_GREEN: Color32 = Color32::from_rgb(120, 210, 130);
/// Amber of warnings.
const WARN_AMBER: Color32 = Color32::from_rgb(240, 190, 80);

/// What the central viewport needs from and gives back to the frame loop.
pub struct ViewportSlot {
    /// The egui texture of the offscreen scene.
    pub texture_id: egui::TextureId,
    /// The scene texture's current size (px).
    pub size_px: (u32, u32),
    /// Filled in: the size the viewport wants (px).
    pub wanted_px: (u32, u32),
    /// Filled in: where the image was drawn (points).
    pub rect: Option<egui::Rect>,
}

fn message(ui: &mut Ui, m: &Option<Msg>) {
    match m {
        Some(Msg::Info(t)) => {
            ui.colored_label(INFO_GREEN, t);
        }
        Some(Msg::Error(t)) => {
            ui.add(egui::Label::new(RichText::new(t).color(ERROR_RED)).wrap());
        }
        None => {}
    }
}

/// Builds the whole UI for one frame.
pub fn build(ui: &mut Ui, model: &mut Model, snapshot: &Snapshot, slot: &mut ViewportSlot) {
    // Panel sizes follow the window so the 3D view keeps at least ~40 % of it.
    let screen = ui.max_rect().size();
    let side = |frac: f32, lo: f32, hi: f32| (screen.x * frac).clamp(lo, hi);
    egui::Panel::top("run_controls").show(ui, |ui| run_controls(ui, model));
    egui::Panel::bottom("plots")
        .resizable(true)
        .default_size((screen.y * 0.28).clamp(110.0, 260.0))
        .min_size(90.0)
        .max_size((screen.y * 0.45).max(90.0))
        .show(ui, |ui| {
            let k_range = [snapshot.field.min, snapshot.field.max];
            plots::show(
                ui,
                &model.driver.history,
                model.driver.sim.scenario.displayed_axis,
                k_range,
            );
        });
    egui::Panel::left("setup")
        .default_size(side(0.225, 250.0, 320.0))
        .min_size(250.0)
        .max_size(side(0.3, 250.0, 480.0))
        .show(ui, |ui| {
            egui::ScrollArea::both().show(ui, |ui| setup_panel(ui, model));
        });
    egui::Panel::right("readouts")
        .default_size(side(0.205, 235.0, 300.0))
        .min_size(235.0)
        .max_size(side(0.3, 235.0, 480.0))
        .show(ui, |ui| {
            egui::ScrollArea::both().show(ui, |ui| readouts_panel(ui, model, snapshot));
        });
    egui::CentralPanel::default()
        .frame(egui::Frame::NONE)
        .show(ui, |ui| {
            viewport(ui, model, snapshot, slot);
        });
}

fn run_controls(ui: &mut Ui, model: &mut Model) {
    ui.horizontal(|ui| {
        let d = &mut model.driver;
        let label = if d.paused { "▶ Play" } else { "❚❚ Pause" };
        if ui.button(label).on_hover_text("Space").clicked() {
            d.paused = !d.paused;
        }
        if ui.add_enabled(d.paused, egui::Button::new("Step")).on_hover_text("one control tick").clicked() {
            d.step_once();
        }
        if ui.button("↺ Reset").on_hover_text("restart the scenario from rest").clicked() {
            d.reset();
        }
        ui.separator();
        ui.label("speed");
        let mut speed = d.speed;
        let slider = egui::Slider::new(&mut speed, SPEED_RANGE.0..=SPEED_RANGE.1).logarithmic(true).suffix("×").max_decimals(2);
        if ui.add(slider).changed() {
            d.set_speed(speed);
        }
        if ui.small_button("1×").clicked() {
            d.set_speed(1.0);
        }
        ui.separator();
        let r = d.rates();
        ui.label(format!("t = {:.2} s", d.sim.time_s()));
        ui.label(format!("real time ×{:.2}", r.real_time_factor));
        ui.label(format!("sim {:.0} ticks/s (T_s {:.1} ms)", r.ticks_per_s, d.sim.sample_period_s() * 1e3));
        ui.label(format!("frame {:.1} ms, {:.0} fps", model.stats.frame_ms, model.stats.fps));
        if d.capped_last_frame {
            ui.colored_label(WARN_AMBER, "⚠ sim capped: slower than asked")
                .on_hover_text("The simulation hit its per-frame tick limit and runs slower than the speed set.");
        }
    });
}

fn setup_panel(ui: &mut Ui, model: &mut Model) {
    ui.heading("Scenario");
    let current = model.driver.sim.scenario.name.clone();
    let mut choice: Option<String> = None;
    egui::ComboBox::from_id_salt("scenario_pick")
        .selected_text(&current)
        .width(160.0)
        .show_ui(ui, |ui| {
            for name in Scenario::built_in_names() {
                if ui.selectable_label(current == name, name).clicked() {
                    choice = Some(name.to_string());
                }
            }
        });
    ui.add(egui::Label::new(RichText::new(&model.driver.sim.scenario.description).weak()).wrap());
    ui.horizontal(|ui| {
        let edit = egui::TextEdit::singleline(&mut model.scenario_path)
            .hint_text("path/to/scenario.toml")
            .desired_width(170.0);
        let r = ui.add(edit);
        let enter = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if ui.button("Load").clicked() || enter {
            choice = Some(model.scenario_path.clone());
        }
    });
    if let Some(c) = choice {
        model.load_scenario(&c);
    }
    message(ui, &model.messages.scenario);

    ui.add_space(6.0);
    egui::CollapsingHeader::new(RichText::new("Stiffness field").heading())
        .default_open(true)
        .show(ui, |ui| {
            if model.field_form.ui(ui) {
                model.apply_field();
            }
            message(ui, &model.messages.field);
        });
    ui.add_space(6.0);
    egui::CollapsingHeader::new(RichText::new("Controller & plant").heading())
        .default_open(false)
        .show(ui, |ui| {
            let model_friction = model.driver.sim.scenario.nominal.coulomb_friction_n;
            if model.params_form.ui(ui, model_friction) {
                model.apply_params();
            }
            message(ui, &model.messages.params);
        });
    // Always visible: the linearised closed loop says these settings oscillate.
    for w in &model.stability_warnings {
        ui.add(egui::Label::new(RichText::new(format!("⚠ unstable: {w}")).color(ERROR_RED)).wrap());
    }
}

/// Detected faults (from the controller's readings) with the reaction in
/// force, and, apart, what the simulation injected (ground truth).
fn faults_section(ui: &mut Ui, model: &mut Model, s: &Snapshot) {
    if s.faults.is_empty() {
        ui.colored_label(INFO_GREEN, "none detected");
    } else {
        for f in &s.faults {
            ui.colored_label(ERROR_RED, f.to_string())
                .on_hover_text("detected by the controller from its sensors");
        }
    }
    match s.reaction {
        compliance_sim::Reaction::None => {}
        compliance_sim::Reaction::HoldRigid => {
            ui.colored_label(
                WARN_AMBER,
                "reaction: holding the pose, compliance ramped to rigid",
            );
        }
        compliance_sim::Reaction::Vent => {
            ui.horizontal(|ui| {
                ui.colored_label(ERROR_RED, "reaction: vented (valves off)");
                if ui
                    .button("Reset faults")
                    .on_hover_text("re-arm the valves; a fault still present vents again")
                    .clicked()
                {
                    model.driver.sim.controller.reset_faults();
                }
            });
        }
    }
    if !s.faults_injected.is_empty() {
        ui.label(
            RichText::new(format!(
                "injected (ground truth): {}",
                s.faults_injected.join(", ")
            ))
            .weak(),
        );
    }
}

fn fmt(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:.decimals$}")
    } else {
        "—".into()
    }
}

fn readouts_panel(ui: &mut Ui, model: &mut Model, s: &Snapshot) {
    ui.heading(format!("Field map, plane {}", s.field.plane.name()));
    super::field_map::show(ui, s, ui.available_width());
    ui.add_space(4.0);
    ui.heading("Fingertip force (N)");
    egui::Grid::new("forces")
        .num_columns(4)
        .striped(true)
        .spacing([10.0, 3.0])
        .show(ui, |ui| {
            ui.label("");
            ui.label(RichText::new("true").color(plots::true_colour()).strong());
            ui.label(
                RichText::new("estimated")
                    .color(plots::est_colour())
                    .strong(),
            );
            ui.label("error");
            ui.end_row();
            for (k, name) in ["x", "y", "z"].into_iter().enumerate() {
                let (t, e) = (f64::from(s.force_true_n[k]), f64::from(s.force_est_n[k]));
                ui.label(name);
                ui.monospace(fmt(t, 3));
                ui.monospace(fmt(e, 3));
                ui.monospace(fmt(e - t, 3));
                ui.end_row();
            }
        });
    ui.add_space(4.0);
    let axis = s.field.axis;
    ui.heading(format!(
        "Stiffness K_{} ({})",
        axis.name(),
        compliance_render::hud::unit(axis)
    ));
    egui::Grid::new("stiffness")
        .num_columns(2)
        .spacing([10.0, 3.0])
        .show(ui, |ui| {
            ui.label("model");
            ui.monospace(fmt(f64::from(s.stiffness_model), 3));
            ui.end_row();
            ui.label(RichText::new("realised, true F").color(plots::true_colour()));
            ui.monospace(fmt(f64::from(s.stiffness_realized_true), 3));
            ui.end_row();
            ui.label(RichText::new("realised, est. F").color(plots::est_colour()));
            ui.monospace(fmt(f64::from(s.stiffness_realized_est), 3));
            ui.end_row();
        });

    ui.add_space(4.0);
    ui.heading("Hand");
    let mm = |v: f64| fmt(v * 1e3, 2);
    ui.monospace(format!(
        "pose   ({}, {}, {}) mm",
        mm(s.hand_pose[0]),
        mm(s.hand_pose[1]),
        mm(s.hand_pose[2])
    ));
    match model.interaction.target_m {
        Some(t) => ui.monospace(format!(
            "target ({}, {}, {}) mm",
            mm(t[0]),
            mm(t[1]),
            mm(t[2])
        )),
        None => ui.monospace("target scenario's own"),
    };
    let mut press = model.interaction.press_n;
    let slider = egui::Slider::new(&mut press, PRESS_RANGE_N.0..=PRESS_RANGE_N.1)
        .text("press (N)")
        .max_decimals(2);
    if ui
        .add(slider)
        .on_hover_text("Ctrl/Shift + wheel over the view")
        .changed()
    {
        model.interaction.press_n = super::interaction::clamp_press(press);
    }
    ui.horizontal(|ui| {
        if ui.button("Centre target").clicked() {
            model.interaction.target_m = Some([0.0; 3]);
        }
        if ui
            .button("Release")
            .on_hover_text("back to the scenario's own target")
            .clicked()
        {
            model.interaction.target_m = None;
        }
    });
    ui.checkbox(
        &mut model.interaction.release_on_mouse_up,
        "release target on mouse up",
    );

    ui.add_space(4.0);
    ui.heading("Faults");
    faults_section(ui, model, s);

    ui.add_space(4.0);
    ui.heading("View & output");
    ui.horizontal(|ui| {
        for (i, view) in compliance_render::View::ALL.into_iter().enumerate() {
            if ui
                .button(view.name())
                .on_hover_text(format!("key {}", i + 1))
                .clicked()
            {
                model.camera = view.camera(s);
            }
        }
    });
    ui.horizontal(|ui| {
        if ui.button("Screenshot").on_hover_text("F12 or P").clicked() {
            model.screenshot_requested = true;
        }
    });
    ui.horizontal(|ui| {
        let recording = model.recording.as_ref().map(|r| r.frames);
        ui.add_enabled(
            recording.is_none(),
            egui::TextEdit::singleline(&mut model.record_path).desired_width(130.0),
        )
        .on_hover_text(".gif, .png (APNG) or .mp4 (needs ffmpeg)");
        match recording {
            None => {
                if ui
                    .button("● Record")
                    .on_hover_text("the 3D view, 30 frames per simulated second")
                    .clicked()
                {
                    model.record_start_requested = true;
                }
            }
            Some(n) => {
                if ui.button(format!("■ Stop ({n})")).clicked() {
                    model.stop_recording();
                }
            }
        }
    });
    ui.add(
        egui::Slider::new(&mut model.render_scale, 0.5..=1.0)
            .text("3D resolution")
            .max_decimals(2),
    )
    .on_hover_text(
        "Render the 3D view at this fraction of its size (faster on a software rasteriser)",
    );
    ui.checkbox(&mut model.hud_numbers, "numbers in 3D view")
        .on_hover_text(
            "Time, forces and stiffness in the 3D view's corner, as the panels here show them \
             (recordings always include them)",
        );
    ui.horizontal(|ui| {
        ui.label("folder");
        ui.add(egui::TextEdit::singleline(&mut model.screenshot_dir).desired_width(150.0));
    });
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut model.csv_path).desired_width(130.0));
        if ui
            .button("Export CSV")
            .on_hover_text("the recorded history, one row per tick")
            .clicked()
        {
            model.export_csv();
        }
    });
    let d = &model.driver;
    let note = if d.history_truncated {
        " (oldest dropped)"
    } else {
        ""
    };
    ui.small(format!("{} samples recorded{note}", d.history.len()));
    message(ui, &model.messages.output);
    ui.add_space(4.0);
    ui.small(RichText::new(&model.adapter).weak());
}

fn viewport(ui: &mut Ui, model: &mut Model, snapshot: &Snapshot, slot: &mut ViewportSlot) {
    let size = ui.available_size();
    let ppp = ui.pixels_per_point();
    let scale = model.render_scale.clamp(0.25, 1.0) * ppp;
    slot.wanted_px = (
        ((size.x * scale).round() as u32).max(1),
        ((size.y * scale).round() as u32).max(1),
    );
    let (allocated, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
    // The image on whole pixels, so that at full 3D resolution each texel is
    // one pixel (and the painter can copy the texture in instead of sampling it).
    let rect = egui::Rect::from_min_size(
        (allocated.min * ppp).round() / ppp,
        egui::vec2(slot.wanted_px.0 as f32, slot.wanted_px.1 as f32) / scale,
    );
    slot.rect = Some(rect);
    let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
    ui.painter()
        .image(slot.texture_id, rect, uv, Color32::WHITE);
    model.interaction.handle(
        ui,
        &response,
        rect,
        slot.size_px,
        &mut model.camera,
        snapshot,
    );

    // A short legend of the mouse controls, bottom left of the view.
    let hint = if model.interaction.dragging_target() {
        "dragging the fingertip target".to_string()
    } else {
        if rect.width() >= 640.0 {
            "left-drag platform: move fingertip · right: orbit · middle: pan · wheel: zoom · Ctrl/Shift+wheel: press"
        } else {
            "left: fingertip · right: orbit · middle: pan · wheel: zoom"
        }
        .to_string()
    };
    let pos = rect.left_bottom() + egui::vec2(8.0, -8.0);
    let galley = ui.painter().layout_no_wrap(
        hint,
        egui::FontId::proportional(12.0),
        Color32::from_gray(200),
    );
    let bg = egui::Rect::from_min_size(
        pos - egui::vec2(4.0, galley.size().y + 2.0),
        galley.size() + egui::vec2(8.0, 4.0),
    );
    ui.painter()
        .rect_filled(bg, 3.0, Color32::from_black_alpha(140));
    ui.painter().galley(
        pos - egui::vec2(0.0, galley.size().y),
        galley,
        Color32::from_gray(200),
    );
    if model.interaction.press_n > 0.0 {
        let t = format!("pressing {:.2} N", model.interaction.press_n);
        ui.painter().text(
            rect.right_bottom() + egui::vec2(-10.0, -10.0),
            egui::Align2::RIGHT_BOTTOM,
            t,
            egui::FontId::proportional(14.0),
            Color32::from_rgb(255, 170, 120),
        );
    }
}
