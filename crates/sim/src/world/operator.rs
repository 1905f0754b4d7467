//! The operator: a virtual fingertip on the platform centre.
//!
//! It pushes with a constant pressing force and twists with a constant torque
//! (both ramped in smoothly) and, on the
//! coupled axes, through a spring-damper towards a target point. The target is
//! held, follows a script (reciprocation, a raster sweep, a seeded random walk),
//! or is set from outside (the app's mouse drag).

use nalgebra::Vector3;

use crate::device::sensors::SensorRng;
use crate::world::field::Axis;

/// How the target point moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// The target stays at the centre.
    Hold,
    /// `centre + amplitude * sin(2 pi t / period)` along one axis.
    Reciprocate {
        /// Axis of motion.
        axis: Axis,
        /// Amplitude (m).
        amplitude_m: f64,
        /// Period (s).
        period_s: f64,
    },
    /// A boustrophedon raster over a rectangle in the x-y plane: sweeps along
    /// `fast_axis` with `lines` passes spread across `slow_axis`.
    Raster {
        /// Axis swept back and forth.
        fast_axis: Axis,
        /// Axis stepped between passes.
        slow_axis: Axis,
        /// Half-extent of the sweep along the fast axis (m).
        half_extent_fast_m: f64,
        /// Half-extent across the slow axis (m).
        half_extent_slow_m: f64,
        /// Number of passes.
        lines: u32,
        /// Duration of one pass (s).
        pass_s: f64,
    },
    /// A seeded random walk of target points, a new one every `interval_s`,
    /// uniformly inside a box of half-extent `half_extent_m`.
    Random {
        /// Half-extent of the box in x, y, z (m).
        half_extent_m: Vector3<f64>,
        /// Time between new targets (s).
        interval_s: f64,
        /// Seed of the walk.
        seed: u64,
    },
}

impl Motion {
    /// How far (m) the target moves from the centre along each hand axis;
    /// `None` where the motion leaves the target to someone else (`Hold`:
    /// the app's user drags it anywhere).
    pub fn reach_m(&self) -> Option<Vector3<f64>> {
        let mut r = Vector3::zeros();
        match self {
            Motion::Hold => return None,
            Motion::Reciprocate {
                axis, amplitude_m, ..
            } => r[axis.index().min(2)] = amplitude_m.abs(),
            Motion::Raster {
                fast_axis,
                slow_axis,
                half_extent_fast_m,
                half_extent_slow_m,
                ..
            } => {
                r[slow_axis.index().min(2)] = half_extent_slow_m.abs();
                r[fast_axis.index().min(2)] = half_extent_fast_m.abs();
            }
            Motion::Random { half_extent_m, .. } => r = half_extent_m.abs(),
        }
        Some(r)
    }
}

/// Operator parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatorParams {
    /// Constant pressing force in hand coordinates (N).
    pub press_force_n: Vector3<f64>,
    /// Constant torque about the hand axes (roll, pitch, yaw) at the platform
    /// centre (N m), ramped in with the force.
    pub press_torque_n_m: Vector3<f64>,
    /// Time over which the pressing force ramps in (s); 0 applies it at once.
    pub ramp_s: f64,
    /// Spring constant of the coupling to the target (N/m).
    pub coupling_stiffness_n_per_m: f64,
    /// Damping of the coupling (N s/m).
    pub coupling_damping_n_s_per_m: f64,
    /// Which translation axes are coupled (x, y, z).
    pub coupled: [bool; 3],
    /// Centre of the target motion in hand coordinates (m).
    pub centre_m: Vector3<f64>,
    /// Target motion.
    pub motion: Motion,
}

impl Default for OperatorParams {
    fn default() -> Self {
        Self {
            press_force_n: Vector3::zeros(),
            press_torque_n_m: Vector3::zeros(),
            ramp_s: 0.0,
            coupling_stiffness_n_per_m: 0.0,
            coupling_damping_n_s_per_m: 0.0,
            coupled: [false; 3],
            centre_m: Vector3::zeros(),
            motion: Motion::Hold,
        }
    }
}

