//! Mouse and wheel in the 3D viewport: orbit (right drag), pan (middle drag),
//! zoom (wheel), drag the fingertip's target (left drag on the platform) and
//! set the pressing force (Ctrl/Shift + wheel).

use compliance_render::OrbitCamera;
use compliance_sim::Snapshot;
use egui::{Event, MouseWheelUnit, PointerButton, Pos2, Rect, Response, Ui};
use glam::{Vec2, Vec3};

/// Half-extent in x and y of the box the dragged target is clamped to (hand frame, m).
pub const REACH_M: f64 = 0.015;
/// Half-extent in z (m): the drag plane is the platform's own height, which
/// pressing can take below -15 mm (fig8 sits near -20 mm).
pub const REACH_Z_M: f64 = 0.025;
/// Range of the pressing force (N).
pub const PRESS_RANGE_N: (f64, f64) = (0.0, 5.0);
/// Range of the twisting torque about z (N m): +/-0.1 turns a 2 N m/rad yaw
/// stiffness by 0.05 rad (2.9 deg).
pub const TWIST_RANGE_N_M: (f64, f64) = (-0.1, 0.1);
/// Pressing force change per wheel line with Ctrl or Shift (N).
const PRESS_PER_LINE_N: f64 = 0.1;
/// Orbit per point of mouse motion (rad).
const ORBIT_RAD_PER_POINT: f32 = 0.008;
/// Zoom exponent per point of wheel motion.
const ZOOM_PER_POINT: f32 = 0.0025;
/// Points per wheel "line".
const POINTS_PER_LINE: f32 = 40.0;
/// A left press this close to the platform centre (in platform radii) drags the
/// target; farther away it orbits.
const GRAB_RADII: f32 = 1.4;

/// What a left drag is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LeftDrag {
    /// Moving the operator's target.
    Target,
    /// Orbiting (pressed off the platform).
    Orbit,
}

/// The operator's hand as the UI sets it, plus the drag in progress.
#[derive(Debug, Clone, PartialEq)]
pub struct Interaction {
    /// Target of the fingertip (hand frame, m); `None` leaves the scenario's own.
    pub target_m: Option<[f64; 3]>,
    /// Pressing force (N, 0..5).
    pub press_n: f64,
    /// Twisting torque about z (N m, within [`TWIST_RANGE_N_M`]).
    pub twist_n_m: f64,
    /// Drop the target (back to the scenario's) when the drag ends.
    pub release_on_mouse_up: bool,
    left: Option<LeftDrag>,
}

impl Default for Interaction {
    fn default() -> Self {
        Self {
            target_m: None,
            press_n: 0.0,
            twist_n_m: 0.0,
            release_on_mouse_up: false,
            left: None,
        }
    }
}

/// Where the ray from `origin` along `dir` meets the horizontal plane at height `z`.
pub fn ray_hits_plane_z(origin: Vec3, dir: Vec3, z: f32) -> Option<Vec3> {
    if dir.z.abs() < 1e-6 {
        return None;
    }
    let t = (z - origin.z) / dir.z;
    (t > 0.0 && t.is_finite()).then(|| origin + dir * t)
}

/// World point to hand coordinates (no rotation: the target is a point), clamped
/// to the reachable box of +/- [`REACH_M`] in x, y and +/- [`REACH_Z_M`] in z.
pub fn world_to_hand_clamped(p: Vec3, standard_height_m: f32) -> [f64; 3] {
    let h = [
        f64::from(p.x),
        f64::from(p.y),
        f64::from(p.z - standard_height_m),
    ];
    let limits = [REACH_M, REACH_M, REACH_Z_M];
    std::array::from_fn(|k| {
        if h[k].is_finite() {
            h[k].clamp(-limits[k], limits[k])
        } else {
            0.0
        }
    })
}

/// Clamps a twisting torque to [`TWIST_RANGE_N_M`] (non-finite becomes 0).
pub fn clamp_twist(n_m: f64) -> f64 {
    if n_m.is_finite() {
        n_m.clamp(TWIST_RANGE_N_M.0, TWIST_RANGE_N_M.1)
    } else {
        0.0
    }
}

