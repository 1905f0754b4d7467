//! Plant identification from sensor data only: excite the cylinders, then fit
//! the nominal model P_n (m, b, Coulomb friction, T_p, k_p) by least squares.
//!
//! The excitation is a multi-sine pose reference (the position loop running,
//! no fingertip on the platform, compliance off), so every rod moves with many
//! speeds and accelerations of both signs. Data used: the 12-bit position and
//! pressure readings and the valve command, never the true plant state.
//!
//! - Pressure: with `d = p1 - p2`, Eq. (3) under a zero-order hold gives
//!   `d[k+1] = a d[k] + 2 (1 - a) k_p u[k] - 2 (1 - a) k_v v_avg[k]`,
//!   `a = exp(-T_s/T_p)`, `v_avg` the mean speed over the period.
//! - Motion: Eq. (4) with `f_e = 0`: `f_c = m l'' + b l' + F_c tanh(l'/v_s)`,
//!   fitted on central differences after the same 2nd-order low-pass on both
//!   sides (which leaves the linear relation intact and removes A/D noise).

use nalgebra::{DMatrix, DVector};

use crate::Hand;
use crate::operator::OperatorParams;
use crate::pneumatics::CylinderParams;
use crate::scenario::Scenario;
use crate::simulation::Simulation;

/// One leg's fit: m, b, friction, T_p, k_p, k_v, residual RMS, rows used.
type LegFit = (f64, f64, f64, f64, f64, f64, f64, usize);

/// Smoothing velocity of the friction regressor (m/s).
const FRICTION_VELOCITY_SCALE_M_PER_S: f64 = 0.5e-3;
/// Length of the excitation (s).
const EXCITATION_S: f64 = 30.0;
/// Cut-off of the regression low-pass (rad/s).
const FILTER_RAD_PER_S: f64 = 2.0 * std::f64::consts::PI * 8.0;

/// Fitted values, averaged over the six cylinders.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Identified {
    /// Equivalent mass m (kg).
    pub mass_kg: f64,
    /// Viscous coefficient b (N s/m).
    pub viscous_n_s_per_m: f64,
    /// Coulomb friction (N).
    pub coulomb_friction_n: f64,
    /// Pressure time constant T_p (s).
    pub pressure_time_constant_s: f64,
    /// Pressure gain k_p (Pa/V).
    pub pressure_gain_pa_per_v: f64,
    /// Velocity coefficient k_v (Pa s/m).
    pub velocity_coefficient_pa_s_per_m: f64,
    /// RMS residual of the force fit (N).
    pub force_fit_rms_n: f64,
    /// Samples used per cylinder.
    pub samples: usize,
}

impl Identified {
    /// Why this fit cannot be a physical model of `base`'s cylinder, if it
    /// cannot: a mass or time constant not above zero, a negative viscosity,
    /// friction below zero or beyond the force the cylinder can make at full
    /// supply pressure, a non-positive gain, or a value that is not finite.
    pub fn non_physical(&self, base: &CylinderParams) -> Option<String> {
        let capacity_n = base.supply_pressure_pa * base.area_head_m2.max(base.area_rod_m2);
        let values = [
            ("mass", self.mass_kg),
            ("viscosity", self.viscous_n_s_per_m),
            ("friction", self.coulomb_friction_n),
            ("T_p", self.pressure_time_constant_s),
            ("k_p", self.pressure_gain_pa_per_v),
            ("k_v", self.velocity_coefficient_pa_s_per_m),
        ];
        if let Some((name, v)) = values.iter().find(|(_, v)| !v.is_finite()) {
            return Some(format!("the fitted {name} is not finite ({v})"));
        }
        if self.mass_kg <= 0.0 {
            return Some(format!(
                "the fitted mass {:.4} kg is not positive",
                self.mass_kg
            ));
        }
        if self.viscous_n_s_per_m < 0.0 {
            return Some(format!(
                "the fitted viscosity {:.3} N s/m is negative",
                self.viscous_n_s_per_m
            ));
        }
        if self.coulomb_friction_n < 0.0 || self.coulomb_friction_n > capacity_n {
            return Some(format!(
                "the fitted friction {:.3} N is outside 0 .. {capacity_n:.1} N (the cylinder's force at full supply)",
                self.coulomb_friction_n
            ));
        }
        if self.pressure_time_constant_s <= 0.0 || self.pressure_gain_pa_per_v <= 0.0 {
            return Some(format!(
                "the fitted valve (T_p {:.2} ms, k_p {:.2} kPa/V) is not a positive lag and gain",
                self.pressure_time_constant_s * 1e3,
                self.pressure_gain_pa_per_v * 1e-3
            ));
        }
        None
    }

