//! The least-squares fits on a [`Recording`]: the valve's pressure model and
//! the rod's motion model with its friction law.
//!
//! Every signal goes through the same zero-phase low-pass (a 2nd-order
//! section run forwards, then backwards) once. A linear filter applied to
//! every term of a linear difference or differential equation leaves the
//! equation intact, the zero-phase one adds no lag between the terms, and
//! the A/D steps are smoothed out of the regressors (the 12-bit position step
//! is 12 um, 1.2 mm/s of velocity over one period).
//!
//! - Pressure: with `d = p1 - p2`, Eq. (3) under a zero-order hold gives
//!   `d[k+1] = a d[k] + 2 (1 - a) k_p u[k] - 2 (1 - a) k_v v_avg[k]`,
//!   `a = exp(-T_s/T_p)`, `v_avg` the mean speed over the period.
//! - Motion: Eq. (4) with `f_e = 0`:
//!   `f_c = m l'' + b l' + (F_c + (F_s - F_c) exp(-(l'/v_st)^2)) tanh(l'/v_s)`.
//!   For each smoothing speed `v_s` and Stribeck speed `v_st` of a grid the
//!   law is linear in `m, b, F_c, F_s - F_c`; every candidate whose values
//!   are physical (m > 0, b, F_c, F_s - F_c >= 0) is solved, and the simplest
//!   law within [`FitSettings::simpler_law_margin`] of the best residual is
//!   kept (no friction, Coulomb, Coulomb with stiction).

use nalgebra::{DMatrix, DVector};

use super::record::Recording;
use crate::device::pneumatics::CylinderParams;

/// Ticks left out at the end (the backward pass's start-up).
const TAIL_TICKS: usize = 100;
/// Ticks on each side of a low-speed tick whose rows are left out (the
/// regression filter's reach).
const LOW_SPEED_REACH_TICKS: usize = 6;

/// The fit's settings (chosen on `fig7-mismatch` and the tuning plants of
/// `examples/ident_tuning.rs`, never on `plant_family`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitSettings {
    /// Cut-off of the regression low-pass (Hz).
    pub regression_cutoff_hz: f64,
    /// Cut-off of the velocity the friction law is evaluated on (Hz).
    pub sign_cutoff_hz: f64,
    /// Rows within reach of a tick slower than this are left out of the rod
    /// fit (m/s): there the 12-bit position cannot tell the friction's sign,
    /// and a sticking rod's friction is no function of its speed. 0: none.
    pub low_speed_exclusion_m_per_s: f64,
    /// A Stribeck speed is tried only above this multiple of the smoothing speed.
    pub stribeck_min_ratio: f64,
    /// A simpler friction law is kept when its residual is within this
    /// factor of the best law's.
    pub simpler_law_margin: f64,
    /// Where the friction law's speeds (and whether a fitted stiction
    /// stays) are finally chosen.
    pub friction_speeds_from: SpeedChoice,
    /// The fractions of a fitted stiction's excess `F_s - F_c` that the
    /// speed re-choice also tries (the fitted one, 1, always). Chosen on the
    /// tuning plants: `[0]` (drop it or keep it) gave 0.203 / 0.105 / 0.060 N
    /// on tune-stiction / tune-stiction2 / tune-medium, `[0, 0.25, 0.5,
    /// 0.75]` 0.203 / 0.087 / 0.057 N, these six 0.170 / 0.107 / 0.054 N.
    pub stiction_fractions: &'static [f64],
}

/// Where the friction law's speeds v_s, v_st are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpeedChoice {
    /// The least-squares grid alone (it leaves out the slow rows where the
    /// speeds act).
    LeastSquares,
    /// Re-chosen by replaying the controller's observer on the training
    /// excitation.
    Training,
    /// Re-chosen by replaying the controller's observer on the slow
    /// excitation ([`super::Excitation::Slow`]).
    Slow,
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            regression_cutoff_hz: 8.0,
            sign_cutoff_hz: 20.0,
            low_speed_exclusion_m_per_s: 1.0e-3,
            stribeck_min_ratio: 0.0,
            simpler_law_margin: 1.02,
            friction_speeds_from: SpeedChoice::Slow,
            stiction_fractions: &[0.0, 0.25, 0.5, 0.75, 1.25, 1.5],
        }
    }
}

fn rad(hz: f64) -> f64 {
    std::f64::consts::TAU * hz
}

/// Friction smoothing speeds tried (m/s): 0.05 mm/s to 50 mm/s, 6 a decade.
fn smoothing_grid_m_per_s() -> impl Iterator<Item = f64> {
    (0..=18).map(|k| 0.05e-3 * 10f64.powf(k as f64 / 6.0))
}

