//! `[plant]`: the true cylinders, the world the controller does not know.

use serde::{Deserialize, Serialize};

use crate::device::chamber::{self, Chamber, PhysicalCylinder, Valve};
use crate::device::kinematics::GeometryParams;
use crate::device::pneumatics::CylinderParams;

use super::checks::{ScenarioError, Validator};

/// How the true plant's air is modelled.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum PlantModel {
    /// The paper's linear Eq. (3): the controller's own model structure.
    #[default]
    Linear,
    /// Chamber volumes with the rod, polytropic air, the valve as an orifice
    /// with a lagging spool, the atmosphere and the supply as bounds, and
    /// gravity ([`crate::device::chamber`]).
    Physical,
}

/// `[plant]`: the true cylinders.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct PlantSection {
    pub bore_mm: f64,
    pub rod_mm: f64,
    pub mass_kg: f64,
    pub viscous_n_s_per_m: f64,
    pub coulomb_friction_n: f64,
    pub friction_velocity_scale_mm_per_s: f64,
    /// Breakaway friction (N); above `coulomb_friction_n` it is stiction.
    pub static_friction_n: f64,
    pub stribeck_velocity_mm_per_s: f64,
    pub pressure_time_constant_ms: f64,
    pub pressure_gain_kpa_per_v: f64,
    pub velocity_length_mm: f64,
    pub supply_pressure_kpa: f64,
    pub operating_pressure_kpa: f64,
    pub valve_limit_v: f64,
    /// `"linear"` (Eq. 3) or `"physical"`; the keys below are the physical
    /// model's. With it, `pressure_gain_kpa_per_v` and
    /// `operating_pressure_kpa` set the valve's steady gain and centre
    /// pressure (its underlaps), while `pressure_time_constant_ms` and
    /// `velocity_length_mm` describe only the linear model (the
    /// `[nominal]` defaults).
    pub model: PlantModel,
    /// Polytropic index of the air (1 isothermal .. 1.4 adiabatic).
    pub polytropic_index: f64,
    /// Dead volume of each chamber (ports, tubes) as cylinder length (mm).
    pub dead_length_mm: f64,
    /// The valve's rated flow, choked from the supply (normal l/min).
    pub valve_flow_l_per_min: f64,
    /// ISO 6358 critical pressure ratio of the valve's paths.
    pub valve_critical_ratio: f64,
    /// Time constant of the valve spool (ms).
    pub spool_time_constant_ms: f64,
    /// Gravity (m/s^2) on the rods and the platform.
    pub gravity_m_per_s2: f64,
    /// Absolute pressure the chambers exhaust to (kPa).
    pub atmosphere_kpa: f64,
    /// RMS calibration error of the built device's joints (mm, each joint's
    /// offset drawn once from the scenario's seed; either plant model): the
    /// controller keeps the nominal `[geometry]`.
    pub joint_error_mm: f64,
}

impl Default for PlantSection {
    fn default() -> Self {
        Self {
            bore_mm: 10.0,
            rod_mm: 3.0,
            mass_kg: 0.3,
            viscous_n_s_per_m: 3.0,
            coulomb_friction_n: 0.0,
            friction_velocity_scale_mm_per_s: 5.0,
            static_friction_n: 0.0,
            stribeck_velocity_mm_per_s: 1.0,
            pressure_time_constant_ms: 30.0,
            pressure_gain_kpa_per_v: 40.0,
            velocity_length_mm: 20.0,
            supply_pressure_kpa: 400.0,
            operating_pressure_kpa: 200.0,
            valve_limit_v: 10.0,
            model: PlantModel::Linear,
            polytropic_index: 1.2,
            // About 0.7 m of 4 mm tube and the ports per chamber: with the
            // 50 l/min valve this gives T_p = 30 ms at mid-stroke.
            dead_length_mm: 115.0,
            valve_flow_l_per_min: 50.0,
            valve_critical_ratio: 0.4,
            spool_time_constant_ms: 3.0,
            gravity_m_per_s2: 9.81,
            atmosphere_kpa: chamber::ATMOSPHERE_PA * 1e-3,
            joint_error_mm: 0.0,
        }
    }
}

