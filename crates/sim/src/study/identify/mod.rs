//! Plant identification from sensor data only: excite the cylinders, fit
//! the nominal model P_n (m, b, the friction law, T_p, k_p, k_v) by least
//! squares, re-choose the friction law's speeds on a slow excitation by
//! replaying the controller's observer, and apply each fitted part only
//! where it beats the nominal model on a third, held-out excitation.
//!
//! - [`record`]: the excitation (multi-sine pose reference, position loop
//!   on, no fingertip, compliance off) and the [`Recording`] of what the
//!   controller read and commanded: the only data the fit sees.
//! - [`fit`]: the valve's pressure model and the rod model with a friction
//!   law chosen from the data (smoothing speed, stiction), zero-phase filtered.
//! - [`validate`]: held-out residuals of nominal and fitted model.

pub mod accept;
pub mod fit;
pub mod record;
pub mod validate;

pub use fit::{FitSettings, FrictionLaw, SpeedChoice};
pub use record::{Excitation, Recording};
pub use validate::HeldOut;

use crate::control::controller::ControlParams;
use crate::device::pneumatics::CylinderParams;
use crate::scenario::Scenario;

/// Fitted values (all six cylinders fitted together); NaN where a fit failed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Identified {
    /// Equivalent mass m (kg).
    pub mass_kg: f64,
    /// Viscous coefficient b (N s/m).
    pub viscous_n_s_per_m: f64,
    /// Coulomb friction F_c (N).
    pub coulomb_friction_n: f64,
    /// Friction smoothing speed v_s (m/s).
    pub friction_velocity_scale_m_per_s: f64,
    /// Static friction F_s (N); equal to F_c when no stiction was found.
    pub static_friction_n: f64,
    /// Stribeck speed v_st (m/s).
    pub stribeck_velocity_m_per_s: f64,
    /// The friction law the data chose.
    pub friction_law: Option<FrictionLaw>,
    /// Pressure time constant T_p (s).
    pub pressure_time_constant_s: f64,
    /// Pressure gain k_p (Pa/V).
    pub pressure_gain_pa_per_v: f64,
    /// Velocity coefficient k_v (Pa s/m).
    pub velocity_coefficient_pa_s_per_m: f64,
    /// RMS residual of the (filtered) force fit (N).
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
            ("static friction", self.static_friction_n),
            (
                "friction smoothing speed",
                self.friction_velocity_scale_m_per_s,
            ),
            ("Stribeck speed", self.stribeck_velocity_m_per_s),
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
        if self.static_friction_n < self.coulomb_friction_n
            || self.friction_velocity_scale_m_per_s <= 0.0
            || self.stribeck_velocity_m_per_s <= 0.0
        {
            return Some(format!(
                "the fitted friction law (static {:.3} N below Coulomb {:.3} N, or a speed not positive) is not physical",
                self.static_friction_n, self.coulomb_friction_n
            ));
        }
        if self.velocity_coefficient_pa_s_per_m < 0.0 {
            return Some(format!(
                "the fitted k_v {:.1} kPa s/m is negative",
                self.velocity_coefficient_pa_s_per_m * 1e-3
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
            friction_velocity_scale_m_per_s: self.friction_velocity_scale_m_per_s,
            static_friction_n: self.static_friction_n,
            stribeck_velocity_m_per_s: self.stribeck_velocity_m_per_s,
            pressure_time_constant_s: self.pressure_time_constant_s,
            pressure_gain_pa_per_v: self.pressure_gain_pa_per_v,
            velocity_coefficient_pa_s_per_m: self.velocity_coefficient_pa_s_per_m,
            ..*base
        }
    }
}

/// Fits the nominal model to a recording. Sees only the recording (readings
/// and valve commands) and the nominal model's areas and pressure limits.
pub fn fit_recording(
    rec: &Recording,
    nominal: &CylinderParams,
    settings: &FitSettings,
) -> Identified {
    let valve = fit::fit_valve(rec, nominal, settings);
    let rod = fit::fit_rod(rec, nominal, settings);
    let nan = f64::NAN;
    Identified {
        mass_kg: rod.map_or(nan, |r| r.mass_kg),
        viscous_n_s_per_m: rod.map_or(nan, |r| r.viscous_n_s_per_m),
        coulomb_friction_n: rod.map_or(nan, |r| r.coulomb_friction_n),
        friction_velocity_scale_m_per_s: rod.map_or(nan, |r| r.friction_velocity_scale_m_per_s),
        static_friction_n: rod.map_or(nan, |r| r.static_friction_n),
        stribeck_velocity_m_per_s: rod.map_or(nan, |r| r.stribeck_velocity_m_per_s),
        friction_law: rod.map(|r| r.law),
        pressure_time_constant_s: valve.map_or(nan, |v| v.pressure_time_constant_s),
        pressure_gain_pa_per_v: valve.map_or(nan, |v| v.pressure_gain_pa_per_v),
        velocity_coefficient_pa_s_per_m: valve.map_or(nan, |v| v.velocity_coefficient_pa_s_per_m),
        force_fit_rms_n: rod.map_or(nan, |r| r.residual_rms_n),
        samples: rod.map_or(0, |r| r.rows / 6),
    }
}