/// Stribeck speeds tried (m/s).
const STRIBECK_GRID_M_PER_S: [f64; 6] = [0.5e-3, 1e-3, 2e-3, 4e-3, 8e-3, 16e-3];

/// The valve's fitted pressure model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValveFit {
    /// T_p (s).
    pub pressure_time_constant_s: f64,
    /// k_p (Pa/V).
    pub pressure_gain_pa_per_v: f64,
    /// k_v (Pa s/m).
    pub velocity_coefficient_pa_s_per_m: f64,
    /// Rows used (all legs).
    pub rows: usize,
}

/// Which friction law the rod fit kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum FrictionLaw {
    /// No friction term.
    None,
    /// Coulomb, smoothed by tanh.
    Coulomb,
    /// Coulomb with a Stribeck (stiction) peak.
    Stribeck,
}

/// The rod's fitted motion model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RodFit {
    /// m (kg).
    pub mass_kg: f64,
    /// b (N s/m).
    pub viscous_n_s_per_m: f64,
    /// F_c (N).
    pub coulomb_friction_n: f64,
    /// v_s (m/s).
    pub friction_velocity_scale_m_per_s: f64,
    /// F_s (N); equal to F_c without stiction.
    pub static_friction_n: f64,
    /// v_st (m/s).
    pub stribeck_velocity_m_per_s: f64,
    /// The law kept.
    pub law: FrictionLaw,
    /// RMS residual of the (filtered) force fit (N).
    pub residual_rms_n: f64,
    /// Rows used (all legs).
    pub rows: usize,
}

