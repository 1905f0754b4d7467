//! The toolbar across the top: run controls (play, step, reset, speed), the
//! everyday actions (record, screenshot, export CSV, compare) and a status
//! line that says only what is true. Every control keeps its width whatever
//! its label says, so nothing moves under the cursor; on a narrow window
//! the bar wraps onto a second row.

use egui::{Button, RichText, Ui};

use super::model::Wipe;
use super::model::{Model, Msg};
use super::sim_driver::SPEED_RANGE;

/// The width (points) of a button wide enough for the widest of `labels`
/// (in `font`): buttons whose label changes keep this width, so that
/// nothing after them moves.
fn button_width(ui: &Ui, labels: &[&str], font: egui::TextStyle) -> f32 {
    let font = font.resolve(ui.style());
    let widest = labels
        .iter()
        .map(|t| {
            ui.painter()
                .layout_no_wrap(t.to_string(), font.clone(), egui::Color32::WHITE)
                .size()
                .x
        })
        .fold(0.0, f32::max);
    widest + 2.0 * ui.spacing().button_padding.x + 2.0
}

/// Amber of warnings.
const WARN_AMBER: egui::Color32 = egui::Color32::from_rgb(240, 190, 80);

/// "x1.00 real time, 100 ticks/s" while live and running;
/// what the view shows otherwise (paused, replaying), never a stale rate.
pub fn rate_text(m: &Model) -> String {
    let d = &m.driver;
    if d.is_replaying() {
        if d.paused {
            "replay paused".into()
        } else {
            format!("replaying at ×{:.2}", d.speed)
        }
    } else if d.paused {
        "paused".into()
    } else {
        let r = d.rates();
        format!(
            "×{:.2} real time · {:.0} ticks/s",
            r.real_time_factor, r.ticks_per_s
        )
    }
}

/// The frame readout: the frame time and rate while frames follow each
/// other; while paused the app draws only on input, so no rate is claimed.
pub fn frame_text(m: &Model) -> String {
    if m.driver.is_idle() && m.recording.is_none() {
        "idle: redrawn on input".into()
    } else {
        format!("{:.0} fps", m.stats.fps)
    }
}

/// Draws the toolbar.
pub fn show(ui: &mut Ui, model: &mut Model) {
    ui.horizontal_wrapped(|ui| {
        let h = ui.spacing().interact_size.y;
        let d = &mut model.driver;
        let labels = ["▶ Play", "❚❚ Pause"];
        let label = labels[usize::from(!d.paused)];
        let play_w = button_width(ui, &labels, egui::TextStyle::Button);
        if ui
            .add_sized([play_w, h], Button::new(label))
            .on_hover_text("Space")
            .clicked()
        {
            d.paused = !d.paused;
        }
        if ui
            .add_enabled(d.paused, Button::new("Step"))
            .on_hover_text("one control tick (Right)")
            .clicked()
        {
            d.step_by(1);
        }
        let live_run = !d.log_only;
        if ui
            .add_enabled(live_run, Button::new("↺ Reset"))
            .on_hover_text("restart the scenario from rest (asks first when that drops more than 5 s of timeline)")
            .on_disabled_hover_text("a logged run is shown: nothing to restart")
            .clicked()
        {
            model.request(Wipe::Reset);
        }
        ui.separator();
        speed(ui, model, h);
        ui.separator();
        actions(ui, model, h);
        ui.separator();
        panel_toggles(ui, model);
        ui.separator();
        ui.label(rate_text(model)).on_hover_text(format!(
            "control period T_s {:.1} ms",
            model.driver.sim.sample_period_s() * 1e3
        ));
        ui.label(frame_text(model))
            .on_hover_text(format!("frame time {:.1} ms", model.stats.frame_ms));
        if model.driver.capped_last_frame && !model.driver.is_replaying() {
            ui.colored_label(WARN_AMBER, "⚠ sim capped: slower than asked")
                .on_hover_text("The simulation hit its per-frame tick limit and runs slower than the speed set.");
        }
    });
}

fn speed(ui: &mut Ui, model: &mut Model, h: f32) {
    let d = &mut model.driver;
    let mut speed = d.speed;
    ui.spacing_mut().slider_width = 80.0;
    let slider = egui::Slider::new(&mut speed, SPEED_RANGE.0..=SPEED_RANGE.1)
        .logarithmic(true)
        .show_value(false);
    if ui
        .add(slider)
        .on_hover_text("playback speed (+ / -: double / halve)")
        .changed()
    {
        d.set_speed(speed);
    }
    let value_w = button_width(ui, &["×16.00"], egui::TextStyle::Monospace);
    ui.add_sized(
        [value_w, h],
        egui::Label::new(RichText::new(format!("×{:.2}", d.speed)).monospace()),
    );
    if ui.small_button("1×").on_hover_text("real time").clicked() {
        d.set_speed(1.0);
    }
}

/// Open or close the panels (on a small window they collapse by themselves).
fn panel_toggles(ui: &mut Ui, model: &mut Model) {
    use super::layout::PanelKind;
    let fit = model.layout.fit;
    for (kind, label, tip) in [
        (
            PanelKind::Setup,
            "Setup",
            "scenario, field and controller editors (left)",
        ),
        (PanelKind::Plots, "Plots", "the plots (bottom)"),
        (
            PanelKind::Readouts,
            "Readouts",
            "map, forces, hand and faults (right)",
        ),
    ] {
        let open = fit.is_some_and(|f| match kind {
            PanelKind::Setup => f.setup.is_some(),
            PanelKind::Readouts => f.readouts.is_some(),
            PanelKind::Plots => f.plots.is_some(),
        });
        if ui
            .selectable_label(open, label)
            .on_hover_text(tip)
            .clicked()
        {
            model.layout.toggle(kind);
        }
    }
}

