//! Faults detected by the controller from its readings: each scripted fault
//! within its stated latency, none in healthy runs, and the detector reads
//! nothing but the measurements.

use compliance_sim::control::Controller;
use compliance_sim::fault_script::FaultKind;
use compliance_sim::sensors::SensorFault;
use compliance_sim::simulation::SensorKind;
use compliance_sim::{Fault, Reaction, Scenario, Simulation};

/// Fault start in the latency runs (s): fig7 is mid-sweep there.
const START_S: f64 = 10.0;

/// fig7 with one scripted fault from [`START_S`] on.
fn scripted(base: &str, kind: FaultKind, leg: u32, magnitude: Option<f64>) -> Simulation {
    let text = compliance_sim::scenario::BUILT_INS
        .iter()
        .find(|(n, _)| *n == base)
        .map(|(_, t)| *t)
        .unwrap();
    let m = magnitude.map(|m| format!("magnitude = {m}\n")).unwrap_or_default();
    let toml = format!(
        "{text}\n[[fault]]\nkind = \"{}\"\nleg = {leg}\nstart_s = {START_S}\n{m}",
        kind.name()
    );
    Simulation::new(Scenario::from_toml_str(&toml, "test").unwrap())
}

/// Runs until the detected fault's code is `code` or `limit_s` passes;
/// returns the latency (s) and the largest true pose change (mm) from the
/// pose at the fault's start over the following `hold_s`.
fn latency(sim: &mut Simulation, code: &str, limit_s: f64, hold_s: f64) -> (Option<f64>, f64) {
    sim.run_until(START_S);
    let before = sim.pose();
    let mut detected = None;
    let mut drift_mm: f64 = 0.0;
    while sim.time_s() < START_S + limit_s.max(hold_s) {
        sim.tick();
        if let Some(f) = sim.sample().fault_detected
            && std::env::var("DEBUG_FAULTS").is_ok()
        {
            eprintln!("{:.2} {}", sim.time_s(), f.code());
        }
        if detected.is_none()
            && sim.sample().fault_detected.map(|f| f.code()).as_deref() == Some(code)
        {
            detected = Some(sim.time_s() - START_S);
        }
        let d = (0..3)
            .map(|k| (sim.pose()[k] - before[k]).abs() * 1e3)
            .fold(0.0, f64::max);
        drift_mm = drift_mm.max(d);
        assert!(sim.pose().iter().all(|v| v.is_finite()));
    }
    (detected.filter(|t| *t <= limit_s), drift_mm)
}

#[test]
fn each_scripted_fault_is_detected_within_its_latency() {
    // (kind, leg, magnitude, code expected, stated latency s, drift bound mm)
    let cases: [(FaultKind, u32, Option<f64>, &str, f64, f64); 8] = [
        (FaultKind::PositionDropout, 3, None, "position_dropout:3", 0.011, 3.0),
        (FaultKind::PressureDropout, 1, None, "pressure_dropout:1", 0.011, 3.0),
        (FaultKind::PositionStuck, 5, None, "position_stuck:5", 1.0, 3.0),
        (FaultKind::PressureStuck, 4, None, "pressure_stuck:4", 1.0, 3.0),
        (FaultKind::PositionNoise, 2, None, "position_noise:2", 0.25, 3.0),
        (FaultKind::PressureNoise, 6, None, "pressure_noise:6", 0.1, 3.0),
        (FaultKind::SupplyDrop, 1, None, "supply_drop", 0.05, 30.0),
        (FaultKind::ValveSaturation, 2, None, "valve_saturation:2", 1.0, 30.0),
    ];
    let mut failures = Vec::new();
    for base in ["fig7", "fig8"] {
        for (kind, leg, mag, code, limit_s, drift_bound_mm) in cases {
            let mut sim = scripted(base, kind, leg, mag);
            let (t, drift_mm) = latency(&mut sim, code, limit_s, 5.0);
            eprintln!(
                "{base} {code}: detected after {:?} s, drift {drift_mm:.2} mm in 5 s, reaction {:?}",
                t,
                sim.controller.reaction
            );
            if t.is_none() {
                failures.push(format!("{base} {code}: not detected within {limit_s} s"));
            }
            if drift_mm >= drift_bound_mm {
                failures.push(format!("{base} {code}: drifted {drift_mm:.2} mm"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn healthy_built_ins_raise_nothing() {
    for name in ["fig7", "fig8"] {
        let mut sim = Simulation::new(Scenario::load(name).unwrap());
        let mut first = None;
        while sim.time_s() < sim.scenario.duration_s {
            sim.tick();
            if first.is_none()
                && let Some(f) = sim.faults().first()
            {
                first = Some((sim.time_s(), *f));
            }
        }
        assert!(first.is_none(), "{name}: {first:?}");
    }
}

#[test]
fn an_injection_flag_with_no_effect_on_the_readings_is_not_a_fault() {
    // Zero extra noise: the channel is flagged as faulty but reads exactly
    // what a healthy one would. A detector reading the flags would raise it.
    let mut sim = Simulation::new(Scenario::load("fig7").unwrap());
    let mut twin = sim.clone();
    sim.inject_sensor_fault(2, SensorKind::Position, SensorFault::Noisy(0.0));
    sim.inject_sensor_fault(4, SensorKind::PressureHead, SensorFault::Noisy(0.0));
    assert!(!sim.injected_faults().is_empty());
    for _ in 0..2000 {
        sim.tick();
        twin.tick();
        assert!(sim.faults().is_empty(), "{:?}", sim.faults());
    }
    assert_eq!(sim.sample(), twin.sample());
}

#[test]
fn the_controller_sees_only_its_measurements() {
    // Replaying a faulty run's measurements into a fresh controller gives
    // the same commands and the same detections, tick for tick: the
    // controller depends on nothing the simulation knows besides them.
    let mut sim = scripted("fig7", FaultKind::PositionStuck, 2, None);
    let s = &sim.scenario;
    let mut replay = Controller::new(s.control, s.nominal, s.sensors.dac_bits);
    replay.enable_detection(*sim.controller.detector_config().unwrap());
    let (geometry, field) = (sim.geometry.clone(), sim.field().clone());
    let mut saw_fault = false;
    for _ in 0..1500 {
        sim.tick();
        let u = replay.tick(&geometry, &field, sim.last_measurement());
        assert_eq!(u, sim.controller.valve_command_v, "t = {}", sim.time_s());
        assert_eq!(replay.faults, sim.controller.faults, "t = {}", sim.time_s());
        saw_fault |= !replay.faults.is_empty();
    }
    assert!(saw_fault, "the replay saw the stuck sensor too");
}

#[test]
fn vent_latches_until_reset() {
    let mut sim = scripted("fig7", FaultKind::ValveSaturation, 2, None);
    sim.run_until(START_S + 3.0);
    assert_eq!(sim.controller.reaction, Reaction::Vent);
    assert!(sim.valve_v().iter().all(|u| *u == 0.0));
    sim.controller.reset_faults();
    assert!(sim.faults().iter().any(|f| matches!(f, Fault::ValveSaturated { .. })));
}
