//! The held-out check: a fitted model is applied only where it predicts a
//! second excitation, not used by the fit, better than the nominal model.
//!
//! - Rod model: the controller's disturbance observer is replayed on the
//!   held-out readings (backward-difference velocity, the controller's
//!   friction-speed estimator, `DisturbanceObserver::update`) with each
//!   model. With no fingertip the true load is zero, so the estimate's RMS is
//!   the force-estimate error that model would give.
//! - Valve model: the RMS error of the one-period pressure prediction
//!   `d[k+1] = a d[k] + 2 (1 - a) (k_p u[k] - k_v v_avg[k])` on the raw readings.

use super::record::Recording;
use crate::control::controller::{ControlParams, DisturbanceObserver};
use crate::control::velocity_filter::VelocityFilter;
use crate::device::pneumatics::CylinderParams;

/// One model part's held-out residuals, nominal against fitted.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct HeldOut {
    /// With the nominal model.
    pub nominal: f64,
    /// With the fitted model.
    pub fitted: f64,
}

impl HeldOut {
    /// The fitted part is kept only when it does strictly better.
    pub fn fitted_is_better(&self) -> bool {
        self.fitted.is_finite() && self.fitted < self.nominal
    }
}

/// RMS of the free-motion load estimate `model`'s observer makes on `rec` (N).
pub fn observer_residual_rms_n(
    rec: &Recording,
    model: &CylinderParams,
    control: &ControlParams,
) -> f64 {
    let ts = rec.sample_period_s;
    let t_q = control.observer_time_constant_s;
    let alpha = (-ts / t_q).exp();
    let filter = VelocityFilter::new(model, ts, &rec.sensor_steps);
    let mut sum = 0.0;
    let mut count = 0usize;
    for leg in 0..6 {
        let mut obs = DisturbanceObserver::default();
        let mut state = None;
        let mut prev: Option<f64> = None;
        for k in 0..rec.len() {
            let l = rec.displacement_m[k][leg];
            let v = prev.map_or(0.0, |p| (l - p) / ts);
            prev = Some(l);
            let u_prev = if k == 0 { 0.0 } else { rec.valve_v[k - 1][leg] };
            let d = rec.p1_pa[k][leg] - rec.p2_pa[k][leg];
            let vf = filter.update(&mut state, l, d, u_prev);
            let f_c = model.generated_force(rec.p1_pa[k][leg], rec.p2_pa[k][leg])
                + rec.static_load_n.get(k).map_or(0.0, |s| s[leg]);
            let e = obs.update(f_c, v, model.friction(vf), model, t_q, alpha);
            if k >= rec.skip {
                sum += e * e;
                count += 1;
            }
        }
    }
    (sum / count.max(1) as f64).sqrt()
}

/// RMS error of `model`'s one-period pressure prediction on `rec` (Pa),
/// periods near a pressure limit left out.
pub fn pressure_residual_rms_pa(rec: &Recording, model: &CylinderParams) -> f64 {
    let ts = rec.sample_period_s;
    let a = (-ts / model.pressure_time_constant_s).exp();
    let (lo, hi) = model.pressure_bounds();
    let margin = 0.02 * (hi - lo);
    let mut sum = 0.0;
    let mut count = 0usize;
    for leg in 0..6 {
        for k in rec.skip..rec.len().saturating_sub(1) {
            let d0 = rec.p1_pa[k][leg] - rec.p2_pa[k][leg];
            let d1 = rec.p1_pa[k + 1][leg] - rec.p2_pa[k + 1][leg];
            if d0.abs() > (hi - lo) - margin || d1.abs() > (hi - lo) - margin {
                continue;
            }
            let v_avg = (rec.displacement_m[k + 1][leg] - rec.displacement_m[k][leg]) / ts;
            let predicted = a * d0
                + 2.0
                    * (1.0 - a)
                    * (model.pressure_gain_pa_per_v * rec.valve_v[k][leg]
                        - model.velocity_coefficient_pa_s_per_m * v_avg);
            sum += (d1 - predicted).powi(2);
            count += 1;
        }
    }
    (sum / count.max(1) as f64).sqrt()
}
