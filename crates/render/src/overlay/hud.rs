//! The 2D heads-up display over the 3D view: colour bar with value labels,
//! a status block (time, forces, stiffness) and active faults in red.
//!
//! Pure CPU: builds [`OverlayVertex`] triangles in pixels for one frame.

use compliance_sim::{Axis, FieldGrid, Snapshot};

use crate::colormap::srgb_hex;
use crate::overlay::builder::Builder;
use crate::overlay::text::GlyphAtlas;
use crate::pipelines::overlay::OverlayVertex;
use crate::scene::device_model::{FORCE_EST_COLOUR, FORCE_TRUE_COLOUR};

// Also at its path from before it moved to `text`.
pub use crate::overlay::text::text_size_px;

/// Unit of a stiffness on `axis`.
pub fn unit(axis: Axis) -> &'static str {
    if axis.is_translation() {
        "N/mm"
    } else {
        "N m/rad"
    }
}

/// Colour bar title, e.g. "K_z [N/mm]".
pub fn bar_title(axis: Axis) -> String {
    format!("K_{} [{}]", axis.name(), unit(axis))
}

/// A value with as many decimals as its range needs.
pub fn format_value(v: f32, span: f32) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    let decimals = if span >= 100.0 {
        0
    } else if span >= 10.0 {
        1
    } else if span >= 0.1 {
        2
    } else {
        3
    };
    format!("{v:.decimals$}")
}

fn vector(f: [f32; 3]) -> String {
    let c = |v: f32| {
        if v.is_finite() {
            format!("{:.2}", if v.abs() < 0.005 { 0.0 } else { v })
        } else {
            "-".into()
        }
    };
    format!("({}, {}, {})", c(f[0]), c(f[1]), c(f[2]))
}

fn torque(t: [f32; 3]) -> String {
    let c = |v: f32| {
        if v.is_finite() {
            format!("{:.3}", if v.abs() < 0.0005 { 0.0 } else { v })
        } else {
            "-".into()
        }
    };
    format!("({}, {}, {})", c(t[0]), c(t[1]), c(t[2]))
}

/// The lines of the status block with their sRGB colours: time and model
/// stiffness, then the true and estimated force with the realised stiffness,
/// then (where the fingertip twists or a rotation is displayed) the true and
/// estimated torque.
pub fn status_lines(s: &Snapshot) -> Vec<(String, u32)> {
    let axis = s.field.axis;
    let k = |v: f32| {
        if v.is_finite() {
            format!("{v:.2}")
        } else {
            "-".into()
        }
    };
    let mut lines = vec![
        (
            format!(
                "t = {:.2} s    K_{} model {} {}",
                s.time_s,
                axis.name(),
                k(s.stiffness_model),
                unit(axis)
            ),
            0xf2f4f7,
        ),
        (
            format!(
                "F true {} N    K {}",
                vector(s.force_true_n),
                k(s.stiffness_realized_true)
            ),
            FORCE_TRUE_COLOUR,
        ),
        (
            format!(
                "F est  {} N    K {}",
                vector(s.force_est_n),
                k(s.stiffness_realized_est)
            ),
            FORCE_EST_COLOUR,
        ),
    ];
    let twisted = s.torque_true_n_m.iter().any(|t| t.abs() > 1e-6);
    if twisted || !axis.is_translation() {
        lines.push((
            format!("T true {} N m", torque(s.torque_true_n_m)),
            FORCE_TRUE_COLOUR,
        ));
        lines.push((
            format!("T est  {} N m", torque(s.torque_est_n_m)),
            FORCE_EST_COLOUR,
        ));
    }
    lines
}

