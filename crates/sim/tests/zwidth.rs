//! The renderable range of every axis (study::zwidth, issue 27): the loop
//! model's rendering error against the nonlinear simulation and against a
//! hand-computed limit, and torque ramps at the ends of each rotation's
//! range.

use compliance_sim::study::zwidth::{self, EXPLORE_HZ, JND};
use compliance_sim::world::operator::{Motion, OperatorParams};
use compliance_sim::{Axis, Scenario, Simulation, StiffnessField};
use nalgebra::Vector3;

fn fig7() -> Scenario {
    Scenario::load("fig7").expect("fig7")
}

/// The loop model and the nonlinear simulation agree on the rendering error
/// (a sinusoidal wrench at 0.1 Hz) within 2 points at the points the
/// command checks, on every axis.
#[test]
fn the_model_error_is_the_simulated_one() {
    let s = fig7();
    for axis in Axis::ALL {
        let r = zwidth::axis_range(&s, axis, 1000.0);
        for k in zwidth::check_points_si(&r) {
            let model = zwidth::model_error(&s, axis, k, EXPLORE_HZ);
            let sim = zwidth::simulate_error(&s, axis, k, EXPLORE_HZ);
            assert!(
                (model - sim).abs() < 0.02,
                "{} at {k}: model {model}, simulated {sim}",
                axis.name()
            );
        }
    }
}

/// Towards zero frequency the observer's integral makes the displayed
/// compliance exactly 1/K: the error at 1 mHz is under 0.5 %; and it is
/// the phase lag that grows the error with frequency (1 Hz is worse than
/// 0.1 Hz on every axis at fig7's stiffness).
#[test]
fn the_error_vanishes_at_zero_frequency() {
    let s = fig7();
    for (axis, k) in [(Axis::Z, 1000.0), (Axis::Y, 100.0), (Axis::Psi, 50.0)] {
        let slow = zwidth::model_error(&s, axis, k, 1e-3);
        assert!(slow < 0.005, "{}: {slow}", axis.name());
        let (mid, fast) = (
            zwidth::model_error(&s, axis, k, 0.1),
            zwidth::model_error(&s, axis, k, 1.0),
        );
        assert!(
            fast > mid && mid > slow,
            "{}: {slow} {mid} {fast}",
            axis.name()
        );
    }
}

/// The bands nest: within 3 % lies inside within 15 %, inside stable.
#[test]
fn the_bands_nest() {
    for r in zwidth::all_axes(&fig7(), 1000.0) {
        let (Some(st), Some(j)) = (r.stable, r.within_jnd) else {
            panic!("{}: no band {r:?}", r.axis.name());
        };
        assert!(j.lo_si >= st.lo_si && j.hi_si <= st.hi_si, "{r:?}");
        if let Some(t) = r.within_tight {
            assert!(t.lo_si >= j.lo_si && t.hi_si <= j.hi_si, "{r:?}");
        }
    }
}

/// A torque ramped in over `ramp_s` about `axis` with `k` N m/rad on it, sized
/// for 4 mrad: the worst `|rot - tau(t)/K|` during the ramp and the hold's
/// mean after, both relative to 4 mrad.
fn torque_ramp(axis: Axis, k: f64, ramp_s: f64) -> (f64, f64) {
    let mut s = fig7();
    let a = axis.index();
    let k0 = s.field.matrix_at(&compliance_sim::Hand::zeros());
    let mut d = [0.0; 6];
    for (i, v) in d.iter_mut().enumerate() {
        *v = k0[(i, i)];
    }
    d[a] = k;
    s.field = StiffnessField::diagonal(d);
    let target = 4e-3;
    let mut torque = Vector3::zeros();
    torque[a - 3] = k * target;
    s.operator = OperatorParams {
        press_torque_n_m: torque,
        ramp_s,
        motion: Motion::Hold,
        ..Default::default()
    };
    let mut sim = Simulation::new(s);
    let (mut worst, mut sum, mut n) = (0.0f64, 0.0, 0.0);
    while sim.time_s() < ramp_s + 6.0 {
        sim.tick();
        let t = sim.time_s();
        let x = (t / ramp_s).clamp(0.0, 1.0);
        let expected = target * x * x * (3.0 - 2.0 * x);
        let rot = sim.pose()[a];
        worst = worst.max((rot - expected).abs());
        if t > ramp_s + 3.0 {
            sum += rot;
            n += 1.0;
        }
    }
    (worst / target, (sum / n - target).abs() / target)
}

/// One A/D code of a leg seen as rotation: 12.2 um (12 bits over the 50 mm
/// stroke) over yaw's 11.3 mm lever, the shortest of the three (rad).
const ONE_CODE_RAD: f64 = 50e-3 / 4096.0 / 11.3e-3;

/// At the top of each rotation's 15 % band and at its lowest stable stiffness
/// (1 N m/rad at least) a torque ramped in over 10 s (slower than the 0.1 Hz
/// the band is judged at) follows tau(t)/K within one JND plus one leg's
/// code flip (1.08 mrad, 27 % of 4 mrad), and its mean over the hold settles
/// within 5 % plus that code over sqrt(6) legs (0.44 mrad).
#[test]
fn torque_ramps_at_the_ends_of_each_rotation_range() {
    let s = fig7();
    let target = 4e-3;
    for axis in [Axis::Phi, Axis::Theta, Axis::Psi] {
        let r = zwidth::axis_range(&s, axis, 1000.0);
        let band = r.within_jnd.expect("a 15 % band");
        let stable = r.stable.expect("a stable band");
        for k in [band.hi_si, stable.lo_si.max(1.0)] {
            let (during, after) = torque_ramp(axis, k, 10.0);
            eprintln!(
                "{} K {k:.3}: during {during:.3}, after {after:.3}",
                axis.name()
            );
            assert!(
                during < JND + ONE_CODE_RAD / target,
                "{} K {k}: during {during}",
                axis.name()
            );
            assert!(
                after < 0.05 + ONE_CODE_RAD / 6f64.sqrt() / target,
                "{} K {k}: after {after}",
                axis.name()
            );
        }
    }
}
