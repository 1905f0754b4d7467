//! The device as drawn: which unit shape goes where, for one [`Snapshot`].
//!
//! Pure CPU and deterministic. Dimensions not in the snapshot (plate
//! thickness, barrel and rod radii) are visual choices of this module. The
//! platform's top surface is its frame's z = 0 plane, so the contact point
//! `fingertip_world_m` lies on it; the platform joints sit on the plate rim.

use compliance_sim::Snapshot;
use glam::{Mat4, Quat, Vec3};

use crate::OrbitCamera;
use crate::colormap::srgb_hex;
use crate::scene::instance::{Instance, Material};
use crate::scene::mesh::Shape;
use crate::scene::relief::Relief;
use crate::scene::trail;

/// Force arrow length per newton (m/N).
pub const FORCE_ARROW_M_PER_N: f32 = 0.006;
/// Joint sphere radius (m).
pub const JOINT_RADIUS_M: f32 = 0.003;
/// Cylinder barrel outer radius (m).
pub const BARREL_RADIUS_M: f32 = 0.0062;
/// Piston rod radius (m).
pub const ROD_RADIUS_M: f32 = 0.0017;
/// Platform plate thickness (m), below the contact surface.
pub const PLATFORM_THICKNESS_M: f32 = 0.005;
/// Fingertip radius (m).
pub const FINGER_RADIUS_M: f32 = 0.0065;
/// Fingertip opacity: light enough that the contact marker and the relief
/// under it show through.
pub const FINGER_OPACITY: f32 = 0.25;
/// Radius (m) of the contact marker's dark ring on the relief.
pub const CONTACT_RING_RADIUS_M: f32 = 0.0011;
/// Largest semi-axis of the compliance ellipsoid (m): it shows the shape
/// and orientation of `K^-1`, scaled to stay readable next to the fingertip.
pub const ELLIPSOID_MAX_SEMI_AXIS_M: f32 = 0.009;
/// Smallest semi-axis drawn (m), so a very stiff direction stays visible.
const ELLIPSOID_MIN_SEMI_AXIS_M: f32 = 0.0006;
/// Compliance ellipsoid colour (sRGB hex) and opacity.
pub const ELLIPSOID_COLOUR: u32 = 0x6fe0c0;
const ELLIPSOID_OPACITY: f32 = 0.28;
/// How far above the relief the operator's target hovers (m).
const TARGET_HOVER_M: f32 = 0.004;
/// How far above the relief the trail's tube runs (m).
const TRAIL_LIFT_M: f32 = 0.0004;

/// Sizes and colours of the parts (sRGB hex).
const BASE_THICKNESS_M: f32 = 0.006;
const BASE_MARGIN_M: f32 = 0.012;
const BARREL_OFFSET_M: f32 = 0.002;
const CAP_LENGTH_M: f32 = 0.003;
const BASE_COLOUR: u32 = 0x34383f;
const MOUNT_COLOUR: u32 = 0x24272c;
const BARREL_COLOUR: u32 = 0xb4bbc4;
const BARREL_HOT_COLOUR: u32 = 0xe8753a;
const CAP_COLOUR: u32 = 0x3c4148;
const ROD_COLOUR: u32 = 0xdfe3e8;
const JOINT_COLOUR: u32 = 0x98a1ac;
const PLATFORM_COLOUR: u32 = 0xe9ebee;
const PLATFORM_RIM_COLOUR: u32 = 0xb9bfc7;
const FINGER_COLOUR: u32 = 0xe6ad8c;
/// True force arrow colour (warm yellow).
pub const FORCE_TRUE_COLOUR: u32 = 0xffd43b;
/// Estimated force arrow colour (cyan).
pub const FORCE_EST_COLOUR: u32 = 0x3bd5ff;
/// Operator target colour (magenta).
pub const TARGET_COLOUR: u32 = 0xff4fa8;
const TRAIL_COLOUR: u32 = 0xff9f43;
const TRAIL_OLD_COLOUR: u32 = 0x7a4a22;
/// At most this many trail segments are drawn (older points are thinned).
const TRAIL_MAX_SEGMENTS: usize = 600;
/// Radius of the trail's tube (m).
pub const TRAIL_RADIUS_M: f32 = 0.00045;
/// How far (in tube radii) the simplified trail may deviate from the
/// contact points: a fifth of the radius cannot be seen at any zoom.
const TRAIL_TOLERANCE_RADII: f32 = 0.2;
/// The trail is drawn in at least this many pieces (when it has as many
/// points), so that its old-to-new colour fade shows no steps.
const TRAIL_FADE_STEPS: usize = 64;

