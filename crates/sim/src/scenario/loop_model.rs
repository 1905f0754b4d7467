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
pub(crate) const N: usize = 36;
pub(crate) const N_FEEDFORWARD: usize = 48;
pub(crate) const N_RAMP_OBSERVER: usize = 6;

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

/// The rotations' poles a controller may choose, fastest first (rad/s).
/// 50 rad/s is the ceiling: from 55 rad/s the friction-compensated rods of
/// fig7-mismatch's true model fall into a rotational limit cycle
/// ([`crate::control::controller::ROTATION_POLES_RAD_PER_S`]).
pub const ROTATION_POLE_CANDIDATES_RAD_PER_S: [f64; 7] = [50.0, 45.0, 40.0, 36.0, 30.0, 25.0, 20.0];

/// The slowest decay per period a design accepts (spectral radius of the
/// loop model), unless the paper's per-link loop is itself slower: at
/// fig7's 10 ms period, 0.95 is a mode that decays by e in 0.2 s.
pub const DESIGN_SPECTRAL_RADIUS: f64 = 0.95;

/// The rotations' poles (same on roll, pitch and yaw) that the controller
/// designs for itself when `[control] rotation_poles_rad_per_s` is left
/// out: the fastest of [`ROTATION_POLE_CANDIDATES_RAD_PER_S`] whose loop
/// model, built from what the controller knows (its nominal model as the
/// plant, its computation delay, the field at the standard posture and a
/// 1 N/mm fingertip on z), decays at least as fast as
/// [`DESIGN_SPECTRAL_RADIUS`] or the per-link loop, whichever is slower.
/// None does: the paper's per-link loop ([`ControlParams::per_link`]).
/// Returns `control` with those rotations. On fig7's device this is
/// 50 rad/s undelayed; a delay or a nominal model with less of the air's velocity
/// damping (`k_v`: the physical plant's linearisation has a sixth of the
/// design's) gets slower rotations instead of an oscillation (issue 27).
pub fn design_rotation_loop(
    geometry: &GeometryParams,
    nominal: &CylinderParams,
    control: &ControlParams,
    stiffness_si: Matrix6<f64>,
    computation_delay_samples: u32,
) -> ControlParams {
    let mut k = [0.0; 6];
    let mut c = [0.0; 6];
    k[Axis::Z.index()] = 1000.0;
    c[Axis::Z.index()] = 5.0;
    // The controller's belief as the plant, never the true plant.
    let model = LoopModel {
        geometry: *geometry,
        plant: *nominal,
        nominal: *nominal,
        control: *control,
        platform: PlatformInertia::default(),
        stiffness_si,
        coupling_stiffness_si: k,
        coupling_damping_si: c,
        computation_delay_samples,
    };
    let per_link = LoopModel {
        control: control.per_link(),
        ..model.clone()
    }
    .spectral_radius();
    let limit = per_link.max(DESIGN_SPECTRAL_RADIUS);
    for p in ROTATION_POLE_CANDIDATES_RAD_PER_S {
        let mut m = model.clone();
        m.control.rotation_poles_rad_per_s = [p; 3];
        // (The estimate is within ~1e-6: equal radii compare equal.)
        if m.spectral_radius() <= limit + 1e-5 {
            return m.control;
        }
    }
    control.per_link()
}
