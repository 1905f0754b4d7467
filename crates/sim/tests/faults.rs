//! Injected faults: the controller detects them from its readings, reacts
//! safely (holds the pose and goes rigid, or vents), and the state never
//! becomes NaN. Runs are compared with fault-free twins.

use compliance_sim::control::controller::Measurement;
use compliance_sim::device::sensors::SensorFault;
use compliance_sim::run::simulation::SensorKind;
use compliance_sim::{Fault, Links, Reaction, Scenario, Simulation};

fn fig7() -> Simulation {
    Simulation::new(Scenario::load("fig7").unwrap())
}

/// Whether a run may take the device to its physical limits.
#[derive(Clone, Copy, PartialEq)]
enum Limits {
    /// No rod in its end-stop cushion, no chamber at 0 or at the supply:
    /// what a healthy run and a held fault must keep to.
    Avoided,
    /// The test drives the device there on purpose.
    Allowed,
}

/// Runs `seconds` and checks every tick: finite state, no numerical reset,
/// and with [`Limits::Avoided`] the device off its end stops and pressure
/// limits. (The plant clamps the pressures to its bounds and projects the
/// rods inside their strokes, so checking those ranges could not fail;
/// being at a limit can.)
fn run_bounded(sim: &mut Simulation, seconds: f64, limits: Limits) -> Vec<Fault> {
    let mut seen = Vec::new();
    let end = sim.time_s() + seconds;
    while sim.time_s() < end {
        sim.tick();
        for c in sim.cylinders() {
            assert!(c.displacement_m.is_finite() && c.velocity_m_per_s.is_finite());
            assert!(c.p1_pa.is_finite() && c.p2_pa.is_finite());
        }
        if limits == Limits::Avoided {
            let t = sim.time_s();
            let stop = sim.plant_at_end_stop();
            let pressure = sim.plant_pressure_at_limit();
            assert!(!stop.contains(&true), "t = {t}: end stop {stop:?}");
            assert!(
                !pressure.contains(&true),
                "t = {t}: pressure limit {pressure:?}"
            );
        }
        assert!(
            sim.pose().iter().all(|v| v.is_finite()),
            "pose {:?}",
            sim.pose()
        );
        assert_eq!(
            sim.numerical_resets(),
            0,
            "a non-finite state had to be reset"
        );
        assert!(sim.controller.wrench_estimate.iter().all(|v| v.is_finite()));
        for f in sim.faults() {
            if !seen.contains(&f) {
                seen.push(f);
            }
        }
    }
    seen
}

#[test]
fn healthy_runs_raise_no_fault() {
    for name in ["fig7", "fig8", "explore"] {
        let mut sim = Simulation::new(Scenario::load(name).unwrap());
        let seen = run_bounded(&mut sim, 30.0, Limits::Avoided);
        assert!(seen.is_empty(), "{name}: {seen:?}");
    }
}

/// Runs `sim` and its fault-free `twin` for `seconds`: returns the first
/// detected fault, the largest pose distance from the twin before it (mm),
/// and the largest from the pose where it was detected after it (mm).
fn against_twin(
    sim: &mut Simulation,
    twin: &mut Simulation,
    seconds: f64,
) -> (Option<Fault>, f64, f64) {
    let dist = |a: &compliance_sim::Hand, b: &compliance_sim::Hand| {
        (0..3)
            .map(|k| (a[k] - b[k]).abs() * 1e3)
            .fold(0.0, f64::max)
    };
    let (mut first, mut held) = (None, None);
    let (mut before_mm, mut after_mm) = (0.0f64, 0.0f64);
    let end = sim.time_s() + seconds;
    while sim.time_s() < end {
        run_bounded(sim, sim.sample_period_s(), Limits::Avoided);
        twin.tick();
        match held {
            None => {
                before_mm = before_mm.max(dist(&sim.pose(), &twin.pose()));
                if let Some(f) = sim.sample().fault_detected {
                    first = Some(f);
                    held = Some(sim.pose());
                }
            }
            Some(h) => after_mm = after_mm.max(dist(&sim.pose(), &h)),
        }
    }
    (first, before_mm, after_mm)
}