/// Excites the scenario's plant and fits the nominal model from sensor data
/// (the raw fit, not yet checked: see [`identify_checked`]).
pub fn identify(scenario: &Scenario) -> Identified {
    identify_with(scenario, &FitSettings::default())
}

/// [`identify`] with other fit settings.
pub fn identify_with(scenario: &Scenario, settings: &FitSettings) -> Identified {
    let rec = record::record(scenario, Excitation::Training);
    let fit = fit_recording(&rec, &scenario.nominal, settings);
    let choice = match settings.friction_speeds_from {
        SpeedChoice::LeastSquares => return fit,
        SpeedChoice::Training => rec,
        SpeedChoice::Slow => record::record(scenario, Excitation::Slow),
    };
    refine_friction_speeds(fit, &choice, &scenario.nominal, &scenario.control, settings)
}

/// Re-chooses the friction law's speeds (smoothing v_s, 0.03-10 mm/s, and
/// for a law with stiction the Stribeck v_st, 0.4-4 mm/s, 12 a decade) and
/// whether a fitted stiction stays, where the controller's own observer,
/// replayed on `rec`, sees the least load (with no fingertip the true load
/// is zero). The forces (m, b, F_c, F_s) stay as fitted. The least-squares
/// fit leaves out every row near a slow tick, where these speeds act, so it
/// cannot place them; the controller evaluates the law exactly there. Sees
/// only the recording, the fit and the nominal model's areas.
pub fn refine_friction_speeds(
    fit: Identified,
    rec: &Recording,
    nominal: &CylinderParams,
    control: &ControlParams,
    settings: &FitSettings,
) -> Identified {
    if fit.non_physical(nominal).is_some() || fit.coulomb_friction_n <= 0.0 {
        return fit;
    }
    let speeds =
        |from: f64, count: usize| (0..count).map(move |k| from * 10f64.powf(k as f64 / 12.0));
    // The laws tried: the fitted one and, where it has stiction, the same
    // without it (the replay, not the least squares' margin, decides whether
    // a small fitted stiction is real).
    let mut laws = vec![fit];
    let excess = fit.static_friction_n - fit.coulomb_friction_n;
    if excess > 0.0 {
        for &f in settings.stiction_fractions {
            laws.push(Identified {
                static_friction_n: fit.coulomb_friction_n + f * excess,
                friction_law: Some(if f > 0.0 {
                    FrictionLaw::Stribeck
                } else {
                    FrictionLaw::Coulomb
                }),
                ..fit
            });
        }
    }
    let mut best = (
        validate::observer_residual_rms_n(rec, &fit.as_nominal(nominal), control),
        fit,
    );
    for law in laws {
        let stribeck: Vec<f64> = if law.static_friction_n > law.coulomb_friction_n {
            speeds(0.4e-3, 13).collect()
        } else {
            vec![law.stribeck_velocity_m_per_s]
        };
        for v_s in speeds(0.03e-3, 31) {
            for &v_st in &stribeck {
                let candidate = Identified {
                    friction_velocity_scale_m_per_s: v_s,
                    stribeck_velocity_m_per_s: v_st,
                    ..law
                };
                let r =
                    validate::observer_residual_rms_n(rec, &candidate.as_nominal(nominal), control);
                if r < best.0 {
                    best = (r, candidate);
                }
            }
        }
    }
    best.1
}

/// What identification found and which parts of it are to be used.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The raw fit.
    pub fit: Identified,
    /// Why the fit is not a physical model, if it is not (then nothing of it is used).
    pub non_physical: Option<String>,
    /// Held-out free-motion force-estimate RMS (N), nominal vs fitted rod model.
    pub rod_held_out_n: HeldOut,
    /// Held-out pressure-prediction RMS (Pa), nominal vs fitted valve model.
    pub valve_held_out_pa: HeldOut,
    /// The closed-loop choice (rod used, valve used) once
    /// [`accept::accept_closed_loop`] has run; `None`: the held-out check alone.
    pub closed_loop: Option<(bool, bool)>,
}

impl Identification {
    /// The fitted rod model (m, b, friction) is used.
    pub fn rod_kept(&self) -> bool {
        self.non_physical.is_none()
            && self.rod_held_out_n.fitted_is_better()
            && self.closed_loop.is_none_or(|(rod, _)| rod)
    }

    /// The fitted valve model (T_p, k_p, k_v) is used.
    pub fn valve_kept(&self) -> bool {
        self.non_physical.is_none()
            && self.valve_held_out_pa.fitted_is_better()
            && self.closed_loop.is_none_or(|(_, valve)| valve)
    }

