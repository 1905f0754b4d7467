//! [`Snapshot`]: the plain data the renderer and the app read every frame.
//!
//! No GPU types and no references into the simulation: a snapshot can be sent to
//! another thread, stored, or compared. Positions are in the world (base) frame
//! in metres, `f32` where only drawing needs them.

use crate::world::field::{Axis, Plane};

pub use crate::control::fault::{Fault, Reaction};

/// A sampled view of the stiffness field over a plane, for a colour map.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FieldGrid {
    /// Which stiffness entry is shown.
    pub axis: Axis,
    /// The plane of the grid (two translation axes of the hand frame).
    pub plane: Plane,
    /// Range of the first in-plane axis (hand frame, m).
    pub u_range_m: [f32; 2],
    /// Range of the second in-plane axis (hand frame, m).
    pub v_range_m: [f32; 2],
    /// The hand coordinate of the out-of-plane axis where the grid was sampled (m).
    pub offset_m: f32,
    /// The operator centre's hand coordinate on the out-of-plane axis (m):
    /// the plane a relief of the field stands on.
    pub relief_base_m: f32,
    /// The scenario's constant press force in hand axes (N): a relief shows
    /// the displacement it causes.
    pub press_n: [f32; 3],
    /// Samples along u.
    pub nu: usize,
    /// Samples along v.
    pub nv: usize,
    /// Row-major values (index `iv * nu + iu`), N/mm (or N m/rad for rotations).
    pub values: Vec<f32>,
    /// Smallest value the field can take on this axis.
    pub min: f32,
    /// Largest value the field can take on this axis.
    pub max: f32,
    /// Changes whenever the field changes, so a renderer can cache the upload.
    pub revision: u64,
}

/// Everything a frame shows.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Snapshot {
    /// Simulated time (s).
    pub time_s: f64,
    /// True hand pose `[x, y, z, phi, theta, psi]` relative to the standard posture (m, rad).
    pub hand_pose: [f64; 6],
    /// Height of the hand origin above the base plane in the standard posture (m).
    pub standard_height_m: f32,
    /// `world_from_platform` as a column-major 4x4 matrix (m).
    pub world_from_platform: [[f32; 4]; 4],
    /// Base joints in the world frame (m).
    pub base_joints_world_m: [[f32; 3]; 6],
    /// Platform joints in the world frame (m).
    pub platform_joints_world_m: [[f32; 3]; 6],
    /// Platform joint circle radius (m), for drawing the plate.
    pub platform_radius_m: f32,
    /// Base joint circle radius (m), for drawing the plate.
    pub base_radius_m: f32,
    /// Rod displacement of each leg (m).
    pub leg_displacement_m: [f32; 6],
    /// Joint-to-joint length of each leg in the standard posture (m).
    pub leg_standard_length_m: [f32; 6],
    /// Stroke limits (m).
    pub stroke_range_m: [f32; 2],
    /// Chamber pressure deviations `[p1, p2]` of each leg (Pa).
    pub pressures_pa: [[f32; 2]; 6],
    /// Valve command of each leg (V) and its limit.
    pub valve_v: [f32; 6],
    /// Valve limit (V).
    pub valve_limit_v: f32,
    /// True fingertip force in hand axes (N).
    pub force_true_n: [f32; 3],
    /// Estimated fingertip force (disturbance observer) in hand axes (N).
    pub force_est_n: [f32; 3],
    /// True fingertip torque about the hand axes (N m).
    pub torque_true_n_m: [f32; 3],
    /// Estimated fingertip torque about the hand axes (N m).
    pub torque_est_n_m: [f32; 3],
    /// Translational block of the displayed compliance `K(h)^-1` at the
    /// current pose, row by row (m/N): its ellipsoid shows where a force
    /// moves the fingertip, off the force's direction when K is coupled.
    pub compliance_m_per_n: [[f32; 3]; 3],
    /// Fingertip contact point in the world frame (m).
    pub fingertip_world_m: [f32; 3],
    /// The operator's target point in the world frame, when coupled (m).
    pub target_world_m: Option<[f32; 3]>,
    /// Model stiffness along the displayed axis at the current pose (N/mm).
    pub stiffness_model: f32,
    /// Realised stiffness from the true force (N/mm), NaN when undefined.
    pub stiffness_realized_true: f32,
    /// Realised stiffness from the estimated force (N/mm), NaN when undefined.
    pub stiffness_realized_est: f32,
    /// The field on its display plane.
    pub field: FieldGrid,
    /// Recent contact points in the world frame (m), oldest first.
    pub trail_world_m: Vec<[f32; 3]>,
    /// Realised (true force) minus model stiffness at each trail point, as a
    /// fraction of the model (NaN where the displacement is too small to tell).
    pub trail_stiffness_error: Vec<f32>,
    /// Faults the controller detected and reports now (from its readings).
    pub faults: Vec<Fault>,
    /// The controller's reaction now (the strongest of its faults', latched for a vent).
    pub reaction: Reaction,
    /// Ground truth, for display only: the faults injected into the
    /// simulated plant and sensors now (`kind:leg`, legs 1..6).
    pub faults_injected: Vec<String>,
}

impl Snapshot {
    /// The principal axes of [`Self::compliance_m_per_n`]: three unit
    /// directions (hand axes) with the compliance along each (m/N), the
    /// most compliant first; `None` when the matrix is not finite.
    pub fn compliance_axes(&self) -> Option<[([f32; 3], f32); 3]> {
        let c = nalgebra::Matrix3::from_fn(|r, k| f64::from(self.compliance_m_per_n[r][k]));
        if !c.iter().all(|v| v.is_finite()) {
            return None;
        }
        // Symmetric in theory; symmetrised against rounding.
        let e = nalgebra::SymmetricEigen::new((c + c.transpose()) * 0.5);
        let mut order = [0usize, 1, 2];
        order.sort_by(|a, b| e.eigenvalues[*b].total_cmp(&e.eigenvalues[*a]));
        Some(order.map(|i| {
            let v = e.eigenvectors.column(i);
            (
                [v[0] as f32, v[1] as f32, v[2] as f32],
                e.eigenvalues[i] as f32,
            )
        }))
    }

    /// Whether the displayed compliance couples the translation axes (an
    /// off-diagonal entry above 0.1 % of the largest diagonal one): a force
    /// then moves the fingertip off its own direction.
    pub fn compliance_is_coupled(&self) -> bool {
        let c = &self.compliance_m_per_n;
        let diag = (0..3).map(|k| c[k][k].abs()).fold(0.0f32, f32::max);
        (0..3).any(|r| (0..3).any(|k| r != k && c[r][k].abs() > 1e-3 * diag))
    }

    /// Maps a hand-frame point (m) to the world frame, ignoring rotation: the
    /// field's plane is drawn in hand coordinates around the standard posture.
    pub fn hand_to_world(&self, p: [f32; 3]) -> [f32; 3] {
        [p[0], p[1], p[2] + self.standard_height_m]
    }

    /// The inverse of [`Self::hand_to_world`].
    pub fn world_to_hand(&self, p: [f32; 3]) -> [f32; 3] {
        [p[0], p[1], p[2] - self.standard_height_m]
    }
}
