//! `[operator]` and `[operator.motion]`: what the fingertip does.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::world::field::Axis;
use crate::world::operator::{Motion, OperatorParams};

use super::checks::{ScenarioError, Validator};

/// `[operator.motion]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
#[allow(missing_docs)]
pub enum MotionSection {
    Hold,
    Reciprocate {
        axis: Axis,
        amplitude_mm: f64,
        period_s: f64,
    },
    Raster {
        fast_axis: Axis,
        slow_axis: Axis,
        half_extent_fast_mm: f64,
        half_extent_slow_mm: f64,
        lines: u32,
        pass_s: f64,
    },
    Random {
        half_extent_mm: [f64; 3],
        interval_s: f64,
        seed: u64,
    },
}

/// `[operator]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct OperatorSection {
    pub press_force_n: [f64; 3],
    /// Torque about the hand's x, y, z axes at the platform centre (N m).
    pub press_torque_n_m: [f64; 3],
    pub ramp_s: f64,
    pub coupling_stiffness_n_per_mm: f64,
    pub coupling_damping_n_s_per_m: f64,
    pub coupled_axes: Vec<Axis>,
    pub centre_mm: [f64; 3],
    pub motion: MotionSection,
}

impl Default for OperatorSection {
    fn default() -> Self {
        Self {
            press_force_n: [0.0; 3],
            press_torque_n_m: [0.0; 3],
            ramp_s: 1.0,
            coupling_stiffness_n_per_mm: 0.0,
            coupling_damping_n_s_per_m: 0.0,
            coupled_axes: Vec::new(),
            centre_mm: [0.0; 3],
            motion: MotionSection::Hold,
        }
    }
}

pub(super) fn operator_from(
    v: &Validator,
    o: &OperatorSection,
) -> Result<OperatorParams, ScenarioError> {
    for (k, x) in o.press_force_n.iter().enumerate() {
        v.finite(&format!("operator.press_force_n[{k}]"), *x)?;
        if x.abs() > crate::world::operator::MAX_FORCE_N {
            return Err(v.err(
                &format!("operator.press_force_n[{k}]"),
                &format!(
                    "more than a fingertip's {} N",
                    crate::world::operator::MAX_FORCE_N
                ),
            ));
        }
    }
    for (k, x) in o.press_torque_n_m.iter().enumerate() {
        let key = format!("operator.press_torque_n_m[{k}]");
        v.finite(&key, *x)?;
        if x.abs() > crate::world::operator::MAX_TORQUE_N_M {
            return Err(v.err(
                &key,
                &format!(
                    "more than a fingertip's {} N m",
                    crate::world::operator::MAX_TORQUE_N_M
                ),
            ));
        }
    }
    v.nonneg("operator.ramp_s", o.ramp_s)?;
    v.nonneg(
        "operator.coupling_stiffness_n_per_mm",
        o.coupling_stiffness_n_per_mm,
    )?;
    v.nonneg(
        "operator.coupling_damping_n_s_per_m",
        o.coupling_damping_n_s_per_m,
    )?;
    for (k, x) in o.centre_mm.iter().enumerate() {
        v.finite(&format!("operator.centre_mm[{k}]"), *x)?;
    }
    let mut coupled = [false; 3];
    for a in &o.coupled_axes {
        if !a.is_translation() {
            return Err(v.err(
                "operator.coupled_axes",
                &format!("only x, y, z can be coupled, got {}", a.name()),
            ));
        }
        coupled[a.index()] = true;
    }
    if coupled.iter().any(|c| *c) && o.coupling_stiffness_n_per_mm <= 0.0 {
        return Err(v.err(
            "operator.coupling_stiffness_n_per_mm",
            "must be positive when coupled_axes is not empty",
        ));
    }
    let motion = match &o.motion {
        MotionSection::Hold => Motion::Hold,
        MotionSection::Reciprocate {
            axis,
            amplitude_mm,
            period_s,
        } => {
            if !axis.is_translation() {
                return Err(v.err("operator.motion.axis", "must be x, y or z"));
            }
            v.nonneg("operator.motion.amplitude_mm", *amplitude_mm)?;
            v.pos("operator.motion.period_s", *period_s)?;
            Motion::Reciprocate {
                axis: *axis,
                amplitude_m: amplitude_mm * 1e-3,
                period_s: *period_s,
            }
        }
        MotionSection::Raster {
            fast_axis,
            slow_axis,
            half_extent_fast_mm,
            half_extent_slow_mm,
            lines,
            pass_s,
        } => {
            if !fast_axis.is_translation() || !slow_axis.is_translation() || fast_axis == slow_axis
            {
                return Err(v.err(
                    "operator.motion.slow_axis",
                    "fast_axis and slow_axis must be two different translation axes",
                ));
            }
            v.nonneg("operator.motion.half_extent_fast_mm", *half_extent_fast_mm)?;
            v.nonneg("operator.motion.half_extent_slow_mm", *half_extent_slow_mm)?;
            v.range("operator.motion.lines", *lines as f64, 1.0, 1000.0)?;
            v.pos("operator.motion.pass_s", *pass_s)?;
            Motion::Raster {
                fast_axis: *fast_axis,
                slow_axis: *slow_axis,
                half_extent_fast_m: half_extent_fast_mm * 1e-3,
                half_extent_slow_m: half_extent_slow_mm * 1e-3,
                lines: *lines,
                pass_s: *pass_s,
            }
        }
        MotionSection::Random {
            half_extent_mm,
            interval_s,
            seed,
        } => {
            for (k, x) in half_extent_mm.iter().enumerate() {
                v.nonneg(&format!("operator.motion.half_extent_mm[{k}]"), *x)?;
            }
            v.pos("operator.motion.interval_s", *interval_s)?;
            Motion::Random {
                half_extent_m: Vector3::from(*half_extent_mm) * 1e-3,
                interval_s: *interval_s,
                seed: *seed,
            }
        }
    };
    Ok(OperatorParams {
        press_force_n: Vector3::from(o.press_force_n),
        press_torque_n_m: Vector3::from(o.press_torque_n_m),
        ramp_s: o.ramp_s,
        coupling_stiffness_n_per_m: o.coupling_stiffness_n_per_mm * 1e3,
        coupling_damping_n_s_per_m: o.coupling_damping_n_s_per_m,
        coupled,
        centre_m: Vector3::from(o.centre_mm) * 1e-3,
        motion,
    })
}
