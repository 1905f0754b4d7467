//! Soak runs: long simulated time with a seeded random fingertip, checking that
//! pressures, strokes and forces stay bounded and nothing becomes NaN.

use nalgebra::Vector3;

use crate::run::simulation::Simulation;
use crate::scenario::Scenario;
use crate::world::operator::{Motion, OperatorParams};

/// What a soak run saw.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SoakReport {
    /// Simulated time (s).
    pub simulated_s: f64,
    /// Control ticks run.
    pub ticks: u64,
    /// Largest |chamber pressure deviation| (Pa).
    pub max_pressure_pa: f64,
    /// Allowed pressure deviation (Pa).
    pub pressure_bound_pa: f64,
    /// Smallest and largest rod displacement (m).
    pub stroke_seen_m: [f64; 2],
    /// Largest |true fingertip force| (N).
    pub max_force_true_n: f64,
    /// Largest |estimated fingertip force| (N).
    pub max_force_est_n: f64,
    /// Any NaN or infinity in the state, estimate or pose.
    pub non_finite: bool,
    /// Non-finite plant states that had to be reset (0 when healthy).
    pub numerical_resets: u64,
    /// Ticks on which the controller reported a fault (0 when healthy: the
    /// device is healthy, so any is a false alarm).
    pub fault_ticks: u64,
    /// The first fault reported and when (s), as `kind:leg`.
    pub first_fault: Option<(f64, crate::run::snapshot::Fault)>,
}

impl SoakReport {
    /// True when every bound held.
    pub fn healthy(&self) -> bool {
        !self.non_finite
            && self.numerical_resets == 0
            && self.fault_ticks == 0
            && self.max_pressure_pa <= self.pressure_bound_pa + 1e-9
    }
}

/// The soak scenario: fig7's device and field, a fingertip pressing 2 N and
/// coupled in x, y, z to random targets in a +/-10 mm box, a new one each 1.5 s.
pub fn soak_scenario(seed: u64) -> Scenario {
    let mut s = Scenario::load("fig7").expect("built-in fig7 is valid");
    s.name = "soak".into();
    s.seed = seed;
    s.operator = OperatorParams {
        press_force_n: Vector3::new(0.0, 0.0, -2.0),
        press_torque_n_m: Vector3::zeros(),
        ramp_s: 1.0,
        coupling_stiffness_n_per_m: 500.0,
        coupling_damping_n_s_per_m: 5.0,
        coupled: [true, true, true],
        centre_m: Vector3::zeros(),
        motion: Motion::Random {
            half_extent_m: Vector3::repeat(0.010),
            interval_s: 1.5,
            seed,
        },
    };
    s
}

/// Runs `seconds` of the soak scenario, calling `progress(fraction)` now and then.
pub fn soak(seconds: f64, seed: u64, mut progress: impl FnMut(f64)) -> SoakReport {
    let mut sim = Simulation::new(soak_scenario(seed));
    let (p_lo, p_hi) = sim.plant.pressure_bounds();
    let mut r = SoakReport {
        simulated_s: 0.0,
        ticks: 0,
        max_pressure_pa: 0.0,
        pressure_bound_pa: p_lo.abs().max(p_hi.abs()),
        stroke_seen_m: [f64::INFINITY, f64::NEG_INFINITY],
        max_force_true_n: 0.0,
        max_force_est_n: 0.0,
        non_finite: false,
        numerical_resets: 0,
        fault_ticks: 0,
        first_fault: None,
    };
    let ticks = (seconds / sim.sample_period_s()).round() as u64;
    let every = (ticks / 100).max(1);
    for k in 0..ticks {
        sim.tick();
        for c in sim.cylinders() {
            r.max_pressure_pa = r.max_pressure_pa.max(c.p1_pa.abs()).max(c.p2_pa.abs());
            r.stroke_seen_m[0] = r.stroke_seen_m[0].min(c.displacement_m);
            r.stroke_seen_m[1] = r.stroke_seen_m[1].max(c.displacement_m);
            r.non_finite |= ![c.displacement_m, c.velocity_m_per_s, c.p1_pa, c.p2_pa]
                .iter()
                .all(|v| v.is_finite());
        }
        let w = sim.wrench_true();
        let e = sim.controller.wrench_estimate;
        r.non_finite |= !(w
            .iter()
            .chain(e.iter())
            .chain(sim.pose().iter())
            .all(|v| v.is_finite()));
        r.max_force_true_n = r.max_force_true_n.max(w.fixed_rows::<3>(0).norm());
        r.max_force_est_n = r.max_force_est_n.max(e.fixed_rows::<3>(0).norm());
        if let Some(f) = sim.faults().first() {
            r.fault_ticks += 1;
            r.first_fault.get_or_insert((sim.time_s(), *f));
        }
        if k % every == 0 {
            progress(k as f64 / ticks as f64);
        }
    }
    r.simulated_s = sim.time_s();
    r.ticks = sim.ticks();
    r.numerical_resets = sim.numerical_resets();
    progress(1.0);
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_soak_stays_bounded() {
        let r = soak(120.0, 11, |_| {});
        assert!(r.healthy(), "{r:?}");
        assert!(
            r.stroke_seen_m[1] - r.stroke_seen_m[0] > 0.005,
            "the fingertip moved the platform: {r:?}"
        );
        assert!(r.max_force_true_n < 20.0, "{r:?}");
    }
}
