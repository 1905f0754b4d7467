//! Identification cures the paper's force-estimate error.

use compliance_sim::Scenario;
use compliance_sim::experiment::run;
use compliance_sim::identify::identify;

#[test]
fn identification_recovers_the_valve_and_friction() {
    let s = Scenario::load("fig7-mismatch").unwrap();
    let fit = identify(&s);
    eprintln!("{fit:?}");
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(
        rel(
            fit.pressure_time_constant_s,
            s.plant.pressure_time_constant_s
        ) < 0.15,
        "T_p {}",
        fit.pressure_time_constant_s
    );
    assert!(
        rel(fit.pressure_gain_pa_per_v, s.plant.pressure_gain_pa_per_v) < 0.05,
        "k_p {}",
        fit.pressure_gain_pa_per_v
    );
    assert!(
        rel(
            fit.velocity_coefficient_pa_s_per_m,
            s.plant.velocity_coefficient_pa_s_per_m
        ) < 0.1
    );
    assert!(
        rel(fit.coulomb_friction_n, s.plant.coulomb_friction_n) < 0.15,
        "F {}",
        fit.coulomb_friction_n
    );
    assert!(fit.mass_kg > s.plant.mass_kg * 0.8, "m {}", fit.mass_kg);
}

#[test]
fn identification_finds_no_friction_where_there_is_none() {
    let s = Scenario::load("fig7").unwrap();
    let fit = identify(&s);
    assert!(fit.coulomb_friction_n < 0.05, "{fit:?}");
    assert!((fit.pressure_gain_pa_per_v / s.plant.pressure_gain_pa_per_v - 1.0).abs() < 0.05);
}

#[test]
fn identified_model_cuts_the_force_estimate_error() {
    let mut s = Scenario::load("fig7-mismatch").unwrap();
    let before = run(&s).metrics;
    s.nominal = identify(&s).as_nominal(&s.nominal);
    let after = run(&s).metrics;
    eprintln!(
        "force RMS error {:.3} N -> {:.3} N",
        before.force_rms_error_n, after.force_rms_error_n
    );
    assert!(before.force_rms_error_n > 0.5);
    assert!(
        after.force_rms_error_n < 0.15,
        "after {}",
        after.force_rms_error_n
    );
    assert!(after.force_rms_error_n < before.force_rms_error_n / 5.0);
    assert!(after.stiffness_rms_rel_error < before.stiffness_rms_rel_error / 2.0);
}
