//! Stability of the linearised sampled-data closed loop: plant (rigid
//! platform, six rods, pressure dynamics), force loop, position loop,
//! disturbance observers, compliance feedback and a fingertip coupled by a
//! spring-damper, all about the standard posture. Stable when every
//! eigenvalue of the one-period state map lies inside the unit circle.

use nalgebra::{DMatrix, Matrix6};

use crate::control::controller::{AxisGains, ControlParams};
use crate::device::kinematics::{Geometry, GeometryParams, Hand};
use crate::device::plant::PlatformInertia;
use crate::device::pneumatics::CylinderParams;
use crate::world::field::Axis;

/// Everything the linear model depends on.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopModel {
    /// Geometry.
    pub geometry: GeometryParams,
    /// True plant.
    pub plant: CylinderParams,
    /// Controller's nominal model.
    pub nominal: CylinderParams,
    /// Controller settings.
    pub control: ControlParams,
    /// Platform inertia.
    pub platform: PlatformInertia,
    /// Displayed stiffness matrix (SI).
    pub stiffness_si: Matrix6<f64>,
    /// Fingertip coupling spring on each hand axis (N/m, N m/rad).
    pub coupling_stiffness_si: [f64; 6],
    /// Fingertip coupling damping on each hand axis (N s/m, N m s/rad).
    pub coupling_damping_si: [f64; 6],
    /// Control periods between a reading and the command computed from it
    /// reaching the valves (`[control] computation_delay_samples`): six more
    /// states per period of delay, the commands on their way.
    pub computation_delay_samples: u32,
}

/// Number of states: plant (h, h', f_c) and controller (l_prev, F, V, the
/// observers' filters in pose coordinates); with the reference-velocity
/// feed-forward also (l_r_prev, l_r' filtered); with the rotations' ramp
/// observer last its second stage (E2, six more).
const N: usize = 36;
const N_FEEDFORWARD: usize = 48;
const N_RAMP_OBSERVER: usize = 6;

impl LoopModel {
    /// The one-period state map `X[k+1] = Phi X[k]`.
    pub fn state_map(&self) -> DMatrix<f64> {
        self.state_map_with_wrench().0
    }

