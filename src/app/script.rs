//! The scripted drag of `gui --frames N`: synthetic mouse events that move the
//! pointer so the fingertip target circles the centre, through the same egui
//! input path a real drag takes.

use compliance_render::OrbitCamera;
use compliance_sim::Snapshot;
use glam::Vec3;

/// Simulated time per frame in a scripted run (s).
pub const FRAME_DT_S: f64 = 1.0 / 60.0;

/// A circle of `radius_m` every `period_s`, pressing with `press_n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Script {
    /// Frames to run.
    pub frames: u64,
    /// Circle radius (m).
    pub radius_m: f64,
    /// Time per revolution (s).
    pub period_s: f64,
    /// Pressing force (N).
    pub press_n: f64,
}

impl Script {
    /// The default drag: 8 mm radius, one turn per 2 s, 2 N.
    pub fn new(frames: u64) -> Self {
        Self {
            frames,
            radius_m: 0.008,
            period_s: 2.0,
            press_n: 2.0,
        }
    }

    /// The target (hand frame, m) the script aims for at `frame`.
    pub fn target_at(&self, frame: u64) -> [f64; 2] {
        let a = std::f64::consts::TAU * frame as f64 * FRAME_DT_S / self.period_s;
        [self.radius_m * a.cos(), self.radius_m * a.sin()]
    }

    /// Events for `frame`, given where the viewport was laid out last frame
    /// (`rect` in points, `size_px` its texture size): move the pointer over the
    /// target point on the platform plane, pressing the left button on the
    /// first frame the viewport is known.
    pub fn events(
        &self,
        frame: u64,
        pressed_already: bool,
        rect: Option<egui::Rect>,
        size_px: (u32, u32),
        camera: &OrbitCamera,
        snapshot: &Snapshot,
    ) -> Vec<egui::Event> {
        let Some(rect) = rect else { return Vec::new() };
        let [x, y] = self.target_at(frame);
        let world = Vec3::new(x as f32, y as f32, snapshot.fingertip_world_m[2]);
        let Some(px) = camera.project(world, size_px.0, size_px.1) else {
            return Vec::new();
        };
        let pos = rect.min
            + egui::vec2(
                px.x / size_px.0.max(1) as f32 * rect.width(),
                px.y / size_px.1.max(1) as f32 * rect.height(),
            );
        let mut out = vec![egui::Event::PointerMoved(pos)];
        if !pressed_already {
            out.push(egui::Event::PointerButton {
                pos,
                button: egui::PointerButton::Primary,
                pressed: true,
                modifiers: egui::Modifiers::default(),
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_has_the_radius() {
        let s = Script::new(120);
        for f in [0, 17, 60, 119] {
            let [x, y] = s.target_at(f);
            assert!(((x * x + y * y).sqrt() - 0.008).abs() < 1e-12);
        }
        let [x, y] = s.target_at(60);
        assert!(
            (x + 0.008).abs() < 1e-9 && y.abs() < 1e-9,
            "half a turn after 1 s"
        );
    }
}