    /// `base` with the parts of the fit that were kept.
    pub fn model(&self, base: &CylinderParams) -> CylinderParams {
        self.model_with(base, self.rod_kept(), self.valve_kept())
    }

    /// `base` with the fitted rod and/or valve parts, as asked.
    pub fn model_with(&self, base: &CylinderParams, rod: bool, valve: bool) -> CylinderParams {
        let fitted = self.fit.as_nominal(base);
        let mut m = *base;
        if rod {
            m.mass_kg = fitted.mass_kg;
            m.viscous_n_s_per_m = fitted.viscous_n_s_per_m;
            m.coulomb_friction_n = fitted.coulomb_friction_n;
            m.friction_velocity_scale_m_per_s = fitted.friction_velocity_scale_m_per_s;
            m.static_friction_n = fitted.static_friction_n;
            m.stribeck_velocity_m_per_s = fitted.stribeck_velocity_m_per_s;
        }
        if valve {
            m.pressure_time_constant_s = fitted.pressure_time_constant_s;
            m.pressure_gain_pa_per_v = fitted.pressure_gain_pa_per_v;
            m.velocity_coefficient_pa_s_per_m = fitted.velocity_coefficient_pa_s_per_m;
        }
        m
    }

    /// One line per part: kept or not, and the held-out numbers behind it.
    pub fn verdict(&self) -> Vec<String> {
        let part = |name: &str, kept: bool, h: &HeldOut, unit: &str, scale: f64| {
            let num = |x: f64| {
                if x.is_finite() {
                    format!("{:.4} {unit}", x * scale)
                } else {
                    "-".to_string()
                }
            };
            format!(
                "{name}: {} (held-out residual {} nominal, {} fitted)",
                if kept {
                    "fitted model used"
                } else {
                    "nominal model kept"
                },
                num(h.nominal),
                num(h.fitted)
            )
        };
        let mut lines = Vec::new();
        if let Some(why) = &self.non_physical {
            lines.push(format!("fit rejected, nominal model kept: {why}"));
        }
        lines.push(part(
            "rod (m, b, friction)",
            self.rod_kept(),
            &self.rod_held_out_n,
            "N",
            1.0,
        ));
        lines.push(part(
            "valve (T_p, k_p, k_v)",
            self.valve_kept(),
            &self.valve_held_out_pa,
            "kPa",
            1e-3,
        ));
        lines
    }
}

/// Identifies the plant (training excitation), then checks the fit against
/// the nominal model on the held-out excitation; see [`Identification::model`].
pub fn identify_checked(scenario: &Scenario) -> Identification {
    identify_checked_with(scenario, &FitSettings::default())
}

/// [`identify_checked`] with other fit settings.
pub fn identify_checked_with(scenario: &Scenario, settings: &FitSettings) -> Identification {
    let nominal = &scenario.nominal;
    let fit = identify_with(scenario, settings);
    let held_out = record::record(scenario, Excitation::HeldOut);
    check(fit, &held_out, nominal, &scenario.control)
}

/// Compares `fit` with `nominal` on the held-out recording.
pub fn check(
    fit: Identified,
    held_out: &Recording,
    nominal: &CylinderParams,
    control: &ControlParams,
) -> Identification {
    let reason = fit.non_physical(nominal);
    let fitted = fit.as_nominal(nominal);
    let nan_if = |bad: bool, x: f64| if bad { f64::NAN } else { x };
    let bad = reason.is_some();
    let valve_held_out_pa = HeldOut {
        nominal: validate::pressure_residual_rms_pa(held_out, nominal),
        fitted: nan_if(bad, validate::pressure_residual_rms_pa(held_out, &fitted)),
    };
    // The rod part is replayed with the valve the controller would use
    // beside it (the fitted one where that is kept): the friction's speed
    // estimate reads the pressures through the valve model.
    let rod_fitted = if valve_held_out_pa.fitted_is_better() {
        fitted
    } else {
        CylinderParams {
            pressure_time_constant_s: nominal.pressure_time_constant_s,
            pressure_gain_pa_per_v: nominal.pressure_gain_pa_per_v,
            velocity_coefficient_pa_s_per_m: nominal.velocity_coefficient_pa_s_per_m,
            ..fitted
        }
    };
    Identification {
        non_physical: reason,
        fit,
        rod_held_out_n: HeldOut {
            nominal: validate::observer_residual_rms_n(held_out, nominal, control),
            fitted: nan_if(
                bad,
                validate::observer_residual_rms_n(held_out, &rod_fitted, control),
            ),
        },
        valve_held_out_pa,
        closed_loop: None,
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
            friction_velocity_scale_m_per_s: 5e-4,
            static_friction_n: 0.8,
            stribeck_velocity_m_per_s: 1e-3,
            friction_law: Some(FrictionLaw::Coulomb),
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
