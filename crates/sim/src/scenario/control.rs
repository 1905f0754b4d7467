//! `[control]`: the controller's settings (sampling, observer, loop gains, detector).

use serde::{Deserialize, Serialize};

/// `[control]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct ControlSection {
    pub sample_period_ms: f64,
    pub plant_substeps: u32,
    pub force_time_constant_ms: f64,
    pub reference_poles_rad_per_s: [f64; 3],
    pub observer_time_constant_ms: f64,
    /// Time constant of the filtered `l_r'` fed forward through the
    /// position loop's velocity gain (ms); 0, the default, is the paper's
    /// Eq. (5) without it.
    pub reference_velocity_filter_ms: f64,
    /// Control periods between reading the sensors and applying the valve
    /// command computed from them (0, 1 or 2): the computer's own time.
    /// Default 1 with `[plant] model = "physical"`, 0 with the linear plant
    /// (the paper's idealised loop).
    pub computation_delay_samples: Option<u32>,
    /// The fault detector and its reactions (on by default). Off, a run
    /// shows the controller alone: a study of the control on a plant the
    /// detector's models do not fit yet (the physical plant, docs/PLANT.md).
    pub fault_detection: bool,
    /// Poles of Eq. (5) about phi, theta, psi (rad/s): the position loop in
    /// pose coordinates, each rotation with these instead of the
    /// translations' `reference_poles_rad_per_s`; left out, they follow the
    /// computation delay (`default_rotation_poles_rad_per_s`).
    pub rotation_poles_rad_per_s: Option<[f64; 3]>,
    /// The observer's T_q about the rotations (ms).
    pub rotation_observer_time_constant_ms: f64,
    /// About the rotations the observer follows a ramp without lag (a
    /// second-order filter and its rate fed forward); false: the paper's
    /// first-order observer.
    pub rotation_ramp_observer: bool,
}

impl Default for ControlSection {
    fn default() -> Self {
        Self {
            sample_period_ms: 10.0,
            plant_substeps: 5,
            force_time_constant_ms: 20.0,
            reference_poles_rad_per_s: [30.0; 3],
            observer_time_constant_ms: 30.0,
            reference_velocity_filter_ms: 0.0,
            computation_delay_samples: None,
            fault_detection: true,
            rotation_poles_rad_per_s: None,
            rotation_observer_time_constant_ms:
                crate::control::controller::ROTATION_OBSERVER_TIME_CONSTANT_S * 1e3,
            rotation_ramp_observer: true,
        }
    }
}
