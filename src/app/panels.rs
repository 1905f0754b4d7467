//! The egui layout: run controls on top, scenario and editors on the left,
//! readouts and outputs on the right, plots at the bottom, the 3D viewport in
//! the centre.

use compliance_sim::{Scenario, Snapshot};
use egui::{Color32, RichText, Ui};

use super::interaction::PRESS_RANGE_N;
use super::model::{Model, Msg};
use super::plots;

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
    use super::layout::{self, PanelKind};
    let screen = ui.max_rect().size();
    let fit = layout::fit(screen, &model.layout.wish);
    model.layout.fit = Some(fit);
    let dragging = ui.input(|i| i.pointer.primary_down());
    egui::Panel::top("run_controls").show(ui, |ui| super::toolbar::show(ui, model));
    if let Some(h) = fit.plots {
        let panel = model.layout.panel(
            PanelKind::Plots,
            h,
            egui::Panel::bottom("plots"),
            layout::PLOTS_MIN_PT..=fit.plots_max,
        );
        let r = panel.show(ui, |ui| {
            let k_range = [snapshot.field.min, snapshot.field.max];
            super::plot_signals::header(ui, &mut model.plot_view, snapshot.time_s);
            let cursor = model.driver.is_replaying().then_some(snapshot.time_s);
            plots::show(
                ui,
                model.driver.history(),
                model.driver.shown_len(),
                model.compare.as_ref().map(|c| c.timeline.samples()),
                model.driver.sim.scenario.displayed_axis,
                k_range,
                &model.plot_view,
                cursor,
            );
        });
        model.layout.drawn(
            PanelKind::Plots,
            h,
            r.response.rect.height(),
            &fit,
            dragging,
        );
    }
    if let Some(w) = fit.setup {
        let panel = model.layout.panel(
            PanelKind::Setup,
            w,
            egui::Panel::left("setup"),
            layout::SETUP_MIN_PT..=fit.setup_max,
        );
        let r = panel.show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| setup_panel(ui, model));
        });
        model
            .layout
            .drawn(PanelKind::Setup, w, r.response.rect.width(), &fit, dragging);
    }
    if let Some(w) = fit.readouts {
        let panel = model.layout.panel(
            PanelKind::Readouts,
            w,
            egui::Panel::right("readouts"),
            layout::READOUTS_MIN_PT..=fit.readouts_max,
        );
        let r = panel.show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| readouts_panel(ui, model, snapshot));
        });
        model.layout.drawn(
            PanelKind::Readouts,
            w,
            r.response.rect.width(),
            &fit,
            dragging,
        );
    }
    egui::Panel::bottom("timeline").show(ui, |ui| super::timeline_bar::show(ui, model));
    egui::CentralPanel::default()
        .frame(egui::Frame::NONE)
        .show(ui, |ui| {
            viewport(ui, model, snapshot, slot);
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
        model.request(super::model::Wipe::LoadScenario(c));
    }
    message(ui, &model.messages.scenario);

    ui.add_space(6.0);
    // A replay, or a live run scrubbed back, has nothing to edit: the
    // editors are greyed out, with the reason.
    let refusal = model.refuse_edit_when_scrubbed();
    if let Some(Msg::Error(why)) = &refusal {
        ui.add(egui::Label::new(RichText::new(why.trim_start_matches("refused: ")).weak()).wrap());
    }
    let editable = refusal.is_none();
    egui::CollapsingHeader::new(RichText::new("Stiffness field").heading())
        .default_open(true)
        .show(ui, |ui| {
            ui.add_enabled_ui(editable, |ui| {
                if model.field_form.ui(ui) {
                    model.apply_field();
                }
            });
            message(ui, &model.messages.field);
        });
    ui.add_space(6.0);
    egui::CollapsingHeader::new(RichText::new("Controller & plant").heading())
        .default_open(false)
        .show(ui, |ui| {
            let model_friction = model.driver.sim.scenario.nominal.coulomb_friction_n;
            ui.add_enabled_ui(editable, |ui| {
                if model.params_form.ui(ui, model_friction) {
                    model.request(super::model::Wipe::ApplyParams);
                }
            });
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

/// `v` with `decimals` decimals; "0.00", never "-0.00", for a value that
/// rounds to zero; a dash for a non-finite one.
fn fmt(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        let s = format!("{v:.decimals$}");
        match s.strip_prefix('-') {
            Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
            _ => s,
        }
    } else {
        "—".into()
    }
}

fn readouts_panel(ui: &mut Ui, model: &mut Model, s: &Snapshot) {
    ui.heading(format!("Field map, plane {}", s.field.plane.name()));
    super::field_map::show(ui, s, ui.available_width());
    ui.add_space(4.0);
    ui.heading("Fingertip wrench");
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
            let names = [
                "F_x (N)",
                "F_y (N)",
                "F_z (N)",
                "T_x (N m)",
                "T_y (N m)",
                "T_z (N m)",
            ];
            for (k, name) in names.into_iter().enumerate() {
                let (t, e) = if k < 3 {
                    (s.force_true_n[k], s.force_est_n[k])
                } else {
                    (s.torque_true_n_m[k - 3], s.torque_est_n_m[k - 3])
                };
                let (t, e) = (f64::from(t), f64::from(e));
                // Torques are a hundredth of the forces: one more decimal.
                let d = if k < 3 { 3 } else { 4 };
                ui.label(name);
                ui.monospace(fmt(t, d));
                ui.monospace(fmt(e, d));
                ui.monospace(fmt(e - t, d));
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
    let mut twist = model.interaction.twist_n_m;
    let range = super::interaction::TWIST_RANGE_N_M;
    let slider = egui::Slider::new(&mut twist, range.0..=range.1)
        .text("twist T_z (N m)")
        .max_decimals(3);
    if ui
        .add(slider)
        .on_hover_text("a torque about z at the fingertip: the platform yaws by T_z / K_psi")
        .changed()
    {
        model.interaction.twist_n_m = super::interaction::clamp_twist(twist);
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
    ui.horizontal_wrapped(|ui| {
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
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("fit")
            .on_hover_text("the whole device in the view (F or double-click)")
            .clicked()
        {
            model.camera = compliance_render::camera_fit::fit(s, &model.camera, model.view_aspect);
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
    output_files(ui, model);
    let d = &model.driver;
    let note = if d.history_truncated() {
        " (oldest dropped)"
    } else {
        ""
    };
    ui.small(format!("{} samples recorded{note}", d.history().len()));
    message(ui, &model.messages.output);
    ui.add_space(4.0);
    ui.small(RichText::new(&model.adapter).weak());
}

/// The files the toolbar's actions write or read, one per row.
fn output_files(ui: &mut Ui, model: &mut Model) {
    let recording = model.recording.is_some();
    egui::Grid::new("output_files")
        .num_columns(2)
        .spacing([6.0, 3.0])
        .show(ui, |ui| {
            let w = 140.0;
            ui.label("record to");
            ui.add_enabled(
                !recording,
                egui::TextEdit::singleline(&mut model.record_path).desired_width(w),
            )
            .on_hover_text(".gif, .png (APNG) or .mp4 (needs ffmpeg); Record on the toolbar");
            ui.end_row();
            ui.label("screenshots in");
            ui.add(egui::TextEdit::singleline(&mut model.screenshot_dir).desired_width(w))
                .on_hover_text("a folder; Screenshot on the toolbar, F12 or P");
            ui.end_row();
            ui.label("CSV to");
            ui.add(egui::TextEdit::singleline(&mut model.csv_path).desired_width(w))
                .on_hover_text("Export CSV on the toolbar: the recorded history, one row per tick");
            ui.end_row();
            ui.label("compare with");
            ui.add(
                egui::TextEdit::singleline(&mut model.compare_path)
                    .hint_text("run.csv")
                    .desired_width(w),
            )
            .on_hover_text(
                "Compare on the toolbar: a logged run (CSV), dashed in the plots, a ghost in the 3D view",
            );
            ui.end_row();
        });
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
    model.view_aspect = rect.width() / rect.height().max(1.0);
    let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
    ui.painter()
        .image(slot.texture_id, rect, uv, Color32::WHITE);
    let live = !model.driver.is_replaying() && !model.driver.log_only;
    model.interaction.handle(
        ui,
        &response,
        rect,
        slot.size_px,
        &mut model.camera,
        snapshot,
        live,
    );
    if let Some(ghost) = model
        .compare
        .as_ref()
        .and_then(|c| c.snapshot_at(snapshot.time_s))
    {
        super::ghost::draw(ui.painter(), &ghost, &model.camera, slot.size_px, rect);
    }

    // A short legend of the mouse controls, bottom left of the view.
    if let Some(r) = &model.recording {
        // Recordings carry the map inset where the hint sits and the status
        // block top left: a badge at the bottom centre instead of the hint.
        ui.painter().text(
            rect.center_bottom() + egui::vec2(0.0, -10.0),
            egui::Align2::CENTER_BOTTOM,
            format!("● recording: {} frames", r.frames),
            egui::FontId::proportional(14.0),
            Color32::from_rgb(255, 110, 100),
        );
    }
    let hint = if model.interaction.dragging_target() {
        "dragging the fingertip target"
    } else if !live {
        if rect.width() >= 640.0 {
            "replay: left/right-drag: orbit · middle: pan · wheel: zoom · double-click or F: fit"
        } else {
            "replay · F: fit view"
        }
    } else if rect.width() >= 1000.0 {
        "left-drag platform: move fingertip · right: orbit · middle: pan · wheel: zoom · Ctrl/Shift+wheel: press · double-click or F: fit"
    } else if rect.width() >= 560.0 {
        "left: fingertip · right: orbit · middle: pan · wheel: zoom · F: fit"
    } else {
        "F: fit view · ?: help"
    };
    let pos = rect.left_bottom() + egui::vec2(8.0, -8.0);
    let hint = if model.recording.is_some() { "" } else { hint };
    let galley = ui.painter().layout_no_wrap(
        hint.to_string(),
        egui::FontId::proportional(12.0),
        Color32::from_gray(200),
    );
    let bg = egui::Rect::from_min_size(
        pos - egui::vec2(4.0, galley.size().y + 2.0),
        galley.size() + egui::vec2(8.0, 4.0),
    );
    if !hint.is_empty() {
        ui.painter()
            .rect_filled(bg, 3.0, Color32::from_black_alpha(140));
    }
    ui.painter().galley(
        pos - egui::vec2(0.0, galley.size().y),
        galley,
        Color32::from_gray(200),
    );
    let bar = super::scale_bar::draw(
        ui.painter(),
        &model.camera,
        rect,
        rect.right_bottom() + egui::vec2(-8.0, -8.0),
    );
    if model.interaction.press_n > 0.0 {
        let t = format!("pressing {:.2} N", model.interaction.press_n);
        ui.painter().text(
            egui::pos2(rect.right() - 10.0, bar.top() - 6.0),
            egui::Align2::RIGHT_BOTTOM,
            t,
            egui::FontId::proportional(14.0),
            Color32::from_rgb(255, 170, 120),
        );
    }
    // Bottom right, above the scale bar and the pressing force: the HUD's
    // colour bar stays visible top right.
    let note = model.messages.output.as_ref().map(|m| match m {
        Msg::Info(t) => super::toasts::Note {
            text: t.clone(),
            error: false,
        },
        Msg::Error(t) => super::toasts::Note {
            text: t.clone(),
            error: true,
        },
    });
    super::toasts::show(
        ui,
        &mut model.toasts,
        note,
        egui::pos2(rect.right() - 8.0, bar.top() - 28.0),
        rect.width() - 16.0,
    );
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use compliance_sim::run::replay::LoggedRun;
    use compliance_sim::{Simulation, run::columns};

    use super::*;
    use crate::app::sim_driver::SimDriver;
    use crate::app::ui_texts::texts;

    #[test]
    fn replaying_fig7_shows_the_logged_values_in_the_panels() {
        // fig7's CSV to 41 s, as `experiment` writes it.
        let scenario = Scenario::load("fig7").expect("built-in");
        let mut sim = Simulation::new(scenario.clone());
        let mut csv = columns::COLUMNS.join(",") + "\n";
        let mut row = Vec::new();
        let mut logged_at_40 = Vec::new();
        for k in 0..=4100 {
            if k > 0 {
                sim.tick();
            }
            columns::format_row(&sim.sample(), &mut row);
            if k == 4000 {
                logged_at_40 = row.clone();
            }
            csv += &(row.join(",") + "\n");
        }
        let run = LoggedRun::read(csv.as_bytes(), Path::new("fig7.csv"), scenario.clone())
            .expect("reads");
        let mut model = Model::new(scenario, "fig7");
        model.driver = SimDriver::from_log(run);
        model.driver.seek_time(40.0);
        let snapshot = model.driver.snapshot();
        assert_eq!(snapshot.time_s, 40.0);
        let ctx = egui::Context::default();
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(1280.0, 800.0),
            )),
            ..Default::default()
        };
        let mut slot = ViewportSlot {
            texture_id: egui::TextureId::Managed(0),
            size_px: (640, 360),
            wanted_px: (640, 360),
            rect: None,
        };
        // Twice: the first frame lays out the panels.
        let mut full = None;
        for _ in 0..2 {
            full = Some(ctx.run_ui(raw.clone(), |ui| {
                build(ui, &mut model, &snapshot, &mut slot)
            }));
        }
        let shown = texts(&full.expect("ran").shapes);
        let cell = |name: &str| -> f64 {
            let k = columns::COLUMNS
                .iter()
                .position(|c| *c == name)
                .expect("column");
            logged_at_40[k].parse().expect("number")
        };
        for name in ["fz_true_n", "fz_est_n", "k_model_n_per_mm"] {
            let want = fmt(cell(name), 3);
            assert!(
                shown.contains(&want),
                "{name} = {want} not shown; texts: {shown:?}"
            );
        }
        assert!(
            shown.iter().any(|t| t.contains("LOG t = 40.00 / 41.00 s")),
            "{shown:?}"
        );
        // The editors say why they are greyed out.
        assert!(
            shown.iter().any(|t| t.starts_with("a logged run is shown")),
            "{shown:?}"
        );
    }

    #[test]
    fn no_negative_zero() {
        assert_eq!(fmt(-0.0001, 2), "0.00");
        assert_eq!(fmt(-0.0, 3), "0.000");
        assert_eq!(fmt(-0.01, 2), "-0.01");
        assert_eq!(fmt(f64::NAN, 2), "—");
    }
}