/// The physical model's air and gravity for `[plant]`, `None` for the
/// linear model; `cylinder` is [`plant_params`]'s result.
pub(super) fn physics_from(
    v: &Validator,
    p: &PlantSection,
    cylinder: &CylinderParams,
    geometry: &GeometryParams,
) -> Result<Option<PhysicalCylinder>, ScenarioError> {
    if p.model == PlantModel::Linear {
        return Ok(None);
    }
    v.range("plant.polytropic_index", p.polytropic_index, 1.0, 1.4)?;
    v.range("plant.dead_length_mm", p.dead_length_mm, 0.5, 2000.0)?;
    v.range(
        "plant.valve_flow_l_per_min",
        p.valve_flow_l_per_min,
        0.1,
        10_000.0,
    )?;
    v.range(
        "plant.valve_critical_ratio",
        p.valve_critical_ratio,
        0.05,
        0.6,
    )?;
    v.range(
        "plant.spool_time_constant_ms",
        p.spool_time_constant_ms,
        0.1,
        100.0,
    )?;
    v.range("plant.gravity_m_per_s2", p.gravity_m_per_s2, 0.0, 30.0)?;
    v.range("plant.atmosphere_kpa", p.atmosphere_kpa, 10.0, 200.0)?;
    let atmosphere_pa = p.atmosphere_kpa * 1e3;
    if !(cylinder.operating_pressure_pa > atmosphere_pa) {
        return Err(v.err(
            "plant.operating_pressure_kpa",
            "must be above the atmosphere (atmosphere_kpa) in the physical model",
        ));
    }
    let valve = Valve::calibrated(
        chamber::sonic_conductance_m3_per_s_pa(p.valve_flow_l_per_min, cylinder.supply_pressure_pa),
        p.valve_critical_ratio,
        p.spool_time_constant_ms * 1e-3,
        cylinder.supply_pressure_pa,
        atmosphere_pa,
        cylinder.operating_pressure_pa,
        cylinder.pressure_gain_pa_per_v * cylinder.valve_limit_v,
    )
    .ok_or_else(|| {
        v.err(
            "plant.pressure_gain_kpa_per_v",
            "no valve underlap gives this gain at this operating pressure",
        )
    })?;
    let half = 0.5 * geometry.stroke_m;
    Ok(Some(PhysicalCylinder {
        chamber: Chamber {
            area_head_m2: cylinder.area_head_m2,
            area_rod_m2: cylinder.area_rod_m2,
            stroke_min_m: -half,
            stroke_max_m: half,
            dead_length_m: p.dead_length_mm * 1e-3,
            polytropic_index: p.polytropic_index,
            temperature_k: chamber::T_REF_K,
        },
        valve,
        atmosphere_pa,
        gravity_m_per_s2: p.gravity_m_per_s2,
    }))
}

pub(super) fn areas(
    v: &Validator,
    section: &str,
    bore_mm: f64,
    rod_mm: f64,
) -> Result<(f64, f64), ScenarioError> {
    v.pos(&format!("{section}.bore_mm"), bore_mm)?;
    v.pos(&format!("{section}.rod_mm"), rod_mm)?;
    if rod_mm >= bore_mm {
        return Err(v.err(
            &format!("{section}.rod_mm"),
            "must be smaller than the bore",
        ));
    }
    let a1 = std::f64::consts::PI * (bore_mm * 1e-3).powi(2) / 4.0;
    let a2 = a1 - std::f64::consts::PI * (rod_mm * 1e-3).powi(2) / 4.0;
    Ok((a1, a2))
}

pub(super) fn plant_params(
    v: &Validator,
    p: &PlantSection,
) -> Result<CylinderParams, ScenarioError> {
    let (a1, a2) = areas(v, "plant", p.bore_mm, p.rod_mm)?;
    v.pos("plant.mass_kg", p.mass_kg)?;
    v.nonneg("plant.viscous_n_s_per_m", p.viscous_n_s_per_m)?;
    v.nonneg("plant.coulomb_friction_n", p.coulomb_friction_n)?;
    v.pos(
        "plant.friction_velocity_scale_mm_per_s",
        p.friction_velocity_scale_mm_per_s,
    )?;
    v.nonneg("plant.static_friction_n", p.static_friction_n)?;
    if p.static_friction_n > 0.0 && p.static_friction_n < p.coulomb_friction_n {
        return Err(v.err(
            "plant.static_friction_n",
            "must be 0 (no stiction) or at least coulomb_friction_n",
        ));
    }
    v.pos(
        "plant.stribeck_velocity_mm_per_s",
        p.stribeck_velocity_mm_per_s,
    )?;
    v.pos(
        "plant.pressure_time_constant_ms",
        p.pressure_time_constant_ms,
    )?;
    v.pos("plant.pressure_gain_kpa_per_v", p.pressure_gain_kpa_per_v)?;
    v.pos("plant.velocity_length_mm", p.velocity_length_mm)?;
    v.pos("plant.supply_pressure_kpa", p.supply_pressure_kpa)?;
    v.pos("plant.operating_pressure_kpa", p.operating_pressure_kpa)?;
    if p.operating_pressure_kpa >= p.supply_pressure_kpa {
        return Err(v.err(
            "plant.operating_pressure_kpa",
            "must be below the supply pressure",
        ));
    }
    v.pos("plant.valve_limit_v", p.valve_limit_v)?;
    let t_p = p.pressure_time_constant_ms * 1e-3;
    let p0 = p.operating_pressure_kpa * 1e3;
    Ok(CylinderParams {
        area_head_m2: a1,
        area_rod_m2: a2,
        mass_kg: p.mass_kg,
        viscous_n_s_per_m: p.viscous_n_s_per_m,
        coulomb_friction_n: p.coulomb_friction_n,
        friction_velocity_scale_m_per_s: p.friction_velocity_scale_mm_per_s * 1e-3,
        static_friction_n: p.static_friction_n,
        stribeck_velocity_m_per_s: p.stribeck_velocity_mm_per_s * 1e-3,
        pressure_time_constant_s: t_p,
        pressure_gain_pa_per_v: p.pressure_gain_kpa_per_v * 1e3,
        velocity_coefficient_pa_s_per_m: t_p * p0 / (p.velocity_length_mm * 1e-3),
        supply_pressure_pa: p.supply_pressure_kpa * 1e3,
        operating_pressure_pa: p0,
        valve_limit_v: p.valve_limit_v,
    })
}