fn actions(ui: &mut Ui, model: &mut Model, h: f32) {
    let record_w = button_width(
        ui,
        &["● Record", "■ Stop 99999"],
        egui::TextStyle::Monospace,
    );
    match model.recording.as_ref().map(|r| r.frames) {
        None => {
            if ui
                .add_sized(
                    [record_w, h],
                    Button::new(RichText::new("● Record").monospace()),
                )
                .on_hover_text(format!(
                    "the 3D view into {} (R; the file name is under View & output)",
                    model.record_path
                ))
                .clicked()
            {
                model.record_start_requested = true;
            }
        }
        Some(n) => {
            if ui
                .add_sized(
                    [record_w, h],
                    Button::new(RichText::new(format!("■ Stop {n:>5}")).monospace()),
                )
                .on_hover_text("stop and write the file (R)")
                .clicked()
            {
                model.stop_recording();
            }
        }
    }
    if ui
        .button("Screenshot")
        .on_hover_text(format!("into {} (F12 or P)", model.screenshot_folder()))
        .clicked()
    {
        model.screenshot_requested = true;
    }
    if ui
        .button("Export CSV")
        .on_hover_text(format!("the recorded history into {}", model.csv_path))
        .clicked()
    {
        model.export_csv();
    }
    let comparing = model.compare.is_some();
    let label = if comparing {
        "Stop compare"
    } else {
        "Compare…"
    };
    if ui
        .add_sized([96.0, h], Button::new(label))
        .on_hover_text("overlay the logged run (CSV) named under View & output")
        .clicked()
    {
        if comparing {
            model.compare = None;
        } else if model.compare_path.trim().is_empty() {
            model.messages.output = Some(Msg::Error(
                "compare: type the run's CSV path under View & output first".into(),
            ));
        } else {
            let path = model.compare_path.clone();
            model.load_compare(&path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::ui_texts::{text_positions, texts};

    fn shown(m: &mut Model) -> Vec<String> {
        let ctx = egui::Context::default();
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(1280.0, 720.0),
            )),
            ..Default::default()
        };
        let out = ctx.run_ui(raw, |ui| show(ui, m));
        texts(&out.shapes)
    }

    #[test]
    fn the_status_says_only_what_is_true() {
        let mut m = Model::new(
            compliance_sim::Scenario::load("free").expect("built-in"),
            "free",
        );
        crate::app::confirm::tests::run_for(&mut m, 1.0);
        // A replay: no live rate, stale or zero.
        m.driver.seek_time(0.5);
        m.driver.paused = false;
        let t = shown(&mut m).join(" | ");
        assert!(!t.contains("ticks/s") && !t.contains("×0.00"), "{t}");
        assert!(t.contains("replaying at ×1.00"), "{t}");
        // Paused: no frame rate claimed.
        m.driver.paused = true;
        let t = shown(&mut m).join(" | ");
        assert!(!t.contains("fps"), "{t}");
        assert!(t.contains("replay paused") && t.contains("idle"), "{t}");
        m.driver.go_live();
        m.driver.paused = true;
        let t = shown(&mut m).join(" | ");
        assert!(
            t.contains("paused") && !t.contains("ticks/s") && !t.contains("fps"),
            "{t}"
        );
    }

    #[test]
    fn play_and_record_keep_their_width() {
        let ctx = egui::Context::default();
        let mut m = Model::new(
            compliance_sim::Scenario::load("free").expect("built-in"),
            "free",
        );
        let dir = tempfile::tempdir().expect("temp dir");
        let mut rects = Vec::new();
        for paused in [false, true] {
            m.driver.paused = paused;
            m.driver.set_speed(if paused { 0.125 } else { 16.0 });
            if paused {
                // Recording: the Record button turns into Stop, in place.
                m.record_path = dir.path().join("r.gif").display().to_string();
                m.start_recording((64, 36));
                assert!(m.recording.is_some(), "{:?}", m.messages.output);
            }
            let raw = egui::RawInput {
                screen_rect: Some(egui::Rect::from_min_size(
                    egui::Pos2::ZERO,
                    egui::vec2(1600.0, 720.0),
                )),
                ..Default::default()
            };
            let out = ctx.run_ui(raw, |ui| show(ui, &mut m));
            // Where each text sits: the actions after Play and the speed value
            // must not move when those labels change.
            let pos = text_positions(&out.shapes);
            rects.push(pos);
        }
        for label in ["Screenshot", "Export CSV", "1×"] {
            let a = rects[0].iter().find(|(t, _)| t == label).map(|p| p.1);
            let b = rects[1].iter().find(|(t, _)| t == label).map(|p| p.1);
            assert!(
                a.is_some() && a == b,
                "{label} moved: {a:?} -> {b:?}; {rects:?}"
            );
        }
        let record = rects[0].iter().find(|(t, _)| t == "● Record").map(|p| p.1);
        let stop = rects[1]
            .iter()
            .find(|(t, _)| t.starts_with("■ Stop"))
            .map(|p| p.1);
        assert!(record.is_some() && stop.is_some());
        m.stop_recording();
    }
}