/// The fingertip's state.
#[derive(Debug, Clone)]
pub struct Operator {
    /// Its parameters.
    pub params: OperatorParams,
    /// Target set from outside; overrides the scripted target while `Some`.
    pub external_target_m: Option<Vector3<f64>>,
    /// Extra pressing force set from outside (the app's press control) (N).
    pub extra_force_n: Vector3<f64>,
    /// Extra torque set from outside (the app's twist control) (N m).
    pub extra_torque_n_m: Vector3<f64>,
    random_state: Option<(SensorRng, f64, Vector3<f64>)>,
}

impl Operator {
    /// An operator with these parameters.
    pub fn new(params: OperatorParams) -> Self {
        let random_state = match &params.motion {
            Motion::Random { seed, .. } => {
                Some((SensorRng::new(*seed), f64::NEG_INFINITY, params.centre_m))
            }
            _ => None,
        };
        Self {
            params,
            external_target_m: None,
            extra_force_n: Vector3::zeros(),
            extra_torque_n_m: Vector3::zeros(),
            random_state,
        }
    }

    /// Smooth 0..1 ramp of the pressing force at time `t_s`.
    fn ramp(&self, t_s: f64) -> f64 {
        if self.params.ramp_s <= 0.0 {
            return 1.0;
        }
        let x = (t_s / self.params.ramp_s).clamp(0.0, 1.0);
        x * x * (3.0 - 2.0 * x)
    }

    /// Advances the scripted target to time `t_s` (call once per control tick).
    pub fn advance(&mut self, t_s: f64) {
        if let (
            Some((rng, next_t, target)),
            Motion::Random {
                half_extent_m,
                interval_s,
                ..
            },
        ) = (self.random_state.as_mut(), &self.params.motion)
            && t_s >= *next_t
        {
            *next_t = if next_t.is_finite() {
                *next_t + interval_s
            } else {
                t_s + interval_s
            };
            let r = Vector3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0
                - Vector3::repeat(1.0);
            *target = self.params.centre_m + r.component_mul(half_extent_m);
        }
    }

    /// Target point at time `t_s` (hand coordinates, m).
    pub fn target_m(&self, t_s: f64) -> Vector3<f64> {
        if let Some(t) = self.external_target_m {
            return t;
        }
        let c = self.params.centre_m;
        match &self.params.motion {
            Motion::Hold => c,
            Motion::Reciprocate {
                axis,
                amplitude_m,
                period_s,
            } => {
                let mut p = c;
                p[axis.index()] += amplitude_m * (std::f64::consts::TAU * t_s / period_s).sin();
                p
            }
            Motion::Raster {
                fast_axis,
                slow_axis,
                half_extent_fast_m,
                half_extent_slow_m,
                lines,
                pass_s,
            } => {
                let lines = (*lines).max(1);
                let pass = (t_s / pass_s).floor().max(0.0);
                let frac = t_s / pass_s - pass;
                let line = (pass as u64 % (2 * lines as u64 - 2).max(1)) as i64;
                // Go across the lines and back again.
                let line = if line < lines as i64 {
                    line
                } else {
                    2 * lines as i64 - 2 - line
                };
                let dir = if (pass as u64).is_multiple_of(2) {
                    1.0
                } else {
                    -1.0
                };
                let fast = half_extent_fast_m * dir * (2.0 * frac - 1.0);
                let slow = if lines == 1 {
                    0.0
                } else {
                    half_extent_slow_m * (2.0 * line as f64 / (lines - 1) as f64 - 1.0)
                };
                let mut p = c;
                p[fast_axis.index()] += fast;
                p[slow_axis.index()] += slow;
                p
            }
            Motion::Random { .. } => self.random_state.as_ref().map(|s| s.2).unwrap_or(c),
        }
    }

    /// Force the fingertip applies to the platform (hand coordinates, N), given
    /// the platform centre's position `p_m` and velocity `v_m_per_s` (hand frame).
    pub fn force_n(&self, t_s: f64, p_m: &Vector3<f64>, v_m_per_s: &Vector3<f64>) -> Vector3<f64> {
        let mut f = self.params.press_force_n * self.ramp(t_s) + self.extra_force_n;
        let target = self.target_m(t_s);
        for k in 0..3 {
            if self.params.coupled[k] {
                f[k] += self.params.coupling_stiffness_n_per_m * (target[k] - p_m[k])
                    - self.params.coupling_damping_n_s_per_m * v_m_per_s[k];
            }
        }
        // A fingertip pushes at most MAX_FORCE_N, whatever the spring asks.
        let norm = f.norm();
        if norm > MAX_FORCE_N {
            f * (MAX_FORCE_N / norm)
        } else if norm.is_finite() {
            f
        } else {
            Vector3::zeros()
        }
    }

