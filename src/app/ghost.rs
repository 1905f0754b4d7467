//! The compared run's ghost in the 3D view: its fingertip (on the relief, as
//! the renderer places the live one) and its platform outline, drawn with
//! egui over the rendered image at the same instant (time axes aligned at
//! t = 0), dashed, in the fingertip's colour.

use compliance_render::OrbitCamera;
use compliance_render::relief::Relief;
use compliance_sim::Snapshot;
use egui::{Color32, Pos2, Rect, Stroke};
use glam::Vec3;

/// Colour of the ghost (a translucent white: it sits over any background).
const GHOST: Color32 = Color32::from_rgba_premultiplied(200, 200, 200, 200);

/// Where `world` lands in `rect` (the image of `size_px` pixels) through `camera`.
fn to_screen(camera: &OrbitCamera, world: Vec3, size_px: (u32, u32), rect: Rect) -> Option<Pos2> {
    let px = camera.project(world, size_px.0, size_px.1)?;
    let sx = rect.width() / size_px.0.max(1) as f32;
    let sy = rect.height() / size_px.1.max(1) as f32;
    Some(rect.min + egui::vec2(px.x * sx, px.y * sy))
}

/// The ghost's outline: the platform's joint hexagon (closed) and the
/// fingertip's point, in screen points; `None` where behind the eye.
pub fn outline(
    ghost: &Snapshot,
    camera: &OrbitCamera,
    size_px: (u32, u32),
    rect: Rect,
) -> Option<(Vec<Pos2>, Pos2)> {
    let mut hexagon = ghost
        .platform_joints_world_m
        .iter()
        .map(|p| to_screen(camera, Vec3::from(*p), size_px, rect))
        .collect::<Option<Vec<_>>>()?;
    hexagon.push(hexagon[0]);
    let relief = Relief::of(&ghost.field);
    let tip = relief.on_relief(
        &ghost.field,
        ghost.standard_height_m,
        Vec3::from(ghost.fingertip_world_m),
    );
    Some((hexagon, to_screen(camera, tip, size_px, rect)?))
}

/// Draws the ghost of `ghost` over the 3D view's `rect`.
pub fn draw(
    painter: &egui::Painter,
    ghost: &Snapshot,
    camera: &OrbitCamera,
    size_px: (u32, u32),
    rect: Rect,
) {
    let Some((hexagon, tip)) = outline(ghost, camera, size_px, rect) else {
        return;
    };
    let stroke = Stroke::new(1.5, GHOST);
    painter.extend(egui::Shape::dashed_line(&hexagon, stroke, 6.0, 4.0));
    painter.circle_stroke(tip, 7.0, stroke);
    painter.line_segment(
        [tip - egui::vec2(4.0, 0.0), tip + egui::vec2(4.0, 0.0)],
        stroke,
    );
    painter.text(
        tip + egui::vec2(10.0, -10.0),
        egui::Align2::LEFT_BOTTOM,
        "B",
        egui::FontId::proportional(12.0),
        GHOST,
    );
}

#[cfg(test)]
mod tests {
    use compliance_sim::{Scenario, Simulation};

    use super::*;

    #[test]
    fn ghost_of_the_same_state_lands_on_the_drawn_fingertip() {
        let mut sim = Simulation::new(Scenario::load("fig7").expect("built-in"));
        sim.run_until(2.0);
        let s = sim.snapshot();
        let camera = compliance_render::View::Iso.camera(&s);
        let rect = Rect::from_min_size(Pos2::new(100.0, 50.0), egui::vec2(640.0, 360.0));
        let (hexagon, tip) = outline(&s, &camera, (640, 360), rect).expect("in front");
        assert_eq!(hexagon.len(), 7);
        assert!(rect.contains(tip), "{tip:?}");
        // Half the image size: the same place, scaled.
        let (_, tip2) = outline(&s, &camera, (320, 180), rect).expect("in front");
        assert!((tip - tip2).length() < 1.0, "{tip:?} {tip2:?}");
    }
}