/// One placed shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Part {
    /// Which unit mesh.
    pub shape: Shape,
    /// Where and how it is drawn.
    pub instance: Instance,
    /// Drawn after the opaque parts and the field, alpha-blended.
    pub translucent: bool,
    /// Lies on the floor, below everything else, and keeps its place from
    /// snapshot to snapshot (the base's contact shadow): a renderer that
    /// caches the background for a camera may draw it there, once.
    pub on_ground: bool,
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

fn finite(v: Vec3) -> bool {
    v.is_finite()
}

/// `world_from_model` that maps the unit cylinder/cone (z from 0 to 1) onto
/// the segment `from`..`to` with `radius`.
fn along(from: Vec3, to: Vec3, radius: f32) -> Option<Mat4> {
    let d = to - from;
    let len = d.length();
    if !(len > 1e-7 && finite(from) && finite(to)) {
        return None;
    }
    let rot = Quat::from_rotation_arc(Vec3::Z, d / len);
    Some(Mat4::from_scale_rotation_translation(
        Vec3::new(radius, radius, len),
        rot,
        from,
    ))
}

/// Barrel length (m): as long as the shortest leg at the lower stroke end
/// allows, so the rod never vanishes into the barrel.
pub fn barrel_length_m(snapshot: &Snapshot) -> f32 {
    let shortest = snapshot
        .leg_standard_length_m
        .iter()
        .copied()
        .fold(f32::MAX, f32::min)
        + snapshot.stroke_range_m[0];
    let standard = snapshot
        .leg_standard_length_m
        .iter()
        .copied()
        .fold(0.0, f32::max);
    (shortest - BARREL_OFFSET_M - JOINT_RADIUS_M - 0.002)
        .clamp(0.25 * standard, 0.75 * standard.max(1e-3))
}

struct Parts {
    list: Vec<Part>,
}

impl Parts {
    fn add(
        &mut self,
        shape: Shape,
        m: Option<Mat4>,
        colour: [f32; 4],
        material: Material,
        translucent: bool,
    ) {
        if let Some(m) = m.filter(|m| m.is_finite()) {
            self.list.push(Part {
                shape,
                instance: Instance::new(m, colour, material),
                translucent,
                on_ground: false,
            });
        }
    }

    fn sphere(&mut self, centre: Vec3, radius: f32, colour: [f32; 4], material: Material) {
        let m = finite(centre).then(|| {
            Mat4::from_scale_rotation_translation(Vec3::splat(radius), Quat::IDENTITY, centre)
        });
        self.add(Shape::Sphere, m, colour, material, false);
    }

    /// A thin low-poly line from `from` to `to`.
    fn line(&mut self, from: Vec3, to: Vec3, radius: f32, colour: [f32; 4]) {
        self.add(
            Shape::Tube,
            along(from, to, radius),
            colour,
            Material::MARKER,
            false,
        );
    }

    fn rod(&mut self, from: Vec3, to: Vec3, radius: f32, colour: [f32; 4], material: Material) {
        self.add(
            Shape::Cylinder,
            along(from, to, radius),
            colour,
            material,
            false,
        );
    }

    /// An arrow whose tip is at `tip`, pointing along `dir` with length `len`.
    fn arrow(&mut self, tip: Vec3, dir: Vec3, len: f32, radius: f32, colour: [f32; 4]) {
        let head = (radius * 4.5).min(0.6 * len);
        let tail = tip - dir * len;
        let neck = tip - dir * head;
        self.rod(tail, neck, radius, colour, Material::MARKER);
        self.add(
            Shape::Cone,
            along(neck, tip, radius * 2.6),
            colour,
            Material::MARKER,
            false,
        );
    }
}

