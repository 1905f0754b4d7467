//! Toasts: the outcome of every action that writes or reads a file (saved
//! screenshot, recording, CSV export, comparison, refusals) shown for a few
//! seconds over the bottom right of the 3D view, wrapped, whatever panel the
//! message also appears in. They take no input: the view under them
//! keeps its drags.

use egui::{Color32, RichText};

/// How long a toast stays (s): confirmations, then errors.
const INFO_S: f64 = 6.0;
const ERROR_S: f64 = 12.0;
/// At most this many at once (the newest).
const MAX_SHOWN: usize = 3;
/// Widest toast (points).
const MAX_WIDTH_PT: f32 = 420.0;

/// A message: its text, and whether it tells of a failure.
#[derive(Debug, Clone, PartialEq)]
pub struct Note {
    /// What it says.
    pub text: String,
    /// A refusal or failure (red, shown longer).
    pub error: bool,
}

/// One toast and when it goes.
#[derive(Debug, Clone, PartialEq)]
pub struct Toast {
    /// What it says.
    pub note: Note,
    /// egui time (s) at which it disappears.
    pub until_s: f64,
}

/// The toasts and the output message last turned into one.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Toasts {
    /// Shown now, oldest first.
    pub shown: Vec<Toast>,
    last: Option<Note>,
}

impl Toasts {
    /// Turns a new output message into a toast (at egui time `now_s`) and
    /// drops the expired ones.
    pub fn update(&mut self, output: Option<Note>, now_s: f64) {
        if output != self.last {
            if let Some(n) = &output {
                let life = if n.error { ERROR_S } else { INFO_S };
                self.shown.push(Toast {
                    note: n.clone(),
                    until_s: now_s + life,
                });
            }
            self.last = output;
        }
        self.shown.retain(|t| t.until_s > now_s);
        if self.shown.len() > MAX_SHOWN {
            self.shown.drain(..self.shown.len() - MAX_SHOWN);
        }
    }
}

/// Draws the toasts, `output` the newest message, with their bottom right
/// corner at `right_bottom`, at most `max_width` wide.
pub fn show(
    ui: &egui::Ui,
    toasts: &mut Toasts,
    output: Option<Note>,
    right_bottom: egui::Pos2,
    max_width: f32,
) {
    let now = ui.input(|i| i.time);
    toasts.update(output, now);
    if toasts.shown.is_empty() {
        return;
    }
    // Asks for a frame when the next one expires, also while paused.
    let next = toasts
        .shown
        .iter()
        .map(|t| t.until_s)
        .fold(f64::INFINITY, f64::min);
    ui.ctx()
        .request_repaint_after(std::time::Duration::from_secs_f64((next - now).max(0.05)));
    let width = max_width.clamp(120.0, MAX_WIDTH_PT);
    egui::Area::new(egui::Id::unique("toasts"))
        .order(egui::Order::Foreground)
        .pivot(egui::Align2::RIGHT_BOTTOM)
        .fixed_pos(right_bottom)
        // Not interactable: a toast over the 3D view must not take its drags.
        .interactable(false)
        .show(ui.ctx(), |ui| {
            ui.set_max_width(width);
            for t in toasts.shown.iter().rev() {
                let text = t.note.text.as_str();
                let colour = if t.note.error {
                    Color32::from_rgb(255, 140, 130)
                } else {
                    Color32::from_rgb(150, 225, 160)
                };
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.set_max_width(width - 16.0);
                    ui.add(egui::Label::new(RichText::new(text).color(colour)).wrap());
                });
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_new_message_is_toasted_until_it_expires() {
        let mut t = Toasts::default();
        let note = |text: &str, error| {
            Some(Note {
                text: text.into(),
                error,
            })
        };
        let saved = note("saved /tmp/a.png", false);
        t.update(saved.clone(), 0.0);
        t.update(saved.clone(), 1.0);
        assert_eq!(t.shown.len(), 1, "the same message once");
        let failed = note("nope", true);
        t.update(failed.clone(), 2.0);
        assert_eq!(t.shown.len(), 2);
        t.update(failed, INFO_S + 0.5);
        assert_eq!(t.shown.len(), 1, "the info expired, the error stays");
        t.update(saved.clone(), 20.0);
        assert_eq!(t.shown.len(), 1);
        assert_eq!(Some(t.shown[0].note.clone()), saved);
    }
}
