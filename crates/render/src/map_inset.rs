//! The 2D field map inset: a top view of the field in its plane (heat map
//! with a contour line at every JND level), the fingertip, its target and
//! its trail coloured by the realised-vs-model stiffness error. Drawn at the
//! bottom right of the frame, under the colour bar.
//!
//! Pure CPU: overlay triangles in pixels.

use compliance_sim::{FieldGrid, Snapshot};

use crate::colormap::normalise;
use crate::device_model::TARGET_COLOUR;
use crate::field_mesh::{grid_is_usable, jnd_level};
use crate::overlay_builder::Builder;
use crate::pipelines::srgb_hex;
use crate::relief::plane_axes;

/// Heat-map cells per side at most (the grid is sampled down to this).
const MAX_CELLS: usize = 32;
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
        let line = crate::hud::text_size_px(height) * 1.25;
        let (box_w, box_h) = ((0.27 * w).min(0.5 * h), 0.36 * h);
        let span = |r: [f32; 2]| (r[1] - r[0]).abs().max(1e-6);
        let (su, sv) = (span(grid.u_range_m), span(grid.v_range_m));
        let swapped = sv > su;
        let aspect = if swapped { sv / su } else { su / sv };
        let (mw, mh) = if aspect > box_w / box_h {
            (box_w, box_w / aspect)
        } else {
            (box_h * aspect, box_h)
        };
        let left = margin + 1.1 * line;
        let bottom = h - margin - 1.3 * line;
        Self {
            min: [left.round(), (bottom - mh).round()],
            max: [(left + mw).round(), bottom.round()],
            swapped,
        }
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