    /// The state map and how a fingertip wrench held over the period enters
    /// it: `X[k+1] = Phi X[k] + Gamma_w w[k]` (`Gamma_w`: states x 6).
    pub fn state_map_with_wrench(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let g = Geometry::new(&self.geometry);
        let j = g.jacobian(&Hand::zeros());
        let (p, n, c) = (&self.plant, &self.nominal, &self.control);
        let ts = c.sample_period_s;
        let tau_r = c.reference_velocity_filter_s;
        let rated = (0..6).any(|k| c.axis_ramp_observer(k));
        let e2_at = if tau_r > 0.0 { N_FEEDFORWARD } else { N };
        // The commands on their way (computation delay) after the ramp
        // observer's states.
        let base = e2_at + if rated { N_RAMP_OBSERVER } else { 0 };
        let delay = self.computation_delay_samples as usize;
        let n_states = base + 6 * delay;
        let area_p = p.area_head_m2 + p.area_rod_m2;
        let area_n = n.area_head_m2 + n.area_rod_m2;

        // Continuous plant: x = [h, h', f_c], inputs u (6) and w (6).
        let mut mass = j.transpose() * j * p.mass_kg;
        for k in 0..6 {
            mass[(k, k)] += if k < 3 {
                self.platform.mass_kg
            } else {
                self.platform.inertia_kg_m2
            };
        }
        let m_inv = mass.try_inverse().unwrap_or_else(Matrix6::zeros);
        let mut kc = Matrix6::zeros();
        let mut cc = Matrix6::zeros();
        for k in 0..6 {
            kc[(k, k)] = self.coupling_stiffness_si[k];
            cc[(k, k)] = self.coupling_damping_si[k];
        }
        // Augmented with u and w for the zero-order hold.
        let mut a = DMatrix::<f64>::zeros(18 + 12, 18 + 12);
        set(&mut a, 0, 6, &Matrix6::identity());
        set(&mut a, 6, 0, &(-m_inv * kc));
        set(
            &mut a,
            6,
            6,
            &(-m_inv * (j.transpose() * j * p.viscous_n_s_per_m + cc)),
        );
        set(&mut a, 6, 12, &(m_inv * j.transpose()));
        set(&mut a, 6, 24, &m_inv);
        set(
            &mut a,
            12,
            6,
            &(-(j * (p.velocity_coefficient_pa_s_per_m * area_p / p.pressure_time_constant_s))),
        );
        set(
            &mut a,
            12,
            12,
            &(-Matrix6::identity() / p.pressure_time_constant_s),
        );
        set(
            &mut a,
            12,
            18,
            &(Matrix6::identity()
                * (p.pressure_gain_pa_per_v * area_p / p.pressure_time_constant_s)),
        );
        let e = (a * ts).exp();
        let phi = e.view((0, 0), (18, 18)).into_owned();
        let gamma = e.view((0, 18), (18, 6)).into_owned();
        let gamma_w = e.view((0, 24), (18, 6)).into_owned();

        // Controller as linear maps of X = [h, h', f_c, l_prev, F, V] (and
        // with the feed-forward [.., l_r_prev, R]). F and V are the
        // observer's filters in pose coordinates (J^-1 of the link ones: with
        // one T_q on every axis the same loop as one per link).
        let block = |r: usize| {
            let mut m = DMatrix::<f64>::zeros(6, n_states);
            for i in 0..6 {
                m[(i, r + i)] = 1.0;
            }
            m
        };
        let h = block(0);
        let f_c = block(12);
        let l_prev = block(18);
        let f_state = block(24);
        let v_state = block(30);
        let jd = to_d(&j);
        let j_inv = to_d(&j.try_inverse().unwrap_or_else(Matrix6::zeros));
        let gains = AxisGains::design(c, n);
        // `J diag(d) J^-1`: a gain per hand axis acting on link quantities.
        let per_axis = |d: &dyn Fn(usize) -> f64| {
            let mut m = DMatrix::<f64>::zeros(6, 6);
            for k in 0..6 {
                m[(k, k)] = d(k);
            }
            &jd * m * &j_inv
        };
        let diag = |d: &dyn Fn(usize) -> f64| {
            DMatrix::<f64>::from_diagonal(&nalgebra::DVector::from_fn(6, |k, _| d(k)))
        };
        let l = &jd * &h;
        let v = (&l - &l_prev) / ts;
        let alpha = |k: usize| (-ts / gains.observer_time_constant_s[k]).exp();
        let gq = |k: usize| n.mass_kg / gains.observer_time_constant_s[k];
        let f_new = diag(&alpha) * &f_state
            + diag(&|k| 1.0 - alpha(k)) * &j_inv * (&f_c - &v * n.viscous_n_s_per_m);
        let v_new = diag(&alpha) * &v_state + diag(&|k| 1.0 - alpha(k)) * &j_inv * &v;
        let e1 = &f_new - diag(&gq) * &j_inv * &v + diag(&gq) * &v_new;
        // The ramp observer's filtered copy E2 of the estimate, and the rate
        // the feed-forward reads the estimate ahead along.
        let e2_new = if rated {
            diag(&alpha) * &block(e2_at) + diag(&|k| 1.0 - alpha(k)) * &e1
        } else {
            DMatrix::zeros(6, n_states)
        };
        let rate = diag(&|k| 1.0 / gains.observer_time_constant_s[k]) * (&e1 - &e2_new);
        let f_hat = &jd * &e1;
        let lead = &jd * diag(&|k| gains.lead_s[k]) * &rate;
        let k_inv = to_d(
            &self
                .stiffness_si
                .try_inverse()
                .unwrap_or_else(Matrix6::zeros),
        );
        let l_r = if c.compliance_enabled {
            &jd * &k_inv * (-(jd.transpose() * &f_hat))
        } else {
            DMatrix::zeros(6, n_states)
        };
        let ff = if c.feedforward_enabled {
            &f_hat + &lead
        } else {
            DMatrix::zeros(6, n_states)
        };
        // Filtered l_r' (control.rs): R[k+1] = b R[k] + (1 - b) (l_r - l_r_prev) / T_s.
        let r_new = if tau_r > 0.0 {
            let beta = (-ts / tau_r).exp();
            &block(42) * beta + (&l_r - &block(36)) * ((1.0 - beta) / ts)
        } else {
            DMatrix::zeros(6, n_states)
        };
        let k1 = per_axis(&|k| gains.position[k].k1_n_per_m);
        let k2 = per_axis(&|k| gains.position[k].k2_n_s_per_m);
        let k3 = per_axis(&|k| gains.position[k].k3);
        let f_ref = &k1 * (&l_r - &l) - &k2 * (&v - &r_new) - &k3 * (&f_c - &ff) + &ff;
        let u = ((&f_ref - &f_c) * (n.pressure_time_constant_s / c.force_time_constant_s)
            + &f_c
            + &v * (n.velocity_coefficient_pa_s_per_m * area_n))
            / (n.pressure_gain_pa_per_v * area_n);

        let mut map = DMatrix::<f64>::zeros(n_states, n_states);
        let x_p = DMatrix::<f64>::identity(n_states, n_states)
            .rows(0, 18)
            .into_owned();
        // With a delay the valves hold the oldest pending command this
        // period; the queue shifts and the new command joins its end.
        let applied = if delay > 0 { block(base) } else { u.clone() };
        map.rows_mut(0, 18)
            .copy_from(&(&phi * &x_p + &gamma * &applied));
        for q in 0..delay {
            let next = if q + 1 < delay {
                block(base + 6 * (q + 1))
            } else {
                u.clone()
            };
            map.rows_mut(base + 6 * q, 6).copy_from(&next);
        }
        map.rows_mut(18, 6).copy_from(&l);
        map.rows_mut(24, 6).copy_from(&f_new);
        map.rows_mut(30, 6).copy_from(&v_new);
        if tau_r > 0.0 {
            map.rows_mut(36, 6).copy_from(&l_r);
            map.rows_mut(42, 6).copy_from(&r_new);
        }
        if rated {
            map.rows_mut(e2_at, 6).copy_from(&e2_new);
        }
        let mut wrench_in = DMatrix::<f64>::zeros(n_states, 6);
        wrench_in.rows_mut(0, 18).copy_from(&gamma_w);
        (map, wrench_in)
    }

