//! The rod-speed estimate the controller evaluates the friction law on.
//!
//! The 12-bit position alone is 1.2 mm/s of velocity per 10 ms period, and
//! the friction law changes sign within a fraction of a millimetre per
//! second; a filtered difference of positions lags and smears exactly there.
//! This estimator reads the position, the pressure difference and the valve
//! command together through the nominal model's Eq. (3): a rod that starts to
//! move shows in the pressure difference (`k_v l'`) before it has moved one
//! position step.

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2, Vector2, Vector3};

use crate::device::pneumatics::CylinderParams;

/// Random-walk step of the rod speed per period (m/s) that the slow
/// estimator assumes, for the slow motion of a fingertip on the display.
/// Chosen on fig7-mismatch and the tuning plants of `examples/ident_tuning.rs`
/// (2e-5, 3e-5, 4e-5 tried; docs/IDENTIFICATION.md), never on the family.
pub const VELOCITY_WALK_SLOW_M_PER_S: f64 = 3e-5;
/// The same for the fast estimator, which takes over at speed (m/s).
pub const VELOCITY_WALK_FAST_M_PER_S: f64 = 1e-3;
/// Speed (m/s) of the fast estimate from which it takes over from the slow
/// one, fully [`BLEND_SPAN_M_PER_S`] above: there the position's step no
/// longer hides the sign, and the slow estimate lags.
pub const BLEND_FROM_M_PER_S: f64 = 2e-3;
/// See [`BLEND_FROM_M_PER_S`] (m/s).
pub const BLEND_SPAN_M_PER_S: f64 = 2e-3;
/// Per-period error of the nominal valve model that the estimators allow
/// for in the pressure difference (Pa); 5 and 20 Pa were no better.
pub const VALVE_MODEL_ERROR_PA: f64 = 10.0;

/// The A/D steps the estimator weighs its two readings by: one code of the
/// position converter (m) and of a pressure converter (Pa). Zero for an
/// unquantised reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSteps {
    /// One position code (m).
    pub position_m: f64,
    /// One pressure code (Pa).
    pub pressure_pa: f64,
}

/// One rod's estimator state: the slow and the fast filter's `[l, l', d]`.
pub type VelocityState = Option<[Vector3<f64>; 2]>;

/// Steady-state Kalman filters for one rod's speed: state `[l, l', d]` with
/// `d = p1 - p2`, `l[k+1] = l[k] + T_s l'[k]`, `l'` a random walk, and Eq. (3)
/// under the held valve command, `d[k+1] = a d[k] + 2 (1 - a) (k_p u[k] -
/// k_v l'[k])`, `a = exp(-T_s/T_p)`, all from the nominal model. Measured:
/// `l` and `d`, each with its A/D step as uniform noise (`step^2 / 12`, the
/// difference of two pressure readings twice that). A slow filter
/// ([`VELOCITY_WALK_SLOW_M_PER_S`]) resolves creeping speeds; a fast one
/// ([`VELOCITY_WALK_FAST_M_PER_S`]) takes over at speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityFilter {
    transition: Matrix3<f64>,
    input: Vector3<f64>,
    gains: [Matrix3x2<f64>; 2],
}

impl VelocityFilter {
    /// The filters for `nominal` at period `ts_s` with A/D `steps`.
    pub fn new(nominal: &CylinderParams, ts_s: f64, steps: &SensorSteps) -> Self {
        let a = (-ts_s / nominal.pressure_time_constant_s).exp();
        #[rustfmt::skip]
        let transition = Matrix3::new(
            1.0, ts_s, 0.0,
            0.0, 1.0, 0.0,
            0.0, -2.0 * (1.0 - a) * nominal.velocity_coefficient_pa_s_per_m, a,
        );
        let input = Vector3::new(0.0, 0.0, 2.0 * (1.0 - a) * nominal.pressure_gain_pa_per_v);
        let gain = |walk: f64| steady_gain(&transition, steps, walk);
        Self {
            transition,
            input,
            gains: [
                gain(VELOCITY_WALK_SLOW_M_PER_S),
                gain(VELOCITY_WALK_FAST_M_PER_S),
            ],
        }
    }