    /// The nominal model with the fitted values (areas, limits kept from `base`).
    pub fn as_nominal(&self, base: &CylinderParams) -> CylinderParams {
        CylinderParams {
            mass_kg: self.mass_kg,
            viscous_n_s_per_m: self.viscous_n_s_per_m,
            coulomb_friction_n: self.coulomb_friction_n,
            friction_velocity_scale_m_per_s: FRICTION_VELOCITY_SCALE_M_PER_S,
            pressure_time_constant_s: self.pressure_time_constant_s,
            pressure_gain_pa_per_v: self.pressure_gain_pa_per_v,
            velocity_coefficient_pa_s_per_m: self.velocity_coefficient_pa_s_per_m,
            ..*base
        }
    }
}

/// The excitation pose at time `t_s`: sums of sines in every axis.
fn excitation(t_s: f64) -> Hand {
    let s = |a: f64, f_hz: f64, ph: f64| a * (std::f64::consts::TAU * f_hz * t_s + ph).sin();
    Hand::new(
        s(2.0e-3, 0.31, 0.0) + s(0.8e-3, 2.3, 1.0),
        s(2.0e-3, 0.43, 0.5) + s(0.8e-3, 3.1, 2.0),
        s(3.0e-3, 0.23, 1.2) + s(1.0e-3, 1.7, 0.3) + s(0.5e-3, 4.3, 0.7),
        s(0.03, 0.37, 0.2) + s(0.01, 2.9, 1.5),
        s(0.03, 0.53, 2.2) + s(0.01, 3.7, 0.4),
        s(0.03, 0.29, 1.1) + s(0.01, 2.1, 2.6),
    )
}

/// A discrete 2nd-order low-pass (two cascaded first-order sections).
fn low_pass(x: &[f64], ts: f64) -> Vec<f64> {
    let a = (-FILTER_RAD_PER_S * ts).exp();
    let mut y1 = x.first().copied().unwrap_or(0.0);
    let mut y2 = y1;
    x.iter()
        .map(|&v| {
            y1 = a * y1 + (1.0 - a) * v;
            y2 = a * y2 + (1.0 - a) * y1;
            y2
        })
        .collect()
}

/// Least squares `x = argmin |A x - b|` via SVD; None when degenerate.
fn least_squares(rows: &[Vec<f64>], b: &[f64]) -> Option<(Vec<f64>, f64)> {
    let n = rows.first()?.len();
    let a = DMatrix::from_fn(rows.len(), n, |r, c| rows[r][c]);
    let bv = DVector::from_column_slice(b);
    let x = a.clone().svd(true, true).solve(&bv, 1e-12).ok()?;
    let res = &a * &x - &bv;
    Some((
        x.iter().copied().collect(),
        (res.norm_squared() / rows.len() as f64).sqrt(),
    ))
}