    /// The pose every period (from rest at the standard posture) under the
    /// fingertip wrench `wrench(t)`, held over each period at its value at
    /// the period's middle: the linear model's answer to a push or a twist
    /// (on top of the fingertip coupling, if any).
    pub fn wrench_response(&self, wrench: &dyn Fn(f64) -> Hand, duration_s: f64) -> Vec<Hand> {
        let (map, input) = self.state_map_with_wrench();
        let ts = self.control.sample_period_s;
        let mut x = nalgebra::DVector::<f64>::zeros(map.nrows());
        let steps = (duration_s / ts).round() as usize;
        let mut out = Vec::with_capacity(steps + 1);
        out.push(Hand::zeros());
        for k in 0..steps {
            let w = wrench((k as f64 + 0.5) * ts);
            let wd = nalgebra::DVector::from_column_slice(w.as_slice());
            x = &map * &x + &input * wd;
            out.push(Hand::from_fn(|i, _| x[i]));
        }
        out
    }

    /// Largest eigenvalue magnitude of the one-period map, as
    /// `lim |Phi^n|^(1/n)` by repeated squaring (2^24 periods). Unlike a QR
    /// eigen-solver this cannot fail to converge on the badly scaled map
    /// (metres next to newtons); the estimate is within ~1e-6 relative.
    pub fn spectral_radius(&self) -> f64 {
        let mut a = self.state_map();
        if a.iter().any(|v| !v.is_finite()) {
            return f64::INFINITY;
        }
        let mut log_r = 0.0;
        let mut weight = 1.0;
        for _ in 0..24 {
            let n = a.norm();
            if n == 0.0 {
                return 0.0;
            }
            if !n.is_finite() {
                return f64::INFINITY;
            }
            a /= n;
            log_r += weight * n.ln();
            weight *= 0.5;
            a = &a * &a;
        }
        let n = a.norm();
        (log_r + weight * n.max(f64::MIN_POSITIVE).ln()).exp()
    }

