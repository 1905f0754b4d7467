//! The stiffness field as a relief: where each point of a [`FieldGrid`] is
//! drawn in the world, and where the fingertip touches it.
//!
//! The height of the relief is the displacement the scenario's press force
//! `F` causes, `F / K`, measured from the softest point: `h = F / K_min - F / K`
//! (mm, >= 0). That is the "projection" the paper says the person feels: a
//! region twice as stiff sinks half as far, and a ridge of stiffness reads as
//! a ridge under the fingertip. It saturates where K is large, as the finger's
//! sinking does. The height is exaggerated by [`Relief::exaggeration`], the
//! step of 1, 2, 3, 5, 10, ... that brings the tallest point nearest to
//! [`RELIEF_TARGET_HEIGHT_M`], and the HUD states it.
//!
//! The relief is fixed in the world: its in-plane coordinates are the hand
//! frame's (the field's own), it stands on the plane through the operator
//! centre normal to the field's plane, [`RELIEF_CLEARANCE_M`] away from it on
//! the side the finger presses from, and rises towards the finger. The
//! fingertip, its force arrows and its trail are drawn on the relief
//! ([`Relief::on_relief`]), so the contact point sits on the landscape.

use compliance_sim::FieldGrid;
use glam::Vec3;

// Also at their path from before they moved to `grid`.
pub use crate::scene::grid::{plane_axes, stiffness_at};

/// Gap (m) between the plane the relief stands on and its softest point.
pub const RELIEF_CLEARANCE_M: f32 = 0.0015;
/// Height (m) the exaggeration aims the tallest point of the relief at.
pub const RELIEF_TARGET_HEIGHT_M: f32 = 0.006;
/// Force (N) the relief is computed for when the scenario presses with none
/// along the displayed axis.
pub const DEFAULT_PRESS_N: f32 = 1.0;
/// The exaggeration factors offered, smallest first.
const STEPS: [f32; 12] = [
    1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 30.0, 50.0, 100.0, 200.0, 300.0, 500.0,
];

/// How a grid becomes a relief.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relief {
    /// Index (0 x, 1 y, 2 z) of the hand axis normal to the field's plane.
    pub normal_axis: usize,
    /// Unit vector (world = hand axes) the relief rises along: towards the finger.
    pub up: Vec3,
    /// Force whose displacement the height shows (N, > 0).
    pub force_n: f32,
    /// Drawn height per real displacement.
    pub exaggeration: f32,
    /// Real displacement range shown, `F / K_max ..= F / K_min` (mm).
    pub sink_range_mm: [f32; 2],
    /// Hand coordinate (m) of the plane the relief stands on, on `normal_axis`.
    pub base_m: f32,
    /// The field is a rotational stiffness (N m/rad): no force sinks into
    /// it, and the height shows 1 / K on the scale of [`Self::force_n`] = 1.
    pub rotational: bool,
}

impl Relief {
    /// The relief of `grid`.
    pub fn of(grid: &FieldGrid) -> Self {
        let (_, _, n) = plane_axes(grid.plane);
        let press_normal = grid.press_n[n];
        // Rises against the press: towards where the finger comes from.
        let sign = if press_normal > 0.0 { -1.0 } else { 1.0 };
        let mut up = Vec3::ZERO;
        up[n] = sign;
        let along = grid.press_n[grid.axis.index().min(2)].abs();
        let force_n = if grid.axis.is_translation() && along > 1e-3 && along.is_finite() {
            along
        } else {
            DEFAULT_PRESS_N
        };
        let k_min = grid.min.max(1e-3);
        let k_max = grid.max.max(k_min);
        let sink_range_mm = [force_n / k_max, force_n / k_min];
        let range_m = (sink_range_mm[1] - sink_range_mm[0]) * 1e-3;
        let exaggeration = if range_m > 1e-9 {
            let want = RELIEF_TARGET_HEIGHT_M / range_m;
            STEPS
                .iter()
                .copied()
                .min_by(|a, b| {
                    (a.ln() - want.ln())
                        .abs()
                        .total_cmp(&(b.ln() - want.ln()).abs())
                })
                .unwrap_or(1.0)
        } else {
            1.0
        };
        Self {
            rotational: !grid.axis.is_translation(),
            normal_axis: n,
            up,
            force_n,
            exaggeration,
            sink_range_mm,
            base_m: if grid.relief_base_m.is_finite() {
                grid.relief_base_m
            } else {
                0.0
            },
        }
    }

    /// Drawn height (m) above the clearance plane of a stiffness `k` (N/mm).
    pub fn height_m(&self, k: f32) -> f32 {
        if !(k.is_finite() && k > 0.0) {
            return 0.0;
        }
        let sink_mm = self.force_n / k.max(1e-6);
        let h_mm = (self.sink_range_mm[1] - sink_mm).clamp(0.0, self.sink_range_mm[1]);
        self.exaggeration * h_mm * 1e-3
    }

    /// Tallest drawn height (m) above the clearance plane.
    pub fn max_height_m(&self) -> f32 {
        self.exaggeration * (self.sink_range_mm[1] - self.sink_range_mm[0]) * 1e-3
    }

