//! Look of the app: the bundled DejaVu Sans for all text (egui's own fonts are
//! not compiled in), a dark theme, and panels without a fill of their own so a
//! software rasteriser does not paint every panel pixel twice.

use std::sync::Arc;

use egui::{Color32, FontFamily, FontId, TextStyle};

/// The bundled DejaVu Sans, shared with the renderer (one copy in the binary).
static FONT: &[u8] = compliance_render::text::FONT_TTF;

/// Panel background (sRGB 0..1, i.e. gamma space, as the surface is not sRGB).
pub const PANEL_BG: wgpu::Color = wgpu::Color {
    r: 27.0 / 255.0,
    g: 29.0 / 255.0,
    b: 33.0 / 255.0,
    a: 1.0,
};

/// Installs fonts, sizes and colours into `ctx`.
pub fn install(ctx: &egui::Context) {
    let mut fonts = egui::FontDefinitions::empty();
    fonts.font_data.insert(
        "DejaVuSans".into(),
        Arc::new(egui::FontData::from_static(FONT)),
    );
    fonts
        .families
        .insert(FontFamily::Proportional, vec!["DejaVuSans".into()]);
    fonts
        .families
        .insert(FontFamily::Monospace, vec!["DejaVuSans".into()]);
    ctx.set_fonts(fonts);
    ctx.set_theme(egui::Theme::Dark);
    ctx.global_style_mut(|s| {
        s.text_styles = [
            (TextStyle::Small, FontId::proportional(10.5)),
            (TextStyle::Body, FontId::proportional(12.5)),
            (TextStyle::Button, FontId::proportional(12.5)),
            (TextStyle::Heading, FontId::proportional(14.5)),
            (TextStyle::Monospace, FontId::monospace(12.0)),
        ]
        .into();
        s.spacing.item_spacing = egui::vec2(6.0, 4.0);
        s.spacing.button_padding = egui::vec2(6.0, 2.0);
        s.spacing.interact_size.y = 18.0;
        // The panels' resize edges: easier to catch than egui's 3 points.
        s.interaction.resize_grab_radius_side = 6.0;
        let v = &mut s.visuals;
        v.panel_fill = Color32::TRANSPARENT;
        v.extreme_bg_color = Color32::from_rgb(16, 17, 20);
        v.faint_bg_color = Color32::from_rgb(34, 37, 42);
        v.window_fill = Color32::from_rgb(32, 35, 40);
        v.selection.bg_fill = Color32::from_rgb(40, 96, 150);
        // Square widget frames: a rounded one tessellates into about four
        // times the triangles (corner arcs, each feathered and stroked), and
        // triangles are what a software rasteriser pays for. At 1280x720 the
        // whole UI went from 8589 to 4537 triangles per frame.
        for w in [
            &mut v.widgets.noninteractive,
            &mut v.widgets.inactive,
            &mut v.widgets.hovered,
            &mut v.widgets.active,
            &mut v.widgets.open,
        ] {
            w.corner_radius = egui::CornerRadius::ZERO;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every non-ASCII character in the UI's source code (outside comments),
    /// such as the symbols on buttons, has a glyph in the bundled font: a
    /// missing one would show as an empty box.
    #[test]
    fn every_symbol_in_the_ui_has_a_glyph() {
        let ctx = egui::Context::default();
        install(&ctx);
        let _ = ctx.run_ui(egui::RawInput::default(), |_| {});
        let sources = [
            ("panels.rs", include_str!("panels.rs")),
            ("editors.rs", include_str!("editors.rs")),
            ("plots.rs", include_str!("plots.rs")),
            ("mod.rs", include_str!("mod.rs")),
            ("interaction.rs", include_str!("interaction.rs")),
            ("model.rs", include_str!("model.rs")),
        ];
        let font = FontId::proportional(12.5);
        let mut missing = Vec::new();
        for (file, text) in sources {
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for c in code.chars().filter(|c| !c.is_ascii()) {
                    if !ctx.fonts_mut(|f| f.has_glyph(&font, c)) {
                        missing.push(format!("{file}:{}: {c:?} (U+{:04X})", n + 1, c as u32));
                    }
                }
            }
        }
        assert!(
            missing.is_empty(),
            "characters without a glyph:\n{}",
            missing.join("\n")
        );
    }
}