    /// Torque the fingertip applies to the platform about the hand axes at
    /// its centre (N m): the ramped press torque plus the extra one, at most
    /// [`MAX_TORQUE_N_M`] in norm.
    pub fn torque_n_m(&self, t_s: f64) -> Vector3<f64> {
        let tau = self.params.press_torque_n_m * self.ramp(t_s) + self.extra_torque_n_m;
        let norm = tau.norm();
        if norm > MAX_TORQUE_N_M {
            tau * (MAX_TORQUE_N_M / norm)
        } else if norm.is_finite() {
            tau
        } else {
            Vector3::zeros()
        }
    }
}

/// The largest force a fingertip applies (N): a hard human push.
pub const MAX_FORCE_N: f64 = 100.0;
/// The largest torque a fingertip applies (N m): a hard twist of a knob
/// between finger and thumb (25 N on each side of a 10 mm lever).
pub const MAX_TORQUE_N_M: f64 = 0.5;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn press_force_ramps_in() {
        let op = Operator::new(OperatorParams {
            press_force_n: Vector3::new(0.0, 0.0, -2.0),
            ramp_s: 1.0,
            ..Default::default()
        });
        let z = Vector3::zeros();
        assert_eq!(op.force_n(0.0, &z, &z).z, 0.0);
        assert!((op.force_n(0.5, &z, &z).z + 1.0).abs() < 1e-12);
        assert_eq!(op.force_n(2.0, &z, &z).z, -2.0);
    }

    #[test]
    fn press_torque_ramps_in_and_is_limited() {
        let mut op = Operator::new(OperatorParams {
            press_torque_n_m: Vector3::new(0.0, 0.04, 0.0),
            ramp_s: 1.0,
            ..Default::default()
        });
        assert_eq!(op.torque_n_m(0.0), Vector3::zeros());
        assert!((op.torque_n_m(0.5).y - 0.02).abs() < 1e-12);
        assert_eq!(op.torque_n_m(3.0), Vector3::new(0.0, 0.04, 0.0));
        op.extra_torque_n_m = Vector3::new(0.0, 0.0, 10.0 * MAX_TORQUE_N_M);
        assert!((op.torque_n_m(3.0).norm() - MAX_TORQUE_N_M).abs() < 1e-12);
        op.extra_torque_n_m = Vector3::new(f64::NAN, 0.0, 0.0);
        assert_eq!(op.torque_n_m(3.0), Vector3::zeros());
    }

    #[test]
    fn spring_pulls_towards_reciprocating_target() {
        let op = Operator::new(OperatorParams {
            coupling_stiffness_n_per_m: 1000.0,
            coupled: [false, true, false],
            motion: Motion::Reciprocate {
                axis: Axis::Y,
                amplitude_m: 0.01,
                period_s: 40.0,
            },
            ..Default::default()
        });
        let z = Vector3::zeros();
        let f = op.force_n(10.0, &z, &z);
        assert!((f.y - 10.0).abs() < 1e-9, "{f}");
        assert_eq!(f.x, 0.0);
    }

    #[test]
    fn raster_covers_the_rectangle() {
        let op = Operator::new(OperatorParams {
            motion: Motion::Raster {
                fast_axis: Axis::Y,
                slow_axis: Axis::X,
                half_extent_fast_m: 0.01,
                half_extent_slow_m: 0.005,
                lines: 3,
                pass_s: 2.0,
            },
            ..Default::default()
        });
        let xs: Vec<f64> = (0..6)
            .map(|k| op.target_m(k as f64 * 2.0 + 1.0).x)
            .collect();
        assert!(
            (xs[0] + 0.005).abs() < 1e-12 && xs[1].abs() < 1e-12 && (xs[2] - 0.005).abs() < 1e-12
        );
        assert!(xs[3].abs() < 1e-12 && (xs[4] + 0.005).abs() < 1e-12);
        assert!((op.target_m(0.0).y + 0.01).abs() < 1e-12);
        assert!((op.target_m(2.0).y - 0.01).abs() < 1e-12);
    }
}
