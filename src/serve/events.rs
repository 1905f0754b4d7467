//! Browser input as the app's input: each checked [`Input`] becomes the egui
//! events a desktop window would have produced for it.

use super::protocol::{Input, InputKind, Mods, PointerKind};

/// The egui modifiers of `m`.
pub fn modifiers(m: Mods) -> egui::Modifiers {
    egui::Modifiers {
        alt: m.alt,
        ctrl: m.ctrl,
        shift: m.shift,
        mac_cmd: false,
        command: m.ctrl,
    }
}

/// The egui button of a browser's `PointerEvent.button` (0, 1, 2).
fn button(b: u8) -> egui::PointerButton {
    match b {
        1 => egui::PointerButton::Middle,
        2 => egui::PointerButton::Secondary,
        _ => egui::PointerButton::Primary,
    }
}

/// Appends the egui events of `input` to `out`; positions are frame pixels
/// (the served UI runs at one point per pixel).
pub fn push(input: &Input, out: &mut Vec<egui::Event>) {
    let modifiers = modifiers(input.mods);
    match &input.what {
        InputKind::Pointer {
            kind,
            x,
            y,
            button: b,
        } => {
            let pos = egui::pos2(*x, *y);
            out.push(egui::Event::PointerMoved(pos));
            if *kind != PointerKind::Move {
                out.push(egui::Event::PointerButton {
                    pos,
                    button: button(*b),
                    pressed: *kind == PointerKind::Down,
                    modifiers,
                });
            }
        }
        InputKind::Wheel { x, y, dx, dy } => {
            out.push(egui::Event::PointerMoved(egui::pos2(*x, *y)));
            // The browser's delta scrolls the view down; egui's moves the content.
            out.push(egui::Event::MouseWheel {
                unit: egui::MouseWheelUnit::Point,
                delta: egui::vec2(-dx, -dy),
                phase: egui::TouchPhase::Move,
                source: egui::MouseWheelSource::Wheel,
                modifiers,
            });
        }
        InputKind::Key { key, down } => {
            if let Some(k) = egui::Key::from_name(key) {
                out.push(egui::Event::Key {
                    key: k,
                    physical_key: None,
                    pressed: *down,
                    repeat: false,
                    modifiers,
                });
            }
            let mut chars = key.chars();
            if let (Some(c), None) = (chars.next(), chars.next())
                && *down
                && !input.mods.ctrl
                && !input.mods.meta
                && !c.is_control()
            {
                out.push(egui::Event::Text(c.to_string()));
            }
        }
    }
}

/// What ends a drag whose driver left or fell silent: the buttons released
/// where the pointer was, then the pointer gone.
pub fn release_all(pos: egui::Pos2, out: &mut Vec<egui::Event>) {
    for button in [
        egui::PointerButton::Primary,
        egui::PointerButton::Secondary,
        egui::PointerButton::Middle,
    ] {
        out.push(egui::Event::PointerButton {
            pos,
            button,
            pressed: false,
            modifiers: egui::Modifiers::default(),
        });
    }
    out.push(egui::Event::PointerGone);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_gives_its_key_and_its_text() {
        let mut out = Vec::new();
        let input = Input {
            n: 1,
            what: InputKind::Key {
                key: "h".into(),
                down: true,
            },
            mods: Mods::default(),
        };
        push(&input, &mut out);
        assert!(matches!(
            out[0],
            egui::Event::Key {
                key: egui::Key::H,
                pressed: true,
                ..
            }
        ));
        assert_eq!(out[1], egui::Event::Text("h".into()));
    }

    #[test]
    fn a_pointer_down_moves_then_presses() {
        let mut out = Vec::new();
        let input = Input {
            n: 1,
            what: InputKind::Pointer {
                kind: PointerKind::Down,
                x: 3.0,
                y: 4.0,
                button: 2,
            },
            mods: Mods::default(),
        };
        push(&input, &mut out);
        assert_eq!(out[0], egui::Event::PointerMoved(egui::pos2(3.0, 4.0)));
        assert!(matches!(
            out[1],
            egui::Event::PointerButton {
                button: egui::PointerButton::Secondary,
                pressed: true,
                ..
            }
        ));
    }
}
