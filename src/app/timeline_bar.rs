//! The timeline bar under the 3D view: the whole stored session (or a
//! logged run) as a slider to drag, with first / step / play / step / live
//! buttons and where the view is (LIVE or REPLAY and t).

use egui::{Color32, RichText, Ui};

use super::model::Model;

/// Colour of the REPLAY badge.
const REPLAY_AMBER: Color32 = Color32::from_rgb(240, 190, 80);
/// Colour of the LIVE badge.
const LIVE_GREEN: Color32 = Color32::from_rgb(120, 210, 130);

/// "LIVE t = 12.34 s" or "REPLAY t = 3.21 / 12.34 s", for the bar and the status line.
pub fn status_text(m: &Model) -> String {
    let d = &m.driver;
    let end = d.timeline.span_s().map_or(0.0, |s| s.1);
    if d.is_replaying() {
        let what = if d.log_only { "LOG" } else { "REPLAY" };
        format!("{what} t = {:.2} / {end:.2} s", d.shown_time_s())
    } else {
        format!("LIVE t = {:.2} s", d.shown_time_s())
    }
}

/// Draws the bar; dragging it scrubs.
pub fn show(ui: &mut Ui, m: &mut Model) {
    // Wrapped: on a narrow view the badge goes onto a second row, uncut.
    ui.horizontal_wrapped(|ui| {
        let replaying = m.driver.is_replaying();
        let badge = RichText::new(status_text(m))
            .monospace()
            .color(if replaying { REPLAY_AMBER } else { LIVE_GREEN });
        if ui
            .button("|◀◀")
            .on_hover_text("first stored tick (Home)")
            .clicked()
        {
            m.driver.seek_index(0);
        }
        if ui
            .button("|◀")
            .on_hover_text("one tick back (Left; Shift: 1 s)")
            .clicked()
        {
            m.driver.step_by(-1);
        }
        let play = if m.driver.paused { "▶" } else { "❚❚" };
        if ui
            .button(play)
            .on_hover_text("play / pause (Space)")
            .clicked()
        {
            m.driver.paused = !m.driver.paused;
        }
        if ui
            .button("▶|")
            .on_hover_text("one tick forward (Right; Shift: 1 s)")
            .clicked()
        {
            m.driver.step_by(1);
        }
        let live_label = if m.driver.log_only {
            "End ▶▶|"
        } else {
            "Live ▶▶|"
        };
        if ui
            .add_enabled(replaying, egui::Button::new(live_label))
            .on_hover_text("back to the live run (End)")
            .clicked()
        {
            m.driver.go_live();
        }
        let Some((t0, t1)) = m.driver.timeline.span_s() else {
            return;
        };
        // The badge before the slider, which takes the rest of the row.
        ui.label(badge);
        ui.spacing_mut().slider_width = (ui.available_width() - 12.0).max(80.0);
        let mut t = m.driver.shown_time_s();
        let slider = egui::Slider::new(&mut t, t0..=t1.max(t0 + 1e-3))
            .show_value(false)
            .clamping(egui::SliderClamping::Always);
        let r = ui
            .add(slider)
            .on_hover_text("drag to scrub through the session");
        if r.changed() {
            m.driver.seek_time(t);
        }
    });
}
