//! `[nominal]`: the controller's model P_n, each key defaulting to the plant's value.

use serde::{Deserialize, Serialize};

use crate::device::pneumatics::CylinderParams;

use super::checks::{ScenarioError, Validator};
use super::plant::{PlantModel, PlantSection, plant_params};
use crate::control::controller::StaticLoadModel;
use crate::device::plant::PlatformInertia;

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
    /// The model's friction law (default: the design's, no stiction).
    pub friction_velocity_scale_mm_per_s: Option<f64>,
    pub static_friction_n: Option<f64>,
    pub stribeck_velocity_mm_per_s: Option<f64>,
    /// What the controller takes the supply and operating pressures to be.
    pub supply_pressure_kpa: Option<f64>,
    pub operating_pressure_kpa: Option<f64>,
    pub pressure_time_constant_ms: Option<f64>,
    pub pressure_gain_kpa_per_v: Option<f64>,
    pub velocity_length_mm: Option<f64>,
    /// Gravity the controller compensates the rods' and the platform's
    /// weight for (m/s^2); default: the plant's with `model = "physical"`,
    /// none with the linear plant.
    pub gravity_m_per_s2: Option<f64>,
    /// The atmosphere the controller takes the rod side to see (kPa);
    /// default as for `gravity_m_per_s2`.
    pub atmosphere_kpa: Option<f64>,
    /// The sensors' noise as the fault detector is told it (their data
    /// sheet; default: the `[sensors]` values).
    pub position_noise_um: Option<f64>,
    pub pressure_noise_pa: Option<f64>,
}

/// The controller's model. Each key defaults to the plant's value; with a
/// physical plant, T_p, k_p and the velocity length default to the plant's
/// own linearisation at mid-stroke (`linearised`: T_p in ms, k_p in kPa/V,
/// L in mm), the model a designer gets from the device's data sheet.
pub(super) fn nominal_params(
    v: &Validator,
    p: &PlantSection,
    n: &NominalSection,
    linearised: Option<(f64, f64, f64)>,
) -> Result<CylinderParams, ScenarioError> {
    let (t_p, k_p, l_c) = linearised.unwrap_or((
        p.pressure_time_constant_ms,
        p.pressure_gain_kpa_per_v,
        p.velocity_length_mm,
    ));
    let merged = PlantSection {
        bore_mm: n.bore_mm.unwrap_or(p.bore_mm),
        rod_mm: n.rod_mm.unwrap_or(p.rod_mm),
        mass_kg: n.mass_kg.unwrap_or(p.mass_kg),
        viscous_n_s_per_m: n.viscous_n_s_per_m.unwrap_or(p.viscous_n_s_per_m),
        coulomb_friction_n: n.coulomb_friction_n.unwrap_or(0.0),
        // The model's friction law is its own (the design default), never the
        // plant's: no stiction, and the default smoothing speed.
        static_friction_n: n.static_friction_n.unwrap_or(0.0),
        friction_velocity_scale_mm_per_s: n
            .friction_velocity_scale_mm_per_s
            .unwrap_or(PlantSection::default().friction_velocity_scale_mm_per_s),
        stribeck_velocity_mm_per_s: n
            .stribeck_velocity_mm_per_s
            .unwrap_or(PlantSection::default().stribeck_velocity_mm_per_s),
        supply_pressure_kpa: n.supply_pressure_kpa.unwrap_or(p.supply_pressure_kpa),
        operating_pressure_kpa: n.operating_pressure_kpa.unwrap_or(p.operating_pressure_kpa),
        pressure_time_constant_ms: n.pressure_time_constant_ms.unwrap_or(t_p),
        pressure_gain_kpa_per_v: n.pressure_gain_kpa_per_v.unwrap_or(k_p),
        velocity_length_mm: n.velocity_length_mm.unwrap_or(l_c),
        model: PlantModel::Linear,
        ..p.clone()
    };
    plant_params(v, &merged).map_err(|mut e| {
        e.key = e.key.replacen("plant.", "nominal.", 1);
        e
    })
}

/// The static loads the controller's model knows of: with a physical plant
/// (or either key given) gravity and the atmosphere, each key defaulting to
/// the plant's value; `None` for the linear plant.
pub(super) fn nominal_static_load(
    v: &Validator,
    p: &PlantSection,
    n: &NominalSection,
) -> Result<Option<StaticLoadModel>, ScenarioError> {
    let physical = p.model == PlantModel::Physical;
    if !physical && n.gravity_m_per_s2.is_none() && n.atmosphere_kpa.is_none() {
        return Ok(None);
    }
    let g = n
        .gravity_m_per_s2
        .unwrap_or(if physical { p.gravity_m_per_s2 } else { 0.0 });
    v.range("nominal.gravity_m_per_s2", g, 0.0, 30.0)?;
    let atm = n.atmosphere_kpa.unwrap_or(if physical {
        p.atmosphere_kpa
    } else {
        p.operating_pressure_kpa
    });
    v.range("nominal.atmosphere_kpa", atm, 0.0, 1000.0)?;
    Ok(Some(StaticLoadModel {
        gravity_m_per_s2: g,
        platform_mass_kg: PlatformInertia::default().mass_kg,
        rod_mass_kg: n.mass_kg.unwrap_or(p.mass_kg),
        atmosphere_pa: atm * 1e3,
    }))
}
