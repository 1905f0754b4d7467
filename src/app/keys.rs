//! Keyboard shortcuts, after the MuJoCo viewer and rerun, and the help
//! overlay that lists them with the mouse actions. They act while no text
//! field has focus (F12 always).

use compliance_sim::Snapshot;
use egui::Key;

use super::model::Model;

/// Every key and mouse action, as the help overlay lists them.
pub const HELP: &[(&str, &str)] = &[
    ("Space", "play / pause (live run or replay)"),
    ("Left / Right", "one control tick back / forward"),
    ("Shift + Left / Right", "one second back / forward"),
    ("Home / End", "first stored tick / back to live"),
    ("+ / -", "speed x2 / /2"),
    ("1 2 3 4", "camera: iso, top, side, contact"),
    ("F or double-click", "fit the whole device in the view"),
    ("F12 or P", "screenshot"),
    ("R", "start / stop recording the 3D view"),
    ("? or F1 (Esc closes)", "this help"),
    ("drag timeline", "scrub through the session"),
    ("left-drag on the platform", "move the fingertip's target"),
    ("right-drag / middle-drag", "orbit / pan the camera"),
    ("wheel", "zoom"),
    ("Ctrl or Shift + wheel", "press harder / softer"),
];

/// Ticks in one second of the scenario's period.
fn ticks_per_second(m: &Model) -> i64 {
    (1.0 / m.driver.sim.sample_period_s()).round().max(1.0) as i64
}

/// Applies this frame's shortcuts to `m`.
pub fn shortcuts(ui: &egui::Ui, m: &mut Model, snapshot: &Snapshot) {
    let typing = ui.ctx().egui_wants_keyboard_input();
    if ui.input(|i| i.key_pressed(Key::F12)) {
        m.screenshot_requested = true;
    }
    if typing {
        return;
    }
    let pressed = |key: Key| ui.input(|i| i.key_pressed(key));
    let shift = ui.input(|i| i.modifiers.shift);
    if pressed(Key::P) {
        m.screenshot_requested = true;
    }
    if pressed(Key::Space) {
        m.driver.paused = !m.driver.paused;
    }
    let step = if shift { ticks_per_second(m) } else { 1 };
    if pressed(Key::ArrowLeft) {
        m.driver.step_by(-step);
    }
    if pressed(Key::ArrowRight) {
        m.driver.step_by(step);
    }
    if pressed(Key::Home) {
        m.driver.seek_index(0);
    }
    if pressed(Key::End) {
        m.driver.go_live();
    }
    if pressed(Key::Plus) || pressed(Key::Equals) {
        m.driver.set_speed(m.driver.speed * 2.0);
    }
    if pressed(Key::Minus) {
        m.driver.set_speed(m.driver.speed / 2.0);
    }
    if pressed(Key::R) {
        if m.recording.is_some() {
            m.stop_recording();
        } else {
            m.record_start_requested = true;
        }
    }
    if pressed(Key::Questionmark) || pressed(Key::F1) {
        m.show_help = !m.show_help;
    }
    if pressed(Key::Escape) {
        m.show_help = false;
    }
    if pressed(Key::F) {
        let aspect = m.view_aspect;
        m.camera = compliance_render::camera_fit::fit(snapshot, &m.camera, aspect);
    }
    let views = [Key::Num1, Key::Num2, Key::Num3, Key::Num4];
    if let Some(view) = views
        .iter()
        .zip(compliance_render::View::ALL)
        .find(|(k, _)| ui.input(|i| i.key_pressed(**k)))
        .map(|(_, v)| v)
    {
        m.camera = view.camera(snapshot);
    }
}

/// The help overlay (when [`Model::show_help`]): every key and mouse action.
pub fn help_overlay(ctx: &egui::Context, m: &mut Model) {
    if !m.show_help {
        return;
    }
    let mut open = true;
    egui::Window::new("Keys and mouse")
        .open(&mut open)
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
        .show(ctx, |ui| {
            egui::Grid::new("help_keys").striped(true).show(ui, |ui| {
                for (key, what) in HELP {
                    ui.strong(*key);
                    ui.label(*what);
                    ui.end_row();
                }
            });
            ui.small("?, F1 or Esc closes this");
        });
    m.show_help &= open;
}