    /// Stable when the spectral radius is below one.
    pub fn is_stable(&self) -> bool {
        self.spectral_radius() < 1.0
    }

    /// This model with the displayed stiffness on `axis` set to `k_si`.
    pub fn with_axis_stiffness(&self, axis: Axis, k_si: f64) -> Self {
        let mut m = self.clone();
        let i = axis.index();
        m.stiffness_si[(i, i)] = k_si;
        m
    }
}

fn set(a: &mut DMatrix<f64>, r: usize, c: usize, m: &Matrix6<f64>) {
    a.view_mut((r, c), (6, 6)).copy_from(m);
}

fn to_d(m: &Matrix6<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |r, c| m[(r, c)])
}

/// The stable range of displayed stiffness on one axis (N/mm), from a log scan.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StableRange {
    /// Smallest stable value found (N/mm); NaN when none is stable.
    pub k_min_n_per_mm: f64,
    /// Largest stable value found (N/mm); NaN when none is stable.
    pub k_max_n_per_mm: f64,
    /// True when the scan's top value was still stable (no upper limit found).
    pub open_above: bool,
    /// True when the scan's bottom value was still stable.
    pub open_below: bool,
}

/// Scan range of the stiffness search (N/mm).
pub const SCAN_N_PER_MM: (f64, f64) = (0.005, 100.0);

/// Finds the stable range on `axis` by a log scan with bisection at the edges.
pub fn stable_range(model: &LoopModel, axis: Axis, steps: usize) -> StableRange {
    let (lo, hi) = SCAN_N_PER_MM;
    let ks: Vec<f64> = (0..steps)
        .map(|i| lo * (hi / lo).powf(i as f64 / (steps - 1) as f64))
        .collect();
    let stable = |k: f64| model.with_axis_stiffness(axis, k * 1e3).is_stable();
    let flags: Vec<bool> = ks.iter().map(|&k| stable(k)).collect();
    let Some(first) = flags.iter().position(|s| *s) else {
        return StableRange {
            k_min_n_per_mm: f64::NAN,
            k_max_n_per_mm: f64::NAN,
            open_above: false,
            open_below: false,
        };
    };
    let last = flags.iter().rposition(|s| *s).unwrap_or(first);
    let bisect = |mut a: f64, mut b: f64| {
        // a unstable, b stable (or the reverse): refine geometrically.
        let sa = stable(a);
        for _ in 0..20 {
            let m = (a * b).sqrt();
            if stable(m) == sa { a = m } else { b = m }
        }
        if sa { a } else { b }
    };
    let k_min = if first == 0 {
        ks[0]
    } else {
        bisect(ks[first - 1], ks[first])
    };
    let k_max = if last == steps - 1 {
        ks[steps - 1]
    } else {
        bisect(ks[last + 1], ks[last])
    };
    StableRange {
        k_min_n_per_mm: k_min,
        k_max_n_per_mm: k_max,
        open_above: last == steps - 1,
        open_below: first == 0,
    }
}

/// One point of the stability map.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MapPoint {
    /// Sampling period (s).
    pub sample_period_s: f64,
    /// Observer time constant (s).
    pub observer_time_constant_s: f64,
    /// Stable range found there.
    pub range: StableRange,
}

impl LoopModel {
    /// The model of a scenario's device and controller (a physical plant
    /// linearised at mid-stroke, with the scenario's computation delay), with a fingertip
    /// coupled to the platform on `axis` by `coupling_n_per_m` and 5 N s/m.
    pub fn from_scenario(s: &crate::scenario::Scenario, axis: Axis, coupling_n_per_m: f64) -> Self {
        let mut k = [0.0; 6];
        let mut c = [0.0; 6];
        k[axis.index().min(2)] = coupling_n_per_m;
        c[axis.index().min(2)] = 5.0;
        // A physical plant enters the loop model as its own linearisation at
        // mid-stroke (docs/PLANT.md), not as the linear keys of [plant].
        let mut plant = s.plant;
        if let Some(ph) = &s.plant_physics {
            let (t_p, k_p, k_v) = ph.linearised_mid(&plant);
            plant.pressure_time_constant_s = t_p;
            plant.pressure_gain_pa_per_v = k_p / plant.valve_limit_v;
            plant.velocity_coefficient_pa_s_per_m = k_v;
        }
        LoopModel {
            geometry: s.geometry,
            plant,
            nominal: s.nominal,
            control: s.control,
            platform: PlatformInertia::default(),
            stiffness_si: s.field.matrix_at(&Hand::zeros()),
            coupling_stiffness_si: k,
            coupling_damping_si: c,
            computation_delay_samples: s.computation_delay_samples,
        }
    }
}

