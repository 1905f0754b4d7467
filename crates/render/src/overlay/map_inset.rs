//! The 2D field map inset: a top view of the field in its plane (heat map
//! with a contour line at every JND level), the fingertip, its target and
//! its trail coloured by the realised-vs-model stiffness error. Drawn at the
//! bottom left of the frame (the colour bar keeps the top right).
//!
//! Pure CPU: overlay triangles in pixels, and the map image ([`raster`]).

use compliance_sim::{FieldGrid, Snapshot};

use crate::colormap::normalise;
use crate::colormap::srgb_hex;
use crate::overlay::builder::Builder;
use crate::scene::device_model::TARGET_COLOUR;
use crate::scene::field_mesh::jnd_level;
use crate::scene::grid::{grid_is_usable, plane_axes};

/// Trail error (fraction of the model) drawn white below, red from [`ERROR_RED`].
const ERROR_WHITE: f32 = 0.05;
/// Trail error drawn red: the just-noticeable difference of stiffness.
const ERROR_RED: f32 = 0.15;
/// Trail dots drawn at most.
const MAX_TRAIL_DOTS: usize = 240;

/// Where the inset's map lies on the frame and which way it is turned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapFrame {
    /// Top-left corner of the map (px).
    pub min: [f32; 2],
    /// Bottom-right corner of the map (px).
    pub max: [f32; 2],
    /// The grid's v axis runs across the map (left to right) and u down
    /// it (as seen from the side the field faces: for an x-y field, y right
    /// and x down, the top view): the longer side is always horizontal.
    pub swapped: bool,
}

impl MapFrame {
    /// The map of `grid` at the bottom left of a `width` x `height` frame,
    /// as large as its box allows at the field's true aspect ratio.
    pub fn of(grid: &FieldGrid, width: u32, height: u32) -> Self {
        let (w, h) = (width as f32, height as f32);
        let margin = (h * 0.03).clamp(6.0, 24.0).round();
        let line = crate::overlay::text::text_size_px(height) * 1.25;
        let (box_w, box_h) = ((0.3 * w).min(0.55 * h), 0.4 * h);
        let left = margin + 1.1 * line;
        let bottom = h - margin - 1.3 * line;
        let f = Self::fit(grid, [left, bottom - box_h], [box_w, box_h]);
        // Bottom-aligned in its box, pixel-aligned.
        let (mw, mh) = (f.max[0] - f.min[0], f.max[1] - f.min[1]);
        Self {
            min: [left.round(), (bottom - mh).round()],
            max: [(left + mw).round(), bottom.round()],
            swapped: f.swapped,
        }
    }

    /// The map of `grid` as large as fits a box of `size` (px) whose top-left
    /// corner is `top_left`, at the field's true aspect ratio, its longer
    /// side horizontal.
    pub fn fit(grid: &FieldGrid, top_left: [f32; 2], size: [f32; 2]) -> Self {
        let span = |r: [f32; 2]| (r[1] - r[0]).abs().max(1e-6);
        let (su, sv) = (span(grid.u_range_m), span(grid.v_range_m));
        let swapped = sv > su;
        let aspect = if swapped { sv / su } else { su / sv };
        let [box_w, box_h] = size.map(|v| v.max(1.0));
        let (mw, mh) = if aspect > box_w / box_h {
            (box_w, box_w / aspect)
        } else {
            (box_h * aspect, box_h)
        };
        Self {
            min: top_left,
            max: [top_left[0] + mw, top_left[1] + mh],
            swapped,
        }
    }

    /// Grid position (`fu`, `fv`), each 0..1 along its range, of pixel `p`
    /// (the inverse of [`Self::to_px`]).
    pub fn grid_at(&self, p: [f32; 2]) -> (f32, f32) {
        let across = (p[0] - self.min[0]) / (self.max[0] - self.min[0]).max(1e-6);
        let up = (self.max[1] - p[1]) / (self.max[1] - self.min[1]).max(1e-6);
        if self.swapped {
            (1.0 - up, across)
        } else {
            (across, up)
        }
    }