#[test]
fn position_sensor_dropout_is_detected_held_and_cleared() {
    let mut sim = fig7();
    sim.run_until(10.0);
    let mut twin = sim.clone();
    sim.inject_sensor_fault(2, SensorKind::Position, SensorFault::Dropout);
    assert_eq!(
        sim.injected_faults(),
        vec!["position_dropout:3".to_string()]
    );
    let (first, before_mm, after_mm) = against_twin(&mut sim, &mut twin, 3.0);
    assert_eq!(first, Some(Fault::PositionDropout { leg: 2 }));
    assert_eq!(sim.controller.reaction, Reaction::HoldRigid);
    // Held: before the reaction this drifted away (the last value held,
    // measured 24.6 mm for a pressure dropout); now 1.05 mm (measured).
    eprintln!("dropout: {before_mm:.3} mm from the twin before, {after_mm:.3} mm after");
    assert!(before_mm < 0.1 && after_mm < 2.0, "{before_mm} {after_mm}");
    sim.inject_sensor_fault(2, SensorKind::Position, SensorFault::None);
    // Cleared 0.5 s after the reading is back, compliance back over 3 s.
    run_bounded(&mut sim, 4.0, Limits::Avoided);
    assert!(sim.faults().is_empty(), "{:?}", sim.faults());
    assert!(sim.injected_faults().is_empty());
    assert!(sim.controller.compliance_fraction >= 1.0, "compliance back");
}

#[test]
fn pressure_sensor_dropout_stuck_and_noise_are_detected_and_held() {
    for fault in [
        SensorFault::Dropout,
        SensorFault::Stuck,
        SensorFault::Noisy(20e3),
    ] {
        let mut sim = fig7();
        sim.run_until(5.0);
        let mut twin = sim.clone();
        sim.inject_sensor_fault(0, SensorKind::PressureHead, fault);
        sim.inject_sensor_fault(3, SensorKind::PressureRod, fault);
        let (first, before_mm, after_mm) = against_twin(&mut sim, &mut twin, 5.0);
        eprintln!(
            "{fault:?}: first {first:?}, {before_mm:.3} mm from the twin before, \
             {after_mm:.3} mm from the detected pose after"
        );
        // Measured (fig7 from 5 s): dropout at once, 0.00 / 0.84 mm; noise
        // 0.21 / 4.22 mm; stuck 0.07 / 0.66 mm. Each must be detected and
        // named (a stuck reading that is never reported fails).
        let named = matches!(
            (fault, first),
            (
                SensorFault::Dropout,
                Some(Fault::PressureDropout { leg: 0 })
            ) | (SensorFault::Noisy(_), Some(Fault::PressureNoise { leg: 0 }))
                | (
                    SensorFault::Stuck,
                    Some(Fault::PressureStuck { leg: 0 | 3 })
                )
        );
        assert!(named, "{fault:?}: {first:?}");
        // Measured after: dropout 0.84 mm, stuck 0.66 mm, noise 4.15 mm
        // (two legs on model pressures while the drag pulls).
        assert!(
            before_mm < 0.5 && after_mm < 5.0,
            "{fault:?}: {before_mm} {after_mm}"
        );
    }
}

#[test]
fn stuck_and_noisy_position_sensors_are_detected_and_held() {
    for fault in [SensorFault::Stuck, SensorFault::Noisy(0.5e-3)] {
        let mut sim = fig7();
        sim.run_until(5.0);
        let mut twin = sim.clone();
        sim.inject_sensor_fault(4, SensorKind::Position, fault);
        let (first, before_mm, after_mm) = against_twin(&mut sim, &mut twin, 5.0);
        eprintln!(
            "{fault:?}: first {first:?}, {before_mm:.3} mm from the twin before, \
             {after_mm:.3} mm from the detected pose after"
        );
        // Before the reaction a stuck position sensor drifted 21.6 mm.
        let expected = match fault {
            SensorFault::Stuck => Fault::PositionStuck { leg: 4 },
            _ => Fault::PositionNoise { leg: 4 },
        };
        assert_eq!(first, Some(expected));
        assert!(
            before_mm < 0.5 && after_mm < 4.0,
            "{fault:?}: {before_mm} {after_mm}"
        );
    }
}

#[test]
fn supply_drop_is_reported_and_bounded() {
    let mut sim = fig7();
    sim.run_until(5.0);
    sim.set_supply_scale(0.55);
    // Held rigid, the platform resists fig7's drag, whose spring keeps
    // stretching: at 55 % supply a chamber reaches the (lowered) supply
    // after 2.7 s (measured) and the controller vents. Look before that.
    let seen = run_bounded(&mut sim, 2.0, Limits::Avoided);
    assert!(seen.contains(&Fault::SupplyLow), "{seen:?}");
    assert_eq!(sim.controller.reaction, Reaction::HoldRigid, "{seen:?}");
    // A supply of 55 % leaves the 2 N press well inside the capacity.
    assert!(sim.pose()[2] < -0.0005, "platform still displays the press");
    sim.set_supply_scale(f64::NAN);
    run_bounded(&mut sim, 1.0, Limits::Avoided);
    assert!(
        !sim.faults().contains(&Fault::SupplyLow),
        "NaN supply scale is ignored"
    );
}