    /// One period: `state` (None before the first reading) is advanced with
    /// the command `u_prev_v` held over the last period and corrected by the
    /// readings `l_m` and `d_pa`; returns the speed estimate (m/s), the slow
    /// filter's below [`BLEND_FROM_M_PER_S`] of the fast one's.
    pub fn update(&self, state: &mut VelocityState, l_m: f64, d_pa: f64, u_prev_v: f64) -> f64 {
        let y = Vector2::new(l_m, d_pa);
        let fresh = Vector3::new(l_m, 0.0, d_pa);
        let mut x = state.unwrap_or([fresh; 2]);
        if state.is_some() {
            for (x, gain) in x.iter_mut().zip(&self.gains) {
                let predicted = self.transition * *x + self.input * u_prev_v;
                *x = predicted + gain * (y - measured() * predicted);
                if !x.iter().all(|v| v.is_finite()) {
                    *x = fresh;
                }
            }
        }
        *state = Some(x);
        let (slow, fast) = (x[0][1], x[1][1]);
        let w = ((fast.abs() - BLEND_FROM_M_PER_S) / BLEND_SPAN_M_PER_S).clamp(0.0, 1.0);
        slow + w * (fast - slow)
    }
}

/// The readings of the state: `l` and `d`.
fn measured() -> Matrix2x3<f64> {
    Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
}

/// The steady-state Kalman gain for a speed random walk of `walk` (m/s per
/// period), by iterating the Riccati equation.
fn steady_gain(transition: &Matrix3<f64>, steps: &SensorSteps, walk: f64) -> Matrix3x2<f64> {
    let h = measured();
    let (dl, dp) = (steps.position_m, steps.pressure_pa);
    // The floors keep the filter defined without quantisation (0 bits).
    let r = Matrix2::new(
        (dl * dl / 12.0).max(1e-18),
        0.0,
        0.0,
        (2.0 * dp * dp / 12.0).max(1e-6),
    );
    let q = Matrix3::from_diagonal(&Vector3::new(
        0.0,
        walk * walk,
        VALVE_MODEL_ERROR_PA * VALVE_MODEL_ERROR_PA,
    ));
    // Any positive start converges to the same steady state.
    let mut p = Matrix3::from_diagonal_element(1e-6);
    let mut gain = Matrix3x2::zeros();
    for _ in 0..2000 {
        p = transition * p * transition.transpose() + q;
        let Some(s_inv) = (h * p * h.transpose() + r).try_inverse() else {
            break;
        };
        gain = p * h.transpose() * s_inv;
        p = (Matrix3::identity() - gain * h) * p;
    }
    gain
}

#[cfg(test)]
mod tests {
    use super::*;

    fn twelve_bit() -> SensorSteps {
        SensorSteps {
            position_m: 0.050 / 4095.0,
            pressure_pa: 400e3 / 4095.0,
        }
    }

    /// A rod creeping at a quarter of the position step per period: the raw
    /// difference reads 0 or 1.22 mm/s, the filter the speed itself; at
    /// 20 mm/s the fast filter keeps up, and a reversal is followed.
    /// The data here are the filter's own model at steady state, which
    /// holds for any valve lag: the check on the device's data (its
    /// dynamics, friction and noise) is
    /// `tests/control_loops.rs::the_friction_speed_estimate_resolves_creep_on_the_device`.
    #[test]
    fn resolves_creep_and_follows_speed() {
        let n = CylinderParams::design();
        let ts = 0.01;
        let steps = twelve_bit();
        let filter = VelocityFilter::new(&n, ts, &steps);
        let q = |x: f64, step: f64| (x / step).round() * step;
        // Measured worst errors (session 8): 0.063 mm/s at 0.3 mm/s, where
        // the raw difference's is 0.92 mm/s.
        for (speed, tol) in [(0.3e-3, 0.1e-3), (-0.3e-3, 0.1e-3), (20e-3, 1e-3)] {
            let mut state = None;
            // The steady pressure difference for a held command u:
            // d = 2 (k_p u - k_v v).
            let u = 0.5;
            let d =
                2.0 * (n.pressure_gain_pa_per_v * u - n.velocity_coefficient_pa_s_per_m * speed);
            let mut worst: f64 = 0.0;
            for k in 0..600 {
                let l = speed * ts * k as f64 + 1.3e-6;
                let v = filter.update(
                    &mut state,
                    q(l, steps.position_m),
                    q(d, steps.pressure_pa),
                    u,
                );
                if k >= 300 {
                    worst = worst.max((v - speed).abs());
                }
            }
            assert!(worst < tol, "speed {speed}: worst error {worst}");
        }
    }