/// Clamps a pressing force to [`PRESS_RANGE_N`] (non-finite becomes 0).
pub fn clamp_press(n: f64) -> f64 {
    if n.is_finite() {
        n.clamp(PRESS_RANGE_N.0, PRESS_RANGE_N.1)
    } else {
        0.0
    }
}

impl Interaction {
    /// True while a left drag moves the target.
    pub fn dragging_target(&self) -> bool {
        self.left == Some(LeftDrag::Target)
    }

    /// Handles this frame's input over the viewport image at `rect` (points),
    /// showing `snapshot` through `camera`, `size_px` pixels big. Without
    /// `live` (a replay, or scrubbed back) a left drag orbits: there is no
    /// live fingertip to move. A double click frames the whole device.
    #[allow(clippy::too_many_arguments)]
    pub fn handle(
        &mut self,
        ui: &Ui,
        response: &Response,
        rect: Rect,
        size_px: (u32, u32),
        camera: &mut OrbitCamera,
        snapshot: &Snapshot,
        live: bool,
    ) {
        let (w, h) = size_px;
        let to_px = |p: Pos2| {
            let rel = p - rect.min;
            Vec2::new(
                rel.x / rect.width().max(1.0) * w as f32,
                rel.y / rect.height().max(1.0) * h as f32,
            )
        };
        let px_per_point = h as f32 / rect.height().max(1.0);
        let (pressed, down, pos, delta) = ui.input(|i| {
            (
                i.pointer.primary_pressed(),
                i.pointer.primary_down(),
                i.pointer.interact_pos(),
                i.pointer.delta(),
            )
        });
        let plane_z = snapshot.fingertip_world_m[2];
        let hit_at = |p: Pos2, cam: &OrbitCamera| {
            let (o, d) = cam.screen_ray(to_px(p), w, h);
            ray_hits_plane_z(o, d, plane_z)
        };

        // Left button: grab the target on the platform, else orbit.
        if pressed
            && response.hovered()
            && let Some(p) = pos
        {
            let c = Vec3::from(snapshot.fingertip_world_m);
            let near = hit_at(p, camera).is_some_and(|hit| {
                (hit - c).truncate().length() <= GRAB_RADII * snapshot.platform_radius_m.max(1e-3)
            });
            self.left = Some(if near && live {
                LeftDrag::Target
            } else {
                LeftDrag::Orbit
            });
        }
        if !down {
            if self.left == Some(LeftDrag::Target) && self.release_on_mouse_up {
                self.target_m = None;
            }
            self.left = None;
        }
        match (self.left, pos) {
            (Some(LeftDrag::Target), Some(p)) => {
                if let Some(hit) = hit_at(p, camera) {
                    self.target_m = Some(world_to_hand_clamped(hit, snapshot.standard_height_m));
                }
            }
            (Some(LeftDrag::Orbit), _) => camera.orbit(
                -delta.x * ORBIT_RAD_PER_POINT,
                delta.y * ORBIT_RAD_PER_POINT,
            ),
            _ => {}
        }

        if response.double_clicked() {
            *camera =
                compliance_render::camera_fit::fit(snapshot, camera, w as f32 / h.max(1) as f32);
            self.left = None;
        }
        if response.dragged_by(PointerButton::Secondary) {
            let d = response.drag_delta();
            camera.orbit(-d.x * ORBIT_RAD_PER_POINT, d.y * ORBIT_RAD_PER_POINT);
        }
        if response.dragged_by(PointerButton::Middle) {
            let d = response.drag_delta() * px_per_point;
            camera.pan(d.x, d.y, h as f32);
        }

        // Wheel: zoom, or with Ctrl/Shift the pressing force. Raw events keep the
        // modifiers (egui would turn Ctrl+wheel into zoom, Shift+wheel sideways).
        if response.hovered() {
            let wheels: Vec<(f32, bool)> = ui.input(|i| {
                i.raw
                    .events
                    .iter()
                    .filter_map(|e| match e {
                        Event::MouseWheel {
                            unit,
                            delta,
                            modifiers,
                            ..
                        } => {
                            let lines = match unit {
                                MouseWheelUnit::Point => delta.y / POINTS_PER_LINE,
                                MouseWheelUnit::Line => delta.y,
                                MouseWheelUnit::Page => delta.y * 10.0,
                            };
                            // Shift may have moved the wheel onto the x axis.
                            let lines = if lines == 0.0 && modifiers.shift {
                                match unit {
                                    MouseWheelUnit::Point => delta.x / POINTS_PER_LINE,
                                    MouseWheelUnit::Line => delta.x,
                                    MouseWheelUnit::Page => delta.x * 10.0,
                                }
                            } else {
                                lines
                            };
                            Some((
                                lines,
                                modifiers.ctrl || modifiers.shift || modifiers.command,
                            ))
                        }
                        _ => None,
                    })
                    .collect()
            });
            for (lines, press) in wheels {
                if press {
                    self.press_n = clamp_press(self.press_n + f64::from(lines) * PRESS_PER_LINE_N);
                } else {
                    camera.zoom((lines * POINTS_PER_LINE * ZOOM_PER_POINT).exp());
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs one egui frame with `events` over a 800x500 viewport at the origin.
    fn frame(
        ctx: &egui::Context,
        it: &mut Interaction,
        cam: &mut OrbitCamera,
        snap: &Snapshot,
        events: Vec<Event>,
    ) {
        frame_as(ctx, it, cam, snap, events, true);
    }

    /// [`frame`], live or (`live` false) replaying.
    fn frame_as(
        ctx: &egui::Context,
        it: &mut Interaction,
        cam: &mut OrbitCamera,
        snap: &Snapshot,
        events: Vec<Event>,
        live: bool,
    ) {
        let input = egui::RawInput {
            screen_rect: Some(Rect::from_min_size(Pos2::ZERO, egui::vec2(800.0, 500.0))),
            events,
            ..Default::default()
        };
        let _ = ctx.run_ui(input, |ui| {
            let (rect, response) =
                ui.allocate_exact_size(egui::vec2(800.0, 500.0), egui::Sense::click_and_drag());
            it.handle(ui, &response, rect, (800, 500), cam, snap, live);
        });
    }

    fn wheel(lines: f32, ctrl: bool) -> Event {
        Event::MouseWheel {
            unit: MouseWheelUnit::Line,
            delta: egui::vec2(0.0, lines),
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Unknown,
            modifiers: egui::Modifiers {
                ctrl,
                ..Default::default()
            },
        }
    }

    /// The first snapshot of a built-in scenario.
    fn snapshot_of(name: &str) -> Snapshot {
        compliance_sim::Simulation::new(compliance_sim::Scenario::load(name).expect("built-in"))
            .snapshot()
    }

    #[test]
    fn wheel_zooms_and_ctrl_wheel_presses() {
        let ctx = egui::Context::default();
        let snap = snapshot_of("free");
        let mut it = Interaction::default();
        let mut cam = OrbitCamera::default();
        let d0 = cam.distance_m;
        let over = Event::PointerMoved(egui::pos2(400.0, 250.0));
        frame(&ctx, &mut it, &mut cam, &snap, vec![over.clone()]);
        frame(&ctx, &mut it, &mut cam, &snap, vec![wheel(3.0, true)]);
        assert!((it.press_n - 0.3).abs() < 1e-9, "{}", it.press_n);
        assert_eq!(cam.distance_m, d0, "Ctrl+wheel must not zoom");
        frame(&ctx, &mut it, &mut cam, &snap, vec![wheel(2.0, false)]);
        assert!(cam.distance_m < d0, "wheel up zooms in");
        frame(&ctx, &mut it, &mut cam, &snap, vec![wheel(-100.0, true)]);
        assert_eq!(it.press_n, 0.0);
    }

    #[test]
    fn left_drag_on_the_platform_moves_the_target() {
        let ctx = egui::Context::default();
        let snap = snapshot_of("free");
        let mut it = Interaction::default();
        let mut cam = OrbitCamera::default();
        let on_platform = |cam: &OrbitCamera, x: f32, y: f32| {
            let p = Vec3::new(x, y, snap.fingertip_world_m[2]);
            let px = cam.project(p, 800, 500).expect("visible");
            egui::pos2(px.x, px.y)
        };
        let start = on_platform(&cam, 0.0, 0.0);
        let press = Event::PointerButton {
            pos: start,
            button: PointerButton::Primary,
            pressed: true,
            modifiers: Default::default(),
        };
        frame(
            &ctx,
            &mut it,
            &mut cam,
            &snap,
            vec![Event::PointerMoved(start)],
        );
        frame(&ctx, &mut it, &mut cam, &snap, vec![press]);
        assert!(it.dragging_target());
        let to = on_platform(&cam, 0.006, -0.004);
        frame(
            &ctx,
            &mut it,
            &mut cam,
            &snap,
            vec![Event::PointerMoved(to)],
        );
        let t = it.target_m.expect("target set");
        assert!(
            (t[0] - 0.006).abs() < 2e-4 && (t[1] + 0.004).abs() < 2e-4,
            "{t:?}"
        );
        // Far outside the reachable box: clamped.
        let far = on_platform(&cam, 0.05, 0.0);
        frame(
            &ctx,
            &mut it,
            &mut cam,
            &snap,
            vec![Event::PointerMoved(far)],
        );
        assert_eq!(it.target_m.map(|t| t[0]), Some(REACH_M));
        let release = Event::PointerButton {
            pos: far,
            button: PointerButton::Primary,
            pressed: false,
            modifiers: Default::default(),
        };
        frame(&ctx, &mut it, &mut cam, &snap, vec![release]);
        assert!(!it.dragging_target());
        assert!(it.target_m.is_some(), "the target stays where it was left");
    }

    fn button(pos: Pos2, button: PointerButton, pressed: bool) -> Event {
        Event::PointerButton {
            pos,
            button,
            pressed,
            modifiers: Default::default(),
        }
    }

    /// A drag with `b` from `from` by `by` points, in 10 steps.
    fn drag(from: Pos2, by: egui::Vec2, b: PointerButton) -> Vec<Vec<Event>> {
        let mut frames = vec![vec![Event::PointerMoved(from)], vec![button(from, b, true)]];
        for k in 1..=10 {
            frames.push(vec![Event::PointerMoved(from + by * (k as f32 / 10.0))]);
        }
        frames.push(vec![button(from + by, b, false)]);
        frames
    }

    #[test]
    fn the_mouse_cannot_lose_the_camera() {
        use compliance_render::camera::{GROUND_Z_M, SCENE_BOX_M, ZOOM_RANGE_M};
        let ctx = egui::Context::default();
        let snap = snapshot_of("fig7");
        let mut it = Interaction::default();
        let mut cam = compliance_render::View::Iso.camera(&snap);
        let centre = egui::pos2(400.0, 250.0);
        frame(
            &ctx,
            &mut it,
            &mut cam,
            &snap,
            vec![Event::PointerMoved(centre)],
        );
        // 40 wheel clicks in: stops at the nearest distance (the view went
        // white about 12 clicks in before).
        for _ in 0..40 {
            frame(&ctx, &mut it, &mut cam, &snap, vec![wheel(1.0, false)]);
        }
        assert_eq!(cam.distance_m, ZOOM_RANGE_M.0);
        for _ in 0..80 {
            frame(&ctx, &mut it, &mut cam, &snap, vec![wheel(-1.0, false)]);
        }
        assert_eq!(cam.distance_m, ZOOM_RANGE_M.1);
        // Right-drag upward, far: the eye stays above the base.
        for ev in drag(centre, egui::vec2(0.0, -2000.0), PointerButton::Secondary) {
            frame(&ctx, &mut it, &mut cam, &snap, ev);
        }
        assert!(
            cam.eye().z > GROUND_Z_M,
            "eye below the base: {}",
            cam.eye()
        );
        assert!(cam.pitch_rad > 0.0);
        // Middle-drag the scene away, many times: the target stays in the scene's box.
        for _ in 0..6 {
            for ev in drag(centre, egui::vec2(390.0, 240.0), PointerButton::Middle) {
                frame(&ctx, &mut it, &mut cam, &snap, ev);
            }
        }
        let (lo, hi) = SCENE_BOX_M;
        assert!(
            cam.target.cmpge(Vec3::from(lo)).all() && cam.target.cmple(Vec3::from(hi)).all(),
            "{}",
            cam.target
        );
        // A double click brings the whole device back into the frame.
        for pressed in [true, false, true, false] {
            frame(
                &ctx,
                &mut it,
                &mut cam,
                &snap,
                vec![button(centre, PointerButton::Primary, pressed)],
            );
        }
        let tip = Vec3::from(snap.fingertip_world_m);
        let p = cam.project(tip, 800, 500).expect("fingertip in front");
        assert!(
            (100.0..700.0).contains(&p.x) && (60.0..440.0).contains(&p.y),
            "fingertip at {p} after the double click"
        );
        assert!(cam.distance_m < 0.7 * ZOOM_RANGE_M.1, "{}", cam.distance_m);
    }

    #[test]
    fn in_a_replay_a_left_drag_on_the_platform_orbits() {
        let ctx = egui::Context::default();
        let snap = snapshot_of("free");
        let mut it = Interaction::default();
        let mut cam = OrbitCamera::default();
        let p = cam
            .project(Vec3::from(snap.fingertip_world_m), 800, 500)
            .expect("visible");
        let yaw = cam.yaw_rad;
        let frames = drag(
            egui::pos2(p.x, p.y),
            egui::vec2(60.0, 0.0),
            PointerButton::Primary,
        );
        for (k, ev) in frames.into_iter().enumerate() {
            frame_as(&ctx, &mut it, &mut cam, &snap, ev, false);
            if k == 3 {
                assert!(!it.dragging_target(), "claims to drag in a replay");
            }
        }
        assert_eq!(it.target_m, None);
        assert!((cam.yaw_rad - yaw).abs() > 0.1, "did not orbit");
    }

    #[test]
    fn ray_meets_plane() {
        let hit = ray_hits_plane_z(Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.6, -0.8), 0.2)
            .expect("hits");
        assert!((hit - Vec3::new(0.0, 0.6, 0.2)).length() < 1e-5);
        assert!(
            ray_hits_plane_z(Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 0.0), 0.2).is_none()
        );
        assert!(
            ray_hits_plane_z(Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, 1.0), 0.2).is_none(),
            "behind"
        );
    }

    #[test]
    fn hand_coordinates_are_clamped() {
        let h = world_to_hand_clamped(Vec3::new(0.004, -0.2, 0.061), 0.060);
        assert!((h[0] - 0.004).abs() < 1e-9);
        assert_eq!(h[1], -REACH_M);
        assert!((h[2] - 0.001).abs() < 1e-6);
        let deep = world_to_hand_clamped(Vec3::new(0.0, 0.0, 0.040), 0.060);
        assert!(
            (deep[2] + 0.020).abs() < 1e-6,
            "pressed 20 mm down is reachable"
        );
        assert_eq!(
            world_to_hand_clamped(Vec3::new(0.0, 0.0, 0.0), 0.060)[2],
            -REACH_Z_M
        );
        assert_eq!(world_to_hand_clamped(Vec3::splat(f32::NAN), 0.06), [0.0; 3]);
    }

    #[test]
    fn press_is_clamped() {
        assert_eq!(clamp_press(7.0), 5.0);
        assert_eq!(clamp_press(-1.0), 0.0);
        assert_eq!(clamp_press(f64::NAN), 0.0);
    }

    #[test]
    fn camera_round_trip_through_the_plane() {
        // A point on the platform plane, projected and cast back, lands on itself.
        let cam = OrbitCamera::default();
        let p = Vec3::new(0.006, -0.004, 0.06);
        let px = cam.project(p, 800, 500).expect("visible");
        let (o, d) = cam.screen_ray(px, 800, 500);
        let hit = ray_hits_plane_z(o, d, p.z).expect("hits");
        assert!((hit - p).length() < 1e-5, "{hit} vs {p}");
    }
}
