//! The app's field map panel: the 2D top view of the field in its plane
//! that `render` and `record` draw as an inset (heat map, a contour line at
//! every JND level, fingertip, target, trail coloured by the stiffness
//! error), drawn with egui into the readouts panel. Geometry, contours and
//! colours come from the render crate's `map_inset`, so both show the same.

use compliance_render::map_inset::{MapFrame, error_colour, raster, raster_key};
use compliance_render::relief::plane_axes;
use compliance_sim::Snapshot;
use egui::{Color32, Mesh, Pos2, Rect, Sense, Shape, Ui, Vec2};

/// Trail dots drawn at most.
const MAX_TRAIL_DOTS: usize = 200;

/// An sRGB egui colour from the render crate's linear rgba.
fn colour(linear: [f32; 4]) -> Color32 {
    let enc = |c: f32| {
        let c = c.clamp(0.0, 1.0);
        let s = if c <= 0.003_130_8 {
            c * 12.92
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    };
    Color32::from_rgba_unmultiplied(
        enc(linear[0]),
        enc(linear[1]),
        enc(linear[2]),
        (linear[3].clamp(0.0, 1.0) * 255.0).round() as u8,
    )
}

/// A quad for a line from `a` to `b`, `width` points wide.
fn line(mesh: &mut Mesh, a: Pos2, b: Pos2, width: f32, c: Color32) {
    let d = b - a;
    let len = d.length();
    if len <= 1e-4 {
        return;
    }
    let n = Vec2::new(-d.y, d.x) / len * (0.5 * width);
    let i = mesh.vertices.len() as u32;
    for p in [a + n, b + n, b - n, a - n] {
        mesh.colored_vertex(p, c);
    }
    mesh.add_triangle(i, i + 1, i + 2);
    mesh.add_triangle(i, i + 2, i + 3);
}

/// How far past the map's edge its marks may be drawn (points): the
/// fingertip's square is 5 points from its centre.
const MARK_MARGIN_PT: f32 = 6.0;

/// A filled square of half-size `r` at `p`.
fn square(mesh: &mut Mesh, p: Pos2, r: f32, c: Color32) {
    mesh.add_colored_rect(Rect::from_center_size(p, Vec2::splat(2.0 * r)), c);
}

/// Shows the map of `s`'s field, `width` points wide at most.
pub fn show(ui: &mut Ui, s: &Snapshot, width: f32) {
    let g = &s.field;
    if !(g.nu >= 2 && g.nv >= 2 && g.values.len() == g.nu * g.nv) {
        ui.label("no field");
        return;
    }
    let (ua, va, _) = plane_axes(g.plane);
    let probe = MapFrame::fit(g, [0.0, 0.0], [width, 0.75 * width]);
    let size = Vec2::new(probe.max[0], probe.max[1]);
    let (rect, _) = ui.allocate_exact_size(size, Sense::hover());
    let frame = MapFrame::fit(g, [rect.min.x, rect.min.y], [size.x, size.y]);
    let px = |fu: f32, fv: f32| {
        let p = frame.to_px(fu, fv);
        Pos2::new(p[0], p[1])
    };
    // Heat map and contours: the render crate's map image (the one the
    // inset of `render` shows), made once per field and size and kept as
    // an egui texture.
    let ppp = ui.ctx().pixels_per_point();
    let image_frame = MapFrame::fit(g, [0.0, 0.0], [size.x * ppp, size.y * ppp]);
    let key = raster_key(g, &image_frame);
    let id = egui::Id::unique("field map image");
    let cached: Option<(u64, egui::TextureHandle)> = ui.ctx().data(|d| d.get_temp(id));
    let texture = match cached {
        Some((k, t)) if k == key => t,
        _ => {
            let (w, h) = image_frame.size_px();
            let rgba = raster(g, &image_frame);
            let image = egui::ColorImage::from_rgba_unmultiplied([w as usize, h as usize], &rgba);
            let t = ui
                .ctx()
                .load_texture("field map", image, egui::TextureOptions::NEAREST);
            ui.ctx().data_mut(|d| d.insert_temp(id, (key, t.clone())));
            t
        }
    };
    let mut mesh = Mesh::with_texture(texture.id());
    mesh.add_rect_with_uv(
        Rect::from_min_max(
            Pos2::new(frame.min[0], frame.min[1]),
            Pos2::new(frame.max[0], frame.max[1]),
        ),
        Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
        Color32::WHITE,
    );
    let mut marks = Mesh::default();
    // Hand coordinates to the map.
    let span = |r: [f32; 2]| {
        if (r[1] - r[0]).abs() > 0.0 {
            r[1] - r[0]
        } else {
            1.0
        }
    };
    let to_map = |w: [f32; 3]| -> Option<Pos2> {
        let h = s.world_to_hand(w);
        let fu = (h[ua] - g.u_range_m[0]) / span(g.u_range_m);
        let fv = (h[va] - g.v_range_m[0]) / span(g.v_range_m);
        let inside = (-0.02..=1.02).contains(&fu) && (-0.02..=1.02).contains(&fv);
        (fu.is_finite() && fv.is_finite() && inside).then(|| px(fu, fv))
    };
    let n = s.trail_world_m.len();
    for i in (0..n).step_by(n.div_ceil(MAX_TRAIL_DOTS).max(1)) {
        if let Some(p) = to_map(s.trail_world_m[i]) {
            let err = s.trail_stiffness_error.get(i).copied().unwrap_or(f32::NAN);
            square(&mut marks, p, 1.5, colour(error_colour(err)));
        }
    }
    if let Some(t) = s.target_world_m.and_then(to_map) {
        let m = Color32::from_rgb(0xff, 0x4f, 0xa8);
        let r = 4.5;
        let c = [
            t + Vec2::new(-r, -r),
            t + Vec2::new(r, -r),
            t + Vec2::new(r, r),
            t + Vec2::new(-r, r),
        ];
        for k in 0..4 {
            line(&mut marks, c[k], c[(k + 1) % 4], 2.0, m);
        }
    }
    // The fingertip is always shown: off the map, at its edge.
    let h = s.world_to_hand(s.fingertip_world_m);
    let fu = (h[ua] - g.u_range_m[0]) / span(g.u_range_m);
    let fv = (h[va] - g.v_range_m[0]) / span(g.v_range_m);
    if fu.is_finite() && fv.is_finite() {
        let f = px(fu.clamp(0.0, 1.0), fv.clamp(0.0, 1.0));
        square(&mut marks, f, 5.0, Color32::BLACK);
        square(&mut marks, f, 3.5, Color32::WHITE);
    }
    ui.painter_at(rect).add(Shape::mesh(mesh));
    // The marks may reach past the map's edge by their size: not cut there.
    ui.painter_at(rect.expand(MARK_MARGIN_PT))
        .add(Shape::mesh(marks));
    let axis = |i: usize| ["x", "y", "z"][i];
    let (across, up) = if frame.swapped { (va, ua) } else { (ua, va) };
    let half = |r: [f32; 2]| 0.5 * (r[1] - r[0]).abs() * 1e3;
    let (h_across, h_up) = if frame.swapped {
        (half(g.v_range_m), half(g.u_range_m))
    } else {
        (half(g.u_range_m), half(g.v_range_m))
    };
    ui.label(format!(
        "{} \u{b1}{h_across:.0} mm across{}, {} \u{b1}{h_up:.0} mm {}",
        axis(across),
        " \u{2192}",
        axis(up),
        if frame.swapped { "down" } else { "up" }
    ));
    ui.horizontal_wrapped(|ui| {
        ui.label("trail, K error:");
        for (label, err) in [("<5%", 0.0), ("<15%", 0.1), ("more", 1.0)] {
            ui.colored_label(colour(error_colour(err)), format!("\u{25a0} {label}"));
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fingertip_marker_is_not_cut_at_the_maps_edge() {
        // The fingertip past the map's edge (as after a Reset, issue 28):
        // shown at the edge, whole.
        let scenario = compliance_sim::Scenario::load("fig7").expect("built-in");
        let mut sim = compliance_sim::Simulation::new(scenario);
        let mut s = sim.snapshot();
        s.fingertip_world_m[0] = s.field.u_range_m[1] + 0.005;
        let ctx = egui::Context::default();
        let raw = egui::RawInput {
            screen_rect: Some(Rect::from_min_size(Pos2::ZERO, Vec2::new(400.0, 400.0))),
            ..Default::default()
        };
        let out = ctx.run_ui(raw, |ui| {
            ui.add_space(20.0);
            ui.horizontal(|ui| {
                ui.add_space(20.0);
                show(ui, &s, 260.0);
            });
        });
        let mut meshes = 0;
        let mut white = 0;
        for c in &out.shapes {
            if let Shape::Mesh(m) = &c.shape {
                meshes += 1;
                white += m
                    .vertices
                    .iter()
                    .filter(|v| v.color == Color32::WHITE)
                    .count();
                for v in &m.vertices {
                    assert!(
                        c.clip_rect.expand(0.01).contains(v.pos),
                        "vertex {:?} cut by {:?}",
                        v.pos,
                        c.clip_rect
                    );
                }
            }
        }
        assert!(meshes >= 2, "{meshes} meshes");
        // The heat map's 4 vertices are white-tinted too: the marker adds its own.
        assert!(white >= 8, "no fingertip marker ({white} white vertices)");
    }
}