    /// Each gain is the optimal steady state of the model the type's doc
    /// states (built here independently of `steady_gain`): for that gain the
    /// prior covariance of the Joseph-form recursion, which holds for any
    /// gain, gives back the same gain as the Kalman gain.
    #[test]
    fn gains_are_the_optimal_steady_state_of_the_stated_model() {
        let n = CylinderParams::design();
        let ts = 0.01;
        let steps = twelve_bit();
        let f = VelocityFilter::new(&n, ts, &steps);
        let (dl, dp) = (steps.position_m, steps.pressure_pa);
        let r = Matrix2::new(dl * dl / 12.0, 0.0, 0.0, 2.0 * dp * dp / 12.0);
        let h = Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let a = (-ts / n.pressure_time_constant_s).exp();
        let tr = Matrix3::new(
            1.0,
            ts,
            0.0,
            0.0,
            1.0,
            0.0,
            0.0,
            -2.0 * (1.0 - a) * n.velocity_coefficient_pa_s_per_m,
            a,
        );
        assert_eq!(f.transition, tr);
        for (gain, walk) in f
            .gains
            .iter()
            .zip([VELOCITY_WALK_SLOW_M_PER_S, VELOCITY_WALK_FAST_M_PER_S])
        {
            let q = Matrix3::from_diagonal(&Vector3::new(0.0, walk * walk, 100.0));
            let i_kh = Matrix3::identity() - gain * h;
            let mut p = Matrix3::identity() * 1e-6;
            for _ in 0..20_000 {
                let post = i_kh * p * i_kh.transpose() + gain * r * gain.transpose();
                p = tr * post * tr.transpose() + q;
            }
            let optimal = p * h.transpose() * (h * p * h.transpose() + r).try_inverse().unwrap();
            for (k, o) in gain.iter().zip(optimal.iter()) {
                assert!(
                    (k - o).abs() <= 1e-6 * o.abs().max(1e-12),
                    "walk {walk}: gain {gain} against {optimal}"
                );
            }
        }
    }

    /// The slow filter alone below the blend, the fast one alone above it,
    /// and in between the straight line from one to the other.
    #[test]
    fn blends_from_slow_to_fast_between_2_and_4_mm_per_s() {
        let n = CylinderParams::design();
        let ts = 0.01;
        let filter = VelocityFilter::new(&n, ts, &twelve_bit());
        for speed in [1e-3, 3e-3, 6e-3] {
            let mut state = None;
            let mut v = 0.0;
            for k in 0..50 {
                let d = -2.0 * n.velocity_coefficient_pa_s_per_m * speed;
                v = filter.update(&mut state, speed * ts * k as f64, d, 0.0);
            }
            let [slow, fast] = state.unwrap().map(|x| x[1]);
            assert!(slow != fast, "{speed}: the two filters differ");
            let w = (fast.abs() - BLEND_FROM_M_PER_S) / BLEND_SPAN_M_PER_S;
            let expected = match speed {
                s if s < 2e-3 => slow,
                s if s > 4e-3 => fast,
                _ => {
                    assert!(w > 0.0 && w < 1.0, "{w}");
                    slow + w * (fast - slow)
                }
            };
            assert_eq!(v, expected, "{speed}");
        }
    }

    /// Without quantisation (0 bits) the filter stays defined and exact on a
    /// steady speed; a NaN reading restarts it instead of poisoning it.
    #[test]
    fn defined_without_quantisation_and_after_a_nan() {
        let n = CylinderParams::design();
        let ts = 0.01;
        let exact = VelocityFilter::new(
            &n,
            ts,
            &SensorSteps {
                position_m: 0.0,
                pressure_pa: 0.0,
            },
        );
        let d = -2.0 * n.velocity_coefficient_pa_s_per_m * 1e-3;
        let mut state = None;
        let mut v = 0.0;
        for k in 0..100 {
            v = exact.update(&mut state, 1e-3 * ts * k as f64, d, 0.0);
        }
        assert!((v - 1e-3).abs() < 1e-5, "{v}");
        let _ = exact.update(&mut state, f64::NAN, d, 0.0);
        let v = exact.update(&mut state, 0.1, d, 0.0);
        assert!(v.is_finite(), "{v}");
        assert!(
            state
                .unwrap()
                .iter()
                .all(|x| x.iter().all(|c| c.is_finite()))
        );
    }
}