    /// Size of the map in whole pixels (at least 1 x 1).
    pub fn size_px(&self) -> (u32, u32) {
        (
            (self.max[0] - self.min[0]).round().max(1.0) as u32,
            (self.max[1] - self.min[1]).round().max(1.0) as u32,
        )
    }

    /// Pixel of the grid position (`fu`, `fv`), each 0..1 along its range.
    pub fn to_px(&self, fu: f32, fv: f32) -> [f32; 2] {
        let (across, up) = if self.swapped {
            (fv, 1.0 - fu)
        } else {
            (fu, fv)
        };
        [
            self.min[0] + (self.max[0] - self.min[0]) * across,
            self.max[1] - (self.max[1] - self.min[1]) * up,
        ]
    }
}

/// Colour (linear rgba) of a trail point whose stiffness error is `error`.
pub fn error_colour(error: f32) -> [f32; 4] {
    let e = error.abs();
    if !e.is_finite() {
        srgb_hex(0x9aa3ad, 0.8)
    } else if e < ERROR_WHITE {
        srgb_hex(0xffffff, 1.0)
    } else if e < ERROR_RED {
        srgb_hex(0xffa126, 1.0)
    } else {
        srgb_hex(0xff3030, 1.0)
    }
}

/// The map image of `grid` in `frame`: sRGB RGBA bytes, row-major, of
/// [`MapFrame::size_px`]: the colour map of the bilinearly interpolated
/// stiffness, darkened along a line one to two pixels wide at every whole
/// JND level (the relief's contour lines). Computed on the CPU once per
/// field and size, so drawing it costs one textured quad.
pub fn raster(grid: &FieldGrid, frame: &MapFrame) -> Vec<u8> {
    let (w, h) = frame.size_px();
    let mut out = vec![0u8; (w * h * 4) as usize];
    if !grid_is_usable(grid) {
        return out;
    }
    let (gu, gv) = ((grid.nu - 1) as f32, (grid.nv - 1) as f32);
    let value = |px: f32, py: f32| -> f32 {
        let (fu, fv) = frame.grid_at([frame.min[0] + px, frame.min[1] + py]);
        let (x, y) = (
            (fu.clamp(0.0, 1.0) * gu).min(gu),
            (fv.clamp(0.0, 1.0) * gv).min(gv),
        );
        let (iu, iv) = (
            (x.floor() as usize).min(grid.nu - 2),
            (y.floor() as usize).min(grid.nv - 2),
        );
        let (a, b) = (x - iu as f32, y - iv as f32);
        let k = |du: usize, dv: usize| grid.values[(iv + dv) * grid.nu + iu + du];
        (1.0 - a) * (1.0 - b) * k(0, 0)
            + a * (1.0 - b) * k(1, 0)
            + (1.0 - a) * b * k(0, 1)
            + a * b * k(1, 1)
    };
    let level = |k: f32| jnd_level(k, grid.min);
    for y in 0..h {
        for x in 0..w {
            let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
            let k = value(cx, cy);
            let l = level(k);
            // Distance (px) to the nearest whole level, from the level's
            // gradient across one pixel.
            let grad = ((level(value(cx + 0.5, cy)) - level(value(cx - 0.5, cy))).powi(2)
                + (level(value(cx, cy + 0.5)) - level(value(cx, cy - 0.5))).powi(2))
            .sqrt();
            let f = l.fract();
            let on_line = l >= 0.5
                && grad > 1e-6
                && (f.min(1.0 - f) / grad) < 0.7
                && l <= level(grid.max) + 0.5;
            let c = crate::colormap::viridis_u8(normalise(k, grid.min, grid.max));
            let c = if on_line {
                c.map(|v| (v as f32 * 0.25) as u8)
            } else {
                c
            };
            let i = ((y * w + x) * 4) as usize;
            out[i..i + 4].copy_from_slice(&[c[0], c[1], c[2], 255]);
        }
    }
    out
}