/// A causal 2nd-order low-pass (two cascaded first-order sections).
pub(crate) fn low_pass(x: &[f64], ts: f64, w_rad_per_s: f64) -> Vec<f64> {
    let a = (-w_rad_per_s * ts).exp();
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

/// `low_pass` forwards, then backwards: no phase lag.
pub(crate) fn zero_phase(x: &[f64], ts: f64, w_rad_per_s: f64) -> Vec<f64> {
    let mut y = low_pass(x, ts, w_rad_per_s);
    y.reverse();
    let mut z = low_pass(&y, ts, w_rad_per_s);
    z.reverse();
    z
}

/// Least squares `x = argmin |A x - b|` via SVD (columns scaled to unit RMS
/// first); the solution and the RMS residual, None when degenerate.
pub(crate) fn least_squares(rows: &[Vec<f64>], b: &[f64]) -> Option<(Vec<f64>, f64)> {
    let n = rows.first()?.len();
    if rows.len() < 2 * n {
        return None;
    }
    let scale: Vec<f64> = (0..n)
        .map(|c| {
            let s = (rows.iter().map(|r| r[c] * r[c]).sum::<f64>() / rows.len() as f64).sqrt();
            if s > 0.0 && s.is_finite() { s } else { 1.0 }
        })
        .collect();
    let a = DMatrix::from_fn(rows.len(), n, |r, c| rows[r][c] / scale[c]);
    let bv = DVector::from_column_slice(b);
    let x = a.clone().svd(true, true).solve(&bv, 1e-10).ok()?;
    let res = &a * &x - &bv;
    let x: Vec<f64> = x.iter().zip(&scale).map(|(v, s)| v / s).collect();
    let rms = (res.norm_squared() / rows.len() as f64).sqrt();
    (x.iter().all(|v| v.is_finite()) && rms.is_finite()).then_some((x, rms))
}

/// One leg's column of a per-tick series.
fn column(series: &[crate::device::kinematics::Links], leg: usize) -> Vec<f64> {
    series.iter().map(|l| l[leg]).collect()
}

/// Ticks where `d` is near a pressure limit, widened by the filter's reach.
fn near_limit(d: &[f64], nominal: &CylinderParams) -> Vec<bool> {
    let (lo, hi) = nominal.pressure_bounds();
    let margin = 0.02 * (hi - lo);
    let raw: Vec<bool> = d.iter().map(|x| x.abs() > (hi - lo) - margin).collect();
    let reach = 8;
    (0..d.len())
        .map(|k| raw[k.saturating_sub(reach)..(k + reach + 1).min(d.len())].contains(&true))
        .collect()
}

/// Fits the pressure model on all six legs together.
pub fn fit_valve(
    rec: &Recording,
    nominal: &CylinderParams,
    settings: &FitSettings,
) -> Option<ValveFit> {
    let ts = rec.sample_period_s;
    let w = rad(settings.regression_cutoff_hz);
    let n = rec.len();
    let mut rows = Vec::new();
    let mut rhs = Vec::new();
    for leg in 0..6 {
        let l = column(&rec.displacement_m, leg);
        let d: Vec<f64> = (0..n)
            .map(|k| rec.p1_pa[k][leg] - rec.p2_pa[k][leg])
            .collect();
        let u = column(&rec.valve_v, leg);
        // v_avg[k] = (l[k+1] - l[k]) / T_s, the last one repeated.
        let v_avg: Vec<f64> = (0..n)
            .map(|k| (l[(k + 1).min(n - 1)] - l[k.min(n.saturating_sub(2))]) / ts)
            .collect();
        let bad = near_limit(&d, nominal);
        let (d_f, u_f, v_f) = (
            zero_phase(&d, ts, w),
            zero_phase(&u, ts, w),
            zero_phase(&v_avg, ts, w),
        );
        for k in rec.skip..n.saturating_sub(TAIL_TICKS) {
            if bad[k] || bad[k + 1] {
                continue;
            }
            rows.push(vec![d_f[k], u_f[k], v_f[k]]);
            rhs.push(d_f[k + 1]);
        }
    }
    let (p, _) = least_squares(&rows, &rhs)?;
    let a = p[0].clamp(1e-6, 1.0 - 1e-9);
    Some(ValveFit {
        pressure_time_constant_s: -ts / a.ln(),
        pressure_gain_pa_per_v: p[1] / (2.0 * (1.0 - a)),
        velocity_coefficient_pa_s_per_m: -p[2] / (2.0 * (1.0 - a)),
        rows: rows.len(),
    })
}

/// The filtered signals of the motion model, all legs stacked.
struct RodSignals {
    acc: Vec<f64>,
    vel: Vec<f64>,
    force: Vec<f64>,
    /// The velocity the friction law is evaluated on (zero-phase, 20 Hz).
    sign_velocity: Vec<f64>,
    /// Where each leg's run of ticks starts in the stacked vectors, and its length.
    legs: Vec<(usize, usize)>,
    /// Rows kept for the fit (not near a low-speed tick).
    keep: Vec<bool>,
    ts: f64,
    w: f64,
}

impl RodSignals {
    fn new(rec: &Recording, nominal: &CylinderParams, settings: &FitSettings) -> Self {
        let ts = rec.sample_period_s;
        let n = rec.len();
        let w = rad(settings.regression_cutoff_hz);
        let mut s = RodSignals {
            acc: Vec::new(),
            vel: Vec::new(),
            force: Vec::new(),
            sign_velocity: Vec::new(),
            legs: Vec::new(),
            keep: Vec::new(),
            ts,
            w,
        };
        for leg in 0..6 {
            let l = column(&rec.displacement_m, leg);
            // The force on the rod from the air and the static loads the
            // controller's model knows (weight, atmosphere), as its observer
            // takes it.
            let f_c: Vec<f64> = (0..n)
                .map(|k| {
                    nominal.generated_force(rec.p1_pa[k][leg], rec.p2_pa[k][leg])
                        + rec.static_load_n.get(k).map_or(0.0, |s| s[leg])
                })
                .collect();
            let central = |x: &[f64], k: usize| (x[k + 1] - x[k - 1]) / (2.0 * ts);
            let second = |x: &[f64], k: usize| (x[k + 1] - 2.0 * x[k] + x[k - 1]) / (ts * ts);
            let l_f = zero_phase(&l, ts, w);
            let l_s = zero_phase(&l, ts, rad(settings.sign_cutoff_hz));
            let f_f = zero_phase(&f_c, ts, w);
            let start = s.acc.len();
            let rows = rec.skip.max(1)..n.saturating_sub(TAIL_TICKS);
            s.acc.extend(rows.clone().map(|k| second(&l_f, k)));
            s.vel.extend(rows.clone().map(|k| central(&l_f, k)));
            s.force.extend(f_f[rows.clone()].iter().copied());
            s.sign_velocity.extend(rows.map(|k| central(&l_s, k)));
            let len = s.acc.len() - start;
            s.legs.push((start, len));
            let slow: Vec<bool> = s.sign_velocity[start..]
                .iter()
                .map(|v| v.abs() < settings.low_speed_exclusion_m_per_s)
                .collect();
            let r = LOW_SPEED_REACH_TICKS;
            s.keep.extend(
                (0..len).map(|k| !slow[k.saturating_sub(r)..(k + r + 1).min(len)].contains(&true)),
            );
        }
        s
    }

    /// The friction shape `tanh(v/v_s) exp(-(v/v_st)^2)` (v_st None: 1), on
    /// the sign velocity and then through the regression filter leg by leg.
    fn friction_regressor(&self, v_s: f64, v_st: Option<f64>) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.acc.len());
        for &(start, len) in &self.legs {
            let raw: Vec<f64> = self.sign_velocity[start..start + len]
                .iter()
                .map(|&v| {
                    let peak = v_st.map_or(1.0, |st| (-(v / st).powi(2)).exp());
                    (v / v_s).tanh() * peak
                })
                .collect();
            out.extend(zero_phase(&raw, self.ts, self.w));
        }
        out
    }
}

