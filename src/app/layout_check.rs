//! Tests of the whole window's layout through egui: at 640x400, 1280x720
//! and 1920x1080 every text shown lies inside the window and none is cut
//! at the right edge of the area it is drawn in; a shrink and a regrow
//! bring the panels back to their sizes.

use compliance_sim::Scenario;

use super::model::Model;
use super::panels::{self, ViewportSlot};
use super::ui_texts::{text_positions, unclipped};

/// Runs `frames` frames of the whole UI at `w` x `h` points; returns the
/// last frame's texts with their (clipped) rects, and each text's clip.
fn run(
    ctx: &egui::Context,
    m: &mut Model,
    w: f32,
    h: f32,
    frames: usize,
) -> Vec<(String, egui::Rect, egui::Rect)> {
    let snapshot = m.driver.snapshot();
    let mut slot = ViewportSlot {
        texture_id: egui::TextureId::Managed(0),
        size_px: (640, 360),
        wanted_px: (640, 360),
        rect: None,
    };
    let mut last = None;
    for _ in 0..frames {
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(w, h),
            )),
            ..Default::default()
        };
        last = Some(ctx.run_ui(raw, |ui| {
            super::keys::shortcuts(ui, m, &snapshot);
            panels::build(ui, m, &snapshot, &mut slot);
        }));
    }
    let out = last.expect("ran");
    let mut texts = Vec::new();
    for c in &out.shapes {
        for (t, r) in text_positions(std::slice::from_ref(c)) {
            texts.push((t, r, c.clip_rect));
        }
    }
    texts
}

fn fig7_model() -> Model {
    let mut m = Model::new(Scenario::load("fig7").expect("built-in"), "fig7");
    super::confirm::tests::run_for(&mut m, 2.0);
    // A long message, as a refused recording shows it.
    m.messages.output = Some(super::model::Msg::Error(
        "cannot record: /a/rather/long/folder/name/clip.avi: unknown extension (use .gif, .png or .mp4)".into(),
    ));
    m
}

#[test]
fn nothing_is_outside_the_window_or_cut_at_the_right() {
    for (w, h) in [(640.0, 400.0), (1280.0, 720.0), (1920.0, 1080.0)] {
        let ctx = egui::Context::default();
        super::style::install(&ctx);
        let mut m = fig7_model();
        let _ = run(&ctx, &mut m, w, h, 3);
        let snapshot = m.driver.snapshot();
        let mut slot = ViewportSlot {
            texture_id: egui::TextureId::Managed(0),
            size_px: (640, 360),
            wanted_px: (640, 360),
            rect: None,
        };
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(w, h),
            )),
            ..Default::default()
        };
        let out = ctx.run_ui(raw, |ui| panels::build(ui, &mut m, &snapshot, &mut slot));
        let window = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w, h));
        let texts = unclipped(&out.shapes);
        assert!(texts.len() > 40, "{w}x{h}: only {} texts", texts.len());
        let mut bad = Vec::new();
        for (t, r, clip) in &texts {
            if t.trim().is_empty() {
                continue;
            }
            let visible = r.intersect(*clip).intersect(window);
            // Scrolled out of sight vertically: not shown, fine.
            if visible.height() <= 0.5 {
                continue;
            }
            if r.right() > clip.right().min(w) + 1.0 || r.left() < clip.left().max(0.0) - 1.0 {
                bad.push(format!("{t:?} at {r:?}, clip {clip:?}"));
            }
        }
        assert!(
            bad.is_empty(),
            "{w}x{h}: cut or outside:\n{}",
            bad.join("\n")
        );
        // The 3D view keeps its room.
        let view = slot.rect.expect("viewport drawn");
        assert!(
            view.width() >= super::layout::VIEW_MIN_PT[0] - 1.0,
            "{w}x{h}: view {view:?}"
        );
        // The everyday actions are on the toolbar, inside the window.
        for label in ["● Record", "Screenshot", "Export CSV", "Compare…"] {
            let (_, r, _) = texts
                .iter()
                .find(|(t, _, _)| t == label)
                .unwrap_or_else(|| panic!("{w}x{h}: no {label}"));
            assert!(window.contains_rect(*r), "{w}x{h}: {label} at {r:?}");
        }
    }
}

#[test]
fn a_shrink_and_a_regrow_give_the_panels_back() {
    let ctx = egui::Context::default();
    super::style::install(&ctx);
    let mut m = fig7_model();
    let _ = run(&ctx, &mut m, 1600.0, 900.0, 3);
    let before = m.layout.fit.expect("laid out");
    let _ = run(&ctx, &mut m, 800.0, 500.0, 3);
    let small = m.layout.fit.expect("laid out");
    assert!(small.setup.is_none(), "{small:?}");
    let _ = run(&ctx, &mut m, 1600.0, 900.0, 3);
    assert_eq!(m.layout.fit, Some(before));
}