/// The stable range on `axis` over a grid of sampling periods and observer
/// time constants.
pub fn stability_map(
    base: &LoopModel,
    axis: Axis,
    periods_s: &[f64],
    observer_s: &[f64],
    steps: usize,
) -> Vec<MapPoint> {
    let mut out = Vec::new();
    for &ts in periods_s {
        for &tq in observer_s {
            let mut m = base.clone();
            m.control.sample_period_s = ts;
            m.control.observer_time_constant_s = tq;
            out.push(MapPoint {
                sample_period_s: ts,
                observer_time_constant_s: tq,
                range: stable_range(&m, axis, steps),
            });
        }
    }
    out
}

/// Checks a point of the map in the full nonlinear simulation: a uniform field
/// with `k_n_per_mm` on `axis` (the scenario's values elsewhere), a fingertip
/// coupled on that axis with `coupling_n_per_m` to a target 2 mm in. Returns the
/// largest |speed| along the axis in the last second of a 6 s run (m/s): about
/// 1 mm/s (A/D quantisation) when stable, tenths of m/s in the limit cycle of
/// an unstable loop.
pub fn simulate_point(
    s: &crate::scenario::Scenario,
    axis: Axis,
    coupling_n_per_m: f64,
    k_n_per_mm: f64,
) -> f64 {
    use crate::world::operator::{Motion, OperatorParams};
    let mut sc = s.clone();
    let a = axis.index().min(2);
    let mut base = sc.field.matrix_at(&Hand::zeros());
    base[(a, a)] = k_n_per_mm * 1e3;
    sc.field = crate::world::field::StiffnessField {
        base_si: base,
        bumps: Vec::new(),
    };
    let mut coupled = [false; 3];
    coupled[a] = true;
    let mut centre = nalgebra::Vector3::zeros();
    centre[a] = -0.002;
    sc.operator = OperatorParams {
        coupling_stiffness_n_per_m: coupling_n_per_m,
        coupling_damping_n_s_per_m: 5.0,
        coupled,
        centre_m: centre,
        motion: Motion::Hold,
        ..Default::default()
    };
    let mut sim = crate::run::simulation::Simulation::new(sc);
    let mut peak = 0.0f64;
    while sim.time_s() < 6.0 {
        sim.tick();
        if sim.time_s() > 5.0 {
            peak = peak.max(sim.velocity()[a].abs());
        }
    }
    peak
}

/// Sampling periods of the `stability` command's map (s).
pub const MAP_PERIODS_S: [f64; 7] = [0.002, 0.005, 0.01, 0.015, 0.02, 0.03, 0.04];
/// Observer time constants of the `stability` command's map (s).
pub const MAP_OBSERVER_S: [f64; 6] = [0.005, 0.01, 0.02, 0.03, 0.05, 0.1];

/// One check of the design point's lower edge in the nonlinear simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeCheck {
    /// Displayed stiffness simulated (N/mm).
    pub k_n_per_mm: f64,
    /// Whether the linear model predicts it stable.
    pub predicted_stable: bool,
    /// Largest speed along the axis in the last second ([`simulate_point`], m/s).
    pub peak_speed_m_per_s: f64,
}

impl EdgeCheck {
    /// Speed below which a simulated point counts as at rest (m/s).
    pub const AT_REST_M_PER_S: f64 = 0.01;

    /// Whether the simulation came to rest.
    pub fn at_rest(&self) -> bool {
        self.peak_speed_m_per_s < Self::AT_REST_M_PER_S
    }

    /// Whether simulation and linear prediction agree.
    pub fn agrees(&self) -> bool {
        self.at_rest() == self.predicted_stable
    }
}

