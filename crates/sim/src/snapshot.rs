//! [`Snapshot`]: the plain data the renderer and the app read every frame.
//!
//! No GPU types and no references into the simulation: a snapshot can be sent to
//! another thread, stored, or compared. Positions are in the world (base) frame
//! in metres, `f32` where only drawing needs them.

use crate::field::{Axis, Plane};

/// How the controller reacts to a detected fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Reaction {
    /// Shown only: the controller carries on.
    None,
    /// Hold the pose where the fault was detected and ramp the displayed
    /// compliance to rigid; a distrusted channel is replaced by its model
    /// estimate (pressures from the valve model, a rod position integrated
    /// from the pressures).
    HoldRigid,
    /// All valves to 0 V, latched until reset: the chambers relax to the
    /// operating pressure, the cylinders exert no force and the platform
    /// yields to the fingertip.
    Vent,
}

impl std::fmt::Display for Reaction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Reaction::None => "shown only",
            Reaction::HoldRigid => "hold pose, ramp to rigid",
            Reaction::Vent => "vent",
        })
    }
}

/// A fault the controller detected from its own readings and commands
/// (see `detect`); legs are 0..6 here and shown 1..6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Fault {
    /// The leg's rod position reads nothing or out of its converter's range.
    PositionDropout {
        /// Leg 0..6.
        leg: usize,
    },
    /// A chamber pressure of the leg reads nothing or out of range.
    PressureDropout {
        /// Leg 0..6.
        leg: usize,
    },
    /// The rod position reading is frozen while the pressures say the rod moves.
    PositionStuck {
        /// Leg 0..6.
        leg: usize,
    },
    /// A chamber pressure reading is frozen while the other chamber moves.
    PressureStuck {
        /// Leg 0..6.
        leg: usize,
    },
    /// The rod position reading is far noisier than its sensor.
    PositionNoise {
        /// Leg 0..6.
        leg: usize,
    },
    /// The chamber pressures disagree by more than the sensors' noise.
    PressureNoise {
        /// Leg 0..6.
        leg: usize,
    },
    /// The supply pressure reads below 90 % of nominal.
    SupplyLow,
    /// The leg's valve does not deliver what is commanded (pressures lag the
    /// model), or its command sat at the D/A limit for 0.1 s.
    ValveSaturated {
        /// Leg 0..6.
        leg: usize,
    },
    /// A chamber pressure reads at 0 (absolute) or at the measured supply.
    PressureAtLimit {
        /// Leg 0..6.
        leg: usize,
    },
    /// The leg's estimated load is beyond 90 % of what it can hold at the
    /// measured supply.
    ForceBeyondCapacity {
        /// Leg 0..6.
        leg: usize,
    },
    /// The rod position reads inside the last millimetre of its stroke.
    EndStop {
        /// Leg 0..6.
        leg: usize,
    },
    /// The reference of this leg was clamped to the stroke.
    ReferenceClamped {
        /// Leg 0..6.
        leg: usize,
    },
    /// Forward kinematics did not converge; the last valid pose is held.
    ForwardKinematicsFailed,
}

impl Fault {
    /// The name in the CSV's `fault_detected` column (the scenario's `kind`
    /// names where there is one).
    pub fn kind(&self) -> &'static str {
        match self {
            Fault::PositionDropout { .. } => "position_dropout",
            Fault::PressureDropout { .. } => "pressure_dropout",
            Fault::PositionStuck { .. } => "position_stuck",
            Fault::PressureStuck { .. } => "pressure_stuck",
            Fault::PositionNoise { .. } => "position_noise",
            Fault::PressureNoise { .. } => "pressure_noise",
            Fault::SupplyLow => "supply_drop",
            Fault::ValveSaturated { .. } => "valve_saturation",
            Fault::PressureAtLimit { .. } => "pressure_at_limit",
            Fault::ForceBeyondCapacity { .. } => "force_beyond_capacity",
            Fault::EndStop { .. } => "end_stop",
            Fault::ReferenceClamped { .. } => "reference_clamped",
            Fault::ForwardKinematicsFailed => "forward_kinematics_failed",
        }
    }

    /// The leg (0..6), for the faults that have one.
    pub fn leg(&self) -> Option<usize> {
        match *self {
            Fault::PositionDropout { leg }
            | Fault::PressureDropout { leg }
            | Fault::PositionStuck { leg }
            | Fault::PressureStuck { leg }
            | Fault::PositionNoise { leg }
            | Fault::PressureNoise { leg }
            | Fault::ValveSaturated { leg }
            | Fault::PressureAtLimit { leg }
            | Fault::ForceBeyondCapacity { leg }
            | Fault::EndStop { leg }
            | Fault::ReferenceClamped { leg } => Some(leg),
            Fault::SupplyLow | Fault::ForwardKinematicsFailed => None,
        }
    }

    /// What the controller does about it.
    pub fn reaction(&self) -> Reaction {
        match self {
            Fault::PositionDropout { .. }
            | Fault::PressureDropout { .. }
            | Fault::PositionStuck { .. }
            | Fault::PressureStuck { .. }
            | Fault::PositionNoise { .. }
            | Fault::PressureNoise { .. }
            | Fault::SupplyLow => Reaction::HoldRigid,
            Fault::ValveSaturated { .. }
            | Fault::PressureAtLimit { .. }
            | Fault::ForceBeyondCapacity { .. } => Reaction::Vent,
            Fault::EndStop { .. }
            | Fault::ReferenceClamped { .. }
            | Fault::ForwardKinematicsFailed => Reaction::None,
        }
    }

    /// The CSV cell: `kind:leg` with the leg 1..6, or `kind` alone.
    pub fn code(&self) -> String {
        match self.leg() {
            Some(l) => format!("{}:{}", self.kind(), l + 1),
            None => self.kind().to_string(),
        }
    }
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = match self {
            Fault::PositionDropout { .. } => "position sensor lost",
            Fault::PressureDropout { .. } => "pressure sensor lost",
            Fault::PositionStuck { .. } => "position sensor stuck",
            Fault::PressureStuck { .. } => "pressure sensor stuck",
            Fault::PositionNoise { .. } => "position sensor noisy",
            Fault::PressureNoise { .. } => "pressure sensor noisy",
            Fault::SupplyLow => "supply pressure low",
            Fault::ValveSaturated { .. } => "valve saturated",
            Fault::PressureAtLimit { .. } => "chamber pressure at its limit",
            Fault::ForceBeyondCapacity { .. } => "load beyond capacity",
            Fault::EndStop { .. } => "at end stop",
            Fault::ReferenceClamped { .. } => "reference clamped to stroke",
            Fault::ForwardKinematicsFailed => "forward kinematics failed, holding last pose",
        };
        if let Some(l) = self.leg() {
            write!(f, "leg {}: ", l + 1)?;
        }
        write!(f, "{what}")?;
        match self.reaction() {
            Reaction::None => Ok(()),
            r => write!(f, " ({r})"),
        }
    }
}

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