/// Where the status block (time, forces, stiffness) lies on a frame
/// `height_px` tall: its panel's top-left and bottom-right corners (px).
pub fn status_box_rect(s: &Snapshot, atlas: &GlyphAtlas, height_px: u32) -> ([f32; 2], [f32; 2]) {
    let h = height_px as f32;
    let line = atlas.line_height_px.ceil();
    let margin = (h * 0.03).clamp(6.0, 24.0).round();
    let pad = (line * 0.35).round();
    let lines = status_lines(s);
    let widest = lines
        .iter()
        .map(|(t, _)| atlas.measure(t))
        .fold(0.0, f32::max);
    (
        [margin, margin],
        [
            margin + widest + 2.0 * pad,
            margin + lines.len() as f32 * line + 2.0 * pad,
        ],
    )
}

/// What the HUD shows besides the colour bar and the faults.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HudParts {
    /// The status block (time, forces, stiffness; top left).
    pub status_box: bool,
    /// The 2D field map inset (bottom left, [`crate::overlay::map_inset`]).
    pub map_inset: bool,
}

impl Default for HudParts {
    fn default() -> Self {
        Self {
            status_box: true,
            map_inset: true,
        }
    }
}

/// All overlay triangles for `snapshot` on a `width` x `height` image: the
/// status block, the colour bar, the map inset and the faults, in that
/// order.
pub fn build(
    s: &Snapshot,
    atlas: &GlyphAtlas,
    width: u32,
    height: u32,
    parts: HudParts,
) -> Vec<OverlayVertex> {
    let mut b = Builder {
        atlas,
        out: Vec::with_capacity(4096),
    };
    let style = Style::of(atlas, width, height);
    if parts.status_box {
        status_block(&mut b, s, &style, height);
    }
    colour_bar(&mut b, s, &style);
    if parts.map_inset {
        crate::overlay::map_inset::build(&mut b, s, width, height);
    }
    faults(&mut b, s, &style, parts.map_inset, width, height);
    b.out
}

/// The measures and colours the blocks of the HUD share.
struct Style {
    /// Frame width (px).
    w: f32,
    /// Frame height (px).
    h: f32,
    /// Line height (whole px).
    line: f32,
    /// Gap between the blocks and the frame's edges (px).
    margin: f32,
    /// Padding inside a panel (px).
    pad: f32,
    /// A panel behind a block (linear rgba).
    panel: [f32; 4],
    /// Text and marks.
    white: [f32; 4],
    /// Captions.
    grey: [f32; 4],
}

impl Style {
    /// The style of a `width` x `height` frame whose text is laid out with `atlas`.
    fn of(atlas: &GlyphAtlas, width: u32, height: u32) -> Self {
        let (w, h) = (width as f32, height as f32);
        let line = atlas.line_height_px.ceil();
        let margin = (h * 0.03).clamp(6.0, 24.0).round();
        let pad = (line * 0.35).round();
        Self {
            w,
            h,
            line,
            margin,
            pad,
            panel: [0.05, 0.06, 0.08, 0.55],
            white: srgb_hex(0xf2f4f7, 1.0),
            grey: srgb_hex(0xaab2bd, 1.0),
        }
    }
}

/// The status block, top left: [`status_lines`] on a panel.
fn status_block(b: &mut Builder<'_>, s: &Snapshot, st: &Style, height: u32) {
    let lines = status_lines(s);
    let (min, max) = status_box_rect(s, b.atlas, height);
    b.rect(min, max, st.panel);
    for (i, (text, hex)) in lines.iter().enumerate() {
        b.text(
            text,
            [st.margin + st.pad, st.margin + st.pad + i as f32 * st.line],
            srgb_hex(*hex, 1.0),
        );
    }
}

/// Where the colour bar lies (px).
struct Bar {
    left: f32,
    right: f32,
    top: f32,
    bottom: f32,
    /// Length of a value label's tick.
    tick: f32,
}

