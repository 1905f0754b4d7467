//! The plant as the simulation runs it (`plant::step`), not the helpers
//! beside it: with the rods held, 1 V on every valve drives the chamber
//! pressures to +/- k_p * 1 V with the time constant T_p (Eq. 3).

use compliance_sim::plant::{PlantState, PlatformInertia, step};
use compliance_sim::{Hand, Links, Scenario, Simulation};

#[test]
fn one_volt_with_the_rods_held_gives_k_p() {
    let scenario = Scenario::load("fig7").unwrap();
    let geometry = Simulation::new(scenario.clone()).geometry.clone();
    // Rods held: platform and rods of a million kilograms barely move.
    let mut cylinder = scenario.plant;
    cylinder.mass_kg = 1e6;
    let platform = PlatformInertia {
        mass_kg: 1e6,
        inertia_kg_m2: 1e6,
    };
    let mut state = PlantState::rest();
    let u = Links::from_element(1.0);
    let no_push = |_: f64, _: &Hand, _: &Hand| Hand::zeros();
    let t_p = cylinder.pressure_time_constant_s;
    let k_p = cylinder.pressure_gain_pa_per_v;
    // One time constant: 1 - 1/e of the way (40 kPa/V -> 25.28 kPa).
    step(
        &geometry, &cylinder, &platform, &mut state, &u, 1.0, 0.0, t_p, 10, &no_push,
    );
    let one_tau = k_p * (1.0 - (-1.0f64).exp());
    for i in 0..6 {
        assert!(
            (state.p1_pa[i] - one_tau).abs() < 1e-3 * k_p,
            "leg {i}: p1 {} Pa after T_p, expected {one_tau}",
            state.p1_pa[i]
        );
        assert!(
            (state.p2_pa[i] + one_tau).abs() < 1e-3 * k_p,
            "leg {i}: p2 {}",
            state.p2_pa[i]
        );
    }
    // Ten time constants: k_p itself, and the rods did not move.
    step(
        &geometry,
        &cylinder,
        &platform,
        &mut state,
        &u,
        1.0,
        t_p,
        9.0 * t_p,
        90,
        &no_push,
    );
    for i in 0..6 {
        assert!(
            (state.p1_pa[i] - k_p).abs() < 1e-3 * k_p,
            "leg {i}: p1 {}",
            state.p1_pa[i]
        );
        assert!(
            (state.p2_pa[i] + k_p).abs() < 1e-3 * k_p,
            "leg {i}: p2 {}",
            state.p2_pa[i]
        );
    }
    assert!(
        state.pose.norm() < 1e-6,
        "the held rods moved: {:?}",
        state.pose
    );
    // Three quarters of the supply scale the drive by 0.75 (headroom above
    // the 200 kPa operating point stays 100 kPa: no clamping).
    let mut half = PlantState::rest();
    step(
        &geometry,
        &cylinder,
        &platform,
        &mut half,
        &u,
        0.75,
        0.0,
        10.0 * t_p,
        100,
        &no_push,
    );
    assert!(
        (half.p1_pa[0] - 0.75 * k_p).abs() < 1e-3 * k_p,
        "{}",
        half.p1_pa[0]
    );
}

/// A non-finite substep (here a NaN wrench from the operator side) is
/// discarded and counted; the state stays finite and at rest.
#[test]
fn a_non_finite_substep_never_enters_the_state() {
    let scenario = Scenario::load("fig7").unwrap();
    let geometry = Simulation::new(scenario.clone()).geometry.clone();
    let mut state = PlantState::rest();
    let nan_push = |_: f64, _: &Hand, _: &Hand| Hand::from_element(f64::NAN);
    let report = step(
        &geometry,
        &scenario.plant,
        &PlatformInertia::default(),
        &mut state,
        &Links::zeros(),
        1.0,
        0.0,
        0.01,
        10,
        &nan_push,
    );
    assert_eq!(report.numerical_resets, 10);
    let all = state
        .pose
        .iter()
        .chain(state.velocity.iter())
        .chain(state.p1_pa.iter())
        .chain(state.p2_pa.iter());
    assert!(all.clone().all(|v| v.is_finite()), "{state:?}");
    assert!(state.velocity.iter().all(|v| *v == 0.0));
    // A healthy step counts none.
    let no_push = |_: f64, _: &Hand, _: &Hand| Hand::zeros();
    let mut state = PlantState::rest();
    let report = step(
        &geometry,
        &scenario.plant,
        &PlatformInertia::default(),
        &mut state,
        &Links::from_element(0.5),
        1.0,
        0.0,
        0.01,
        10,
        &no_push,
    );
    assert_eq!(report.numerical_resets, 0);
}
