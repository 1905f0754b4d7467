//! The 3D view's scale bar: a length at the orbit target's depth, chosen
//! from 1-2-5 steps so that the bar is 50-160 points long, with the ground
//! grid's spacing beside it. (The bar measures lengths at the orbit
//! centre's depth: nearer things look larger.)

use compliance_render::OrbitCamera;
use egui::{Color32, Painter, Pos2, Rect, Stroke};

/// Bar lengths offered (mm).
const STEPS_MM: [f32; 9] = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0];
/// Shortest bar wanted (points).
const MIN_BAR_PT: f32 = 50.0;

/// Points per millimetre at the orbit target's depth in a view `view_height_pt` high.
pub fn points_per_mm(camera: &OrbitCamera, view_height_pt: f32) -> f32 {
    let visible_m = 2.0 * camera.distance_m * (0.5 * camera.fov_y_rad).tan();
    view_height_pt / (visible_m * 1e3).max(1e-6)
}

/// The bar's length (mm) and size (points): the shortest step at least [`MIN_BAR_PT`] long.
pub fn choose(points_per_mm: f32) -> (f32, f32) {
    let mm = STEPS_MM
        .into_iter()
        .find(|mm| mm * points_per_mm >= MIN_BAR_PT)
        .unwrap_or(STEPS_MM[STEPS_MM.len() - 1]);
    (mm, mm * points_per_mm)
}

/// Draws the bar with its right end at `right_bottom`; returns its rect.
pub fn draw(painter: &Painter, camera: &OrbitCamera, view: Rect, right_bottom: Pos2) -> Rect {
    let (mm, len) = choose(points_per_mm(camera, view.height()));
    let label = format!(
        "{mm:.0} mm (grid {:.0} mm)",
        compliance_render::scene::ground::GRID_SPACING_M * 1e3
    );
    let colour = Color32::from_gray(215);
    let galley = painter.layout_no_wrap(label, egui::FontId::proportional(12.0), colour);
    let width = galley.size().x.max(len) + 8.0;
    let bg = Rect::from_min_max(
        right_bottom - egui::vec2(width, galley.size().y + 14.0),
        right_bottom,
    );
    painter.rect_filled(bg, 3.0, Color32::from_black_alpha(140));
    let y = bg.bottom() - 5.0;
    let (x1, x0) = (bg.right() - 4.0, bg.right() - 4.0 - len);
    let stroke = Stroke::new(2.0, colour);
    painter.line_segment([egui::pos2(x0, y), egui::pos2(x1, y)], stroke);
    for x in [x0, x1] {
        painter.line_segment([egui::pos2(x, y - 4.0), egui::pos2(x, y)], stroke);
    }
    painter.galley(
        egui::pos2(bg.right() - 4.0 - galley.size().x, bg.top() + 2.0),
        galley,
        colour,
    );
    bg
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bar_measures_the_length_it_says() {
        let cam = OrbitCamera::default();
        let ppmm = points_per_mm(&cam, 500.0);
        // Two points 1 mm apart at the target's depth, across the screen.
        let (right, _) = cam.right_up();
        let a = cam.project(cam.target, 800, 500).expect("visible");
        let b = cam
            .project(cam.target + right * 0.001, 800, 500)
            .expect("visible");
        assert!(
            ((b - a).length() - ppmm).abs() < 0.01 * ppmm,
            "{} vs {ppmm}",
            (b - a).length()
        );
        let (mm, len) = choose(ppmm);
        assert!(
            (MIN_BAR_PT..2.6 * MIN_BAR_PT).contains(&len),
            "{mm} mm = {len} pt"
        );
        assert_eq!(choose(1e-6).0, 500.0);
    }
}
