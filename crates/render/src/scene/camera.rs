//! [`OrbitCamera`]: a camera circling a target point, world z up, metres,
//! kept by the mouse's moves within limits that stop it getting lost.

use compliance_sim::Snapshot;
use glam::{Mat4, Vec2, Vec3, Vec4};

use crate::scene::relief::Relief;

/// Smallest and largest pitch (rad): just short of the poles, where the
/// up vector would become parallel to the view direction.
const PITCH_LIMIT_RAD: f32 = 1.55;
/// Closest and farthest orbit distance a command line may ask for (m); the
/// mouse keeps to the narrower [`ZOOM_RANGE_M`].
const DISTANCE_RANGE_M: (f32, f32) = (0.02, 5.0);

/// Eye-to-target distance the mouse can set (m). At 60 mm the platform
/// still leaves the relief around it in view (at 25 mm it filled the view
/// white); at 600 mm the 0.1 m device is a third of the frame high.
pub const ZOOM_RANGE_M: (f32, f32) = (0.06, 0.6);
/// Lowest elevation of the eye above the target's horizontal plane the
/// mouse can set (rad): with the target above the base, the eye stays above it.
pub const MIN_PITCH_RAD: f32 = 0.05;
/// Box the orbit target stays in (world, m): the device, its field and some
/// room around them. Its floor is the top of the base plate, so that with
/// [`MIN_PITCH_RAD`] the eye never looks at the device from below.
pub const SCENE_BOX_M: ([f32; 3], [f32; 3]) = ([-0.09, -0.09, 0.0], [0.09, 0.09, 0.12]);
/// Height of the ground under the device (world, m): the underside of the
/// base plate, where the ground grid lies.
pub const GROUND_Z_M: f32 = -0.0095;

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

    /// Turns the camera: `dx_rad` around world z, `dy_rad` in elevation
    /// (kept above the base and short of straight down: see
    /// [`OrbitCamera::keep_in_scene`]).
    pub fn orbit(&mut self, dx_rad: f32, dy_rad: f32) {
        if dx_rad.is_finite() {
            self.yaw_rad = (self.yaw_rad + dx_rad).rem_euclid(std::f32::consts::TAU);
        }
        if dy_rad.is_finite() {
            self.pitch_rad += dy_rad;
        }
        self.keep_in_scene();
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
        self.keep_in_scene();
    }

    /// Divides the distance by `factor`: above 1 moves closer, below 1 backs
    /// off, within [`ZOOM_RANGE_M`]. Non-positive or
    /// non-finite factors are ignored.
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance_m /= factor;
        }
        self.keep_in_scene();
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

impl OrbitCamera {
    /// Brings the camera back within the interactive limits: distance in
    /// [`ZOOM_RANGE_M`], elevation from [`MIN_PITCH_RAD`] to just short of
    /// straight down, target inside [`SCENE_BOX_M`]. Non-finite fields are
    /// replaced by the default camera's.
    pub fn keep_in_scene(&mut self) {
        let d = OrbitCamera::default();
        if !self.target.is_finite() {
            self.target = d.target;
        }
        if !self.distance_m.is_finite() {
            self.distance_m = d.distance_m;
        }
        if !self.pitch_rad.is_finite() {
            self.pitch_rad = d.pitch_rad;
        }
        if !self.yaw_rad.is_finite() {
            self.yaw_rad = d.yaw_rad;
        }
        let (lo, hi) = SCENE_BOX_M;
        self.target = self.target.clamp(Vec3::from(lo), Vec3::from(hi));
        self.distance_m = self.distance_m.clamp(ZOOM_RANGE_M.0, ZOOM_RANGE_M.1);
        self.pitch_rad = self.pitch_rad.clamp(MIN_PITCH_RAD, PITCH_LIMIT_RAD);
    }
}

/// A named camera placement, framed on a snapshot's field and device.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum View {
    /// From the front right and above: the relief large, the device below it.
    Iso,
    /// Straight down from above the relief.
    Top,
    /// Level with the relief: a horizontal relief seen across its first
    /// in-plane axis (its profile against the sky), a vertical one face on.
    Side,
    /// A close-up of the fingertip on the relief.
    Contact,
}

impl View {
    /// Every view, in the order of the app's keys 1-4.
    pub const ALL: [View; 4] = [View::Iso, View::Top, View::Side, View::Contact];

