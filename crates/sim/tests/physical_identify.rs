//! The fault detector, the identifier and its closed-loop acceptance on the
//! physical plant (docs/PLANT.md): each test fails on the bug it names.

use std::path::Path;

use compliance_sim::Scenario;
use compliance_sim::study::experiment;
use compliance_sim::study::identify::{self, Excitation, accept};

fn example(name: &str) -> Scenario {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../docs/examples/{name}.toml"));
    Scenario::from_path(&path).expect("example loads")
}

/// fig7-physical with the detector on, shortened.
fn fig7_detecting(duration_s: f64) -> Scenario {
    let mut s = example("fig7-physical");
    s.fault_detection = true;
    s.duration_s = duration_s;
    s
}

/// The chamber sum of the physical plant settles about 3 kPa off zero; a
/// detector that expects Eq. (3)'s decay to zero raised pressure_noise here
/// within 0.06 s.
#[test]
fn a_healthy_physical_run_raises_no_fault() {
    let run = experiment::run(&fig7_detecting(30.0));
    let first = run
        .samples
        .iter()
        .find_map(|x| x.fault_detected.map(|f| (x.t_s, f)));
    assert!(first.is_none(), "false fault {first:?}");
    assert!(run.problems.is_empty(), "{:?}", run.problems);
}

/// The followed level must not hide a noisy pressure channel: the scripted
/// 20 kPa noise on the physical plant is reported within its stated latency.
#[test]
fn pressure_noise_is_still_detected_on_the_physical_plant() {
    use compliance_sim::control::detect::stated_latency_s;
    use compliance_sim::world::fault_script::{FaultKind, ScriptedFault};
    let mut s = fig7_detecting(20.0);
    s.faults.push(ScriptedFault {
        kind: FaultKind::PressureNoise,
        leg: 2,
        start_s: 10.0,
        end_s: None,
        magnitude_si: 20e3,
    });
    let mut sim = compliance_sim::Simulation::new(s);
    let mut latency = None;
    while sim.time_s() < 20.0 {
        sim.tick();
        let faults = sim.faults();
        if sim.time_s() < 10.0 {
            assert!(faults.is_empty(), "before the fault: {faults:?}");
        } else if latency.is_none() && faults.iter().any(|f| f.code() == "pressure_noise:3") {
            // (Codes number the legs from 1: leg 2 is ":3".)
            latency = Some(sim.time_s() - 10.0);
        }
    }
    let latency = latency.expect("the noisy channel is reported");
    assert!(
        latency <= stated_latency_s(FaultKind::PressureNoise),
        "{latency} s"
    );
}

/// The rod model's force includes the weight and the atmosphere the
/// controller knows of: without them the held-out residual was the 2 N
/// static load and the fitted mass NaN.
#[test]
fn the_rod_fit_allows_for_the_static_loads() {
    let s = example("fig7-physical");
    let rec = identify::record::record(&s, Excitation::Training);
    assert!(
        rec.static_load_n.iter().any(|l| l.abs().max() > 1.0),
        "the recording carries the controller's static loads"
    );
    let ident = identify::identify_checked(&s);
    assert!(ident.non_physical.is_none(), "{:?}", ident.non_physical);
    let m = ident.fit.mass_kg;
    assert!((0.2..0.45).contains(&m), "mass {m} kg (true 0.3)");
    assert!(
        ident.rod_held_out_n.nominal < 0.1,
        "held-out residual {} N with the nominal model",
        ident.rod_held_out_n.nominal
    );
}

/// The identifier's commands are the ones in effect over each period: with
/// a delay of d samples, the command computed d ticks earlier.
#[test]
fn recorded_commands_are_delayed_as_the_plant_applies_them() {
    let mut s = example("fig7-physical");
    s.computation_delay_samples = 2;
    let rec = identify::record::record(&s, Excitation::Training);
    let mut s0 = s.clone();
    s0.computation_delay_samples = 0;
    // The first two periods have no command in effect yet.
    assert!(rec.valve_v[0].iter().all(|u| *u == 0.0));
    assert!(rec.valve_v[1].iter().all(|u| *u == 0.0));
    assert!(rec.valve_v.iter().skip(2).any(|u| u.abs().max() > 0.0));
    // The simulation applies exactly these: replaying the plant's valve
    // (what the plant saw) matches, tick by tick.
    let mut sim = compliance_sim::Simulation::new({
        let mut c = s.clone();
        c.operator = Default::default();
        c.faults.clear();
        // The recording drives the rods with the paper's per-link loop.
        c.control = c.control.per_link();
        c
    });
    sim.controller.params.compliance_enabled = false;
    sim.controller.disable_detection();
    let ramp = |t: f64| (t / 2.0).clamp(0.0, 1.0);
    for k in 0..300 {
        let t = sim.time_s();
        sim.controller.home = Excitation::Training.pose(t) * ramp(t);
        sim.tick();
        let applied = sim.valve_v();
        for i in 0..6 {
            assert!(
                (applied[i] - rec.valve_v[k][i]).abs() < 1e-9,
                "tick {k} leg {i}: plant {} recorded {}",
                applied[i],
                rec.valve_v[k][i]
            );
        }
    }
}