/// Excites the scenario's plant and fits the nominal model from sensor data.
pub fn identify(scenario: &Scenario) -> Identified {
    let mut s = scenario.clone();
    s.operator = OperatorParams::default();
    let mut sim = Simulation::new(s);
    sim.controller.params.compliance_enabled = false;
    // Its multi-sine pushes the valves and pressures hard on purpose: with
    // the fault reactions on, a vent would leave nothing to fit.
    sim.controller.disable_detection();
    let ts = sim.sample_period_s();
    let n = (EXCITATION_S / ts) as usize;
    let nominal = scenario.nominal;
    let (a1, a2) = (nominal.area_head_m2, nominal.area_rod_m2);
    let mut l = vec![[0.0f64; 6]; n];
    let mut d = vec![[0.0f64; 6]; n];
    let mut f_c = vec![[0.0f64; 6]; n];
    let mut u = vec![[0.0f64; 6]; n];
    let ramp = |t: f64| (t / 2.0).clamp(0.0, 1.0);
    for k in 0..n {
        let t = sim.time_s();
        sim.controller.home = excitation(t) * ramp(t);
        sim.tick();
        // The command applied over this period and the readings it was computed from.
        let m = *sim.last_measurement();
        for i in 0..6 {
            l[k][i] = m.displacement_m[i];
            d[k][i] = m.p1_pa[i] - m.p2_pa[i];
            f_c[k][i] = m.p1_pa[i] * a1 - m.p2_pa[i] * a2;
            u[k][i] = sim.valve_v()[i];
        }
    }
    let skip = (3.0 / ts) as usize; // past the ramp
    let (lo, hi) = nominal.pressure_bounds();
    let mut fits = Vec::new();
    for i in 0..6 {
        // Pressure model.
        let mut rows = Vec::new();
        let mut rhs = Vec::new();
        for k in skip..n - 1 {
            let v_avg = (l[k + 1][i] - l[k][i]) / ts;
            // Skip periods touching a pressure limit (the model is linear inside).
            let m = 0.02 * (hi - lo);
            if d[k][i].abs() > (hi - lo) - m || d[k + 1][i].abs() > (hi - lo) - m {
                continue;
            }
            rows.push(vec![d[k][i], u[k][i], v_avg]);
            rhs.push(d[k + 1][i]);
        }
        let Some((p, _)) = least_squares(&rows, &rhs) else {
            continue;
        };
        let a = p[0].clamp(1e-6, 1.0 - 1e-9);
        let t_p = -ts / a.ln();
        let k_p = p[1] / (2.0 * (1.0 - a));
        let k_v = -p[2] / (2.0 * (1.0 - a));

        // Motion model on filtered central differences.
        let mut acc = vec![0.0; n];
        let mut vel = vec![0.0; n];
        for k in 1..n - 1 {
            acc[k] = (l[k + 1][i] - 2.0 * l[k][i] + l[k - 1][i]) / (ts * ts);
            vel[k] = (l[k + 1][i] - l[k - 1][i]) / (2.0 * ts);
        }
        // The friction sign comes from a smoothed velocity (the raw one is
        // quantised to 1.2 mm/s steps); it is filtered again like the rest.
        let vel_smooth = low_pass(&vel, ts);
        let fric: Vec<f64> = vel_smooth
            .iter()
            .map(|v| (v / FRICTION_VELOCITY_SCALE_M_PER_S).tanh())
            .collect();
        let fc: Vec<f64> = (0..n).map(|k| f_c[k][i]).collect();
        let (acc_f, vel_ff, fric_f, fc_f) = (
            low_pass(&acc, ts),
            low_pass(&vel, ts),
            low_pass(&fric, ts),
            low_pass(&fc, ts),
        );
        let mut rows = Vec::new();
        let mut rhs = Vec::new();
        for k in skip..n - 1 {
            rows.push(vec![acc_f[k], vel_ff[k], fric_f[k]]);
            rhs.push(fc_f[k]);
        }
        let Some((q, rms)) = least_squares(&rows, &rhs) else {
            continue;
        };
        fits.push((q[0], q[1], q[2], t_p, k_p, k_v, rms, rows.len()));
    }
    let count = fits.len().max(1) as f64;
    let mean = |f: fn(&LegFit) -> f64| fits.iter().map(f).sum::<f64>() / count;
    Identified {
        mass_kg: mean(|f| f.0),
        viscous_n_s_per_m: mean(|f| f.1),
        coulomb_friction_n: mean(|f| f.2).max(0.0),
        pressure_time_constant_s: mean(|f| f.3),
        pressure_gain_pa_per_v: mean(|f| f.4),
        velocity_coefficient_pa_s_per_m: mean(|f| f.5),
        force_fit_rms_n: mean(|f| f.6),
        samples: fits.first().map(|f| f.7).unwrap_or(0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn low_pass_keeps_dc() {
        let y = low_pass(&vec![2.0; 500], 0.01);
        assert!((y[499] - 2.0).abs() < 1e-9);
    }
}

#[cfg(test)]
mod physical_tests {
    use super::*;

    #[test]
    fn non_physical_fits_are_named() {
        let base = CylinderParams::design();
        let good = Identified {
            mass_kg: 0.45,
            viscous_n_s_per_m: 6.0,
            coulomb_friction_n: 0.8,
            pressure_time_constant_s: 0.04,
            pressure_gain_pa_per_v: 34e3,
            velocity_coefficient_pa_s_per_m: 4e5,
            force_fit_rms_n: 0.01,
            samples: 100,
        };
        assert_eq!(good.non_physical(&base), None);
        let bad = |f: &dyn Fn(&mut Identified)| {
            let mut x = good;
            f(&mut x);
            x.non_physical(&base)
        };
        assert!(bad(&|x| x.mass_kg = -1.47).unwrap().contains("mass"));
        assert!(
            bad(&|x| x.viscous_n_s_per_m = -17.0)
                .unwrap()
                .contains("viscosity")
        );
        assert!(
            bad(&|x| x.coulomb_friction_n = 1e4)
                .unwrap()
                .contains("friction")
        );
        assert!(
            bad(&|x| x.pressure_gain_pa_per_v = 0.0)
                .unwrap()
                .contains("k_p")
        );
        assert!(
            bad(&|x| x.mass_kg = f64::NAN)
                .unwrap()
                .contains("not finite")
        );
    }
}
