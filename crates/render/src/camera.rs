//! [`OrbitCamera`]: a camera circling a target point, world z up, metres.

use glam::{Mat4, Vec2, Vec3, Vec4};

/// Smallest and largest pitch (rad): just short of the poles, where the
/// up vector would become parallel to the view direction.
const PITCH_LIMIT_RAD: f32 = 1.55;
/// Closest and farthest orbit distance (m).
const DISTANCE_RANGE_M: (f32, f32) = (0.02, 5.0);

/// A perspective camera orbiting `target`.
///
/// The eye sits at `target + distance_m * (cos pitch cos yaw, cos pitch sin yaw, sin pitch)`,
/// so yaw turns around world z and a positive pitch looks down from above.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// The point looked at and orbited around (world, m).
    pub target: Vec3,
    /// Angle around world z of the eye seen from the target (rad), 0 = on +x.
    pub yaw_rad: f32,
    /// Elevation of the eye above the target's horizontal plane (rad).
    pub pitch_rad: f32,
    /// Eye-to-target distance (m).
    pub distance_m: f32,
    /// Vertical field of view (rad).
    pub fov_y_rad: f32,
}

impl Default for OrbitCamera {
    /// Frames the whole device (base plate to fingertip) from the front right,
    /// slightly above, so the field sheet and all six legs are visible.
    fn default() -> Self {
        Self {
            target: Vec3::new(0.0, 0.0, 0.036),
            yaw_rad: -0.62,
            pitch_rad: 0.55,
            distance_m: 0.29,
            fov_y_rad: 30f32.to_radians(),
        }
    }
}