    /// Lower-case name, as `--view` takes it.
    pub fn name(self) -> &'static str {
        match self {
            View::Iso => "iso",
            View::Top => "top",
            View::Side => "side",
            View::Contact => "contact",
        }
    }

    /// The view called `name` (case-insensitive), or a message listing the names.
    pub fn parse(name: &str) -> Result<Self, String> {
        View::ALL
            .into_iter()
            .find(|v| v.name().eq_ignore_ascii_case(name.trim()))
            .ok_or_else(|| format!("unknown view '{name}': use iso, top, side or contact"))
    }

    /// The camera of this view for `snapshot`. Every view but `contact`
    /// depends only on the field (its plane and extent), so it stays still
    /// while the fingertip moves; `contact` follows the fingertip.
    pub fn camera(self, snapshot: &Snapshot) -> OrbitCamera {
        let f = Framing::of(snapshot);
        let base = OrbitCamera::default();
        match self {
            View::Iso => OrbitCamera {
                target: f.iso_target,
                yaw_rad: f.finger_yaw_rad + ISO_YAW_OFFSET_RAD,
                pitch_rad: ISO_PITCH_RAD,
                distance_m: ISO_DISTANCE_M,
                ..base
            },
            View::Top => OrbitCamera {
                target: f.field_centre,
                yaw_rad: f.top_yaw_rad,
                pitch_rad: PITCH_LIMIT_RAD,
                distance_m: TOP_DISTANCE_M,
                ..base
            },
            View::Side => OrbitCamera {
                target: f.field_centre,
                yaw_rad: f.side_yaw_rad,
                pitch_rad: SIDE_PITCH_RAD,
                distance_m: SIDE_DISTANCE_M,
                ..base
            },
            View::Contact => OrbitCamera {
                target: f.contact,
                yaw_rad: f.finger_yaw_rad + ISO_YAW_OFFSET_RAD,
                pitch_rad: CONTACT_PITCH_RAD,
                distance_m: CONTACT_DISTANCE_M,
                ..base
            },
        }
    }
}

/// Azimuth of the iso and contact views from the direction the relief
/// faces (rad).
const ISO_YAW_OFFSET_RAD: f32 = -0.62;
/// Elevation of the iso view (rad).
const ISO_PITCH_RAD: f32 = 0.65;
/// Distance of the iso view (m): the relief about half the frame wide.
const ISO_DISTANCE_M: f32 = 0.19;
/// Distance of the top view (m).
const TOP_DISTANCE_M: f32 = 0.115;
/// Elevation of the side view (rad): just above level, so the relief's
/// profile stands against the background.
const SIDE_PITCH_RAD: f32 = 0.1;
/// Distance of the side view (m).
const SIDE_DISTANCE_M: f32 = 0.13;
/// Elevation and distance of the contact close-up.
const CONTACT_PITCH_RAD: f32 = 0.5;
const CONTACT_DISTANCE_M: f32 = 0.075;

/// Where the views look: the relief's centre, the contact on it, and the
/// directions the relief faces.
struct Framing {
    field_centre: Vec3,
    iso_target: Vec3,
    contact: Vec3,
    /// Azimuth (rad) of the relief's up vector, or of the front for a
    /// horizontal relief.
    finger_yaw_rad: f32,
    /// Azimuth (rad) of the side view.
    side_yaw_rad: f32,
    /// Azimuth (rad) of the top view.
    top_yaw_rad: f32,
}

