//! `[nominal]`: the controller's model P_n, each key defaulting to the plant's value.

use serde::{Deserialize, Serialize};

use crate::device::pneumatics::CylinderParams;

use super::checks::{ScenarioError, Validator};
use super::plant::{PlantSection, plant_params};

/// `[nominal]`: the controller's model; every key defaults to the plant's value.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct NominalSection {
    pub bore_mm: Option<f64>,
    pub rod_mm: Option<f64>,
    pub mass_kg: Option<f64>,
    pub viscous_n_s_per_m: Option<f64>,
    pub coulomb_friction_n: Option<f64>,
    pub pressure_time_constant_ms: Option<f64>,
    pub pressure_gain_kpa_per_v: Option<f64>,
    pub velocity_length_mm: Option<f64>,
}

pub(super) fn nominal_params(
    v: &Validator,
    p: &PlantSection,
    n: &NominalSection,
) -> Result<CylinderParams, ScenarioError> {
    let merged = PlantSection {
        bore_mm: n.bore_mm.unwrap_or(p.bore_mm),
        rod_mm: n.rod_mm.unwrap_or(p.rod_mm),
        mass_kg: n.mass_kg.unwrap_or(p.mass_kg),
        viscous_n_s_per_m: n.viscous_n_s_per_m.unwrap_or(p.viscous_n_s_per_m),
        coulomb_friction_n: n.coulomb_friction_n.unwrap_or(0.0),
        // The model's friction law is its own (the design default), never the
        // plant's: no stiction, and the default smoothing speed.
        static_friction_n: 0.0,
        friction_velocity_scale_mm_per_s: PlantSection::default().friction_velocity_scale_mm_per_s,
        stribeck_velocity_mm_per_s: PlantSection::default().stribeck_velocity_mm_per_s,
        pressure_time_constant_ms: n
            .pressure_time_constant_ms
            .unwrap_or(p.pressure_time_constant_ms),
        pressure_gain_kpa_per_v: n
            .pressure_gain_kpa_per_v
            .unwrap_or(p.pressure_gain_kpa_per_v),
        velocity_length_mm: n.velocity_length_mm.unwrap_or(p.velocity_length_mm),
        ..p.clone()
    };
    plant_params(v, &merged).map_err(|mut e| {
        e.key = e.key.replacen("plant.", "nominal.", 1);
        e
    })
}