/// Every part of the device, the fingertip and the markers for `snapshot`.
/// `camera` only orients the two force arrows side by side on screen.
pub fn build(snapshot: &Snapshot, camera: &OrbitCamera) -> Vec<Part> {
    let s = snapshot;
    let mut p = Parts {
        list: Vec::with_capacity(128),
    };
    let world_from_platform = Mat4::from_cols_array_2d(&s.world_from_platform);
    let platform_up = world_from_platform
        .transform_vector3(Vec3::Z)
        .normalize_or(Vec3::Z);

    // Base plate and the joint mounts on it.
    let base_top = -JOINT_RADIUS_M;
    let base_r = s.base_radius_m + BASE_MARGIN_M;
    p.rod(
        Vec3::new(0.0, 0.0, base_top - BASE_THICKNESS_M),
        Vec3::new(0.0, 0.0, base_top),
        base_r,
        srgb_hex(BASE_COLOUR, 1.0),
        Material::BRUSHED,
    );
    // A soft contact shadow under the base: one disc fading out at its rim.
    let shadow_r = base_r * 1.3;
    let z = base_top - BASE_THICKNESS_M - 0.0012;
    let disc = Mat4::from_scale_rotation_translation(
        Vec3::new(shadow_r, shadow_r, 0.00005),
        Quat::IDENTITY,
        Vec3::new(0.0, 0.0, z),
    );
    p.list.push(Part {
        shape: Shape::Cylinder,
        instance: Instance::new(disc, [0.0, 0.0, 0.0, 0.55], Material::MATTE).with_soft_edge(0.62),
        translucent: true,
        on_ground: true,
    });
    for b in s.base_joints_world_m.map(v3) {
        let foot = Vec3::new(b.x, b.y, base_top);
        p.rod(
            foot - Vec3::Z * 0.0005,
            foot + Vec3::Z * 0.0015,
            JOINT_RADIUS_M * 1.5,
            srgb_hex(MOUNT_COLOUR, 1.0),
            Material::BRUSHED,
        );
        p.sphere(
            b,
            JOINT_RADIUS_M,
            srgb_hex(JOINT_COLOUR, 1.0),
            Material::BRUSHED,
        );
    }

    // Legs: barrel anchored at the base joint, rod reaching the platform joint.
    let barrel_len = barrel_length_m(s);
    for i in 0..6 {
        let b = v3(s.base_joints_world_m[i]);
        let top = v3(s.platform_joints_world_m[i]);
        let d = (top - b).normalize_or(Vec3::Z);
        let start = b + d * BARREL_OFFSET_M;
        let end = start + d * barrel_len;
        let saturation = if s.valve_limit_v > 0.0 {
            (s.valve_v[i].abs() / s.valve_limit_v).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let hot = saturation * saturation;
        let cool = srgb_hex(BARREL_COLOUR, 1.0);
        let warm = srgb_hex(BARREL_HOT_COLOUR, 1.0);
        let colour = std::array::from_fn(|k| cool[k] + (warm[k] - cool[k]) * hot);
        p.rod(start, end, BARREL_RADIUS_M, colour, Material::BRUSHED);
        let cap = srgb_hex(CAP_COLOUR, 1.0);
        p.rod(
            start - d * 0.0005,
            start + d * CAP_LENGTH_M,
            BARREL_RADIUS_M * 1.12,
            cap,
            Material::BRUSHED,
        );
        p.rod(
            end - d * CAP_LENGTH_M,
            end + d * 0.0005,
            BARREL_RADIUS_M * 1.12,
            cap,
            Material::BRUSHED,
        );
        p.rod(
            end - d * CAP_LENGTH_M,
            top,
            ROD_RADIUS_M,
            srgb_hex(ROD_COLOUR, 1.0),
            Material::CHROME,
        );
        p.sphere(
            top,
            JOINT_RADIUS_M,
            srgb_hex(JOINT_COLOUR, 1.0),
            Material::BRUSHED,
        );
    }

    // Platform plate: top surface through the platform origin, joints on its rim.
    let plate_r = (s.platform_radius_m - 0.4 * JOINT_RADIUS_M).max(0.005);
    let plate = world_from_platform
        * Mat4::from_translation(Vec3::new(0.0, 0.0, -PLATFORM_THICKNESS_M))
        * Mat4::from_scale(Vec3::new(plate_r, plate_r, PLATFORM_THICKNESS_M));
    p.add(
        Shape::Cylinder,
        Some(plate),
        srgb_hex(PLATFORM_COLOUR, 1.0),
        Material::MATTE,
        false,
    );
    let rim = world_from_platform
        * Mat4::from_translation(Vec3::new(0.0, 0.0, -PLATFORM_THICKNESS_M - 0.0004))
        * Mat4::from_scale(Vec3::new(plate_r + 0.0006, plate_r + 0.0006, 0.0018));
    p.add(
        Shape::Cylinder,
        Some(rim),
        srgb_hex(PLATFORM_RIM_COLOUR, 1.0),
        Material::BRUSHED,
        false,
    );

    // The fingertip, its trail, target and force arrows are drawn on the
    // field's relief, where the contact point sits on the landscape.
    let relief = Relief::of(&s.field);
    let on_relief = |q: Vec3| relief.on_relief(&s.field, s.standard_height_m, q);
    let contact = on_relief(v3(s.fingertip_world_m));

    // Trail of contact points, faded from old to new.
    let trail: Vec<Vec3> = s
        .trail_world_m
        .iter()
        .map(|q| v3(*q))
        .filter(|q| finite(*q))
        .map(on_relief)
        .collect();
    if trail.len() >= 2 {
        let stride = trail.len().div_ceil(TRAIL_MAX_SEGMENTS).max(1);
        let mut points: Vec<Vec3> = trail.iter().step_by(stride).copied().collect();
        if points.last() != trail.last() {
            points.extend(trail.last().copied());
        }
        // Straight stretches drawn as one tube each (invisibly: within a
        // fifth of the tube's radius), but in at least TRAIL_FADE_STEPS
        // pieces so that the colour fades smoothly.
        let n = points.len() - 1;
        let kept = trail::simplify(
            &points,
            TRAIL_TOLERANCE_RADII * TRAIL_RADIUS_M,
            (n / TRAIL_FADE_STEPS).max(1),
        );
        let (old, new) = (srgb_hex(TRAIL_OLD_COLOUR, 1.0), srgb_hex(TRAIL_COLOUR, 1.0));
        for w in kept.windows(2) {
            // The colour of the segment's newer end, by its age along the trail.
            let a = w[1] as f32 / n as f32;
            let colour = std::array::from_fn(|c| {
                if c == 3 {
                    1.0
                } else {
                    old[c] + (new[c] - old[c]) * a
                }
            });
            let lift = relief.up * TRAIL_LIFT_M;
            p.line(
                points[w[0]] + lift,
                points[w[1]] + lift,
                TRAIL_RADIUS_M,
                colour,
            );
        }
    }

    // Operator target and the coupling spring to the contact point.
    if let Some(t) = s
        .target_world_m
        .map(v3)
        .filter(|t| finite(*t))
        .map(on_relief)
        // Hovering above the relief, so it never covers the contact marker
        // when the spring is slack.
        .map(|t| t + relief.up * TARGET_HOVER_M)
    {
        let colour = srgb_hex(TARGET_COLOUR, 1.0);
        p.sphere(t, 0.0018, colour, Material::MARKER);
        if (t - contact).length() > 0.0005 {
            p.line(contact, t, 0.00035, colour);
        }
    }

    // Force arrows ending at the contact point, side by side on screen.
    let view = camera.forward();
    let forces = [
        (s.force_true_n, FORCE_TRUE_COLOUR, 1.0f32),
        (s.force_est_n, FORCE_EST_COLOUR, -1.0),
    ];
    for (f, hex, side_sign) in forces {
        let f = v3(f);
        let len = f.length() * FORCE_ARROW_M_PER_N;
        if !(len.is_finite() && len > 0.0015) {
            continue;
        }
        let dir = f.normalize();
        let side = dir.cross(view).normalize_or(camera.right_up().0);
        // Far enough apart that the contact marker shows between them.
        let tip = contact + side * side_sign * (CONTACT_RING_RADIUS_M + 0.0012);
        p.arrow(tip, dir, len, 0.00075, srgb_hex(hex, 1.0));
    }

    // The contact point itself: a white dot in a dark ring on the relief,
    // opaque, so the translucent fingertip over it never hides it.
    if finite(contact) {
        let ring = Mat4::from_scale_rotation_translation(
            Vec3::new(CONTACT_RING_RADIUS_M, CONTACT_RING_RADIUS_M, 0.0002),
            Quat::from_rotation_arc(Vec3::Z, relief.up),
            contact,
        );
        p.add(
            Shape::Cylinder,
            Some(ring),
            srgb_hex(0x111317, 1.0),
            Material::MARKER,
            false,
        );
        let dot = Mat4::from_scale_rotation_translation(
            Vec3::new(
                0.6 * CONTACT_RING_RADIUS_M,
                0.6 * CONTACT_RING_RADIUS_M,
                0.0003,
            ),
            Quat::from_rotation_arc(Vec3::Z, relief.up),
            contact,
        );
        p.add(
            Shape::Cylinder,
            Some(dot),
            srgb_hex(0xffffff, 1.0),
            Material::MARKER,
            false,
        );
    }

    // A coupled K: the compliance ellipsoid around the contact point, its
    // axes the principal directions of K^-1, their lengths in proportion to
    // the compliance along each (the longest ELLIPSOID_MAX_SEMI_AXIS_M).
    // A push moves the fingertip towards the long axes, off its direction.
    if s.compliance_is_coupled()
        && finite(contact)
        && let Some(m) = compliance_ellipsoid(s, contact)
    {
        p.add(
            Shape::Sphere,
            Some(m),
            srgb_hex(ELLIPSOID_COLOUR, ELLIPSOID_OPACITY),
            Material::MATTE,
            true,
        );
    }

    // Fingertip: a translucent capsule resting on the contact point, coming
    // from the side the relief faces, tilted as a finger from the operator's
    // side.
    if finite(contact) {
        // Mostly upright (the finger presses from above), leaning towards
        // the side a vertical relief faces, or towards -x over a horizontal one.
        let lean = if relief.up.z.abs() > 0.5 {
            Vec3::NEG_X
        } else {
            relief.up
        };
        let axis = (0.94 * Vec3::Z + 0.34 * lean + 0.2 * platform_up).normalize();
        let bottom_centre = contact + relief.up * FINGER_RADIUS_M;
        let m = Mat4::from_scale_rotation_translation(
            Vec3::splat(FINGER_RADIUS_M),
            Quat::from_rotation_arc(Vec3::Z, axis),
            bottom_centre,
        );
        p.add(
            Shape::Capsule,
            Some(m),
            srgb_hex(FINGER_COLOUR, FINGER_OPACITY),
            Material::SKIN,
            true,
        );
    }
    p.list
}

/// `world_from_model` of the unit sphere stretched into the compliance
/// ellipsoid of `s` at `centre` (hand axes are world axes; see
/// [`Snapshot::hand_to_world`]).
pub fn compliance_ellipsoid(s: &Snapshot, centre: Vec3) -> Option<Mat4> {
    let axes = s.compliance_axes()?;
    let largest = axes[0].1;
    if !(largest.is_finite() && largest > 0.0) {
        return None;
    }
    let scale = ELLIPSOID_MAX_SEMI_AXIS_M / largest;
    let mut cols = axes.map(|(dir, c)| v3(dir) * (c * scale).max(ELLIPSOID_MIN_SEMI_AXIS_M));
    // Right-handed, so the sphere's triangles keep their winding.
    if cols[0].cross(cols[1]).dot(cols[2]) < 0.0 {
        cols[2] = -cols[2];
    }
    // Columns: each principal direction times its semi-axis (a rotation
    // times a scale; the eigenvectors are orthonormal).
    let m = Mat4::from_cols(
        cols[0].extend(0.0),
        cols[1].extend(0.0),
        cols[2].extend(0.0),
        centre.extend(1.0),
    );
    m.is_finite().then_some(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snapshot(t: f64) -> Snapshot {
        let mut sim =
            compliance_sim::Simulation::new(compliance_sim::Scenario::load("fig8").expect("fig8"));
        sim.run_until(t);
        sim.snapshot()
    }

    fn end_of(part: &Part) -> (Vec3, Vec3) {
        let m = Mat4::from_cols_array_2d(&part.instance.world_from_model);
        (m.transform_point3(Vec3::ZERO), m.transform_point3(Vec3::Z))
    }

    #[test]
    fn rods_reach_the_platform_joints_and_barrels_start_at_the_base_joints() {
        let s = snapshot(12.0);
        let parts = build(&s, &OrbitCamera::default());
        let rod_radius = |p: &Part| Vec3::from_slice(&p.instance.world_from_model[0][..3]).length();
        let rods: Vec<_> = parts
            .iter()
            .filter(|p| p.shape == Shape::Cylinder && (rod_radius(p) - ROD_RADIUS_M).abs() < 1e-6)
            .collect();
        assert_eq!(rods.len(), 6);
        for (i, rod) in rods.iter().enumerate() {
            let (_, end) = end_of(rod);
            assert!((end - v3(s.platform_joints_world_m[i])).length() < 1e-6);
        }
        let barrels: Vec<_> = parts
            .iter()
            .filter(|p| {
                p.shape == Shape::Cylinder && (rod_radius(p) - BARREL_RADIUS_M).abs() < 1e-6
            })
            .collect();
        assert_eq!(barrels.len(), 6);
        let len = barrel_length_m(&s);
        for (i, barrel) in barrels.iter().enumerate() {
            let (start, end) = end_of(barrel);
            assert!((start - v3(s.base_joints_world_m[i])).length() < BARREL_OFFSET_M + 1e-6);
            assert!(
                ((end - start).length() - len).abs() < 1e-6,
                "barrel length is fixed"
            );
        }
    }

    #[test]
    fn visible_rod_follows_the_leg_length() {
        // The rods as `build` places them: each runs from the barrel's end
        // (its cap) to the platform joint, so its visible length changes
        // exactly as the joint-to-joint length does.
        let rod_ends = |s: &Snapshot| -> Vec<(Vec3, Vec3)> {
            build(s, &OrbitCamera::default())
                .iter()
                .filter(|p| {
                    p.shape == Shape::Cylinder
                        && (Vec3::from_slice(&p.instance.world_from_model[0][..3]).length()
                            - ROD_RADIUS_M)
                            .abs()
                            < 1e-7
                })
                .map(end_of)
                .collect()
        };
        let (rest, pressed) = (snapshot(0.0), snapshot(12.0));
        let (a, b) = (rod_ends(&rest), rod_ends(&pressed));
        assert_eq!((a.len(), b.len()), (6, 6));
        for (s, ends) in [(&rest, &a), (&pressed, &b)] {
            for (i, (bottom, top)) in ends.iter().enumerate() {
                let base = v3(s.base_joints_world_m[i]);
                let joint = v3(s.platform_joints_world_m[i]);
                let d = (joint - base).normalize();
                let cap = base + d * (BARREL_OFFSET_M + barrel_length_m(s) - CAP_LENGTH_M);
                assert!(
                    (*top - joint).length() < 1e-6,
                    "leg {i}: rod top {top} vs joint {joint}"
                );
                assert!(
                    (*bottom - cap).length() < 1e-6,
                    "leg {i}: rod bottom {bottom} vs {cap}"
                );
            }
        }
        for i in 0..6 {
            let leg = |s: &Snapshot| {
                (v3(s.platform_joints_world_m[i]) - v3(s.base_joints_world_m[i])).length()
            };
            let visible = |e: &(Vec3, Vec3)| (e.1 - e.0).length();
            let d_visible = visible(&b[i]) - visible(&a[i]);
            assert!(
                (d_visible - (leg(&pressed) - leg(&rest))).abs() < 1e-6,
                "leg {i}: the rod grew {d_visible} m, the leg {} m",
                leg(&pressed) - leg(&rest)
            );
            assert!(
                pressed.leg_displacement_m[i].abs() > 1e-5,
                "leg {i} did not move"
            );
        }
    }

    #[test]
    fn both_force_arrows_end_near_the_contact_point() {
        let s = snapshot(12.0);
        let parts = build(&s, &OrbitCamera::default());
        let cones: Vec<_> = parts.iter().filter(|p| p.shape == Shape::Cone).collect();
        assert_eq!(cones.len(), 2);
        // The contact as drawn: on the relief.
        let contact =
            Relief::of(&s.field).on_relief(&s.field, s.standard_height_m, v3(s.fingertip_world_m));
        for cone in cones {
            let (_, tip) = end_of(cone);
            let d = (tip - contact).length();
            // Beside the contact marker, not over it.
            assert!(d > CONTACT_RING_RADIUS_M && d < 0.003, "{d}");
        }
        let translucent: Vec<Shape> = parts
            .iter()
            .filter(|p| p.translucent)
            .map(|p| p.shape)
            .collect();
        assert_eq!(
            translucent,
            [Shape::Cylinder, Shape::Capsule],
            "the shadow and the fingertip are translucent"
        );
    }

    #[test]
    fn trail_is_simplified_but_ends_at_the_newest_point_and_fades_smoothly() {
        let s = snapshot(30.0);
        let relief = Relief::of(&s.field);
        let trail: Vec<Vec3> = s
            .trail_world_m
            .iter()
            .map(|q| relief.on_relief(&s.field, s.standard_height_m, v3(*q)))
            .collect();
        assert!(trail.len() > 4 * TRAIL_FADE_STEPS, "a long trail");
        let parts = build(&s, &OrbitCamera::default());
        let tubes: Vec<&Part> = parts
            .iter()
            .filter(|p| {
                p.shape == Shape::Tube
                    && (Vec3::from_slice(&p.instance.world_from_model[0][..3]).length()
                        - TRAIL_RADIUS_M)
                        .abs()
                        < 1e-7
            })
            .collect();
        assert!(
            (TRAIL_FADE_STEPS..trail.len() / 2).contains(&tubes.len()),
            "{} tubes for {} points",
            tubes.len(),
            trail.len()
        );
        let lift = relief.up * TRAIL_LIFT_M;
        let (first, _) = end_of(tubes[0]);
        let (_, last) = end_of(tubes[tubes.len() - 1]);
        assert!((first - lift - trail[0]).length() < 1e-6);
        assert!((last - lift - trail[trail.len() - 1]).length() < 1e-6);
        // Joined end to end, each within tolerance of the trail, and the
        // colour brightening from old to new in small steps.
        for w in tubes.windows(2) {
            assert!((end_of(w[0]).1 - end_of(w[1]).0).length() < 1e-6);
            let (a, b) = (w[0].instance.colour, w[1].instance.colour);
            assert!(b[0] > a[0] && b[0] - a[0] < 0.05, "{a:?} -> {b:?}");
        }
        for p in &trail {
            let d = tubes
                .iter()
                .map(|t| {
                    let (a, b) = end_of(t);
                    crate::scene::trail::distance_to_segment(*p + lift, a, b)
                })
                .fold(f32::MAX, f32::min);
            assert!(
                d <= TRAIL_TOLERANCE_RADII * TRAIL_RADIUS_M + 1e-6,
                "{p} {d}"
            );
        }
    }

    #[test]
    fn a_coupled_k_draws_its_compliance_ellipsoid_along_its_principal_axes() {
        let ellipsoids = |name: &str| -> Vec<Part> {
            let mut sim = compliance_sim::Simulation::new(
                compliance_sim::Scenario::load(name).expect("built-in"),
            );
            sim.run_until(3.0);
            let s = sim.snapshot();
            build(&s, &OrbitCamera::default())
                .into_iter()
                .filter(|p| {
                    p.shape == Shape::Sphere
                        && p.translucent
                        && p.instance.colour[..3] == srgb_hex(ELLIPSOID_COLOUR, 1.0)[..3]
                })
                .collect()
        };
        assert!(ellipsoids("fig7").is_empty(), "fig7's K is diagonal");
        let e = ellipsoids("fig7-rotated");
        assert_eq!(e.len(), 1);
        let m = Mat4::from_cols_array_2d(&e[0].instance.world_from_model);
        // fig7-rotated: principal compliances 10, 10, 2 mm/N; the stiff axis
        // is z rotated 30 deg about y, (sin 30, 0, cos 30).
        let stiff = Vec3::new(0.5, 0.0, 3f32.sqrt() / 2.0);
        let cols = [
            m.x_axis.truncate(),
            m.y_axis.truncate(),
            m.z_axis.truncate(),
        ];
        let shortest = cols
            .iter()
            .min_by(|a, b| a.length().total_cmp(&b.length()))
            .unwrap();
        assert!(
            shortest.normalize().dot(stiff).abs() > 0.9999,
            "{shortest} vs {stiff}"
        );
        assert!((shortest.length() - ELLIPSOID_MAX_SEMI_AXIS_M * 0.2).abs() < 1e-5);
        let longest = cols.iter().map(|c| c.length()).fold(0.0, f32::max);
        assert!((longest - ELLIPSOID_MAX_SEMI_AXIS_M).abs() < 1e-6);
        assert!(m.determinant() > 0.0, "right-handed");
    }

    #[test]
    fn non_finite_input_is_skipped_not_drawn() {
        let mut s = snapshot(0.0);
        s.platform_joints_world_m[2] = [f32::NAN; 3];
        s.force_true_n = [f32::INFINITY, 0.0, 0.0];
        let parts = build(&s, &OrbitCamera::default());
        assert!(parts.iter().all(|p| {
            p.instance
                .world_from_model
                .iter()
                .flatten()
                .all(|v| v.is_finite())
        }));
    }
}