    /// World point (m) of the relief at in-plane hand coordinates (`u`, `v`)
    /// where the stiffness is `k`, for a device of standard height
    /// `standard_height_m`.
    pub fn point(&self, grid: &FieldGrid, standard_height_m: f32, u: f32, v: f32, k: f32) -> Vec3 {
        let (ua, va, n) = plane_axes(grid.plane);
        let mut hand = Vec3::ZERO;
        hand[ua] = u;
        hand[va] = v;
        hand[n] = self.base_m;
        hand += self.up * (RELIEF_CLEARANCE_M + self.height_m(k));
        hand + Vec3::Z * standard_height_m
    }

    /// Where a world point `world` (a contact point, m) is drawn on the
    /// relief: its in-plane coordinates kept, lifted onto the surface.
    pub fn on_relief(&self, grid: &FieldGrid, standard_height_m: f32, world: Vec3) -> Vec3 {
        let (ua, va, _) = plane_axes(grid.plane);
        let hand = world - Vec3::Z * standard_height_m;
        let k = stiffness_at(grid, hand[ua], hand[va]).unwrap_or(grid.min);
        self.point(grid, standard_height_m, hand[ua], hand[va], k)
    }

    /// One line for the HUD: what the height shows and its exaggeration.
    pub fn caption(&self) -> String {
        let e = self.exaggeration.round() as i64;
        if self.rotational {
            // A torque turns, it does not sink: the height is 1 / K, higher
            // where stiffer, as for a force.
            format!("relief: higher = stiffer (1/K), x{e}")
        } else {
            format!("relief: sink under {:.1} N, x{e}", self.force_n)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use compliance_sim::{Scenario, Simulation};

    fn grid(name: &str) -> FieldGrid {
        let mut sim = Simulation::new(Scenario::load(name).expect("built-in"));
        sim.snapshot().field
    }

    #[test]
    fn fig7_relief_is_the_sink_under_2_n_exaggerated_twice() {
        let g = grid("fig7");
        let r = Relief::of(&g);
        assert_eq!(r.normal_axis, 2);
        assert_eq!(r.up, Vec3::Z, "pressed down: rises up");
        assert!((r.force_n - 2.0).abs() < 1e-6);
        // 2 N on 0.5..1.5 N/mm: 1.333..4 mm of sinking, 2.667 mm of relief;
        // x2 is the step nearest to 6 mm.
        assert!(
            (r.sink_range_mm[0] - 4.0 / 3.0).abs() < 1e-5,
            "{:?}",
            r.sink_range_mm
        );
        assert!((r.sink_range_mm[1] - 4.0).abs() < 1e-5);
        assert_eq!(r.exaggeration, 2.0);
        assert_eq!(r.height_m(0.5), 0.0);
        // K = 1 N/mm sinks 2 mm: 2 mm above the softest, drawn 4 mm.
        assert!((r.height_m(1.0) - 0.004).abs() < 1e-7);
        assert!((r.max_height_m() - 2.0 * (4.0 - 4.0 / 3.0) * 1e-3).abs() < 1e-7);
        assert_eq!(r.caption(), "relief: sink under 2.0 N, x2");
        // twist's field is K_psi (N m/rad): no "sink under 1.0 N" there.
        let twist = Relief::of(&grid("twist"));
        assert!(twist.rotational && twist.caption().starts_with("relief: higher = stiffer"));
    }

    #[test]
    fn fig8_relief_rises_against_the_x_push() {
        let g = grid("fig8");
        let r = Relief::of(&g);
        assert_eq!(r.normal_axis, 0);
        assert_eq!(r.up, Vec3::NEG_X, "pushed along +x: rises towards -x");
        // 1 N on 0.5..2 N/mm: 0.5..2 mm, 1.5 mm of relief, x5 nearest 6 mm
        // in log terms (x3 gives 4.5 mm, x5 7.5 mm).
        assert!((r.force_n - 1.0).abs() < 1e-6);
        assert_eq!(r.exaggeration, 5.0);
    }

    #[test]
    fn the_contact_is_lifted_onto_the_surface_at_its_stiffness() {
        let g = grid("fig7");
        let r = Relief::of(&g);
        // The peak of Eq. 6 is at the origin: the contact there sits on the
        // top of the relief.
        let top = r.on_relief(&g, 0.06, Vec3::new(0.0, 0.0, 0.0587));
        let k = stiffness_at(&g, 0.0, 0.0).expect("inside");
        assert!((k - 1.5).abs() < 0.01, "{k}");
        assert!((top.z - (0.06 + RELIEF_CLEARANCE_M + r.height_m(k))).abs() < 1e-7);
        assert!(top.x.abs() < 1e-9 && top.y.abs() < 1e-9);
        // Far out on the flank the field is 0.5 N/mm: the relief's floor.
        let low = r.on_relief(&g, 0.06, Vec3::new(0.0, 0.015, 0.056));
        assert!((low.z - (0.06 + RELIEF_CLEARANCE_M)).abs() < 2e-5, "{low}");
        // Bilinear interpolation reproduces a sample exactly.
        let (u, v) = (g.u_range_m[0], g.v_range_m[0]);
        assert_eq!(stiffness_at(&g, u, v), Some(g.values[0]));
    }
}
