//! The stiffness field as a surface in the world: where each grid sample of a
//! [`FieldGrid`] is drawn, and the triangle mesh through them.
//!
//! The grid lies in hand coordinates; the world is the hand frame lifted by
//! the standard height (`Snapshot::hand_to_world`). An `xy` grid is drawn at
//! the platform's surface height in the standard posture and lifted by value
//! (up to [`FIELD_LIFT_M`]) so stiff regions read as a raised ridge of the
//! virtual object. `yz` and `xz` grids are flat vertical sheets at the hand's
//! out-of-plane coordinate `offset_m`.

use compliance_sim::{FieldGrid, Plane};
use glam::Vec3;

use crate::colormap::normalise;

/// Height (m) an `xy` sheet rises at the field's maximum.
pub const FIELD_LIFT_M: f32 = 0.003;

/// One field vertex: world position, unit normal, normalised value.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FieldVertex {
    /// World position (m).
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Value normalised to the grid's `min..max`.
    pub t: f32,
}

/// A triangle mesh of the field surface.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FieldMesh {
    /// One vertex per grid sample, row-major like the grid.
    pub vertices: Vec<FieldVertex>,
    /// Two triangles per grid cell.
    pub indices: Vec<u32>,
}

/// True when the grid's sizes and value count agree and it has at least 2x2 samples.
pub fn grid_is_usable(grid: &FieldGrid) -> bool {
    grid.nu >= 2 && grid.nv >= 2 && grid.nu.checked_mul(grid.nv) == Some(grid.values.len())
}

/// Normalised value of sample (`iu`, `iv`), 0 when out of range.
pub fn sample_t(grid: &FieldGrid, iu: usize, iv: usize) -> f32 {
    if iu >= grid.nu || iv >= grid.nv {
        return 0.0;
    }
    grid.values
        .get(iv * grid.nu + iu)
        .map_or(0.0, |v| normalise(*v, grid.min, grid.max))
}

/// World position (m) where sample (`iu`, `iv`) of `grid` is drawn, for a
/// device whose standard height is `standard_height_m`.
pub fn sample_world(grid: &FieldGrid, standard_height_m: f32, iu: usize, iv: usize) -> Vec3 {
    let frac = |i: usize, n: usize| {
        if n > 1 {
            i as f32 / (n - 1) as f32
        } else {
            0.5
        }
    };
    let u = grid.u_range_m[0] + (grid.u_range_m[1] - grid.u_range_m[0]) * frac(iu, grid.nu);
    let v = grid.v_range_m[0] + (grid.v_range_m[1] - grid.v_range_m[0]) * frac(iv, grid.nv);
    let hand = match grid.plane {
        Plane::Xy | Plane::Xyz => Vec3::new(u, v, FIELD_LIFT_M * sample_t(grid, iu, iv)),
        Plane::Yz => Vec3::new(grid.offset_m, u, v),
        Plane::Xz => Vec3::new(u, grid.offset_m, v),
    };
    hand + Vec3::new(0.0, 0.0, standard_height_m)
}

/// Grid indices (`iu`, `iv`) of the largest value (first one on ties).
pub fn peak_sample(grid: &FieldGrid) -> Option<(usize, usize)> {
    if !grid_is_usable(grid) {
        return None;
    }
    let (i, _) = grid
        .values
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .fold(None, |best: Option<(usize, f32)>, (i, &v)| match best {
            Some((_, b)) if b >= v => best,
            _ => Some((i, v)),
        })?;
    Some((i % grid.nu, i / grid.nu))
}

/// Builds the surface of `grid`; empty for an unusable grid.
pub fn build(grid: &FieldGrid, standard_height_m: f32) -> FieldMesh {
    if !grid_is_usable(grid) {
        return FieldMesh::default();
    }
    let (nu, nv) = (grid.nu, grid.nv);
    let pos = |iu: usize, iv: usize| sample_world(grid, standard_height_m, iu, iv);
    let mut vertices = Vec::with_capacity(nu * nv);
    for iv in 0..nv {
        for iu in 0..nu {
            // Central differences along the grid give the surface tangents.
            let du = pos((iu + 1).min(nu - 1), iv) - pos(iu.saturating_sub(1), iv);
            let dv = pos(iu, (iv + 1).min(nv - 1)) - pos(iu, iv.saturating_sub(1));
            let n = du.cross(dv).normalize_or(Vec3::Z);
            vertices.push(FieldVertex {
                position: pos(iu, iv).to_array(),
                normal: n.to_array(),
                t: sample_t(grid, iu, iv),
            });
        }
    }
    let mut indices = Vec::with_capacity((nu - 1) * (nv - 1) * 6);
    for iv in 0..nv - 1 {
        for iu in 0..nu - 1 {
            let a = (iv * nu + iu) as u32;
            let b = a + nu as u32;
            indices.extend([a, a + 1, b + 1, a, b + 1, b]);
        }
    }
    FieldMesh { vertices, indices }
}

#[cfg(test)]
mod tests {
    use super::*;
    use compliance_sim::Axis;

    fn grid(plane: Plane) -> FieldGrid {
        let n = 5;
        let values = (0..n * n)
            .map(|i| if i == 2 * n + 3 { 2.0 } else { 1.0 })
            .collect();
        FieldGrid {
            axis: Axis::Z,
            plane,
            u_range_m: [-0.01, 0.01],
            v_range_m: [-0.02, 0.0],
            offset_m: 0.004,
            nu: n,
            nv: n,
            values,
            min: 1.0,
            max: 2.0,
            revision: 0,
        }
    }

    #[test]
    fn xy_sheet_sits_at_standard_height_and_lifts_at_the_peak() {
        let g = grid(Plane::Xy);
        assert_eq!(peak_sample(&g), Some((3, 2)));
        let low = sample_world(&g, 0.06, 0, 0);
        assert!(
            (low - Vec3::new(-0.01, -0.02, 0.06)).length() < 1e-7,
            "{low}"
        );
        let peak = sample_world(&g, 0.06, 3, 2);
        assert!(
            (peak - Vec3::new(0.005, -0.01, 0.06 + FIELD_LIFT_M)).length() < 1e-7,
            "{peak}"
        );
        let mesh = build(&g, 0.06);
        assert_eq!(mesh.vertices.len(), 25);
        assert_eq!(mesh.indices.len(), 4 * 4 * 6);
        assert_eq!(mesh.vertices[2 * 5 + 3].t, 1.0);
        assert!(mesh.vertices[0].normal[2] > 0.99);
    }

    #[test]
    fn yz_sheet_is_vertical_at_the_offset() {
        let g = grid(Plane::Yz);
        let p = sample_world(&g, 0.06, 4, 0);
        assert!((p - Vec3::new(0.004, 0.01, 0.04)).length() < 1e-7, "{p}");
        let mesh = build(&g, 0.06);
        assert!(
            mesh.vertices
                .iter()
                .all(|v| (v.position[0] - 0.004).abs() < 1e-7)
        );
        assert!(mesh.vertices.iter().all(|v| v.normal[0].abs() > 0.99));
    }

    #[test]
    fn malformed_grids_build_nothing() {
        let mut g = grid(Plane::Xy);
        g.values.pop();
        assert!(build(&g, 0.06).indices.is_empty());
        assert_eq!(peak_sample(&g), None);
        g.nu = 0;
        assert!(!grid_is_usable(&g));
    }
}