/// The scenario's design point's stable range (from `map` where it holds the
/// scenario's T_s and T_q, else computed) and its lower edge checked in the
/// nonlinear simulation at 0.7 and 1.4 times the predicted edge (none when
/// the range has no finite lower edge).
pub fn design_point_checks(
    s: &crate::scenario::Scenario,
    map: &[MapPoint],
    base: &LoopModel,
    axis: Axis,
    coupling_n_per_m: f64,
) -> (StableRange, Vec<EdgeCheck>) {
    let design = map
        .iter()
        .find(|p| {
            (p.sample_period_s - s.control.sample_period_s).abs() < 1e-9
                && (p.observer_time_constant_s - s.control.observer_time_constant_s).abs() < 1e-9
        })
        .map(|p| p.range)
        .unwrap_or_else(|| stable_range(base, axis, 40));
    let mut checks = Vec::new();
    if design.k_min_n_per_mm.is_finite() {
        for factor in [0.7, 1.4] {
            let k = design.k_min_n_per_mm * factor;
            checks.push(EdgeCheck {
                k_n_per_mm: k,
                predicted_stable: factor > 1.0,
                peak_speed_m_per_s: simulate_point(s, axis, coupling_n_per_m, k),
            });
        }
    }
    (design, checks)
}

/// Coupling assumed for a fingertip that is not coupled by a spring (N/m): a
/// pressing human fingertip is roughly this stiff.
pub const FINGER_STIFFNESS_N_PER_M: f64 = 1000.0;

