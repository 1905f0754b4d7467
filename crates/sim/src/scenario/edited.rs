//! The ranges of [`super::ranges`] applied to a scenario already validated
//! and then edited (the app's setup panels), and the warnings of a valid
//! scenario that its numbers may not be trusted for.

use super::Scenario;
use super::checks::{ScenarioError, Validator};
use super::ranges::{
    MAX_ROTATIONAL_N_M_PER_RAD, MAX_STIFFNESS_N_PER_MM, check_fingertip, check_loop,
    cylinder_ranges, within,
};
use crate::text::num;

/// What a validated scenario may run but should not be trusted for, one
/// line each: a motion reaching beyond half the legs' stroke along an axis
/// (the platform tilts and stops short of the target: a 40 mm sweep on a
/// 50 mm stroke reached 31.8 mm with 160 % stiffness error).
pub fn warnings(s: &Scenario) -> Vec<String> {
    let mut out = Vec::new();
    let axis = s.displayed_axis;
    if !axis.is_translation() && s.operator.press_torque_n_m[axis.index() - 3] == 0.0 {
        out.push(format!(
            "experiment.displayed_axis = \"{}\" but operator.press_torque_n_m applies no torque \
             about it: the platform never turns that way and its stiffness error measures nothing",
            axis.name()
        ));
    }
    let half_mm = 0.5 * s.geometry.stroke_m * 1e3;
    if let Some(reach) = s.operator.motion.reach_m() {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let r_mm = reach[k] * 1e3;
            if r_mm > half_mm {
                out.push(format!(
                    "operator.motion reaches {} mm along {axis}, beyond half the legs' stroke \
                     ({} mm of geometry.stroke_mm): the platform may stop short of the target \
                     and the numbers may not describe the display",
                    num(r_mm),
                    num(half_mm)
                ));
            }
        }
    }
    out
}

/// The same ranges for a scenario already validated and then edited (the
/// app's setup panels): its loop, fingertip, plant friction and mass, and
/// its field's diagonal and bumps. `who` names the editor in the message.
pub fn check_edited(s: &Scenario, who: &str) -> Result<(), ScenarioError> {
    let v = Validator { file: who };
    let c = &s.control;
    let tick_ms = c.sample_period_s * 1e3;
    check_loop(
        &v,
        tick_ms,
        c.observer_time_constant_s * 1e3,
        c.force_time_constant_s * 1e3,
        &c.reference_poles_rad_per_s,
    )?;
    let o = &s.operator;
    check_fingertip(
        &v,
        o.coupling_stiffness_n_per_m * 1e-3,
        o.coupling_damping_n_s_per_m,
    )?;
    let step_ms = tick_ms / s.plant_substeps.max(1) as f64;
    let p = &s.plant;
    for (key, range, why) in cylinder_ranges(step_ms) {
        let x = match key {
            "mass_kg" => p.mass_kg,
            "viscous_n_s_per_m" => p.viscous_n_s_per_m,
            "coulomb_friction_n" => p.coulomb_friction_n,
            _ => continue,
        };
        within(&v, &format!("plant.{key}"), x, range, why)?;
    }
    let k = &s.field.base_si;
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        let key = format!("stiffness.{axis}_n_per_mm");
        let range = (0.0, MAX_STIFFNESS_N_PER_MM);
        within(
            &v,
            &key,
            k[(i, i)] * 1e-3,
            range,
            "a rigid wall for a fingertip is about 10 N/mm",
        )?;
    }
    for i in 3..6 {
        let range = (0.0, MAX_ROTATIONAL_N_M_PER_RAD);
        let why = "far stiffer than a fingertip can twist";
        within(
            &v,
            "stiffness.rotational_n_m_per_rad",
            k[(i, i)],
            range,
            why,
        )?;
    }
    for (i, b) in s.field.bumps.iter().enumerate() {
        let (key, x, most) = if b.axis.is_translation() {
            (
                "amplitude_n_per_mm",
                b.amplitude_si * 1e-3,
                MAX_STIFFNESS_N_PER_MM,
            )
        } else {
            (
                "amplitude_n_m_per_rad",
                b.amplitude_si,
                MAX_ROTATIONAL_N_M_PER_RAD,
            )
        };
        let key = format!("stiffness.bump[{i}].{key}");
        within(&v, &key, x, (-most, most), "beyond any displayable field")?;
    }
    Ok(())
}
