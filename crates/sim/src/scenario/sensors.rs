//! `[sensors]`: the converters' resolution and noise, as written and in SI.

use serde::{Deserialize, Serialize};

/// `[sensors]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct SensorSection {
    pub adc_bits: u32,
    pub dac_bits: u32,
    pub position_noise_um: f64,
    pub pressure_noise_pa: f64,
    /// Resolution of the rod position A/D (bits); default `adc_bits`.
    pub position_bits: Option<u32>,
    /// Resolution of the chamber pressure A/D (bits); default `adc_bits`.
    pub pressure_bits: Option<u32>,
}

impl Default for SensorSection {
    fn default() -> Self {
        Self {
            adc_bits: 12,
            dac_bits: 12,
            position_noise_um: 0.0,
            pressure_noise_pa: 0.0,
            position_bits: None,
            pressure_bits: None,
        }
    }
}

/// Sensor settings in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// A/D resolution of the supply sensor (bits).
    pub adc_bits: u32,
    /// A/D resolution of the rod positions (bits).
    pub position_bits: u32,
    /// A/D resolution of the chamber pressures (bits).
    pub pressure_bits: u32,
    /// D/A resolution (bits).
    pub dac_bits: u32,
    /// Position noise standard deviation (m).
    pub position_noise_m: f64,
    /// Pressure noise standard deviation (Pa).
    pub pressure_noise_pa: f64,
    /// Position noise the controller's detector is told (m, the data sheet).
    pub nominal_position_noise_m: f64,
    /// Pressure noise the controller's detector is told (Pa).
    pub nominal_pressure_noise_pa: f64,
}
