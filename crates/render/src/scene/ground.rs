//! The ground grid under the device: thin lines on the floor every
//! [`GRID_SPACING_M`], so that the scale and the floor stay readable
//! however the camera turns. Parts on the ground (see
//! [`Part::on_ground`]): a renderer draws them into its cached background.

use glam::{Mat4, Quat, Vec3};

use crate::colormap::srgb_hex;
use crate::scene::camera::GROUND_Z_M;
use crate::scene::device_model::Part;
use crate::scene::instance::{Instance, Material};
use crate::scene::mesh::Shape;

/// Distance between two grid lines (m).
pub const GRID_SPACING_M: f32 = 0.01;
/// Lines on each side of the centre line: the grid spans +/- this many spacings.
const HALF_LINES: i32 = 8;
/// Radius of a line's tube (m).
const LINE_RADIUS_M: f32 = 0.00022;
/// Line colour (sRGB hex) and opacity; the centre lines are brighter.
const LINE_COLOUR: u32 = 0x8a93a0;
const LINE_OPACITY: f32 = 0.35;
const AXIS_OPACITY: f32 = 0.6;
/// The grid lies just under the base's contact shadow.
const LIFT_M: f32 = -0.0022;

/// The grid's lines, as translucent parts on the ground.
pub fn parts() -> Vec<Part> {
    let half = HALF_LINES as f32 * GRID_SPACING_M;
    let z = GROUND_Z_M + LIFT_M;
    let mut out = Vec::with_capacity(4 * HALF_LINES as usize + 2);
    for k in -HALF_LINES..=HALF_LINES {
        let c = k as f32 * GRID_SPACING_M;
        let alpha = if k == 0 { AXIS_OPACITY } else { LINE_OPACITY };
        for (from, to) in [
            (Vec3::new(c, -half, z), Vec3::new(c, half, z)),
            (Vec3::new(-half, c, z), Vec3::new(half, c, z)),
        ] {
            let d = to - from;
            let m = Mat4::from_scale_rotation_translation(
                Vec3::new(LINE_RADIUS_M, LINE_RADIUS_M, d.length()),
                Quat::from_rotation_arc(Vec3::Z, d.normalize()),
                from,
            );
            out.push(Part {
                shape: Shape::Tube,
                instance: Instance::new(m, srgb_hex(LINE_COLOUR, alpha), Material::MATTE),
                translucent: true,
                on_ground: true,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_lie_on_the_floor_every_spacing() {
        let p = parts();
        assert_eq!(p.len(), 2 * (2 * HALF_LINES as usize + 1));
        for part in &p {
            let start = Vec3::from_slice(&part.instance.world_from_model[3][..3]);
            assert!(part.on_ground && part.translucent);
            assert!((start.z - (GROUND_Z_M + LIFT_M)).abs() < 1e-6);
            let on_grid = |x: f32| ((x / GRID_SPACING_M).round() * GRID_SPACING_M - x).abs() < 1e-6;
            assert!(on_grid(start.x) && on_grid(start.y), "{start}");
        }
    }
}