impl Framing {
    fn of(s: &Snapshot) -> Self {
        let g = &s.field;
        let relief = Relief::of(g);
        let sh = s.standard_height_m;
        let u = 0.5 * (g.u_range_m[0] + g.u_range_m[1]);
        let v = 0.5 * (g.v_range_m[0] + g.v_range_m[1]);
        let mid = relief.point(g, sh, u, v, g.min) + relief.up * 0.5 * relief.max_height_m();
        let field_centre = if mid.is_finite() {
            mid
        } else {
            OrbitCamera::default().target
        };
        let contact = relief.on_relief(g, sh, Vec3::from_array(s.fingertip_world_m));
        let contact = if contact.is_finite() {
            contact
        } else {
            field_centre
        };
        let horizontal = relief.up.z.abs() > 0.5;
        // A horizontal relief is seen from the front (+x, the default's
        // side); a vertical one from the side it rises towards.
        let finger_yaw_rad = if horizontal {
            0.0
        } else {
            relief.up.y.atan2(relief.up.x)
        };
        // Side: across the relief's first in-plane axis for a horizontal
        // relief (the sweep is usually along y, seen from +x), along the
        // horizontal in-plane axis for a vertical one.
        let side_yaw_rad = if horizontal { 0.0 } else { finger_yaw_rad };
        // Top: the field's longer side across the screen, as the map inset
        // draws it (y to the right and x down, or x right and y up).
        let long_v =
            (g.v_range_m[1] - g.v_range_m[0]).abs() > (g.u_range_m[1] - g.u_range_m[0]).abs();
        let top_yaw_rad = if horizontal && long_v {
            0.0
        } else {
            -std::f32::consts::FRAC_PI_2
        };
        // The iso view looks a little below the relief, so the device under
        // it is in the frame too.
        let iso_target = field_centre - Vec3::Z * 0.016;
        Self {
            field_centre,
            iso_target,
            contact,
            finger_yaw_rad,
            side_yaw_rad,
            top_yaw_rad,
        }
    }
}

/// A camera given on the command line: a named [`View`] or an orbit around
/// the iso view's target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraChoice {
    /// One of the named views.
    View(View),
    /// Azimuth and elevation (deg) and distance (mm) around the iso target.
    Orbit {
        /// Azimuth around world z (deg), 0 = eye on +x.
        azimuth_deg: f32,
        /// Elevation above the horizontal (deg).
        elevation_deg: f32,
        /// Eye-to-target distance (mm).
        distance_mm: f32,
    },
}

impl Default for CameraChoice {
    fn default() -> Self {
        CameraChoice::View(View::Iso)
    }
}

impl CameraChoice {
    /// Parses `AZIMUTH_DEG,ELEVATION_DEG,DISTANCE_MM`, e.g. `-35,30,200`.
    pub fn parse_orbit(text: &str) -> Result<Self, String> {
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let [az, el, d] = parts.as_slice() else {
            return Err(format!(
                "camera '{text}' is not AZIMUTH_DEG,ELEVATION_DEG,DISTANCE_MM, e.g. -35,30,200"
            ));
        };
        let text = compliance_sim::text::escape(text);
        let num = |s: &str, what: &str| -> Result<f32, String> {
            let s = compliance_sim::text::escape(s);
            let v: f64 = s
                .parse()
                .map_err(|_| format!("camera '{text}': {what} '{s}' is not a number"))?;
            if !v.is_finite() {
                return Err(format!("camera '{text}': {what} must be finite, got {s}"));
            }
            // Beyond f32 (and any sensible angle or distance) before the cast.
            if v.abs() > 1e6 {
                return Err(format!(
                    "camera '{text}': {what} {} is out of range",
                    compliance_sim::text::num(v)
                ));
            }
            Ok(v as f32)
        };
        let (azimuth_deg, elevation_deg, distance_mm) = (
            num(az, "azimuth")?,
            num(el, "elevation")?,
            num(d, "distance")?,
        );
        if !(-360.0..=360.0).contains(&azimuth_deg) {
            return Err(format!(
                "camera '{text}': azimuth must be within -360..360 deg, got {azimuth_deg}"
            ));
        }
        if !(-89.0..=89.0).contains(&elevation_deg) {
            return Err(format!(
                "camera '{text}': elevation must be within -89..89 deg, got {elevation_deg}"
            ));
        }
        let (lo, hi) = (DISTANCE_RANGE_M.0 * 1e3, DISTANCE_RANGE_M.1 * 1e3);
        if !(lo..=hi).contains(&distance_mm) {
            return Err(format!(
                "camera '{text}': distance must be within {lo}..{hi} mm, got {distance_mm}"
            ));
        }
        Ok(CameraChoice::Orbit {
            azimuth_deg,
            elevation_deg,
            distance_mm,
        })
    }

