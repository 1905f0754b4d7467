//! The stiffness field as a surface in the world: where each grid sample of a
//! [`FieldGrid`] is drawn, and the triangle mesh through them.
//!
//! The grid lies in hand coordinates; the world is the hand frame lifted by
//! the standard height (`Snapshot::hand_to_world`). Every sample is drawn on
//! the field's relief ([`crate::scene::relief`]): its height the displacement the
//! press force causes there, exaggerated.

use compliance_sim::FieldGrid;
use glam::Vec3;

use crate::colormap::normalise;
use crate::scene::relief::Relief;

// Also at its path from before it moved to `grid`.
pub use crate::scene::grid::grid_is_usable;

/// One field vertex: world position, unit normal, normalised value and
/// where on the grid it lies.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FieldVertex {
    /// World position (m).
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Value normalised to the grid's `min..max`.
    pub t: f32,
    /// Grid coordinates (`iu`, `iv`) of the sample.
    pub grid: [f32; 2],
}

/// A triangle mesh of the field surface.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FieldMesh {
    /// One vertex per grid sample used, row-major like the grid.
    pub vertices: Vec<FieldVertex>,
    /// Two triangles per cell, split along the cell's (0, 0)-(1, 1)
    /// diagonal.
    pub indices: Vec<u32>,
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
/// device whose standard height is `standard_height_m`: on the field's
/// relief ([`crate::scene::relief`]).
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
    let k = if iu < grid.nu && iv < grid.nv {
        grid.values
            .get(iv * grid.nu + iu)
            .copied()
            .unwrap_or(grid.min)
    } else {
        grid.min
    };
    Relief::of(grid).point(grid, standard_height_m, u, v, k)
}

