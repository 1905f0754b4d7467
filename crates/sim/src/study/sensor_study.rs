//! The sensor-resolution study (`identify --sensor-study`): what limits the
//! family's errors when the controller is given the true cylinder as its
//! model (a reference no controller has). Every `plant_family` plant runs
//! fig7's motion with the position and pressure A/D at each resolution asked
//! (default 10, 12 (the device), 14 and 16 bits), without and with the
//! `l_r'` feed-forward, so that a builder can read which resolution a target
//! accuracy needs. Nothing is chosen from it.

use crate::control::controller::REFERENCE_VELOCITY_FILTER_S;
use crate::scenario::{Scenario, ScenarioError};
use crate::study::experiment::run;
use crate::study::plant_family::plant_family;

/// The resolutions studied when none are asked for.
pub const DEFAULT_BITS: [u32; 4] = [10, 12, 14, 16];
/// Resolutions a study accepts (bits).
pub const BITS_RANGE: std::ops::RangeInclusive<u32> = 8..=24;

/// One plant at one resolution, without and with the feed-forward.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Floor {
    /// A/D bits of position and pressure.
    pub bits: u32,
    /// Force-estimate RMS (N): Eq. (5), feed-forward.
    pub force_n: [f64; 2],
    /// Realised-stiffness RMS error (fraction): Eq. (5), feed-forward.
    pub stiffness: [f64; 2],
    /// Both runs valid (no divergence, limits, oscillation, freeze).
    pub valid: bool,
}

/// `scenario` with the true cylinder as its model and both converters at
/// `bits`, with the feed-forward or not, run and measured.
pub fn floor(scenario: &Scenario, bits: u32) -> Floor {
    let mut out = Floor {
        bits,
        force_n: [0.0; 2],
        stiffness: [0.0; 2],
        valid: true,
    };
    for (k, ff) in [0.0, REFERENCE_VELOCITY_FILTER_S].into_iter().enumerate() {
        let mut s = scenario.clone();
        s.nominal = s.plant;
        s.sensors.adc_bits = bits;
        s.sensors.position_bits = bits;
        s.sensors.pressure_bits = bits;
        s.control.reference_velocity_filter_s = ff;
        let r = run(&s);
        out.valid &= r.problems.is_empty();
        out.force_n[k] = r.metrics.force_rms_error_n;
        out.stiffness[k] = r.metrics.stiffness_rms_rel_error;
    }
    out
}

/// Every family plant at every resolution: `(plant name, floors)`.
pub fn study(bits: &[u32]) -> Result<Vec<(&'static str, Vec<Floor>)>, ScenarioError> {
    let family = plant_family()?;
    Ok(family
        .iter()
        .map(|v| {
            (
                v.name,
                bits.iter().map(|&b| floor(&v.scenario, b)).collect(),
            )
        })
        .collect())
}