    /// The camera for `snapshot`.
    pub fn camera(&self, snapshot: &Snapshot) -> OrbitCamera {
        match *self {
            CameraChoice::View(v) => v.camera(snapshot),
            CameraChoice::Orbit {
                azimuth_deg,
                elevation_deg,
                distance_mm,
            } => OrbitCamera {
                yaw_rad: azimuth_deg.to_radians(),
                pitch_rad: elevation_deg.to_radians(),
                distance_m: distance_mm * 1e-3,
                ..View::Iso.camera(snapshot)
            },
        }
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
        assert_eq!(cam.distance_m, ZOOM_RANGE_M.1);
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

    #[test]
    fn limits_hold_whatever_the_mouse_does() {
        let mut cam = OrbitCamera::default();
        for _ in 0..200 {
            cam.zoom(1.5);
        }
        assert_eq!(cam.distance_m, ZOOM_RANGE_M.0);
        for _ in 0..200 {
            cam.zoom(0.5);
        }
        assert_eq!(cam.distance_m, ZOOM_RANGE_M.1);
        cam.orbit(0.0, -10.0);
        assert_eq!(cam.pitch_rad, MIN_PITCH_RAD);
        for _ in 0..500 {
            cam.pan(400.0, -300.0, 360.0);
        }
        let (lo, hi) = SCENE_BOX_M;
        assert!(cam.target.cmpge(Vec3::from(lo)).all() && cam.target.cmple(Vec3::from(hi)).all());
        // Wherever the target is, the eye stays above the base plate.
        for pan in [(0.0, 4000.0), (0.0, -4000.0)] {
            cam.pan(pan.0, pan.1, 360.0);
            cam.orbit(0.0, -1.0);
            assert!(cam.eye().z > GROUND_Z_M + 0.002, "{}", cam.eye());
        }
        let mut broken = OrbitCamera {
            target: Vec3::NAN,
            distance_m: f32::INFINITY,
            ..cam
        };
        broken.keep_in_scene();
        assert!(broken.eye().is_finite());
    }

    fn snapshot(name: &str, t: f64) -> Snapshot {
        let mut sim = compliance_sim::Simulation::new(
            compliance_sim::Scenario::load(name).expect("built-in"),
        );
        sim.run_until(t);
        sim.snapshot()
    }

    #[test]
    fn views_parse_and_frame_the_relief() {
        assert_eq!(View::parse("TOP"), Ok(View::Top));
        assert!(
            View::parse("front")
                .unwrap_err()
                .contains("iso, top, side or contact")
        );
        for name in ["fig7", "fig8"] {
            let s = snapshot(name, 20.0);
            let contact = Relief::of(&s.field).on_relief(
                &s.field,
                s.standard_height_m,
                Vec3::from_array(s.fingertip_world_m),
            );
            for view in View::ALL {
                let cam = view.camera(&s);
                // The fingertip's contact is in the frame of every view,
                // away from the edges.
                let p = cam.project(contact, 1280, 720).expect("in front");
                assert!(
                    (100.0..1180.0).contains(&p.x) && (60.0..660.0).contains(&p.y),
                    "{name} {view:?}: contact at {p}"
                );
            }
            // The contact view is a close-up: the fingertip's radius spans
            // many more pixels than in the iso view.
            let near = View::Contact.camera(&s);
            let far = View::Iso.camera(&s);
            assert!((near.eye() - contact).length() < 0.6 * (far.eye() - contact).length());
            // Top looks down, side looks across.
            assert!(View::Top.camera(&s).forward().z < -0.99);
            assert!(View::Side.camera(&s).forward().z.abs() < 0.15);
            // A vertical relief is seen face on from the side it rises towards.
            let up = Relief::of(&s.field).up;
            if up.z.abs() < 0.5 {
                assert!(View::Side.camera(&s).forward().dot(-up) > 0.95);
            }
        }
    }

    #[test]
    fn orbit_cameras_parse_with_limits() {
        let c = CameraChoice::parse_orbit("-35, 30, 200").expect("valid");
        let s = snapshot("fig7", 1.0);
        let cam = c.camera(&s);
        assert!((cam.yaw_rad - (-35f32).to_radians()).abs() < 1e-6);
        assert!((cam.distance_m - 0.2).abs() < 1e-6);
        assert_eq!(cam.target, View::Iso.camera(&s).target);
        for bad in ["1,2", "a,2,3", "0,95,200", "0,0,1e9", "0,nan,100", "0,0,0"] {
            assert!(CameraChoice::parse_orbit(bad).is_err(), "{bad}");
        }
        // A huge azimuth is named, not called infinite (it is beyond f32).
        let e = CameraChoice::parse_orbit("4e200,10,150").unwrap_err();
        assert!(e.contains("4e200") && !e.contains("inf"), "{e}");
        assert!(CameraChoice::parse_orbit("361,10,150").is_err());
    }
}