/// JND level of a stiffness `k` on a field spanning `min..max`: the number
/// of 15 % steps above `min` (`ln(k / min) / ln 1.15`), so the contour lines
/// at whole levels are the ones the colour bar ticks. 0 where undefined.
pub fn jnd_level(k: f32, min: f32) -> f32 {
    let weber = compliance_sim::world::perception::STIFFNESS_WEBER_FRACTION as f32;
    if !(k.is_finite() && min > 0.0 && k > 0.0) {
        return 0.0;
    }
    (k / min).ln() / (1.0 + weber).ln()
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

/// Builds the surface of `grid` through every sample; empty for an unusable
/// grid.
pub fn build(grid: &FieldGrid, standard_height_m: f32) -> FieldMesh {
    if !grid_is_usable(grid) {
        return FieldMesh::default();
    }
    let all = |n: usize| (0..n).collect::<Vec<_>>();
    build_on(grid, standard_height_m, &all(grid.nu), &all(grid.nv))
}

/// The surface of `grid` through the samples in columns `us` and rows `vs`
/// (increasing, each from the first to the last sample): the same sheet
/// with fewer, larger cells. The value between the kept samples comes from
/// the full grid in the shader, so only the shape is coarser
/// ([`interpolation_error_m`] says by how much). Empty for an unusable grid
/// or fewer than two columns or rows.
pub fn build_on(grid: &FieldGrid, standard_height_m: f32, us: &[usize], vs: &[usize]) -> FieldMesh {
    if !grid_is_usable(grid) || us.len() < 2 || vs.len() < 2 {
        return FieldMesh::default();
    }
    let (nu, nv) = (grid.nu, grid.nv);
    let pos = |iu: usize, iv: usize| sample_world(grid, standard_height_m, iu, iv);
    let mut vertices = Vec::with_capacity(us.len() * vs.len());
    for &iv in vs {
        for &iu in us {
            // Central differences along the grid give the surface tangents.
            let du = pos((iu + 1).min(nu - 1), iv) - pos(iu.saturating_sub(1), iv);
            let dv = pos(iu, (iv + 1).min(nv - 1)) - pos(iu, iv.saturating_sub(1));
            let n = du.cross(dv).normalize_or(Vec3::Z);
            vertices.push(FieldVertex {
                position: pos(iu, iv).to_array(),
                normal: n.to_array(),
                t: sample_t(grid, iu, iv),
                grid: [iu as f32, iv as f32],
            });
        }
    }
    let row = us.len() as u32;
    let mut indices = Vec::with_capacity((us.len() - 1) * (vs.len() - 1) * 6);
    for r in 0..vs.len() as u32 - 1 {
        for c in 0..row - 1 {
            let a = r * row + c;
            let b = a + row;
            indices.extend([a, a + 1, b + 1, a, b + 1, b]);
        }
    }
    FieldMesh { vertices, indices }
}

/// Largest distance (m) between a sample of `grid` and the surface
/// [`build_on`] draws through columns `us` and rows `vs`, at the same grid
/// position; 0 for an unusable grid.
pub fn interpolation_error_m(
    grid: &FieldGrid,
    standard_height_m: f32,
    us: &[usize],
    vs: &[usize],
) -> f32 {
    if !grid_is_usable(grid) {
        return 0.0;
    }
    let pos = |iu: usize, iv: usize| sample_world(grid, standard_height_m, iu, iv);
    let mut worst: f32 = 0.0;
    for rows in vs.windows(2) {
        for cols in us.windows(2) {
            let (u0, u1, v0, v1) = (cols[0], cols[1], rows[0], rows[1]);
            let (p00, p10, p01, p11) = (pos(u0, v0), pos(u1, v0), pos(u0, v1), pos(u1, v1));
            for iv in v0..=v1 {
                for iu in u0..=u1 {
                    let fu = (iu - u0) as f32 / (u1 - u0) as f32;
                    let fv = (iv - v0) as f32 / (v1 - v0) as f32;
                    // The cell's two triangles, as in `build_on`.
                    let drawn = if fu >= fv {
                        p00 + fu * (p10 - p00) + fv * (p11 - p10)
                    } else {
                        p00 + fv * (p01 - p00) + fu * (p11 - p01)
                    };
                    worst = worst.max((pos(iu, iv) - drawn).length());
                }
            }
        }
    }
    worst
}

/// Greedy choice of kept indices 0..n: from each kept index, the farthest
/// next one whose straight line stays within `tolerance` of everything in
/// between (`deviation(i, j)` measures that).
fn greedy(n: usize, tolerance: f32, deviation: impl Fn(usize, usize) -> f32) -> Vec<usize> {
    let mut kept = vec![0];
    let mut i = 0;
    while i + 1 < n {
        let mut j = i + 1;
        while j + 1 < n && deviation(i, j + 1) <= tolerance {
            j += 1;
        }
        kept.push(j);
        i = j;
    }
    kept
}

/// Columns and rows of `grid` for a coarser surface whose shape stays
/// within `tolerance_m` of the full one ([`interpolation_error_m`]): dense
/// where the surface bends, sparse where it is flat. Every column and row
/// for an unusable grid (nothing to drop), and for a tolerance of zero.
pub fn kept_samples(
    grid: &FieldGrid,
    standard_height_m: f32,
    tolerance_m: f32,
) -> (Vec<usize>, Vec<usize>) {
    let all = |n: usize| (0..n).collect::<Vec<_>>();
    if !grid_is_usable(grid) || !(tolerance_m > 0.0) {
        return (all(grid.nu), all(grid.nv));
    }
    let (nu, nv) = (grid.nu, grid.nv);
    let points: Vec<Vec3> = (0..nv)
        .flat_map(|iv| (0..nu).map(move |iu| sample_world(grid, standard_height_m, iu, iv)))
        .collect();
    let p = |iu: usize, iv: usize| points[iv * nu + iu];
    // Worst distance of the samples between a and b from their chord, over
    // every line of samples (rows for columns, columns for rows).
    let chord = |lines: usize, at: &dyn Fn(usize, usize) -> Vec3, a: usize, b: usize| {
        let mut worst: f32 = 0.0;
        for line in 0..lines {
            let (pa, pb) = (at(line, a), at(line, b));
            for k in a + 1..b {
                let f = (k - a) as f32 / (b - a) as f32;
                worst = worst.max((at(line, k) - pa.lerp(pb, f)).length());
            }
        }
        worst
    };
    let along_u = |iv: usize, iu: usize| p(iu, iv);
    let along_v = |iu: usize, iv: usize| p(iu, iv);
    // Each direction gets half the budget; the surface through both is
    // checked, and the budget tightened in the rare case it is exceeded.
    let mut budget = 0.5 * tolerance_m;
    for _ in 0..6 {
        let us = greedy(nu, budget, |a, b| chord(nv, &along_u, a, b));
        let vs = greedy(nv, budget, |a, b| chord(nu, &along_v, a, b));
        if interpolation_error_m(grid, standard_height_m, &us, &vs) <= tolerance_m {
            return (us, vs);
        }
        budget *= 0.5;
    }
    (all(nu), all(nv))
}

/// The normalised value and the [`jnd_level`] of every sample, row-major
/// like the grid (the two-channel texture the field shader reads); empty for
/// an unusable grid.
pub fn values(grid: &FieldGrid) -> Vec<[f32; 2]> {
    if !grid_is_usable(grid) {
        return Vec::new();
    }
    (0..grid.nv)
        .flat_map(|iv| {
            (0..grid.nu).map(move |iu| {
                let k = grid.values[iv * grid.nu + iu];
                [sample_t(grid, iu, iv), jnd_level(k, grid.min)]
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::relief::RELIEF_CLEARANCE_M;
    use compliance_sim::{Axis, Plane};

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
            relief_base_m: 0.004,
            press_n: [0.0, 0.0, 0.0],
            nu: n,
            nv: n,
            values,
            min: 1.0,
            max: 2.0,
            revision: 0,
        }
    }

    /// Drawn height of the peak (2 N/mm) above the floor (1 N/mm) under
    /// the default 1 N: 1 - 0.5 = 0.5 mm, exaggerated x10 (12 wanted).
    const PEAK_LIFT_M: f32 = 0.005;

    #[test]
    fn xy_relief_stands_on_the_centre_plane_and_rises_at_the_peak() {
        let g = grid(Plane::Xy);
        assert_eq!(peak_sample(&g), Some((3, 2)));
        let floor = 0.06 + 0.004 + RELIEF_CLEARANCE_M;
        let low = sample_world(&g, 0.06, 0, 0);
        assert!(
            (low - Vec3::new(-0.01, -0.02, floor)).length() < 1e-7,
            "{low}"
        );
        let peak = sample_world(&g, 0.06, 3, 2);
        assert!(
            (peak - Vec3::new(0.005, -0.01, floor + PEAK_LIFT_M)).length() < 1e-6,
            "{peak}"
        );
        let mesh = build(&g, 0.06);
        assert_eq!(mesh.vertices.len(), 25);
        assert_eq!(mesh.indices.len(), 4 * 4 * 6);
        assert_eq!(mesh.vertices[2 * 5 + 3].t, 1.0);
        assert!(mesh.vertices[0].normal[2] > 0.99);
    }

    #[test]
    fn yz_relief_is_vertical_and_rises_against_the_push() {
        let mut g = grid(Plane::Yz);
        g.axis = Axis::X;
        g.press_n = [1.0, 0.0, 0.0];
        let p = sample_world(&g, 0.06, 4, 0);
        let floor_x = 0.004 - RELIEF_CLEARANCE_M;
        assert!((p - Vec3::new(floor_x, 0.01, 0.04)).length() < 1e-7, "{p}");
        let peak = sample_world(&g, 0.06, 3, 2);
        assert!((peak.x - (floor_x - PEAK_LIFT_M)).abs() < 1e-6, "{peak}");
        let mesh = build(&g, 0.06);
        assert!(
            mesh.vertices
                .iter()
                .all(|v| v.position[0] <= floor_x + 1e-7)
        );
        assert!(mesh.vertices[0].normal[0].abs() > 0.99);
    }

    #[test]
    fn jnd_levels_count_15_percent_steps() {
        assert_eq!(jnd_level(0.5, 0.5), 0.0);
        assert!((jnd_level(0.5 * 1.15, 0.5) - 1.0).abs() < 1e-5);
        assert!((jnd_level(0.5 * 1.15f32.powi(7), 0.5) - 7.0).abs() < 1e-4);
        assert_eq!(jnd_level(f32::NAN, 0.5), 0.0);
        assert_eq!(jnd_level(1.0, 0.0), 0.0);
        let g = grid(Plane::Xy);
        let v = values(&g);
        assert_eq!(v.len(), 25);
        assert_eq!(v[2 * 5 + 3][0], 1.0);
        assert!((v[2 * 5 + 3][1] - 2f32.ln() / 1.15f32.ln()).abs() < 1e-5);
        assert_eq!(v[0], [0.0, 0.0]);
    }

    #[test]
    fn coarser_surfaces_keep_the_corners_and_bound_their_error() {
        let g = grid(Plane::Xy);
        let fine = build(&g, 0.06);
        let all = [0, 1, 2, 3, 4];
        assert_eq!(build_on(&g, 0.06, &all, &all), fine);
        assert_eq!(interpolation_error_m(&g, 0.06, &all, &all), 0.0);
        let coarse = build_on(&g, 0.06, &[0, 3, 4], &[0, 3, 4]);
        assert_eq!(coarse.vertices.len(), 9);
        assert_eq!(coarse.indices.len(), 2 * 2 * 6);
        let corners = |m: &FieldMesh| {
            [0, m.vertices.len() - 1].map(|i| (m.vertices[i].position, m.vertices[i].grid))
        };
        assert_eq!(corners(&fine), corners(&coarse));
        assert_eq!(coarse.vertices[4].grid, [3.0, 3.0]);
        // The peak (3, 2) is not a kept sample: the coarse sheet misses some
        // of its lift, and the error says so.
        let err = interpolation_error_m(&g, 0.06, &[0, 3, 4], &[0, 3, 4]);
        assert!(
            err > 0.1 * PEAK_LIFT_M && err <= PEAK_LIFT_M + 1e-6,
            "{err}"
        );
        for tolerance in [0.0, 1e-5, 1e-4, 1e-3, 1e-2] {
            let (us, vs) = kept_samples(&g, 0.06, tolerance);
            assert!(interpolation_error_m(&g, 0.06, &us, &vs) <= tolerance);
            assert_eq!((us[0], vs[0]), (0, 0));
            assert_eq!((*us.last().unwrap(), *vs.last().unwrap()), (4, 4));
            if tolerance < 0.5 * PEAK_LIFT_M {
                assert!(us.contains(&3) && vs.contains(&2), "{us:?} {vs:?}");
            }
        }
        // A uniform field makes a flat relief: its corners suffice.
        let mut flat = grid(Plane::Yz);
        flat.values = vec![1.0; 25];
        assert_eq!(kept_samples(&flat, 0.06, 1e-6), (vec![0, 4], vec![0, 4]));
        assert_eq!(build_on(&flat, 0.06, &[0, 4], &[0, 4]).indices.len(), 6);
    }

    #[test]
    fn malformed_grids_build_nothing() {
        let mut g = grid(Plane::Xy);
        g.values.pop();
        assert!(build(&g, 0.06).indices.is_empty());
        assert!(build_on(&g, 0.06, &[0, 4], &[0, 4]).indices.is_empty());
        assert!(values(&g).is_empty());
        assert_eq!(peak_sample(&g), None);
        g.nu = 0;
        assert!(!grid_is_usable(&g));
    }
}
