//! Identification from sensor data: fitted parameters against the truth on
//! plants the identifier was not tuned on, the held-out check, and that the
//! identifier sees nothing but the readings and commands.

mod common;

use compliance_sim::Scenario;
use compliance_sim::device::pneumatics::CylinderParams;
use compliance_sim::study::experiment::run;
use compliance_sim::study::identify::{
    Excitation, FitSettings, FrictionLaw, SpeedChoice, check, fit_recording, identify,
    identify_checked, record, refine_friction_speeds,
};
use compliance_sim::study::plant_family::{Variant, evaluate, evaluate_with, plant_family};

fn variant(name: &str) -> Variant {
    plant_family()
        .unwrap()
        .into_iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variant {name}"))
}

/// (name, fitted, true, allowed relative error).
type Row = (&'static str, f64, f64, f64);

fn check_rows(variant: &str, rows: &[Row]) {
    let mut failed = Vec::new();
    for &(name, got, truth, allowed) in rows {
        let off = got / truth - 1.0;
        eprintln!(
            "{variant} {name}: fitted {got:.5}, true {truth:.5} ({:+.1} %, allowed {:.0} %)",
            100.0 * off,
            100.0 * allowed
        );
        if off.is_nan() || off.abs() > allowed {
            failed.push(format!("{name}: fitted {got}, true {truth}"));
        }
    }
    assert!(failed.is_empty(), "{variant}: {failed:?}");
}

/// The rows every plant has, with the bands `bands` = (m, b, F_c, T_p, k_p, k_v).
fn common_rows(
    fit: &compliance_sim::study::identify::Identified,
    p: &CylinderParams,
    bands: [f64; 6],
) -> Vec<Row> {
    vec![
        ("m", fit.mass_kg, p.mass_kg, bands[0]),
        ("b", fit.viscous_n_s_per_m, p.viscous_n_s_per_m, bands[1]),
        (
            "F_c",
            fit.coulomb_friction_n,
            p.coulomb_friction_n,
            bands[2],
        ),
        (
            "T_p",
            fit.pressure_time_constant_s,
            p.pressure_time_constant_s,
            bands[3],
        ),
        (
            "k_p",
            fit.pressure_gain_pa_per_v,
            p.pressure_gain_pa_per_v,
            bands[4],
        ),
        (
            "k_v",
            fit.velocity_coefficient_pa_s_per_m,
            p.velocity_coefficient_pa_s_per_m,
            bands[5],
        ),
    ]
}

/// Valve, Coulomb friction and viscosity within a few per cent of the truth;
/// the mass comes out 5-12 % high on every plant: the fit's m is the rod's
/// effective mass, which includes the platform's inertia reflected onto the
/// rod (measured 0.023-0.040 kg per rod).
const CLEAN: [f64; 6] = [0.15, 0.10, 0.05, 0.02, 0.01, 0.02];

#[test]
fn fitted_parameters_match_the_truth_on_family_plants() {
    // (variant, bands for m, b, F_c, T_p, k_p, k_v, band for v_s or None
    // where it is below what 12-bit, 10 ms data resolve).
    let cases: [(&str, [f64; 6], Option<f64>); 5] = [
        ("slow-valve", CLEAN, Some(0.2)),
        ("kp-minus-20", CLEAN, Some(0.2)),
        ("heavy", CLEAN, Some(0.2)),
        ("kp-plus-20", CLEAN, Some(0.2)),
        ("smooth-0.1", CLEAN, None),
    ];
    for (name, bands, v_s_band) in cases {
        let v = variant(name);
        let fit = identify(&v.scenario);
        let p = &v.scenario.plant;
        let mut rows = common_rows(&fit, p, bands);
        if let Some(band) = v_s_band {
            rows.push((
                "v_s",
                fit.friction_velocity_scale_m_per_s,
                p.friction_velocity_scale_m_per_s,
                band,
            ));
        } else {
            // A near-sign friction: the fit's smoothing speed is at most 1 mm/s.
            assert!(
                fit.friction_velocity_scale_m_per_s < 1e-3,
                "{name}: {fit:?}"
            );
        }
        // The mass is never below the rod's own.
        assert!(fit.mass_kg > p.mass_kg, "{name}: {fit:?}");
        check_rows(name, &rows);
    }
}

#[test]
fn stiction_is_found_on_the_stiction_plant() {
    let v = variant("stiction");
    let fit = identify(&v.scenario);
    let p = &v.scenario.plant;
    assert_eq!(fit.friction_law, Some(FrictionLaw::Stribeck), "{fit:?}");
    let static_true = p.coulomb_friction_n + p.stiction_excess_n();
    // Measured: F_s 1.71 N (true 1.30), F_c 0.798 N (0.80), m 0.509 kg (0.45).
    check_rows(
        "stiction",
        &[
            ("F_c", fit.coulomb_friction_n, p.coulomb_friction_n, 0.05),
            ("F_s", fit.static_friction_n, static_true, 0.45),
            ("m", fit.mass_kg, p.mass_kg, 0.2),
            ("b", fit.viscous_n_s_per_m, p.viscous_n_s_per_m, 0.15),
            (
                "k_p",
                fit.pressure_gain_pa_per_v,
                p.pressure_gain_pa_per_v,
                0.01,
            ),
        ],
    );
}

#[test]
fn identification_recovers_the_preset_plant() {
    // fig7-mismatch is where the fit's settings were chosen; measured:
    // m 0.478 (0.45), b 6.04 (6), F_c 0.799 (0.8), v_s 0.5 (0.5) mm/s,
    // T_p 40.1 (40) ms, k_p 34.00 (34) kPa/V, k_v 400 (400) kPa s/m.
    let s = Scenario::load("fig7-mismatch").unwrap();
    let fit = identify(&s);
    let p = &s.plant;
    let mut rows = common_rows(&fit, p, [0.12, 0.05, 0.02, 0.01, 0.005, 0.01]);
    rows.push((
        "v_s",
        fit.friction_velocity_scale_m_per_s,
        p.friction_velocity_scale_m_per_s,
        0.2,
    ));
    check_rows("fig7-mismatch", &rows);
    assert_eq!(fit.friction_law, Some(FrictionLaw::Coulomb));
}

#[test]
fn identification_finds_no_friction_where_there_is_none() {
    let s = Scenario::load("fig7").unwrap();
    let fit = identify(&s);
    assert!(fit.coulomb_friction_n < 0.05, "{fit:?}");
    assert!(fit.static_friction_n < 0.05, "{fit:?}");
    // Measured: k_p 38.67 kPa/V (40), T_p 29.4 ms (30), m 0.316 kg (0.3).
    assert!((fit.pressure_gain_pa_per_v / s.plant.pressure_gain_pa_per_v - 1.0).abs() < 0.05);
    assert!((fit.mass_kg / s.plant.mass_kg - 1.0).abs() < 0.1, "{fit:?}");
}

/// True when `x` is one of `adc`'s codes: a reading, not a true value.
fn on_codes(x: f64, adc: &compliance_sim::device::sensors::Quantizer) -> bool {
    let k = (x - adc.min) / adc.step();
    (k - k.round()).abs() < 1e-6 && (adc.min..=adc.max).contains(&x)
}

#[test]
fn the_identifier_sees_only_readings_and_commands() {
    use compliance_sim::control::controller::Measurement;
    use compliance_sim::study::identify::Recording;
    use compliance_sim::{Geometry, Links, Simulation};
    // A device unlike heavy's nominal model in every cylinder parameter,
    // its joints and its sensors' noise, with a computation delay, a
    // fingertip pressing and a scripted sensor fault.
    let mut s = common::unlike_scenario(variant("heavy").scenario);
    s.computation_delay_samples = 1;
    // Valves that deliver at most 0.2 V: the excitation's commands reach
    // 0.24 V (measured; 0.19 V at the 99th percentile), so the valves clip
    // some and what they got differs from what was commanded.
    s.plant.valve_limit_v = 0.2;
    let stuck = compliance_sim::world::fault_script::FaultKind::PositionStuck;
    s.faults = vec![compliance_sim::world::fault_script::ScriptedFault {
        kind: stuck,
        leg: 1,
        start_s: 5.0,
        end_s: None,
        magnitude_si: stuck.default_magnitude_si(),
    }];
    s.operator = Scenario::load("fig7").unwrap().operator;
    let rec = record::record(&s, Excitation::Training);
    // The recording is readings, commands, the model's static loads and
    // what the controller knows of its converters (a field added to it
    // breaks this destructuring).
    let Recording {
        sample_period_s,
        displacement_m,
        p1_pa,
        p2_pa,
        valve_v,
        static_load_n,
        skip: _,
        sensor_steps,
    } = &rec;
    // Replayed into a blind controller (built from the scenario without the
    // device, the fingertip or the fault) under the same excitation, the
    // recorded readings give exactly the recorded commands and static
    // loads, delayed as the controller knows; each reading is on its A/D's
    // codes. So record() keeps what the controller saw and sent, not the
    // plant's state, the valves' (clipped at the plant's 0.2 V) or the truth.
    let mut b = common::blind(&s);
    // record() drives the rods with the paper's per-link loop (issue 27).
    b.control = b.control.per_link();
    let built = Simulation::new(b.clone()).controller;
    let config = *built.detector_config().unwrap();
    let mut c = built;
    c.params.compliance_enabled = false;
    c.disable_detection();
    assert_eq!(*sensor_steps, c.sensor_steps());
    assert_eq!(*sample_period_s, b.control.sample_period_s);
    let geometry = Geometry::new(&b.geometry);
    let mut in_flight = std::collections::VecDeque::new();
    for k in 0..rec.len() {
        c.home = Excitation::Training.reference(k as f64 * sample_period_s);
        let m = Measurement {
            displacement_m: displacement_m[k],
            p1_pa: p1_pa[k],
            p2_pa: p2_pa[k],
            supply_pa: b.nominal.supply_pressure_pa,
        };
        for i in 0..6 {
            assert!(
                on_codes(m.displacement_m[i], &config.position_adc),
                "tick {k}"
            );
            assert!(on_codes(m.p1_pa[i], &config.pressure_adc), "tick {k}");
            assert!(on_codes(m.p2_pa[i], &config.pressure_adc), "tick {k}");
        }
        in_flight.push_back(c.tick(&geometry, &b.field, &m));
        let applied = if in_flight.len() > b.computation_delay_samples as usize {
            in_flight.pop_front().unwrap()
        } else {
            Links::zeros()
        };
        assert_eq!(valve_v[k], applied, "tick {k}");
        assert_eq!(static_load_n[k], c.static_load_model_n, "tick {k}");
    }
    // Not one recorded number is one of the device's parameters or
    // pressure bounds (the commands would equal the plant's valve limit
    // where the valves clip them).
    let (lo, hi) = s.plant.pressure_bounds();
    let mut plant: Vec<(&str, f64)> = common::parameters(&s.plant);
    plant.extend([("pressure floor", lo), ("pressure ceiling", hi)]);
    let recorded = [displacement_m, p1_pa, p2_pa, valve_v, static_load_n];
    for series in recorded {
        for x in series.iter().flat_map(|l| l.iter()) {
            if let Some((name, _)) = plant.iter().find(|(_, v)| x.abs() == v.abs()) {
                panic!("the plant's {name} = {x} is in the recording");
            }
        }
    }
    // The fit: identify() equals a fit on the recordings alone with the
    // blind scenario's model: nothing but the readings, the commands and
    // the nominal model reach it.
    let slow = record::record(&s, Excitation::Slow);
    let from_recording = refine_friction_speeds(
        fit_recording(&rec, &b.nominal, &FitSettings::default()),
        &slow,
        &b.nominal,
        &b.control,
        &FitSettings::default(),
    );
    let direct = identify(&s);
    assert_eq!(format!("{from_recording:?}"), format!("{direct:?}"));
    // And the fit does follow the data: the device's rods weigh 1.31 times
    // the nominal's, the blind scenario's (the nominal cylinder as the
    // plant) do not.
    let nominal_plant = identify(&b);
    eprintln!(
        "m fitted {:.4} kg (true {:.4}), on the nominal plant {:.4} kg (true {:.4})",
        direct.mass_kg, s.plant.mass_kg, nominal_plant.mass_kg, b.plant.mass_kg
    );
    assert!(
        (direct.mass_kg / s.plant.mass_kg - 1.0).abs() < 0.1,
        "{direct:?}"
    );
    assert!(
        direct.mass_kg > 1.15 * nominal_plant.mass_kg,
        "{nominal_plant:?} vs {direct:?}"
    );
}

#[test]
fn a_fit_worse_than_the_nominal_model_is_not_applied() {
    let s = variant("kp-minus-20").scenario;
    let held_out = record::record(&s, Excitation::HeldOut);
    let good = identify(&s);
    let ok = check(good, &held_out, &s.nominal, &s.control);
    assert!(ok.rod_kept() && ok.valve_kept(), "{:?}", ok.verdict());
    assert!(ok.rod_held_out_n.fitted < ok.rod_held_out_n.nominal / 3.0);
    // Spoil each part: three times the friction and the valve gain. (Four
    // times the mass, or a third of the gain with three times the lag, still
    // beat the nominal model here: the held-out accelerations are small and
    // the one-period prediction forgives a slow valve.)
    let mut bad = good;
    bad.coulomb_friction_n *= 3.0;
    bad.static_friction_n *= 3.0;
    bad.pressure_gain_pa_per_v *= 3.0;
    let worse = check(bad, &held_out, &s.nominal, &s.control);
    assert!(
        !worse.rod_kept() && !worse.valve_kept(),
        "{:?}",
        worse.verdict()
    );
    assert_eq!(worse.model(&s.nominal), s.nominal);
    assert!(
        worse
            .verdict()
            .iter()
            .all(|l| l.contains("nominal model kept"))
    );
}

#[test]
fn a_non_physical_fit_is_rejected_and_reported() {
    let s = variant("light").scenario;
    let held_out = record::record(&s, Excitation::HeldOut);
    let mut bad = identify(&s);
    bad.viscous_n_s_per_m = -17.0;
    let c = check(bad, &held_out, &s.nominal, &s.control);
    let why = c.non_physical.clone().expect("rejected");
    assert!(why.contains("viscosity"), "{why}");
    assert!(!c.rod_kept() && !c.valve_kept());
    assert_eq!(c.model(&s.nominal), s.nominal);
    assert!(c.verdict()[0].contains("rejected"), "{:?}", c.verdict());
}

#[test]
fn identified_model_cuts_the_errors_on_family_plants() {
    // Measured (identified, nominal): slow-valve 0.066 N (0.77 N), 4.1 %
    // (21.5 %); kp-minus-20 0.089 N (0.97 N), 5.2 % (23.4 %).
    for name in ["slow-valve", "kp-minus-20"] {
        let r = evaluate(&variant(name));
        eprintln!(
            "{name}: force {:.3} -> {:.3} N, stiffness {:.2} -> {:.2} %",
            r.before.force_rms_error_n,
            r.after.force_rms_error_n,
            100.0 * r.before.stiffness_rms_rel_error,
            100.0 * r.after.stiffness_rms_rel_error
        );
        assert!(r.problems.is_empty(), "{name}: {:?}", r.problems);
        assert!(r.identification.rod_kept() && r.identification.valve_kept());
        assert!(r.after.force_rms_error_n < 0.11, "{name}");
        assert!(r.after.force_rms_error_n < r.before.force_rms_error_n / 5.0);
        assert!(r.after.stiffness_rms_rel_error < r.before.stiffness_rms_rel_error / 3.0);
    }
}

#[test]
fn friction_speeds_chosen_on_slow_motion_reach_the_true_models_error() {
    // The least squares leave out the slow rows where the friction's
    // smoothing speed acts; re-chosen by replaying the controller's observer
    // on the slow excitation. Measured (force N: least squares only ->
    // slow choice, true model), session 8 with the friction's Kalman speed
    // estimate: light 0.113 -> 0.036 (0.036), v_s 0.533 mm/s (0.5);
    // smooth-0.1 0.230 -> 0.151 (0.133). Session 7, with the 2 x 25 ms
    // filtered difference: light 0.112 -> 0.043 (0.042), smooth-0.1 0.185 ->
    // 0.148 (0.142).
    for name in ["light", "smooth-0.1"] {
        let v = variant(name);
        let least_squares = FitSettings {
            friction_speeds_from: SpeedChoice::LeastSquares,
            ..FitSettings::default()
        };
        let ls = evaluate_with(&v, &least_squares).after;
        let slow = evaluate(&v);
        let mut oracle = v.scenario.clone();
        oracle.nominal = v.scenario.plant;
        let best = run(&oracle).metrics.force_rms_error_n;
        let got = slow.after.force_rms_error_n;
        eprintln!(
            "{name}: least squares {:.3} N, slow choice {got:.3} N, true model {best:.3} N, v_s {:.3} mm/s",
            ls.force_rms_error_n,
            slow.identification.fit.friction_velocity_scale_m_per_s * 1e3
        );
        assert!(slow.problems.is_empty(), "{name}: {:?}", slow.problems);
        assert!(got < best + 0.025, "{name}: {got} vs true model {best}");
        assert!(got < 0.9 * ls.force_rms_error_n, "{name}: {got} vs {ls:?}");
    }
    let light = evaluate(&variant("light")).identification.fit;
    let v_s = light.friction_velocity_scale_m_per_s;
    let truth = variant("light")
        .scenario
        .plant
        .friction_velocity_scale_m_per_s;
    assert!(
        (v_s / truth - 1.0).abs() < 0.1,
        "light v_s {v_s} vs {truth}"
    );
}

#[test]
fn identified_model_cuts_the_preset_error() {
    let mut s = Scenario::load("fig7-mismatch").unwrap();
    let before = run(&s).metrics;
    let ident = identify_checked(&s);
    s.nominal = ident.model(&s.nominal);
    let after = run(&s).metrics;
    eprintln!(
        "force RMS error {:.3} N -> {:.3} N",
        before.force_rms_error_n, after.force_rms_error_n
    );
    assert!(before.force_rms_error_n > 0.5);
    assert!(
        after.force_rms_error_n < 0.1,
        "after {}",
        after.force_rms_error_n
    );
    assert!(after.stiffness_rms_rel_error < before.stiffness_rms_rel_error / 3.0);
}

/// The controller's friction compensation on its own: with the true
/// cylinder as its model (a reference, never what a controller is given),
/// the force error left is the friction's speed estimate's. Measured on
/// tune-sharp (v_s 0.15 mm/s, a tuning plant): 0.082 N with the Kalman
/// speed estimate, 0.101 N with the 2 x 25 ms filtered difference it
/// replaced; on tune-light 0.049 N (0.061 N).
#[test]
fn friction_compensation_with_the_true_model_reaches_its_floor() {
    let base = Scenario::load("fig7-mismatch").unwrap();
    let plants = compliance_sim::study::plant_family::tuning_plants(&base);
    for (name, bound_n) in [("tune-sharp", 0.09), ("tune-light", 0.055)] {
        let v = plants.iter().find(|v| v.name == name).unwrap();
        let mut oracle = v.scenario.clone();
        oracle.nominal = v.scenario.plant;
        let r = run(&oracle);
        let got = r.metrics.force_rms_error_n;
        eprintln!("{name}: force {got:.4} N with the true model");
        assert!(r.problems.is_empty(), "{name}: {:?}", r.problems);
        assert!(got < bound_n, "{name}: {got:.4} N, bound {bound_n} N");
    }
}