#[cfg(test)]
mod tests {
    use compliance_sim::Scenario;

    use super::*;

    /// A key press as egui receives it from winit .
    fn key_event(key: Key, modifiers: egui::Modifiers) -> egui::Event {
        egui::Event::Key {
            key,
            physical_key: Some(key),
            pressed: true,
            repeat: false,
            modifiers,
        }
    }

    fn model() -> Model {
        let mut m = Model::new(Scenario::load("fig7").expect("built-in"), "fig7");
        for _ in 0..120 {
            m.driver.advance(1.0 / 60.0, true);
        }
        m
    }

    /// Runs one egui frame with `events` and the shortcuts.
    fn press(ctx: &egui::Context, m: &mut Model, events: Vec<egui::Event>) {
        let snapshot = m.driver.snapshot();
        // egui-winit reports the held modifiers before the key.
        let modifiers = match events.first() {
            Some(egui::Event::Key { modifiers, .. }) => *modifiers,
            _ => egui::Modifiers::NONE,
        };
        let mut all = vec![egui::Event::ModifiersChanged(modifiers)];
        all.extend(events);
        let raw = egui::RawInput {
            events: all,
            ..Default::default()
        };
        let _ = ctx.run_ui(raw, |ui| shortcuts(ui, m, &snapshot));
    }

    fn key(k: Key) -> Vec<egui::Event> {
        vec![key_event(k, egui::Modifiers::NONE)]
    }

    #[test]
    fn keys_drive_playback_speed_views_and_help() {
        let ctx = egui::Context::default();
        let mut m = model();
        let t_live = m.driver.sim.time_s();
        press(&ctx, &mut m, key(Key::Space));
        assert!(m.driver.paused);
        press(&ctx, &mut m, key(Key::ArrowLeft));
        assert!(m.driver.is_replaying());
        assert!((m.driver.shown_time_s() - (t_live - 0.01)).abs() < 1e-9);
        press(
            &ctx,
            &mut m,
            vec![key_event(Key::ArrowLeft, egui::Modifiers::SHIFT)],
        );
        assert!((m.driver.shown_time_s() - (t_live - 1.01)).abs() < 1e-9);
        press(&ctx, &mut m, key(Key::ArrowRight));
        assert!((m.driver.shown_time_s() - (t_live - 1.0)).abs() < 1e-9);
        press(&ctx, &mut m, key(Key::Home));
        assert_eq!(m.driver.shown_time_s(), 0.0);
        press(&ctx, &mut m, key(Key::End));
        assert!(!m.driver.is_replaying() && !m.driver.paused);
        press(&ctx, &mut m, key(Key::Plus));
        assert_eq!(m.driver.speed, 2.0);
        press(&ctx, &mut m, key(Key::Minus));
        press(&ctx, &mut m, key(Key::Minus));
        assert_eq!(m.driver.speed, 0.5);
        let before = m.camera;
        press(&ctx, &mut m, key(Key::Num2));
        assert_ne!(m.camera, before, "2 = top view");
        press(&ctx, &mut m, key(Key::Questionmark));
        assert!(m.show_help);
        press(&ctx, &mut m, key(Key::F1));
        assert!(!m.show_help);
        press(&ctx, &mut m, key(Key::F1));
        press(&ctx, &mut m, key(Key::Escape));
        assert!(!m.show_help, "Esc closes the help");
        m.camera.distance_m = 0.6;
        press(&ctx, &mut m, key(Key::F));
        assert!(m.camera.distance_m < 0.4, "F fits: {}", m.camera.distance_m);
        press(&ctx, &mut m, key(Key::P));
        assert!(m.screenshot_requested);
        press(&ctx, &mut m, key(Key::R));
        assert!(m.record_start_requested);
    }

    #[test]
    fn help_lists_every_key_the_shortcuts_handle() {
        let text: String = HELP.iter().map(|(k, _)| *k).collect::<Vec<_>>().join(" ");
        for k in [
            "Space", "Left", "Right", "Shift", "Home", "End", "+", "-", "1", "4", "F12", "P", "R",
            "?", "F1", "F ", "Esc",
        ] {
            assert!(text.contains(k), "{k} missing from the help");
        }
    }
}
