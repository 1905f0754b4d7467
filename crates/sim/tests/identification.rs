//! Identification cures the paper's force-estimate error.

use compliance_sim::Scenario;
use compliance_sim::experiment::run;
use compliance_sim::identify::identify;

#[test]
fn identification_recovers_the_valve_and_friction() {
    let s = Scenario::load("fig7-mismatch").unwrap();
    let fit = identify(&s);
    eprintln!("{fit:?}");
    let p = &s.plant;
    // (name, fitted, true plant, measured now, allowed relative deviation from
    // the measured value). Identification is deterministic here (no sensor
    // noise), so the bands only need room for floating-point and solver
    // changes; they are two-sided so a regression either way fails.
    let rows = [
        // T_p: 43.65 ms against the true 40 ms (+9 %).
        (
            "T_p (s)",
            fit.pressure_time_constant_s,
            p.pressure_time_constant_s,
            0.04365,
            0.03,
        ),
        // k_p: 33.76 kPa/V against the true 34 kPa/V (-0.7 %).
        (
            "k_p (Pa/V)",
            fit.pressure_gain_pa_per_v,
            p.pressure_gain_pa_per_v,
            33_762.0,
            0.01,
        ),
        // k_v: 388.1 kPa s/m against the true 400 kPa s/m (-3 %).
        (
            "k_v (Pa s/m)",
            fit.velocity_coefficient_pa_s_per_m,
            p.velocity_coefficient_pa_s_per_m,
            388_099.0,
            0.02,
        ),
        // Coulomb friction: 0.772 N against the true 0.8 N (-3.5 %).
        (
            "F (N)",
            fit.coulomb_friction_n,
            p.coulomb_friction_n,
            0.7723,
            0.03,
        ),
        // Mass and viscosity are biased (documented here, not endorsed):
        // 0.711 kg against the true 0.45 kg (+58 %) and 9.88 N s/m against the
        // true 6 N s/m (+65 %). The bands catch the bias growing or shrinking.
        // (Measured: with the friction regressor in identify.rs low-passed
        // once, like acc/vel/f_c, instead of twice, m comes out 0.442 kg and
        // b 9.45 N s/m, so most of the mass bias is that extra lag.)
        ("m (kg)", fit.mass_kg, p.mass_kg, 0.7114, 0.05),
        (
            "b (N s/m)",
            fit.viscous_n_s_per_m,
            p.viscous_n_s_per_m,
            9.884,
            0.05,
        ),
    ];
    for (name, got, truth, measured, margin) in rows {
        let off = got / measured - 1.0;
        eprintln!(
            "{name}: fitted {got:.5e}, true {truth:.5e} ({:+.1} %), {:+.2} % from the measured {measured:.5e}",
            100.0 * (got / truth - 1.0),
            100.0 * off
        );
        assert!(
            off.abs() < margin,
            "{name}: fitted {got}, {:.1} % from the measured {measured} (allowed {:.0} %; true plant {truth})",
            100.0 * off,
            100.0 * margin
        );
    }
    // What the fit is for: the valve and friction are close to the plant.
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(rel(fit.pressure_gain_pa_per_v, p.pressure_gain_pa_per_v) < 0.02);
    assert!(rel(fit.coulomb_friction_n, p.coulomb_friction_n) < 0.07);
    assert!(
        rel(
            fit.velocity_coefficient_pa_s_per_m,
            p.velocity_coefficient_pa_s_per_m
        ) < 0.06
    );
    assert!(rel(fit.pressure_time_constant_s, p.pressure_time_constant_s) < 0.12);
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