/// Warnings for a scenario whose field leaves the stable range on an axis the
/// fingertip acts on (the operator's coupled axes, or the displayed axis with
/// a [`FINGER_STIFFNESS_N_PER_M`] finger). Empty when everything is stable.
pub fn scenario_warnings(s: &crate::scenario::Scenario) -> Vec<String> {
    let mut axes: Vec<(Axis, f64)> = Vec::new();
    for a in [Axis::X, Axis::Y, Axis::Z] {
        if s.operator.coupled[a.index()] {
            axes.push((a, s.operator.coupling_stiffness_n_per_m.max(1.0)));
        }
    }
    if s.displayed_axis.is_translation() && !axes.iter().any(|(a, _)| *a == s.displayed_axis) {
        axes.push((s.displayed_axis, FINGER_STIFFNESS_N_PER_M));
    }
    let mut out = Vec::new();
    for (axis, coupling) in axes {
        let model = LoopModel::from_scenario(s, axis, coupling);
        let range = stable_range(&model, axis, 24);
        let (lo, hi) = s.field.axis_range(axis);
        let (lo, hi) = (lo * 1e-3, hi * 1e-3);
        let name = axis.name();
        if !range.k_min_n_per_mm.is_finite() {
            out.push(format!(
                "K_{name}: no displayed stiffness is stable with these settings"
            ));
        } else if lo < range.k_min_n_per_mm {
            out.push(format!(
                "K_{name} goes down to {lo:.3} N/mm, below the stable limit {:.3} N/mm for a {:.2} N/mm fingertip: expect oscillation",
                range.k_min_n_per_mm,
                coupling * 1e-3
            ));
        } else if !range.open_above && hi > range.k_max_n_per_mm {
            out.push(format!(
                "K_{name} reaches {hi:.2} N/mm, above the stable limit {:.2} N/mm",
                range.k_max_n_per_mm
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn model_from(s: &Scenario) -> LoopModel {
        LoopModel::from_scenario(s, Axis::Z, 1000.0)
    }

    #[test]
    fn design_point_is_stable() {
        let s = Scenario::load("fig7").unwrap();
        let m = model_from(&s);
        let r = m.spectral_radius();
        assert!(r < 1.0, "spectral radius {r}");
    }

    #[test]
    fn soft_display_against_stiff_finger_is_unstable() {
        // A displayed stiffness far below the finger's coupling gives a loop gain
        // k_c / K in the hundreds.
        let s = Scenario::load("fig7").unwrap();
        let m = model_from(&s).with_axis_stiffness(Axis::Z, 1.0);
        assert!(!m.is_stable(), "radius {}", m.spectral_radius());
    }

    #[test]
    fn built_in_scenarios_are_stable_and_a_soft_field_warns() {
        for name in ["fig7", "fig8", "free", "explore"] {
            let s = Scenario::load(name).unwrap();
            assert!(
                scenario_warnings(&s).is_empty(),
                "{name}: {:?}",
                scenario_warnings(&s)
            );
        }
        let mut s = Scenario::load("fig7").unwrap();
        s.field.base_si[(2, 2)] = 50.0; // K_z from 0.05 N/mm against a 1 N/mm finger
        let w = scenario_warnings(&s);
        assert!(w.iter().any(|m| m.contains("K_z")), "{w:?}");
    }

    #[test]
    fn map_edge_agrees_with_simulation() {
        // Either side of the lower edge at the design point, in the nonlinear sim.
        let s = Scenario::load("fig7").unwrap();
        let r = stable_range(&model_from(&s), Axis::Z, 30);
        eprintln!("{r:?}");
        // Measured 0.1048 N/mm (docs/RESULTS.md: K_z >= 0.105 N/mm at T_s = 10 ms,
        // T_q = 30 ms, a 1 N/mm fingertip); the bisection resolves it far
        // finer than this. Bounds +/- ~10 % (measured: the model's finger
        // coupling 20 % too stiff gives 0.117 and fails, which the old
        // 0.01..1.0 passed; T_q 20 % off only moves it to 0.100 / 0.106).
        assert!(
            r.k_min_n_per_mm > 0.095 && r.k_min_n_per_mm < 0.115,
            "{r:?}"
        );
        let inside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 1.4);
        let outside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 0.7);
        assert!(
            inside < 0.01,
            "inside the stable range the platform rests (peak {inside} m/s)"
        );
        assert!(outside > 0.05, "outside it oscillates (peak {outside} m/s)");
    }

    /// A computation delay adds the commands on their way to the model (six
    /// states a period). The edge moves, and the nonlinear simulation with
    /// the same delay agrees either side of it, for one and two periods.
    #[test]
    fn computation_delay_edge_agrees_with_simulation() {
        let undelayed_model = model_from(&Scenario::load("fig7").unwrap());
        let undelayed = stable_range(&undelayed_model, Axis::Z, 30);
        for delay in [1u32, 2] {
            let mut s = Scenario::load("fig7").unwrap();
            s.computation_delay_samples = delay;
            let m = model_from(&s);
            assert_eq!(
                m.state_map().nrows(),
                undelayed_model.state_map().nrows() + 6 * delay as usize
            );
            let r = stable_range(&m, Axis::Z, 30);
            eprintln!("delay {delay}: {r:?} (none: {undelayed:?})");
            assert!(
                r.k_min_n_per_mm.is_finite() && r.k_min_n_per_mm > 0.0,
                "{r:?}"
            );
            assert!(
                (r.k_min_n_per_mm - undelayed.k_min_n_per_mm).abs() > 1e-3,
                "the delay must move the edge: {r:?} vs {undelayed:?}"
            );
            let inside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 1.4);
            let outside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 0.7);
            assert!(inside < 0.01, "delay {delay}: inside, peak {inside} m/s");
            assert!(outside > 0.05, "delay {delay}: outside, peak {outside} m/s");
        }
    }

    /// The `l_r'` feed-forward adds its filter to the model (48 states) and
    /// moves the lower edge up; the nonlinear simulation agrees either side.
    #[test]
    fn reference_feedforward_edge_agrees_with_simulation() {
        let mut s = Scenario::load("fig7").unwrap();
        s.control.reference_velocity_filter_s =
            crate::control::controller::REFERENCE_VELOCITY_FILTER_S;
        let m = model_from(&s);
        assert_eq!(m.state_map().nrows(), N_FEEDFORWARD + N_RAMP_OBSERVER);
        assert_eq!(
            LoopModel {
                control: m.control.per_link(),
                ..m.clone()
            }
            .state_map()
            .nrows(),
            N_FEEDFORWARD
        );
        let r = stable_range(&m, Axis::Z, 30);
        eprintln!("{r:?}");
        // Measured 0.161 N/mm (without the feed-forward 0.105 N/mm).
        assert!(r.k_min_n_per_mm > 0.145 && r.k_min_n_per_mm < 0.18, "{r:?}");
        let inside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 1.4);
        let outside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 0.7);
        assert!(inside < 0.01, "inside: peak {inside} m/s");
        assert!(outside > 0.05, "outside: peak {outside} m/s");
    }

    /// A 0.2 N m torque ramped in over 1 s about yaw at 50 N m/rad: the
    /// linear model's swing is the nonlinear simulation's, for the paper's
    /// per-link loop (155 / 157 mrad measured) and for the default
    /// rotations (6.7 / 7.0 mrad).
    #[test]
    fn a_torque_ramp_swings_the_model_as_it_swings_the_simulation() {
        use crate::world::operator::{Motion, OperatorParams};
        let smooth = |t: f64| {
            let x = t.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        let fig7 = Scenario::load("fig7").unwrap();
        for (control, lo, hi) in [
            (fig7.control.per_link(), 0.13, 0.18),
            (fig7.control, 0.005, 0.008),
        ] {
            let mut s = fig7.clone();
            s.control = control;
            s.field = crate::world::field::StiffnessField::diagonal([
                100.0, 100.0, 500.0, 50.0, 50.0, 50.0,
            ]);
            let mut m = model_from(&s);
            m.stiffness_si = s.field.base_si;
            let model = m
                .wrench_response(
                    &|t| Hand::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.2 * smooth(t)),
                    3.0,
                )
                .iter()
                .map(|h| h[5].abs())
                .fold(0.0, f64::max);
            s.operator = OperatorParams {
                press_torque_n_m: nalgebra::Vector3::new(0.0, 0.0, 0.2),
                ramp_s: 1.0,
                motion: Motion::Hold,
                ..Default::default()
            };
            let mut sim = crate::run::simulation::Simulation::new(s);
            let mut simulated = 0.0f64;
            while sim.time_s() < 3.0 {
                sim.tick();
                simulated = simulated.max(sim.pose()[5].abs());
            }
            eprintln!(
                "per link {}: yaw peak {:.2} mrad in the model, {:.2} simulated",
                control.is_per_link(),
                model * 1e3,
                simulated * 1e3
            );
            assert!((lo..hi).contains(&model), "model {model}");
            assert!(
                (simulated / model - 1.0).abs() < 0.1,
                "model {model}, simulated {simulated}"
            );
        }
    }

    /// The rotations' faster loop keeps the margins the paper's loop has at
    /// fig7's design point: with the plant's valve gain, rod mass or
    /// pressure time constant off the nominal it is stable wherever the
    /// per-link loop is (both lose stability at twice the valve gain).
    #[test]
    fn the_rotations_design_keeps_the_per_link_loops_margins() {
        let s = Scenario::load("fig7").unwrap();
        let ours = model_from(&s);
        let paper = LoopModel {
            control: s.control.per_link(),
            ..ours.clone()
        };
        for (what, factor) in [
            ("k_p", 0.5),
            ("k_p", 1.5),
            ("m", 0.67),
            ("m", 1.5),
            ("m", 2.0),
            ("T_p", 0.67),
            ("T_p", 1.5),
        ] {
            let varied = |m: &LoopModel| {
                let mut m = m.clone();
                match what {
                    "k_p" => m.plant.pressure_gain_pa_per_v *= factor,
                    "m" => m.plant.mass_kg *= factor,
                    _ => m.plant.pressure_time_constant_s *= factor,
                }
                m.spectral_radius()
            };
            let (r_ours, r_paper) = (varied(&ours), varied(&paper));
            eprintln!("{what} x {factor}: radius {r_ours:.4} (per link {r_paper:.4})");
            assert!(r_paper < 1.0, "{what} x {factor}: per link {r_paper}");
            // At least half the per-link loop's distance from instability
            // (measured: the same to 0.002 where the translations' modes set
            // the radius; rods at 0.67 of the nominal mass leave the
            // rotations less damped, 0.906 against 0.891).
            assert!(
                1.0 - r_ours > 0.5 * (1.0 - r_paper),
                "{what} x {factor}: {r_ours} (per link {r_paper})"
            );
        }
    }
}
