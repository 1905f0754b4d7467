//! Asking before an action wipes the session's timeline: Reset, "Apply &
//! restart" and loading another scenario restart the simulation and drop
//! its stored history. Below [`CONFIRM_AFTER_S`] of timeline they act at
//! once; above, a modal dialog asks (Enter confirms, Esc cancels).

use egui::{Key, RichText};

use super::model::{Model, Wipe};

/// Timelines at most this long (s of simulated time) are wiped without asking.
pub const CONFIRM_AFTER_S: f64 = 5.0;

impl Wipe {
    fn button(&self) -> &'static str {
        match self {
            Wipe::Reset => "Reset",
            Wipe::ApplyParams => "Apply & restart",
            Wipe::LoadScenario(_) => "Load",
        }
    }
}

impl Model {
    /// Simulated seconds the stored timeline spans (0 for a logged run: a
    /// file on disk, nothing is lost).
    pub fn timeline_to_lose_s(&self) -> f64 {
        if self.driver.log_only {
            return 0.0;
        }
        self.driver
            .timeline
            .span_s()
            .map_or(0.0, |(t0, t1)| t1 - t0)
    }

    /// Does `w` now, or asks first when it would wipe more than [`CONFIRM_AFTER_S`].
    pub fn request(&mut self, w: Wipe) {
        if self.timeline_to_lose_s() > CONFIRM_AFTER_S {
            self.pending_wipe = Some(w);
        } else {
            self.perform(w);
        }
    }

    fn perform(&mut self, w: Wipe) {
        match w {
            Wipe::Reset => self.driver.reset(),
            Wipe::ApplyParams => self.apply_params(),
            Wipe::LoadScenario(name) => self.load_scenario(&name),
        }
    }
}

/// The dialog, while an action waits for an answer.
pub fn dialog(ctx: &egui::Context, m: &mut Model) {
    let Some(w) = m.pending_wipe.clone() else {
        return;
    };
    let lose_s = m.timeline_to_lose_s();
    let mut answer: Option<bool> = None;
    let modal = egui::Modal::new(egui::Id::unique("confirm_wipe")).show(ctx, |ui| {
        ui.set_max_width(340.0);
        ui.heading(format!("{}: discard the timeline?", w.button()));
        ui.add(
            egui::Label::new(format!(
                "This restarts the simulation and drops its {} of stored history \
                 (Export CSV keeps a copy).",
                duration(lose_s)
            ))
            .wrap(),
        );
        ui.horizontal(|ui| {
            if ui
                .button(RichText::new(w.button()).strong())
                .on_hover_text("Enter")
                .clicked()
            {
                answer = Some(true);
            }
            if ui.button("Cancel").on_hover_text("Esc").clicked() {
                answer = Some(false);
            }
        });
    });
    if ui_key(ctx, Key::Enter) {
        answer = Some(true);
    }
    if modal.should_close() || ui_key(ctx, Key::Escape) {
        answer = answer.or(Some(false));
    }
    if let Some(yes) = answer {
        m.pending_wipe = None;
        if yes {
            m.perform(w);
        }
    }
}

fn ui_key(ctx: &egui::Context, key: Key) -> bool {
    ctx.input(|i| i.key_pressed(key))
}

/// "42.0 s" or "7 min 12 s".
fn duration(s: f64) -> String {
    if s < 60.0 {
        format!("{s:.1} s")
    } else {
        format!("{} min {:02.0} s", (s / 60.0).floor(), s % 60.0)
    }
}

#[cfg(test)]
pub mod tests {
    use super::*;

    /// Runs `m` live for `run_s` of simulated time, in frames of 1/60 s.
    pub fn run_for(m: &mut Model, run_s: f64) {
        for _ in 0..(run_s * 60.0).round() as usize {
            m.driver.advance(1.0 / 60.0, true);
        }
    }

    fn model(run_s: f64) -> Model {
        let mut m = Model::new(
            compliance_sim::Scenario::load("free").expect("built-in"),
            "free",
        );
        run_for(&mut m, run_s);
        m
    }

    /// One frame of the dialog with `events`.
    fn frame(ctx: &egui::Context, m: &mut Model, events: Vec<egui::Event>) {
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(1280.0, 720.0),
            )),
            events,
            ..Default::default()
        };
        let _ = ctx.run_ui(raw, |ui| dialog(ui.ctx(), m));
    }

    fn key(k: Key) -> Vec<egui::Event> {
        vec![egui::Event::Key {
            key: k,
            physical_key: None,
            pressed: true,
            repeat: false,
            modifiers: egui::Modifiers::NONE,
        }]
    }

    #[test]
    fn a_long_timeline_is_not_wiped_without_asking() {
        let ctx = egui::Context::default();
        let mut m = model(8.0);
        let ticks = m.driver.sim.ticks();
        for w in [
            Wipe::Reset,
            Wipe::ApplyParams,
            Wipe::LoadScenario("fig7".into()),
        ] {
            m.request(w.clone());
            assert_eq!(m.pending_wipe, Some(w));
            frame(&ctx, &mut m, vec![]);
            frame(&ctx, &mut m, key(Key::Escape));
            assert_eq!(m.pending_wipe, None, "Esc cancels");
            assert_eq!(m.driver.sim.ticks(), ticks, "nothing wiped");
        }
        m.request(Wipe::Reset);
        frame(&ctx, &mut m, vec![]);
        frame(&ctx, &mut m, key(Key::Enter));
        assert_eq!(m.pending_wipe, None);
        assert_eq!(m.driver.sim.ticks(), 0, "confirmed: reset");
    }

    #[test]
    fn a_short_timeline_resets_at_once() {
        let mut m = model(2.0);
        m.request(Wipe::Reset);
        assert_eq!(m.pending_wipe, None);
        assert_eq!(m.driver.sim.ticks(), 0);
        assert_eq!(duration(432.0), "7 min 12 s");
    }
}