/// Fits the motion model and its friction law on all six legs together.
pub fn fit_rod(
    rec: &Recording,
    nominal: &CylinderParams,
    settings: &FitSettings,
) -> Option<RodFit> {
    let sig = RodSignals::new(rec, nominal, settings);
    let kept: Vec<usize> = (0..sig.acc.len()).filter(|&k| sig.keep[k]).collect();
    let force: Vec<f64> = kept.iter().map(|&k| sig.force[k]).collect();
    let rows_of = |extra: &[&Vec<f64>]| -> Vec<Vec<f64>> {
        kept.iter()
            .map(|&k| {
                let mut r = vec![sig.acc[k], sig.vel[k]];
                r.extend(extra.iter().map(|e| e[k]));
                r
            })
            .collect()
    };
    let physical = |x: &[f64]| x[0] > 0.0 && x.iter().skip(1).all(|v| *v >= 0.0);
    let mut best: [Option<RodFit>; 3] = [None, None, None];
    let mut consider = |slot: usize, fit: RodFit| {
        if best[slot].is_none_or(|b| fit.residual_rms_n < b.residual_rms_n) {
            best[slot] = Some(fit);
        }
    };
    let rows_used = kept.len();
    let fit_of = |x: &[f64], law: FrictionLaw, v_s: f64, v_st: f64, rms: f64| RodFit {
        mass_kg: x[0],
        viscous_n_s_per_m: x[1],
        coulomb_friction_n: x.get(2).copied().unwrap_or(0.0),
        friction_velocity_scale_m_per_s: v_s,
        static_friction_n: x.get(2).copied().unwrap_or(0.0) + x.get(3).copied().unwrap_or(0.0),
        stribeck_velocity_m_per_s: v_st,
        law,
        residual_rms_n: rms,
        rows: rows_used,
    };
    let default = CylinderParams::design();
    if let Some((x, rms)) = least_squares(&rows_of(&[]), &force)
        && physical(&x)
    {
        let v_s = default.friction_velocity_scale_m_per_s;
        let v_st = default.stribeck_velocity_m_per_s;
        consider(0, fit_of(&x, FrictionLaw::None, v_s, v_st, rms));
    }
    for v_s in smoothing_grid_m_per_s() {
        let coulomb = sig.friction_regressor(v_s, None);
        if let Some((x, rms)) = least_squares(&rows_of(&[&coulomb]), &force)
            && physical(&x)
        {
            let v_st = default.stribeck_velocity_m_per_s;
            consider(1, fit_of(&x, FrictionLaw::Coulomb, v_s, v_st, rms));
        }
        for v_st in STRIBECK_GRID_M_PER_S
            .into_iter()
            .filter(|st| *st > settings.stribeck_min_ratio * v_s)
        {
            let peak = sig.friction_regressor(v_s, Some(v_st));
            if let Some((x, rms)) = least_squares(&rows_of(&[&coulomb, &peak]), &force)
                && physical(&x)
            {
                consider(2, fit_of(&x, FrictionLaw::Stribeck, v_s, v_st, rms));
            }
        }
    }
    let lowest = best
        .iter()
        .flatten()
        .map(|f| f.residual_rms_n)
        .fold(f64::INFINITY, f64::min);
    best.into_iter()
        .flatten()
        .find(|f| f.residual_rms_n <= settings.simpler_law_margin * lowest)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_keep_dc_and_zero_phase_has_no_lag() {
        let w = rad(8.0);
        let y = low_pass(&[2.0; 500], 0.01, w);
        assert!((y[499] - 2.0).abs() < 1e-9);
        // A slow sine comes out of the zero-phase filter in phase.
        let x: Vec<f64> = (0..2000).map(|k| (0.01 * k as f64).sin()).collect();
        let z = zero_phase(&x, 0.01, w);
        let peak_in = (500..1200).max_by(|&a, &b| x[a].total_cmp(&x[b])).unwrap();
        let peak_out = (500..1200).max_by(|&a, &b| z[a].total_cmp(&z[b])).unwrap();
        assert_eq!(peak_in, peak_out);
    }

    #[test]
    fn least_squares_recovers_a_line() {
        let rows: Vec<Vec<f64>> = (0..50).map(|k| vec![k as f64, 1e-3]).collect();
        let b: Vec<f64> = (0..50).map(|k| 3.0 * k as f64 + 2.0).collect();
        let (x, rms) = least_squares(&rows, &b).unwrap();
        assert!(
            (x[0] - 3.0).abs() < 1e-9 && (x[1] - 2000.0).abs() < 1e-6,
            "{x:?}"
        );
        assert!(rms < 1e-9);
    }
}