#[test]
fn valve_saturation_is_reported() {
    let mut s = Scenario::load("fig7").unwrap();
    // The 2 N press needs ~0.06 V per valve. The controller's own D/A limited
    // to 0.02 V: the command sits at the D/A's end (the trivial path).
    s.plant.valve_limit_v = 0.02;
    s.nominal.valve_limit_v = 0.02;
    let mut sim = Simulation::new(s.clone());
    let seen = run_bounded(&mut sim, 3.0, Limits::Avoided);
    assert!(
        seen.iter()
            .any(|f| matches!(f, Fault::ValveSaturated { .. })),
        "{seen:?}"
    );
    assert!(sim.valve_v().amax() <= 0.02 + 1e-12);
    // Valves that deliver 0.02 V while the controller's model (and D/A)
    // says 10 V: every command is far inside the D/A's range, so only the
    // rods falling short of the commanded travel can tell.
    s.nominal.valve_limit_v = 10.0;
    let mut sim = Simulation::new(s);
    let dac_max = sim.controller.detector_config().unwrap().dac.max;
    let mut found = None;
    while sim.time_s() < 3.0 && found.is_none() {
        sim.tick();
        assert!(sim.controller.valve_command_v.amax() < 0.5 * dac_max);
        found = sim
            .faults()
            .into_iter()
            .find(|f| matches!(f, Fault::ValveSaturated { .. }))
            .map(|f| (sim.time_s(), f));
    }
    eprintln!("valve limited at 0.02 V, D/A at {dac_max} V: {found:?}");
    assert!(found.is_some(), "not reported within 3 s");
}

#[test]
fn end_stop_is_reported() {
    let mut s = Scenario::load("fig7").unwrap();
    s.operator.press_force_n.z = -25.0; // K_z 0.5 N/mm: asks for 50 mm of travel
    let mut sim = Simulation::new(s);
    let seen = run_bounded(&mut sim, 4.0, Limits::Allowed);
    assert!(
        seen.iter().any(|f| matches!(f, Fault::EndStop { .. })),
        "{seen:?}"
    );
}

#[test]
fn fk_failure_holds_last_pose() {
    let mut sim = fig7();
    sim.run_until(3.0);
    let pose = sim.controller.pose_estimate;
    let geometry = sim.geometry.clone();
    let field = sim.field().clone();
    // Link lengths no pose joins: five legs fully in, one fully out.
    let bad = Measurement {
        displacement_m: Links::new(-0.025, -0.025, -0.025, -0.025, -0.025, 0.025),
        p1_pa: Links::zeros(),
        p2_pa: Links::zeros(),
        supply_pa: 400e3,
    };
    let u = sim.controller.tick(&geometry, &field, &bad);
    assert!(sim.controller.flags.fk_failed);
    assert_eq!(sim.controller.pose_estimate, pose, "last valid pose held");
    assert!(u.iter().all(|v| v.is_finite()));
}

/// The friction's speed estimate reads the pressures through the valve
/// model, so after a measured supply drop it must be fed the command the
/// valve actually gets (the compensated one times the supply fraction).
/// fig7-mismatch with its true cylinder as the model (friction 0.8 N), supply
/// at 55 % from 5 s: the estimate's RMS error against the true rod speeds
/// over the next 2 s. Measured 0.73 mm/s; fed the uncompensated command
/// 11.9 mm/s, the command divided by the fraction again 32 mm/s.
#[test]
fn the_friction_speed_estimate_allows_for_a_measured_supply_drop() {
    let mut s = Scenario::load("fig7-mismatch").unwrap();
    s.nominal = s.plant;
    let mut sim = Simulation::new(s);
    sim.run_until(5.0);
    sim.set_supply_scale(0.55);
    let (mut sum, mut n) = (0.0, 0usize);
    for _ in 0..200 {
        sim.tick();
        for i in 0..6 {
            let e =
                sim.controller.friction_velocity_m_per_s[i] - sim.cylinders()[i].velocity_m_per_s;
            sum += e * e;
            n += 1;
        }
    }
    let rms = (sum / n as f64).sqrt();
    eprintln!("speed estimate RMS error {:.4} mm/s", rms * 1e3);
    assert!(
        sim.faults().contains(&Fault::SupplyLow),
        "{:?}",
        sim.faults()
    );
    assert!(rms < 2e-3, "{rms}");
}
