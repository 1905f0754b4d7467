//! Injected faults: the controller degrades safely, reports the fault, and the
//! state never becomes NaN.

use compliance_sim::control::Measurement;
use compliance_sim::sensors::SensorFault;
use compliance_sim::simulation::SensorKind;
use compliance_sim::{Fault, Links, Scenario, Simulation};

fn fig7() -> Simulation {
    Simulation::new(Scenario::load("fig7").unwrap())
}

/// Runs `seconds` and checks every tick: finite state, pressures and strokes in range.
fn run_bounded(sim: &mut Simulation, seconds: f64) -> Vec<Fault> {
    let (lo, hi) = sim.plant.pressure_bounds();
    let mut seen = Vec::new();
    let end = sim.time_s() + seconds;
    while sim.time_s() < end {
        sim.tick();
        for c in sim.cylinders() {
            assert!(c.displacement_m.is_finite() && c.velocity_m_per_s.is_finite());
            assert!(c.p1_pa >= lo && c.p1_pa <= hi && c.p2_pa >= lo && c.p2_pa <= hi);
            assert!(
                c.displacement_m >= sim.geometry.stroke_min_m
                    && c.displacement_m <= sim.geometry.stroke_max_m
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

/// Largest pose (mm) and force-estimate (N) difference between `a` and `b`.
fn differences(a: &Simulation, b: &Simulation) -> (f64, f64) {
    let pose_mm = (0..3)
        .map(|k| (a.pose()[k] - b.pose()[k]).abs() * 1e3)
        .fold(0.0, f64::max);
    let force_n = (0..3)
        .map(|k| (a.sample().force_est_n[k] - b.sample().force_est_n[k]).abs())
        .fold(0.0, f64::max);
    (pose_mm, force_n)
}

#[test]
fn healthy_runs_raise_no_fault() {
    for name in ["fig7", "fig8", "explore"] {
        let mut sim = Simulation::new(Scenario::load(name).unwrap());
        let seen = run_bounded(&mut sim, 30.0);
        assert!(seen.is_empty(), "{name}: {seen:?}");
    }
}

#[test]
fn position_sensor_dropout_is_held_and_reported() {
    let mut sim = fig7();
    sim.run_until(10.0);
    let z_before = sim.pose()[2];
    sim.inject_sensor_fault(2, SensorKind::Position, SensorFault::Dropout);
    let seen = run_bounded(&mut sim, 3.0);
    assert!(seen.contains(&Fault::SensorInvalid { leg: 2 }), "{seen:?}");
    assert!(seen.contains(&Fault::SensorFaultInjected { leg: 2 }));
    // Degraded, not runaway: the platform stays within a few mm of where it was.
    assert!(
        (sim.pose()[2] - z_before).abs() < 0.005,
        "z moved {} mm",
        (sim.pose()[2] - z_before) * 1e3
    );
    sim.inject_sensor_fault(2, SensorKind::Position, SensorFault::None);
    run_bounded(&mut sim, 3.0);
    assert!(
        !sim.faults()
            .iter()
            .any(|f| matches!(f, Fault::SensorInvalid { .. }))
    );
}

#[test]
fn pressure_sensor_dropout_stuck_and_noise_stay_bounded() {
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
        let seen = run_bounded(&mut sim, 5.0);
        twin.run_until(sim.time_s());
        assert!(
            seen.contains(&Fault::SensorFaultInjected { leg: 0 }),
            "{fault:?}: {seen:?}"
        );
        let (pose_mm, force_n) = differences(&sim, &twin);
        eprintln!(
            "{fault:?}: pose {pose_mm:.4} mm, estimate {force_n:.4} N from the fault-free twin"
        );
        // Measured against the fault-free twin after 5 s (fig7 from 5 s):
        // stuck 0.35 mm / 0.096 N, 20 kPa noise 1.26 mm / 0.26 N. A dropout
        // (the last value held) drifts 24.6 mm / 0.78 N: the controller has
        // no safe reaction to it yet (issue 14, faults detected from the
        // sensors), so it is only bounded by the checks in run_bounded.
        match fault {
            SensorFault::Stuck => {
                assert!(pose_mm < 0.5 && force_n < 0.15, "{pose_mm} mm {force_n} N")
            }
            SensorFault::Noisy(_) => {
                assert!(pose_mm < 2.0 && force_n < 0.4, "{pose_mm} mm {force_n} N")
            }
            _ => {}
        }
    }
}

#[test]
fn stuck_and_noisy_position_sensors_stay_bounded() {
    for fault in [SensorFault::Stuck, SensorFault::Noisy(0.5e-3)] {
        let mut sim = fig7();
        sim.run_until(5.0);
        let mut twin = sim.clone();
        sim.inject_sensor_fault(4, SensorKind::Position, fault);
        run_bounded(&mut sim, 5.0);
        twin.run_until(sim.time_s());
        let (pose_mm, force_n) = differences(&sim, &twin);
        eprintln!(
            "{fault:?}: pose {pose_mm:.4} mm, estimate {force_n:.4} N from the fault-free twin"
        );
        // Measured: 0.5 mm of position noise 0.070 mm / 0.44 N. A stuck
        // position sensor drifts 21.6 mm: no safe reaction yet (issue 14).
        if let SensorFault::Noisy(_) = fault {
            assert!(pose_mm < 0.15 && force_n < 0.6, "{pose_mm} mm {force_n} N");
        }
    }
}

#[test]
fn supply_drop_is_reported_and_bounded() {
    let mut sim = fig7();
    sim.run_until(5.0);
    sim.set_supply_scale(0.55);
    let seen = run_bounded(&mut sim, 5.0);
    assert!(seen.contains(&Fault::SupplyLow));
    // A supply of 55 % leaves the 2 N press well inside the capacity.
    assert!(sim.pose()[2] < -0.0005, "platform still displays the press");
    sim.set_supply_scale(f64::NAN);
    assert!(
        !sim.faults().contains(&Fault::SupplyLow),
        "NaN supply scale is ignored"
    );
}

#[test]
fn valve_saturation_is_reported() {
    let mut s = Scenario::load("fig7").unwrap();
    // The 2 N press needs ~0.06 V per valve; allow 0.02 V.
    s.plant.valve_limit_v = 0.02;
    s.nominal.valve_limit_v = 0.02;
    let mut sim = Simulation::new(s);
    let seen = run_bounded(&mut sim, 3.0);
    assert!(
        seen.iter()
            .any(|f| matches!(f, Fault::ValveSaturated { .. })),
        "{seen:?}"
    );
    assert!(sim.valve_v().amax() <= 0.02 + 1e-12);
}

#[test]
fn end_stop_is_reported() {
    let mut s = Scenario::load("fig7").unwrap();
    s.operator.press_force_n.z = -25.0; // K_z 0.5 N/mm: asks for 50 mm of travel
    let mut sim = Simulation::new(s);
    let seen = run_bounded(&mut sim, 4.0);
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