/// The colour bar, right edge, on its panel: the title, the bar with its
/// value labels, JND ticks and the marker of the stiffness under the
/// fingertip ([`bar_scale`], [`jnd_ticks`], [`stiffness_marker`]; left out
/// on a frame too short for the bar), then the plane's and the relief's
/// captions.
fn colour_bar(b: &mut Builder<'_>, s: &Snapshot, st: &Style) {
    let g = &s.field;
    let title = bar_title(g.axis);
    let span = g.max - g.min;
    // A uniform field has one value: one label, at the bar's middle, and
    // one colour instead of the gradient.
    let uniform = crate::colormap::is_uniform(g.min, g.max);
    let labels = value_labels(g, span, uniform);
    let label_w = labels
        .iter()
        .map(|(_, l)| b.atlas.measure(l))
        .fold(0.0, f32::max);
    let bar_w = (st.line * 0.8).round();
    let bar_right = st.w - st.margin - st.pad;
    let bar_left = bar_right - bar_w;
    let tick = (st.line * 0.3).round();
    let bar_top = st.margin + st.pad + 1.6 * st.line;
    // The bar's panel (with its two caption lines) ends above 62 % of the
    // height; the map inset lies below on the left.
    let bar_bottom = (bar_top + st.h * 0.33).min(st.h - st.margin - 3.0 * st.line);
    let jnd = jnd_levels(g);
    let caption = bar_caption(g, uniform, jnd.len());
    let relief_caption = crate::scene::relief::Relief::of(g).caption();
    let panel_left = (bar_left - tick - 4.0 - label_w - st.pad)
        .min(bar_right - b.atlas.measure(&title))
        .min(bar_right - b.atlas.measure(&caption))
        .min(bar_right - b.atlas.measure(&relief_caption))
        - st.pad;
    b.rect(
        [panel_left, st.margin],
        [
            st.w - st.margin,
            bar_bottom + 0.5 * st.line + 2.0 * st.line + st.pad,
        ],
        st.panel,
    );
    b.text_right(&title, bar_right, st.margin + st.pad, st.white);
    if bar_bottom > bar_top + 4.0 {
        let bar = Bar {
            left: bar_left,
            right: bar_right,
            top: bar_top,
            bottom: bar_bottom,
            tick,
        };
        bar_scale(b, &bar, uniform, &labels, st);
        jnd_ticks(b, &bar, g, &jnd, st);
        stiffness_marker(b, &bar, s, st);
    }
    b.text_right(&caption, bar_right, bar_bottom + 0.5 * st.line, st.grey);
    b.text_right(
        &relief_caption,
        bar_right,
        bar_bottom + 1.5 * st.line,
        st.grey,
    );
}

/// The colour bar's value labels: where each lies down the bar (0 top, 1
/// bottom) and its text. Maximum, middle and minimum; a uniform field's one
/// value in the middle.
fn value_labels(g: &FieldGrid, span: f32, uniform: bool) -> Vec<(f32, String)> {
    if uniform {
        vec![(0.5, format_value(g.max, span))]
    } else {
        [g.max, 0.5 * (g.min + g.max), g.min]
            .iter()
            .enumerate()
            .map(|(i, v)| (i as f32 * 0.5, format_value(*v, span)))
            .collect()
    }
}

/// The field's just-noticeable stiffness levels (15 % Weber fraction) from
/// its minimum to its maximum, one per distinguishable level; none for a
/// field without a positive range.
fn jnd_levels(g: &FieldGrid) -> Vec<f32> {
    let weber = compliance_sim::world::perception::STIFFNESS_WEBER_FRACTION as f32;
    if g.min > 0.0 && g.max > g.min {
        compliance_sim::world::perception::jnd_levels(g.min as f64, g.max as f64, weber as f64)
            .into_iter()
            .map(|v| v as f32)
            .collect()
    } else {
        Vec::new()
    }
}

/// The caption under the colour bar: the field's plane, and whether it is
/// uniform or how many JND levels it spans.
fn bar_caption(g: &FieldGrid, uniform: bool, jnd_levels: usize) -> String {
    if uniform {
        format!("plane {}, uniform", g.plane.name())
    } else if jnd_levels > 1 {
        format!("plane {}, {} JND levels", g.plane.name(), jnd_levels)
    } else {
        format!("plane {}", g.plane.name())
    }
}

