//! What the controller concluded about its own channels ([`Fault`], from
//! the detector in [`super::detect`]) and what it does about it
//! ([`Reaction`]): the controller's verdicts, shown in every snapshot.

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