/// A part is used only if the calibration run displays no worse with it:
/// the chosen candidate's errors are within 2 % of the nominal model's.
#[test]
fn closed_loop_acceptance_never_chooses_a_worse_display() {
    for name in ["fig8", "fig7-physical"] {
        let s = if name == "fig8" {
            Scenario::load(name).expect("built-in")
        } else {
            example(name)
        };
        let mut ident = identify::identify_checked(&s);
        let a = accept::accept_closed_loop(&s, &mut ident);
        let nominal = a.candidates[0].2;
        let chosen = a
            .candidates
            .iter()
            .find(|(r, v, _)| (*r, *v) == (a.rod, a.valve))
            .expect("the choice is a candidate")
            .2;
        assert!(
            chosen.stiffness_rms_rel_error <= nominal.stiffness_rms_rel_error * 1.02 + 1e-12
                && chosen.force_rms_error_n <= nominal.force_rms_error_n * 1.02 + 1e-12,
            "{name}: {a:?}"
        );
        assert_eq!(ident.closed_loop, Some((a.rod, a.valve)));
        assert_eq!((ident.rod_kept(), ident.valve_kept()), (a.rod, a.valve));
        // The calibration run is not the reported one.
        let c = accept::calibration_scenario(&s);
        assert_ne!(c.seed, s.seed);
        assert!(c.duration_s <= 30.0);
    }
}

/// A supply installed at 350 kPa against the data sheet's 400 kPa is the
/// device's supply, not a drop: no fault, and no compensation for it (as a
/// 12.5 % drop it raised supply_drop at 0.03 s; compensated silently, it
/// displayed 297 % stiffness error). One already below 80 % of the data
/// sheet at power-up is still reported.
#[test]
fn the_supply_is_judged_against_the_one_installed() {
    let with_supply = |kpa: f64| {
        // The plant's supply; the controller's model keeps the data sheet's.
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples/fig7-physical.toml");
        let text = std::fs::read_to_string(path)
            .expect("example")
            .replacen(
                "supply_pressure_kpa = 400.0",
                &format!("supply_pressure_kpa = {kpa:.1}"),
                1,
            )
            .replacen("duration_s = 100.0", "duration_s = 30.0", 1)
            .replacen("fault_detection = false", "fault_detection = true", 1)
            + "\n[nominal]\nsupply_pressure_kpa = 400.0\n";
        let s = Scenario::from_toml_str(&text, "test").expect("scenario");
        assert_eq!(s.nominal.supply_pressure_pa, 400e3);
        assert!(s.fault_detection);
        s
    };
    let run = experiment::run(&with_supply(350.0));
    let first = run
        .samples
        .iter()
        .find_map(|x| x.fault_detected.map(|f| (x.t_s, f)));
    assert!(first.is_none(), "{first:?}");
    assert!(
        run.metrics.stiffness_rms_rel_error < 0.05,
        "{} %",
        run.metrics.stiffness_rms_rel_error * 100.0
    );
    let run = experiment::run(&with_supply(300.0));
    let first = run
        .samples
        .iter()
        .find_map(|x| x.fault_detected.map(|f| (x.t_s, f)));
    assert!(
        matches!(first, Some((t, f)) if f.code() == "supply_drop" && t < 0.2),
        "{first:?}"
    );
}

/// A stuck position or pressure reading during motion is named from its
/// frozen code (the data sheet's noise would change it) within the stated
/// latency, with nothing else named first.
#[test]
fn stuck_readings_are_named_from_their_frozen_codes() {
    use compliance_sim::study::fault_latency::{detect, stated};
    use compliance_sim::world::fault_script::FaultKind;
    let s = fig7_detecting(40.0);
    for (kind, leg, within_s) in [
        (FaultKind::PositionStuck, 4, 3.0),
        (FaultKind::PressureStuck, 3, 0.5),
    ] {
        let d = detect(&s, kind, leg, 25.0, 12.0);
        let t = d
            .latency_s
            .unwrap_or_else(|| panic!("{kind:?} not named: {d:?}"));
        assert!(t <= within_s && t <= stated(kind), "{kind:?}: {t} s");
        assert!(d.wrong_first.is_none(), "{d:?}");
    }
}

/// Sensors quieter than their data sheet repeat their codes at rest: that
/// alone is no fault (it raised pressure_stuck at 6.2 s on fig8's motion
/// before the partner channels had to move too).
#[test]
fn quiet_sensors_are_not_stuck() {
    let mut s = example("fig8-physical");
    s.fault_detection = true;
    s.duration_s = 30.0;
    s.sensors.position_noise_m = 1e-6;
    s.sensors.pressure_noise_pa = 50.0;
    assert_eq!(s.sensors.nominal_pressure_noise_pa, 200.0);
    let run = experiment::run(&s);
    let first = run
        .samples
        .iter()
        .find_map(|x| x.fault_detected.map(|f| (x.t_s, f)));
    assert!(first.is_none(), "{first:?}");
}
