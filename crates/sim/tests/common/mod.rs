//! Shared by the leak tests (detection.rs, identification.rs): a scenario
//! whose device differs from the controller's model in every parameter, and
//! the same scenario as a blind controller would know it.

#![allow(dead_code)]

use compliance_sim::Scenario;
use compliance_sim::device::pneumatics::CylinderParams;
use compliance_sim::world::operator::OperatorParams;

/// A cylinder unlike `n` in every parameter (each one off by its own
/// factor, or offset where `n`'s is zero), still physical (static friction
/// above Coulomb, operating pressure below the supply). Written as a struct
/// literal: a parameter added to `CylinderParams` must be given here too.
pub fn unlike(n: &CylinderParams) -> CylinderParams {
    let coulomb = n.coulomb_friction_n * 1.25 + 0.31;
    CylinderParams {
        area_head_m2: n.area_head_m2 * 1.07,
        area_rod_m2: n.area_rod_m2 * 0.93,
        mass_kg: n.mass_kg * 1.31,
        viscous_n_s_per_m: n.viscous_n_s_per_m * 1.21 + 1.3,
        coulomb_friction_n: coulomb,
        friction_velocity_scale_m_per_s: n.friction_velocity_scale_m_per_s * 1.5 + 1.1e-4,
        static_friction_n: n.static_friction_n.max(coulomb) * 1.3 + 0.11,
        stribeck_velocity_m_per_s: n.stribeck_velocity_m_per_s * 1.4 + 1.3e-3,
        pressure_time_constant_s: n.pressure_time_constant_s * 1.17,
        pressure_gain_pa_per_v: n.pressure_gain_pa_per_v * 0.87,
        velocity_coefficient_pa_s_per_m: n.velocity_coefficient_pa_s_per_m * 1.11 + 1.7,
        supply_pressure_pa: n.supply_pressure_pa * 1.05,
        operating_pressure_pa: n.operating_pressure_pa * 1.03,
        valve_limit_v: n.valve_limit_v * 0.9,
    }
}

/// Every parameter of `p` as (name, value), for checks that none of them
/// shows up where it must not (exhaustive: a new field breaks the build).
pub fn parameters(p: &CylinderParams) -> Vec<(&'static str, f64)> {
    let CylinderParams {
        area_head_m2,
        area_rod_m2,
        mass_kg,
        viscous_n_s_per_m,
        coulomb_friction_n,
        friction_velocity_scale_m_per_s,
        static_friction_n,
        stribeck_velocity_m_per_s,
        pressure_time_constant_s,
        pressure_gain_pa_per_v,
        velocity_coefficient_pa_s_per_m,
        supply_pressure_pa,
        operating_pressure_pa,
        valve_limit_v,
    } = *p;
    vec![
        ("area_head_m2", area_head_m2),
        ("area_rod_m2", area_rod_m2),
        ("mass_kg", mass_kg),
        ("viscous_n_s_per_m", viscous_n_s_per_m),
        ("coulomb_friction_n", coulomb_friction_n),
        (
            "friction_velocity_scale_m_per_s",
            friction_velocity_scale_m_per_s,
        ),
        ("static_friction_n", static_friction_n),
        ("stribeck_velocity_m_per_s", stribeck_velocity_m_per_s),
        ("pressure_time_constant_s", pressure_time_constant_s),
        ("pressure_gain_pa_per_v", pressure_gain_pa_per_v),
        (
            "velocity_coefficient_pa_s_per_m",
            velocity_coefficient_pa_s_per_m,
        ),
        ("supply_pressure_pa", supply_pressure_pa),
        ("operating_pressure_pa", operating_pressure_pa),
        ("valve_limit_v", valve_limit_v),
    ]
}

/// `s` with a device unlike its nominal model in every parameter: the
/// cylinders ([`unlike`]), joints off the nominal geometry by 0.3 mm, and
/// sensors noisier than their data sheet.
pub fn unlike_scenario(mut s: Scenario) -> Scenario {
    s.plant = unlike(&s.nominal);
    for ((name, truth), (_, model)) in parameters(&s.plant).into_iter().zip(parameters(&s.nominal))
    {
        assert!(truth != model, "{name} is the nominal {model}");
    }
    s.joint_error_m = 0.3e-3;
    s.sensors.position_noise_m = 1.3 * s.sensors.nominal_position_noise_m;
    s.sensors.pressure_noise_pa = 1.4 * s.sensors.nominal_pressure_noise_pa;
    s
}

/// What a controller built from `s` alone can know: `s` with the device
/// replaced by the nominal model and geometry, data-sheet sensors, no
/// fingertip and no scripted fault.
pub fn blind(s: &Scenario) -> Scenario {
    let mut b = s.clone();
    b.plant = s.nominal;
    b.joint_error_m = 0.0;
    b.sensors.position_noise_m = s.sensors.nominal_position_noise_m;
    b.sensors.pressure_noise_pa = s.sensors.nominal_pressure_noise_pa;
    b.operator = OperatorParams::default();
    b.faults.clear();
    b.seed = s.seed.wrapping_add(1);
    b
}