/// A key that changes whenever [`raster`] of `grid` in `frame` would.
pub fn raster_key(grid: &FieldGrid, frame: &MapFrame) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for v in grid
        .values
        .iter()
        .chain(&grid.u_range_m)
        .chain(&grid.v_range_m)
        .chain(&[grid.min, grid.max])
        .chain(&frame.min)
        .chain(&frame.max)
    {
        v.to_bits().hash(&mut h);
    }
    (grid.nu, grid.nv, frame.swapped).hash(&mut h);
    h.finish()
}

/// Adds the inset for `s` to `b` on a `width` x `height` frame.
pub fn build(b: &mut Builder<'_>, s: &Snapshot, width: u32, height: u32) {
    let g = &s.field;
    if !grid_is_usable(g) {
        return;
    }
    let frame = MapFrame::of(g, width, height);
    let (min, max) = (frame.min, frame.max);
    let side = (max[0] - min[0]).min(max[1] - min[1]);
    let line = b.atlas.line_height_px.ceil();
    let pad = (line * 0.35).round();
    let white = srgb_hex(0xf2f4f7, 1.0);
    let grey = srgb_hex(0xaab2bd, 1.0);
    let (ua, va, _) = plane_axes(g.plane);
    let axis_name = |i: usize| ["x", "y", "z"][i];
    let (across, up) = if frame.swapped { (va, ua) } else { (ua, va) };
    let half_mm = |r: [f32; 2]| 0.5 * (r[1] - r[0]).abs() * 1e3;
    let (h_across, h_up) = if frame.swapped {
        (half_mm(g.v_range_m), half_mm(g.u_range_m))
    } else {
        (half_mm(g.u_range_m), half_mm(g.v_range_m))
    };
    let title = format!(
        "map: {} \u{b1}{h_across:.0} mm, {} \u{b1}{h_up:.0} mm",
        axis_name(across),
        axis_name(up)
    );
    let title_w = b.atlas.measure(&title);
    b.rect(
        [min[0] - pad - 0.9 * line, min[1] - line - pad],
        [
            (max[0] + pad).max(min[0] + title_w + pad),
            max[1] + 1.2 * line + pad,
        ],
        // Opaque: an inset, whatever lies behind it.
        [0.05, 0.06, 0.08, 1.0],
    );
    b.text(&title, [min[0], min[1] - line], white);
    // Grid coordinates (fractional samples) to pixels.
    let (gu, gv) = ((g.nu - 1) as f32, (g.nv - 1) as f32);
    let to_px = |p: [f32; 2]| frame.to_px(p[0] / gu, p[1] / gv);
    // Heat map and contours: one quad of the cached map image
    // ([`raster`], uploaded by the renderer when the field or size changes).
    b.quad(
        min,
        max,
        [0.0, 0.0],
        [1.0, 1.0],
        [1.0; 4],
        crate::pipelines::overlay::QuadMode::Image,
    );
    // Hand coordinates (m) to pixels.
    let span = |r: [f32; 2]| {
        if (r[1] - r[0]).abs() > 0.0 {
            r[1] - r[0]
        } else {
            1.0
        }
    };
    let hand_px = |p: [f32; 3]| -> Option<[f32; 2]> {
        let fu = (p[ua] - g.u_range_m[0]) / span(g.u_range_m);
        let fv = (p[va] - g.v_range_m[0]) / span(g.v_range_m);
        let inside = (-0.02..=1.02).contains(&fu) && (-0.02..=1.02).contains(&fv);
        (fu.is_finite() && fv.is_finite() && inside).then(|| to_px([fu * gu, fv * gv]))
    };
    let hand = |w: [f32; 3]| s.world_to_hand(w);
    // Trail, coloured by the stiffness error.
    let n = s.trail_world_m.len();
    let stride = n.div_ceil(MAX_TRAIL_DOTS).max(1);
    let dot = (side / 90.0).clamp(1.5, 4.0);
    for i in (0..n).step_by(stride) {
        let Some(p) = hand_px(hand(s.trail_world_m[i])) else {
            continue;
        };
        let err = s.trail_stiffness_error.get(i).copied().unwrap_or(f32::NAN);
        b.rect(
            [p[0] - dot, p[1] - dot],
            [p[0] + dot, p[1] + dot],
            error_colour(err),
        );
    }
    // Target: a magenta ring (four bars); fingertip: a white dot with a dark rim.
    if let Some(t) = s.target_world_m.and_then(|t| hand_px(hand(t))) {
        let (r, w) = (2.6 * dot, 1.2 * dot);
        let m = srgb_hex(TARGET_COLOUR, 1.0);
        b.rect([t[0] - r, t[1] - r], [t[0] + r, t[1] - r + w], m);
        b.rect([t[0] - r, t[1] + r - w], [t[0] + r, t[1] + r], m);
        b.rect([t[0] - r, t[1] - r], [t[0] - r + w, t[1] + r], m);
        b.rect([t[0] + r - w, t[1] - r], [t[0] + r, t[1] + r], m);
    }
    if let Some(f) = hand_px(hand(s.fingertip_world_m)) {
        let r = 2.4 * dot;
        b.rect(
            [f[0] - r - 1.5, f[1] - r - 1.5],
            [f[0] + r + 1.5, f[1] + r + 1.5],
            srgb_hex(0x000000, 1.0),
        );
        b.rect([f[0] - r, f[1] - r], [f[0] + r, f[1] + r], white);
    }
    // Frame, axis names and extent.
    let edge = srgb_hex(0xdfe3e8, 0.9);
    b.line([min[0], min[1]], [max[0], min[1]], 1.0, edge);
    b.line([max[0], min[1]], [max[0], max[1]], 1.0, edge);
    b.line([max[0], max[1]], [min[0], max[1]], 1.0, edge);
    b.line([min[0], max[1]], [min[0], min[1]], 1.0, edge);
    // The second axis' name at the end it grows towards.
    let up_label_y = if frame.swapped { max[1] - line } else { min[1] };
    b.text(axis_name(up), [min[0] - 0.8 * line, up_label_y], grey);
    b.text_right(axis_name(across), max[0], max[1] + 0.1 * line, grey);
    // Legend of the trail's colours, under the map on the left.
    let mut x = min[0];
    let y = max[1] + 0.1 * line;
    for (label, err) in [("<5%", 0.0), ("<15%", 0.1), ("more", 1.0)] {
        let sq = 0.45 * line;
        b.rect(
            [x, y + 0.5 * line - 0.5 * sq],
            [x + sq, y + 0.5 * line + 0.5 * sq],
            error_colour(err),
        );
        x += sq + 3.0;
        x += b.text(label, [x, y], grey) + 0.4 * line;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use compliance_sim::{Scenario, Simulation};

    #[test]
    fn fig7_map_contours_lie_at_the_colour_bars_jnd_levels() {
        let mut sim = Simulation::new(Scenario::load("fig7").expect("fig7"));
        sim.run_until(1.0);
        let g = sim.snapshot().field;
        // A map large enough to resolve the rings: 1200 px across y's 30.4 mm.
        let frame = MapFrame::fit(&g, [0.0, 0.0], [1200.0, 1200.0]);
        let (w, h) = frame.size_px();
        let img = raster(&g, &frame);
        // Walk the row through the peak (x = 0) from the centre to the
        // right (+y): Eq. 6 is K = 0.5 * 1.15^k at r_k^2 = -10 ln(0.5
        // (1.15^k - 1)) mm^2 for the 7 JND steps k = 1..7.
        let row = h / 2;
        let mm_per_px = (g.v_range_m[1] - g.v_range_m[0]) * 1e3 / w as f32;
        let dark = |x: u32| {
            let i = ((row * w + x) * 4) as usize;
            img[i..i + 3].iter().all(|c| *c < 70)
        };
        let mut found: Vec<f32> = Vec::new();
        let mut run: Option<u32> = None;
        for x in w / 2..w {
            match (dark(x), run) {
                (true, None) => run = Some(x),
                (false, Some(x0)) => {
                    found.push(((x0 + x - 1) as f32 / 2.0 + 0.5 - w as f32 / 2.0) * mm_per_px);
                    run = None;
                }
                _ => {}
            }
        }
        let expected: Vec<f32> = (1..=7)
            .rev()
            .map(|k| (-10.0 * (0.5 * (1.15f32.powi(k) - 1.0)).ln()).sqrt())
            .collect();
        assert_eq!(
            found.len(),
            7,
            "lines at {found:?} mm, expected {expected:?}"
        );
        for (f, e) in found.iter().zip(&expected) {
            // Bilinear interpolation between 0.48 mm grid samples and the
            // line's own width: within 0.1 mm.
            assert!(
                (f - e).abs() < 0.1,
                "a line at {f:.3} mm, expected {e:.3} mm"
            );
        }
    }

    #[test]
    fn the_inset_stays_inside_its_corner_and_shows_the_fingertip() {
        let mut sim = Simulation::new(Scenario::load("fig8").expect("fig8"));
        sim.run_until(12.0);
        let s = sim.snapshot();
        let atlas = crate::overlay::text::GlyphAtlas::new(crate::overlay::text::text_size_px(720))
            .expect("font");
        let mut b = Builder {
            atlas: &atlas,
            out: Vec::new(),
        };
        build(&mut b, &s, 1280, 720);
        let frame = MapFrame::of(&s.field, 1280, 720);
        let (min, max) = (frame.min, frame.max);
        // Bottom left, clear of the colour bar's box (right quarter, top 62 %).
        assert!(
            max[0] < 0.4 * 1280.0 && min[1] > 0.5 * 720.0,
            "{min:?} {max:?}"
        );
        assert!(min[0] > 0.0 && max[1] < 720.0);
        // fig8's map spans y +/-15.2 mm across and z +/-7 mm up, to scale.
        assert!(!frame.swapped);
        let aspect = (max[0] - min[0]) / (max[1] - min[1]);
        assert!((aspect - 15.2 / 7.0).abs() < 0.05, "{aspect}");
        for v in &b.out {
            assert!(v.pos_px[0] >= 0.0 && v.pos_px[0] <= 0.75 * 1280.0, "{v:?}");
            assert!(
                v.pos_px[1] >= min[1] - 80.0 && v.pos_px[1] <= 720.0,
                "{v:?}"
            );
        }
        // The heat map is one quad of the map image, over the map.
        let image: Vec<_> = b
            .out
            .iter()
            .filter(|v| v.mode == crate::pipelines::overlay::QuadMode::Image as u32 as f32)
            .collect();
        assert_eq!(image.len(), 6);
        assert!(
            image
                .iter()
                .all(|v| v.pos_px[0] == min[0] || v.pos_px[0] == max[0])
        );
        // The image: the peak of Eq. 7 (y = 0, z = -10 mm: the grid's
        // centre) in the top colour, the corners in the bottom one, and
        // dark contour pixels between.
        let (w, h) = frame.size_px();
        let img = raster(&s.field, &frame);
        assert_eq!(img.len(), (w * h * 4) as usize);
        let px = |x: u32, y: u32| {
            let i = ((y * w + x) * 4) as usize;
            [img[i], img[i + 1], img[i + 2]]
        };
        let top = crate::colormap::top_colour_u8();
        let centre = px(w / 2, h / 2);
        let near = |a: [u8; 3], b: [u8; 3]| (0..3).all(|k| a[k].abs_diff(b[k]) <= 12);
        assert!(near(centre, top), "{centre:?} vs {top:?}");
        assert!(near(px(0, 0), crate::colormap::viridis_u8(0.0)));
        let dark = (0..w)
            .filter(|x| px(*x, h / 2).iter().all(|c| *c < 70))
            .count();
        // 9 levels above 0.5 N/mm on either side of the peak, 1-2 px each.
        assert!(
            (18..=60).contains(&dark),
            "{dark} dark pixels along the centre row"
        );
        assert_eq!(error_colour(0.01), srgb_hex(0xffffff, 1.0));
        assert_eq!(error_colour(-0.2), srgb_hex(0xff3030, 1.0));
        assert_ne!(error_colour(0.1), error_colour(0.2));
    }
}