/// The bar itself: its frame, the colour map upright (one colour for a
/// uniform field), and the value labels with their ticks on its left.
fn bar_scale(b: &mut Builder<'_>, bar: &Bar, uniform: bool, labels: &[(f32, String)], st: &Style) {
    b.rect(
        [bar.left - 1.0, bar.top - 1.0],
        [bar.right + 1.0, bar.bottom + 1.0],
        srgb_hex(0xdfe3e8, 0.9),
    );
    if uniform {
        b.colour_swatch([bar.left, bar.top], [bar.right, bar.bottom], 0.5);
    } else {
        b.colour_bar([bar.left, bar.top], [bar.right, bar.bottom]);
    }
    for (at, label) in labels {
        let y = bar.top + (bar.bottom - bar.top) * at;
        b.rect(
            [bar.left - bar.tick, y.round() - 1.0],
            [bar.left, y.round() + 1.0],
            st.white,
        );
        b.text_right(
            label,
            bar.left - bar.tick - 4.0,
            (y - 0.5 * st.line).round(),
            st.white,
        );
    }
}

/// One short tick per JND level (`jnd`, from [`jnd_levels`]) on the bar's
/// right edge.
fn jnd_ticks(b: &mut Builder<'_>, bar: &Bar, g: &FieldGrid, jnd: &[f32], st: &Style) {
    for level in jnd {
        let t = crate::colormap::normalise(*level, g.min, g.max);
        let y = (bar.bottom - (bar.bottom - bar.top) * t).round();
        b.rect(
            [bar.right + 1.0, y - 0.5],
            [bar.right + 1.0 + 0.6 * bar.tick, y + 0.5],
            st.white,
        );
    }
}

/// Where the stiffness under the fingertip lies on the bar: a white line
/// with a dark rim across it (nothing when the stiffness is not finite).
fn stiffness_marker(b: &mut Builder<'_>, bar: &Bar, s: &Snapshot, st: &Style) {
    let g = &s.field;
    let t = crate::colormap::normalise(s.stiffness_model, g.min, g.max);
    if s.stiffness_model.is_finite() {
        let y = (bar.bottom - (bar.bottom - bar.top) * t).round();
        b.rect(
            [bar.left - 3.0, y - 1.5],
            [bar.right + 3.0, y + 1.5],
            srgb_hex(0x111111, 0.9),
        );
        b.rect(
            [bar.left - 2.0, y - 0.5],
            [bar.right + 2.0, y + 0.5],
            st.white,
        );
    }
}

