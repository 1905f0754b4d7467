//! Reading a [`FieldGrid`]: whether it can be drawn at all, which hand axes
//! its plane spans, and its stiffness between samples. Shared by the
//! relief, the field mesh and the map inset.

use compliance_sim::{FieldGrid, Plane};

/// True when the grid's sizes and value count agree and it has at least 2x2 samples.
pub fn grid_is_usable(grid: &FieldGrid) -> bool {
    grid.nu >= 2 && grid.nv >= 2 && grid.nu.checked_mul(grid.nv) == Some(grid.values.len())
}

/// Bilinear interpolation of the grid's values (N/mm) at in-plane hand
/// coordinates (`u`, `v`) (m), clamped to the grid; `None` for an unusable grid.
pub fn stiffness_at(grid: &FieldGrid, u: f32, v: f32) -> Option<f32> {
    if !grid_is_usable(grid) {
        return None;
    }
    let frac = |x: f32, r: [f32; 2], n: usize| {
        let span = r[1] - r[0];
        let f = if span.abs() > 0.0 {
            (x - r[0]) / span
        } else {
            0.0
        };
        (f.clamp(0.0, 1.0) * (n - 1) as f32).clamp(0.0, (n - 1) as f32)
    };
    let (fu, fv) = (
        frac(u, grid.u_range_m, grid.nu),
        frac(v, grid.v_range_m, grid.nv),
    );
    let (iu, iv) = (
        (fu.floor() as usize).min(grid.nu - 2),
        (fv.floor() as usize).min(grid.nv - 2),
    );
    let (a, b) = (fu - iu as f32, fv - iv as f32);
    let k = |du: usize, dv: usize| grid.values[(iv + dv) * grid.nu + iu + du];
    let value = (1.0 - a) * (1.0 - b) * k(0, 0)
        + a * (1.0 - b) * k(1, 0)
        + (1.0 - a) * b * k(0, 1)
        + a * b * k(1, 1);
    value.is_finite().then_some(value)
}

/// The in-plane hand axes (u, v) and the normal one of `plane`.
pub fn plane_axes(plane: Plane) -> (usize, usize, usize) {
    match plane {
        Plane::Xy | Plane::Xyz => (0, 1, 2),
        Plane::Yz => (1, 2, 0),
        Plane::Xz => (0, 2, 1),
    }
}
