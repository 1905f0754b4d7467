//! [`Measurement`]: what the controller reads every tick, the only window it
//! has on the device (the detector reads the same).

use crate::device::kinematics::Links;

/// What the controller reads every tick (already through the A/D).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Rod displacements (m); NaN where a channel dropped out.
    pub displacement_m: Links,
    /// Head-chamber pressures (Pa).
    pub p1_pa: Links,
    /// Rod-chamber pressures (Pa).
    pub p2_pa: Links,
    /// Absolute supply pressure (Pa), from the supply's own sensor.
    pub supply_pa: f64,
}