/// The active faults in red, bottom left: right of the map inset when it
/// is shown (`map_inset`) and the field can be drawn.
fn faults(b: &mut Builder<'_>, s: &Snapshot, st: &Style, map_inset: bool, width: u32, height: u32) {
    if s.faults.is_empty() {
        return;
    }
    let g = &s.field;
    let texts: Vec<String> = s.faults.iter().map(|f| format!("! {f}")).collect();
    let widest = texts.iter().map(|t| b.atlas.measure(t)).fold(0.0, f32::max);
    let top = st.h - st.margin - texts.len() as f32 * st.line - 2.0 * st.pad;
    let left = if map_inset && crate::scene::grid::grid_is_usable(g) {
        crate::overlay::map_inset::MapFrame::of(g, width, height).max[0] + 2.0 * st.pad + st.margin
    } else {
        st.margin
    };
    b.rect(
        [left, top],
        [left + widest + 2.0 * st.pad, st.h - st.margin],
        [0.25, 0.0, 0.0, 0.6],
    );
    for (i, text) in texts.iter().enumerate() {
        b.text(
            text,
            [left + st.pad, top + st.pad + i as f32 * st.line],
            srgb_hex(0xff4a4a, 1.0),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipelines::overlay::{QuadMode, batched, check_same_picture, runs};

    #[test]
    fn titles_and_numbers() {
        assert_eq!(bar_title(Axis::Z), "K_z [N/mm]");
        assert_eq!(bar_title(Axis::Phi), "K_phi [N m/rad]");
        assert_eq!(format_value(1.5, 1.0), "1.50");
        assert_eq!(format_value(50.0, 200.0), "50");
        assert_eq!(format_value(f32::NAN, 1.0), "-");
        assert_eq!(vector([0.001, -2.0, f32::NAN]), "(0.00, -2.00, -)");
    }

    #[test]
    fn overlay_stays_on_screen_and_lists_faults() {
        let mut sim =
            compliance_sim::Simulation::new(compliance_sim::Scenario::load("fig7").expect("fig7"));
        sim.run_until(1.0);
        let mut s = sim.snapshot();
        let atlas = GlyphAtlas::new(text_size_px(360)).expect("font");
        let plain = build(&s, &atlas, 640, 360, HudParts::default());
        assert_eq!(plain.len() % 6, 0);
        for v in &plain {
            assert!(
                v.pos_px[0] >= 0.0
                    && v.pos_px[0] <= 640.0
                    && v.pos_px[1] >= 0.0
                    && v.pos_px[1] <= 360.0,
                "{v:?}"
            );
        }
        assert!(
            plain
                .iter()
                .any(|v| v.mode == crate::pipelines::overlay::QuadMode::ColourMap as u32 as f32)
        );
        s.faults.push(compliance_sim::Fault::SupplyLow);
        let with_fault = build(&s, &atlas, 640, 360, HudParts::default());
        assert!(with_fault.len() > plain.len() + 6 * 10, "fault text added");
        // Without the status block: the colour bar and the faults stay, and
        // nothing is drawn in the block's corner.
        let no_status = build(
            &s,
            &atlas,
            640,
            360,
            HudParts {
                status_box: false,
                map_inset: true,
            },
        );
        assert!(
            no_status.len() + 6 * 40 < with_fault.len(),
            "status text left out"
        );
        assert!(
            no_status
                .iter()
                .any(|v| v.mode == crate::pipelines::overlay::QuadMode::ColourMap as u32 as f32)
        );
        let margin = (360.0_f32 * 0.03).clamp(6.0, 24.0).round();
        assert!(
            !no_status
                .iter()
                .any(|v| v.pos_px[0] < 200.0 && v.pos_px[1] < margin + 4.0 * atlas.line_height_px),
            "something drawn where the status block was"
        );
    }

    #[test]
    fn hud_draws_in_six_runs_where_its_blocks_lie_apart() {
        let mut sim =
            compliance_sim::Simulation::new(compliance_sim::Scenario::load("fig7").expect("fig7"));
        sim.run_until(20.0);
        let mut s = sim.snapshot();
        s.faults = vec![
            compliance_sim::Fault::SupplyLow,
            compliance_sim::Fault::ValveSaturated { leg: 3 },
        ];
        for (w, h) in [
            (320, 200),
            (640, 360),
            (739, 494),
            (1280, 720),
            (1920, 1080),
        ] {
            let atlas = GlyphAtlas::new(text_size_px(h)).expect("font");
            let v = build(&s, &atlas, w, h, HudParts::default());
            let (ordered, ranges) = batched(&v);
            check_same_picture(&v, &ordered, &ranges);
            assert!(runs(&v).len() >= 14, "{}", runs(&v).len());
            let modes: Vec<QuadMode> = ranges.iter().map(|(m, _)| *m).collect();
            use QuadMode::*;
            // Panels, frames, ticks and the inset's dots in one solid run,
            // all text in one, the colour bar, its marker; the map image
            // after its panel and before the dots and marks on it.
            assert_eq!(
                modes.iter().filter(|m| **m == Image).count(),
                1,
                "{w}x{h}: {modes:?}"
            );
            if w >= 640 {
                assert!(modes.len() <= 6, "{w}x{h}: {modes:?}");
            } else {
                // So narrow that the status block runs into the colour
                // bar's panel: text over both.
                assert!(modes.len() <= 8, "{w}x{h}: {modes:?}");
            }
            eprintln!("{w}x{h}: {modes:?}");
        }
    }
}