/// Contour segments (grid coordinates, fractional samples) of `grid` at
/// every whole JND level, by marching squares over its cells.
pub fn contour_segments(grid: &FieldGrid) -> Vec<([f32; 2], [f32; 2])> {
    let mut out = Vec::new();
    if !grid_is_usable(grid) {
        return out;
    }
    let level = |iu: usize, iv: usize| jnd_level(grid.values[iv * grid.nu + iu], grid.min);
    let top = jnd_level(grid.max, grid.min).floor() as i32;
    for iv in 0..grid.nv - 1 {
        for iu in 0..grid.nu - 1 {
            // Corners counter-clockwise: (0,0) (1,0) (1,1) (0,1).
            let c = [
                ([iu as f32, iv as f32], level(iu, iv)),
                ([iu as f32 + 1.0, iv as f32], level(iu + 1, iv)),
                ([iu as f32 + 1.0, iv as f32 + 1.0], level(iu + 1, iv + 1)),
                ([iu as f32, iv as f32 + 1.0], level(iu, iv + 1)),
            ];
            let (lo, hi) = c
                .iter()
                .fold((f32::MAX, f32::MIN), |(lo, hi), (_, l)| (lo.min(*l), hi.max(*l)));
            for k in (lo.ceil() as i32).max(1)..=(hi.floor() as i32).min(top) {
                let k = k as f32;
                // Crossings of level k on the four edges.
                let mut pts: Vec<[f32; 2]> = Vec::with_capacity(4);
                for e in 0..4 {
                    let ((pa, la), (pb, lb)) = (c[e], c[(e + 1) % 4]);
                    if (la < k) != (lb < k) {
                        let f = (k - la) / (lb - la);
                        pts.push([pa[0] + f * (pb[0] - pa[0]), pa[1] + f * (pb[1] - pa[1])]);
                    }
                }
                match pts.len() {
                    2 => out.push((pts[0], pts[1])),
                    // A saddle: pair the crossings in edge order.
                    4 => {
                        out.push((pts[0], pts[1]));
                        out.push((pts[2], pts[3]));
                    }
                    _ => {}
                }
            }
        }
    }
    out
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
    // Heat map.
    let step = (g.nu.max(g.nv) - 1).div_ceil(MAX_CELLS).max(1);
    let ticks = |n: usize| {
        let mut v: Vec<usize> = (0..n).step_by(step).collect();
        if *v.last().unwrap_or(&0) != n - 1 {
            v.push(n - 1);
        }
        v
    };
    let (us, vs) = (ticks(g.nu), ticks(g.nv));
    let t = |iu: usize, iv: usize| normalise(g.values[iv * g.nu + iu], g.min, g.max);
    for w in vs.windows(2) {
        for c in us.windows(2) {
            let (u0, u1, v0, v1) = (c[0], c[1], w[0], w[1]);
            let p = |iu: usize, iv: usize| to_px([iu as f32, iv as f32]);
            b.colour_map_triangle(
                [p(u0, v0), p(u1, v0), p(u1, v1)],
                [t(u0, v0), t(u1, v0), t(u1, v1)],
            );
            b.colour_map_triangle(
                [p(u0, v0), p(u1, v1), p(u0, v1)],
                [t(u0, v0), t(u1, v1), t(u0, v1)],
            );
        }
    }
    // JND contours.
    let contour = srgb_hex(0x101216, 0.85);
    for (a, c) in contour_segments(g) {
        b.line(to_px(a), to_px(c), 1.4, contour);
    }
    // Hand coordinates (m) to pixels.
    let span = |r: [f32; 2]| if (r[1] - r[0]).abs() > 0.0 { r[1] - r[0] } else { 1.0 };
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
        b.rect([f[0] - r - 1.5, f[1] - r - 1.5], [f[0] + r + 1.5, f[1] + r + 1.5], srgb_hex(0x000000, 1.0));
        b.rect([f[0] - r, f[1] - r], [f[0] + r, f[1] + r], white);
    }
    // Frame, axis names and extent.
    let edge = srgb_hex(0xdfe3e8, 0.9);
    b.line([min[0], min[1]], [max[0], min[1]], 1.0, edge);
    b.line([max[0], min[1]], [max[0], max[1]], 1.0, edge);
    b.line([max[0], max[1]], [min[0], max[1]], 1.0, edge);
    b.line([min[0], max[1]], [min[0], min[1]], 1.0, edge);
    // The second axis' name at the end it grows towards.
    let up_label_y = if frame.swapped {
        max[1] - line
    } else {
        min[1]
    };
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
    fn fig7_contours_are_the_colour_bars_jnd_levels() {
        let mut sim = Simulation::new(Scenario::load("fig7").expect("fig7"));
        sim.run_until(1.0);
        let g = sim.snapshot().field;
        let segs = contour_segments(&g);
        assert!(!segs.is_empty());
        // Eq. 6 is radially symmetric around the origin: every contour
        // point lies where K = 0.5 * 1.15^k for a whole k, i.e. at the
        // radius r^2 = -10 ln((0.5 * 1.15^k - 0.5) / 1.0) mm^2.
        let to_mm = |p: [f32; 2]| {
            let u = g.u_range_m[0] + (g.u_range_m[1] - g.u_range_m[0]) * p[0] / (g.nu - 1) as f32;
            let v = g.v_range_m[0] + (g.v_range_m[1] - g.v_range_m[0]) * p[1] / (g.nv - 1) as f32;
            (u * 1e3, v * 1e3)
        };
        let radii: Vec<f32> = (1..=7)
            .map(|k| {
                let kk = 0.5 * 1.15f32.powi(k);
                (-10.0 * ((kk - 0.5) / 1.0).ln()).sqrt()
            })
            .collect();
        let mut seen = [false; 7];
        for (a, _) in &segs {
            let (x, y) = to_mm(*a);
            let r = (x * x + y * y).sqrt();
            let (i, d) = radii
                .iter()
                .enumerate()
                .map(|(i, q)| (i, (q - r).abs()))
                .fold((0, f32::MAX), |b, c| if c.1 < b.1 { c } else { b });
            // Linear interpolation on a 0.5-mm grid: within 0.1 mm.
            assert!(d < 0.1, "contour point at r = {r} mm, nearest level {} mm", radii[i]);
            seen[i] = true;
        }
        assert_eq!(seen, [true; 7], "all 7 JND steps above 0.5 N/mm have a contour");
    }

    #[test]
    fn the_inset_stays_inside_its_corner_and_shows_the_fingertip() {
        let mut sim = Simulation::new(Scenario::load("fig8").expect("fig8"));
        sim.run_until(12.0);
        let s = sim.snapshot();
        let atlas = crate::text::GlyphAtlas::new(crate::hud::text_size_px(720)).expect("font");
        let mut b = Builder {
            atlas: &atlas,
            out: Vec::new(),
        };
        build(&mut b, &s, 1280, 720);
        let frame = MapFrame::of(&s.field, 1280, 720);
        let (min, max) = (frame.min, frame.max);
        // Bottom left, clear of the colour bar's box (right quarter, top 62 %).
        assert!(max[0] < 0.4 * 1280.0 && min[1] > 0.5 * 720.0, "{min:?} {max:?}");
        assert!(min[0] > 0.0 && max[1] < 720.0);
        // fig8's map spans y +/-15.2 mm across and z +/-7 mm up, to scale.
        assert!(!frame.swapped);
        let aspect = (max[0] - min[0]) / (max[1] - min[1]);
        assert!((aspect - 15.2 / 7.0).abs() < 0.05, "{aspect}");
        for v in &b.out {
            assert!(v.pos_px[0] >= 0.0 && v.pos_px[0] <= 0.75 * 1280.0, "{v:?}");
            assert!(v.pos_px[1] >= min[1] - 80.0 && v.pos_px[1] <= 720.0, "{v:?}");
        }
        // The heat map covers the square with the colour map.
        let heat = b
            .out
            .iter()
            .filter(|v| v.mode == crate::pipelines::overlay::QuadMode::ColourMap as u32 as f32)
            .count();
        assert!(heat >= 31 * 31 * 6, "{heat}");
        assert_eq!(error_colour(0.01), srgb_hex(0xffffff, 1.0));
        assert_eq!(error_colour(-0.2), srgb_hex(0xff3030, 1.0));
        assert_ne!(error_colour(0.1), error_colour(0.2));
    }
}