impl OrbitCamera {
    /// Eye position (world, m).
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        self.target + self.distance_m * Vec3::new(cp * cy, cp * sy, sp)
    }

    /// Unit vector from the eye towards the target.
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye()).normalize_or(Vec3::NEG_X)
    }

    /// Screen-right and screen-up unit vectors in the world.
    pub fn right_up(&self) -> (Vec3, Vec3) {
        let f = self.forward();
        let right = f.cross(Vec3::Z).normalize_or(Vec3::Y);
        (right, right.cross(f))
    }

    /// Turns the camera: `dx_rad` around world z, `dy_rad` in elevation (clamped
    /// short of the poles).
    pub fn orbit(&mut self, dx_rad: f32, dy_rad: f32) {
        if dx_rad.is_finite() {
            self.yaw_rad = (self.yaw_rad + dx_rad).rem_euclid(std::f32::consts::TAU);
        }
        if dy_rad.is_finite() {
            self.pitch_rad = (self.pitch_rad + dy_rad).clamp(-PITCH_LIMIT_RAD, PITCH_LIMIT_RAD);
        }
    }

    /// Moves the target so that the scene follows a mouse drag of
    /// (`dx_px`, `dy_px`) pixels (y down) in a viewport `viewport_height_px` high.
    pub fn pan(&mut self, dx_px: f32, dy_px: f32, viewport_height_px: f32) {
        if !(dx_px.is_finite() && dy_px.is_finite()) || viewport_height_px <= 0.0 {
            return;
        }
        let metres_per_px =
            2.0 * self.distance_m * (0.5 * self.fov_y_rad).tan() / viewport_height_px;
        let (right, up) = self.right_up();
        self.target += (-dx_px * right + dy_px * up) * metres_per_px;
    }

    /// Divides the distance by `factor`: above 1 moves closer, below 1 backs off.
    /// Non-positive or non-finite factors are ignored.
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance_m =
                (self.distance_m / factor).clamp(DISTANCE_RANGE_M.0, DISTANCE_RANGE_M.1);
        }
    }

    /// `view_from_world`: the look-at matrix (right-handed, z up).
    pub fn view_from_world(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye(), self.target, Vec3::Z)
    }

    /// `clip_from_view`: perspective with wgpu's 0..1 depth range.
    pub fn clip_from_view(&self, aspect: f32) -> Mat4 {
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        let near = (self.distance_m * 0.05).max(1e-4);
        let far = self.distance_m * 20.0 + 1.0;
        Mat4::perspective_rh(self.fov_y_rad.clamp(0.01, 3.0), aspect, near, far)
    }

    /// `clip_from_world` = `clip_from_view * view_from_world`.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.clip_from_view(aspect) * self.view_from_world()
    }

    /// Pixel position (origin top-left, y down) of a world point in a
    /// `width` x `height` image, or `None` behind the eye or beyond the far plane.
    /// Points outside the image still get (off-screen) coordinates.
    pub fn project(&self, world: Vec3, width: u32, height: u32) -> Option<Vec2> {
        let (w, h) = (width.max(1) as f32, height.max(1) as f32);
        let clip = self.view_proj(w / h) * world.extend(1.0);
        if clip.w <= 1e-9 || clip.z < 0.0 || clip.z > clip.w {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some(Vec2::new((ndc.x + 1.0) * 0.5 * w, (1.0 - ndc.y) * 0.5 * h))
    }

    /// The ray through pixel `px` (origin top-left): its origin on the near
    /// plane and its unit direction (world).
    pub fn screen_ray(&self, px: Vec2, width: u32, height: u32) -> (Vec3, Vec3) {
        let (w, h) = (width.max(1) as f32, height.max(1) as f32);
        let world_from_clip = self.view_proj(w / h).inverse();
        let ndc = Vec2::new(2.0 * px.x / w - 1.0, 1.0 - 2.0 * px.y / h);
        let unproject = |z: f32| {
            let p: Vec4 = world_from_clip * Vec4::new(ndc.x, ndc.y, z, 1.0);
            p.truncate() / p.w
        };
        let near = unproject(0.0);
        let far = unproject(1.0);
        (near, (far - near).normalize_or(self.forward()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_projects_to_the_image_centre() {
        let cam = OrbitCamera::default();
        let p = cam.project(cam.target, 640, 360).expect("target in front");
        assert!((p - Vec2::new(320.0, 180.0)).length() < 1e-3, "{p}");
    }

    #[test]
    fn behind_the_eye_is_none() {
        let cam = OrbitCamera::default();
        let behind = cam.eye() - cam.forward() * 0.1;
        assert!(cam.project(behind, 640, 360).is_none());
    }

    #[test]
    fn screen_ray_passes_through_the_projected_point() {
        let cam = OrbitCamera::default();
        let p = Vec3::new(0.02, -0.01, 0.06);
        let px = cam.project(p, 800, 600).expect("visible");
        let (o, d) = cam.screen_ray(px, 800, 600);
        let closest = o + d * (p - o).dot(d);
        assert!(
            (closest - p).length() < 1e-5,
            "miss by {}",
            (closest - p).length()
        );
        assert!((d.length() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn up_in_the_world_is_up_on_screen() {
        let cam = OrbitCamera::default();
        let a = cam
            .project(Vec3::new(0.0, 0.0, 0.03), 640, 360)
            .expect("visible");
        let b = cam
            .project(Vec3::new(0.0, 0.0, 0.06), 640, 360)
            .expect("visible");
        assert!(b.y < a.y - 10.0, "{a} {b}");
    }

    #[test]
    fn orbit_clamps_pitch_and_zoom_clamps_distance() {
        let mut cam = OrbitCamera::default();
        cam.orbit(0.3, 10.0);
        assert!(cam.pitch_rad <= PITCH_LIMIT_RAD);
        cam.orbit(f32::NAN, f32::NAN);
        assert!(cam.pitch_rad.is_finite() && cam.yaw_rad.is_finite());
        let d = cam.distance_m;
        cam.zoom(2.0);
        assert!((cam.distance_m - d / 2.0).abs() < 1e-6);
        cam.zoom(0.0);
        cam.zoom(-1.0);
        assert!((cam.distance_m - d / 2.0).abs() < 1e-6);
        cam.zoom(1e-9);
        assert_eq!(cam.distance_m, DISTANCE_RANGE_M.1);
    }

    #[test]
    fn pan_moves_the_scene_with_the_mouse() {
        let mut cam = OrbitCamera::default();
        let p = Vec3::new(0.0, 0.0, 0.05);
        let before = cam.project(p, 640, 360).expect("visible");
        cam.pan(40.0, -25.0, 360.0);
        let after = cam.project(p, 640, 360).expect("visible");
        let moved = after - before;
        assert!(
            (moved.x - 40.0).abs() < 2.0 && (moved.y + 25.0).abs() < 2.0,
            "{moved}"
        );
    }
}
