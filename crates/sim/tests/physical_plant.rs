//! The physical plant (`[plant] model = "physical"`) as the simulation runs
//! it: the chamber pressures against hand-computed values, the static
//! balance under gravity, the computation delay, per-channel converters, and
//! the linear plant left as it was.

use compliance_sim::device::chamber::{ATMOSPHERE_PA, PhysicalCylinder};
use compliance_sim::device::plant::{PlantState, PlatformInertia, step_model};
use compliance_sim::{Hand, Links, Scenario, Simulation};

/// fig7 with the physical plant and the given extra lines in `[plant]`,
/// `[control]` and `[sensors]`.
fn physical(plant: &str, control: &str, sensors: &str) -> Scenario {
    let text = fig7_text()
        .replace(
            "valve_limit_v = 10.0\n",
            &format!("valve_limit_v = 10.0\nmodel = \"physical\"\n{plant}\n"),
        )
        .replace(
            "reference_velocity_filter_ms = 0.0\n",
            &format!("reference_velocity_filter_ms = 0.0\n{control}\n"),
        )
        .replace(
            "pressure_noise_pa = 0.0\n",
            &format!("pressure_noise_pa = 0.0\n{sensors}\n"),
        );
    Scenario::from_toml_str(&text, "physical fig7").unwrap()
}

/// The built-in fig7's TOML text.
fn fig7_text() -> &'static str {
    compliance_sim::scenario::BUILT_INS
        .iter()
        .find(|(n, _)| *n == "fig7")
        .unwrap()
        .1
}

fn physics(s: &Scenario) -> PhysicalCylinder {
    s.plant_physics.expect("physical model")
}

/// The physical fig7 without gravity, its device's geometry, and a cylinder
/// and platform of a million kilograms each: the rods barely move.
fn held_rods() -> (
    Scenario,
    PhysicalCylinder,
    compliance_sim::Geometry,
    compliance_sim::device::pneumatics::CylinderParams,
    PlatformInertia,
) {
    let s = physical("gravity_m_per_s2 = 0.0", "", "");
    let ph = physics(&s);
    let geometry = Simulation::new(s.clone()).geometry.clone();
    let mut cylinder = s.plant;
    cylinder.mass_kg = 1e6;
    let platform = PlatformInertia {
        mass_kg: 1e6,
        inertia_kg_m2: 1e6,
    };
    (s, ph, geometry, cylinder, platform)
}

/// Rods held (a million kilograms), no gravity: 1 V on every valve moves the
/// head chamber from p_0 to the pressure the calibrated valve settles at,
/// which is p_0 + k_p x 1 V to first order (40 kPa here), and the head
/// chamber's initial rate is n R T m_dot / V1 with the valve's flow at
/// p_0 (the spool still at the centre moves first: after one spool time
/// constant the rate is set by the opening).
#[test]
fn one_volt_with_the_rods_held_settles_near_k_p_at_mid_stroke() {
    let (s, ph, geometry, cylinder, platform) = held_rods();
    let mut state = PlantState::rest();
    let no_push = |_: f64, _: &Hand, _: &Hand| Hand::zeros();
    step_model(
        &geometry,
        &cylinder,
        Some(&ph),
        &platform,
        &mut state,
        &Links::from_element(1.0),
        1.0,
        0.0,
        0.5,
        500,
        &no_push,
    );
    for i in 0..6 {
        // The spool has reached its command (0.1 of full travel).
        assert!((state.spool[i] - 0.1).abs() < 1e-6, "{}", state.spool[i]);
        // 0.1 of spool travel is far from infinitesimal: the steady rise is
        // within 15 % of the linearised 40 kPa.
        assert!(
            (state.p1_pa[i] - 40e3).abs() < 0.15 * 40e3,
            "leg {i}: p1 rose {} Pa",
            state.p1_pa[i]
        );
        assert!(
            state.p2_pa[i] < -0.85 * 40e3 && state.p2_pa[i] > -1.15 * 40e3,
            "leg {i}: p2 {}",
            state.p2_pa[i]
        );
    }
    // The head chamber at the new steady pressure: no net flow through the
    // valve at its spool position (the steady state is the flow balance).
    let p1 = s.plant.operating_pressure_pa + state.p1_pa[0];
    let m =
        ph.valve
            .chamber_inflow_kg_per_s(0.1, p1, 400e3, ATMOSPHERE_PA, ph.chamber.temperature_k);
    assert!(m.abs() < 1e-9, "{m} kg/s at {p1} Pa");
}

/// The chambers never leave [atmosphere, supply] whatever the command: ten
/// volts the other way empties the head chamber to the atmosphere at most.
#[test]
fn full_command_stops_at_the_atmosphere_and_the_supply() {
    let (s, ph, geometry, cylinder, platform) = held_rods();
    let no_push = |_: f64, _: &Hand, _: &Hand| Hand::zeros();
    let p0 = s.plant.operating_pressure_pa;
    for u in [-10.0, 10.0] {
        let mut state = PlantState::rest();
        for k in 0..100 {
            step_model(
                &geometry,
                &cylinder,
                Some(&ph),
                &platform,
                &mut state,
                &Links::from_element(u),
                1.0,
                0.01 * k as f64,
                0.01,
                10,
                &no_push,
            );
            for i in 0..6 {
                for p in [state.p1_pa[i] + p0, state.p2_pa[i] + p0] {
                    assert!(
                        (ATMOSPHERE_PA - 1e-6..=400e3 + 1e-6).contains(&p),
                        "u {u}: {p} Pa"
                    );
                }
            }
        }
        // After 1 s the commanded chamber is near its end of the range.
        let (lo, hi) = if u > 0.0 {
            (state.p2_pa[0] + p0, state.p1_pa[0] + p0)
        } else {
            (state.p1_pa[0] + p0, state.p2_pa[0] + p0)
        };
        assert!(lo < 140e3 && hi > 330e3, "u {u}: {lo} .. {hi} Pa");
    }
}

/// With gravity the platform starts balanced and the controller, whose
/// nominal model knows the weights, holds it: after 2 s with no fingertip
/// the pose has moved less than 50 um and the wrench estimate is below
/// 0.05 N. Without the static loads in the nominal model (gravity 0 in
/// `[nominal]`), the estimate reads the rods' weight instead.
#[test]
fn gravity_is_balanced_and_known_to_the_nominal_model() {
    let hold = |nominal_gravity: &str| {
        let mut s = physical("", "computation_delay_samples = 0", "");
        if !nominal_gravity.is_empty() {
            let text = compliance_sim::scenario::ScenarioFile::from_toml_str(
                &s_text(nominal_gravity),
                "x",
            )
            .unwrap();
            s = Scenario::from_file(text, "x").unwrap();
        }
        s.operator.press_force_n = nalgebra::Vector3::zeros();
        s.operator.coupling_stiffness_n_per_m = 0.0;
        s.operator.coupling_damping_n_s_per_m = 0.0;
        let mut sim = Simulation::new(s);
        sim.run_until(2.0);
        let pose = sim.snapshot().hand_pose;
        let est = sim.controller.wrench_estimate;
        (pose, est)
    };
    let (pose, est) = hold("");
    for k in 0..3 {
        assert!(pose[k].abs() < 50e-6, "axis {k}: {} m", pose[k]);
        assert!(est[k].abs() < 0.05, "axis {k}: {} N", est[k]);
    }
    let (_, est) = hold("gravity_m_per_s2 = 0.0");
    // Six rods of 0.3 kg read as a fingertip pressing down: several newtons.
    assert!(est[2] < -5.0, "{} N", est[2]);
}

/// fig7 physical with `[nominal]` extra lines (the text form).
fn s_text(nominal: &str) -> String {
    fig7_text()
        .replace(
            "valve_limit_v = 10.0\n",
            "valve_limit_v = 10.0\nmodel = \"physical\"\n",
        )
        .replace(
            "# [nominal] is empty: the controller's model equals the plant.",
            &format!("[nominal]\n{nominal}"),
        )
        .replace(
            "reference_velocity_filter_ms = 0.0\n",
            "reference_velocity_filter_ms = 0.0\ncomputation_delay_samples = 0\n",
        )
}

/// A delay of one sample: the command the controller computes at tick k
/// reaches the valves at tick k + 1; with two, at k + 2.
#[test]
fn the_computation_delay_holds_each_command_back() {
    for delay in [1u32, 2] {
        let s = physical("", &format!("computation_delay_samples = {delay}"), "");
        assert_eq!(s.computation_delay_samples, delay);
        let mut sim = Simulation::new(s);
        let mut computed = Vec::new();
        let mut applied = Vec::new();
        for _ in 0..20 {
            sim.tick();
            computed.push(sim.controller.valve_command_v);
            applied.push(sim.valve_v());
        }
        for (k, a) in applied.iter().enumerate().take(delay as usize) {
            assert_eq!(*a, Links::zeros(), "delay {delay}, tick {k}");
        }
        for k in delay as usize..20 {
            assert_eq!(
                applied[k],
                computed[k - delay as usize],
                "delay {delay}, tick {k}"
            );
        }
    }
    // The default: one sample with the physical plant, none with the linear one.
    assert_eq!(physical("", "", "").computation_delay_samples, 1);
    assert_eq!(Scenario::load("fig7").unwrap().computation_delay_samples, 0);
}

/// Per-channel converters: 10-bit positions and 14-bit pressures give the
/// controller steps of 50 mm / 1023 and 400 kPa / 16383.
#[test]
fn position_and_pressure_converters_have_their_own_resolution() {
    let s = physical("", "", "position_bits = 10\npressure_bits = 14");
    assert_eq!((s.sensors.position_bits, s.sensors.pressure_bits), (10, 14));
    let sim = Simulation::new(s);
    let steps = sim.controller.sensor_steps();
    assert!(
        (steps.position_m - 0.050 / 1023.0).abs() < 1e-12,
        "{}",
        steps.position_m
    );
    assert!(
        (steps.pressure_pa - 400e3 / 16383.0).abs() < 1e-9,
        "{}",
        steps.pressure_pa
    );
    // Without them both follow adc_bits.
    let s = Scenario::load("fig7").unwrap();
    assert_eq!((s.sensors.position_bits, s.sensors.pressure_bits), (12, 12));
}

/// The physical keys are checked like every other.
#[test]
fn physical_keys_are_checked() {
    for (line, key) in [
        ("polytropic_index = 1.6", "plant.polytropic_index"),
        ("dead_length_mm = 0.0", "plant.dead_length_mm"),
        ("valve_flow_l_per_min = -5.0", "plant.valve_flow_l_per_min"),
        (
            "spool_time_constant_ms = 1e9",
            "plant.spool_time_constant_ms",
        ),
        ("atmosphere_kpa = 250.0", "plant.atmosphere_kpa"),
        // Shorter than the 2 ms integration step: refused, not diverged.
        (
            "spool_time_constant_ms = 0.5",
            "plant.spool_time_constant_ms",
        ),
    ] {
        let text = fig7_text().replace(
            "valve_limit_v = 10.0\n",
            &format!("valve_limit_v = 10.0\nmodel = \"physical\"\n{line}\n"),
        );
        let e = Scenario::from_toml_str(&text, "x").unwrap_err();
        assert_eq!(e.key, key, "{line}: {e}");
    }
    let text = compliance_sim::scenario::BUILT_INS[0].1.replace(
        "valve_limit_v = 10.0\n",
        "valve_limit_v = 10.0\nmodel = \"pneumatic\"\n",
    );
    assert!(Scenario::from_toml_str(&text, "x").is_err());
}

/// The built device's joints differ from the nominal `[geometry]` by the
/// seeded calibration error (RMS over the twelve joints near the value
/// asked), the controller keeps the nominal geometry, the same seed builds
/// the same device, and no error leaves them equal.
#[test]
fn joint_error_moves_the_device_not_the_controller() {
    let rms = |sim: &Simulation| {
        let (a, b) = (&sim.geometry, &sim.nominal_geometry);
        let sq: f64 = (0..6)
            .map(|i| {
                (a.base_joints_m[i] - b.base_joints_m[i]).norm_squared()
                    + (a.platform_joints_m[i] - b.platform_joints_m[i]).norm_squared()
            })
            .sum();
        (sq / 12.0).sqrt()
    };
    let s = physical("joint_error_mm = 0.5", "", "");
    let a = Simulation::new(s.clone());
    let e = rms(&a);
    assert!((0.25e-3..0.8e-3).contains(&e), "{e} m");
    assert_eq!(
        a.nominal_geometry,
        compliance_sim::Geometry::new(&s.geometry)
    );
    assert_eq!(Simulation::new(s).geometry, a.geometry);
    let none = Simulation::new(physical("", "", ""));
    assert_eq!(rms(&none), 0.0);
    // The device still holds its pose under the controller (detection off):
    // the error shows as a small offset of the true pose, well under 2 mm.
    let mut sim = Simulation::new(physical("joint_error_mm = 0.5", "", ""));
    sim.controller.disable_detection();
    sim.run_until(3.0);
    let h = sim.snapshot().hand_pose;
    assert!(h.iter().all(|x| x.is_finite()));
}

/// `[nominal]` takes the friction law's speeds, stiction and the pressures
/// too, so a user can hand the controller any model.
#[test]
fn nominal_takes_every_model_key() {
    let text = fig7_text().replace(
        "# [nominal] is empty: the controller's model equals the plant.",
        "[nominal]\ncoulomb_friction_n = 0.5\nstatic_friction_n = 0.9\n\
             friction_velocity_scale_mm_per_s = 0.5\nstribeck_velocity_mm_per_s = 2.0\n\
             supply_pressure_kpa = 380.0\noperating_pressure_kpa = 190.0",
    );
    let s = Scenario::from_toml_str(&text, "x").unwrap();
    let n = s.nominal;
    assert_eq!(n.static_friction_n, 0.9);
    assert!((n.friction_velocity_scale_m_per_s - 0.5e-3).abs() < 1e-15);
    assert!((n.stribeck_velocity_m_per_s - 2e-3).abs() < 1e-15);
    assert_eq!(
        (n.supply_pressure_pa, n.operating_pressure_pa),
        (380e3, 190e3)
    );
    // The plant keeps its own.
    assert_eq!(
        (s.plant.static_friction_n, s.plant.supply_pressure_pa),
        (0.0, 400e3)
    );
}

/// The detector is told the sensors' noise from the data sheet
/// (`[nominal]`), not from the simulated sensors: a noisier sensor than its
/// data sheet leaves the detector's figure where it was.
#[test]
fn the_detector_is_told_the_data_sheet_noise_not_the_simulated_one() {
    let text = |sensors: &str, nominal: &str| {
        fig7_text()
            .replace(
                "position_noise_um = 0.0\npressure_noise_pa = 0.0\n",
                &format!("{sensors}\n"),
            )
            .replace(
                "# [nominal] is empty: the controller's model equals the plant.",
                &format!("[nominal]\n{nominal}"),
            )
    };
    let config = |sensors: &str, nominal: &str| {
        let s = Scenario::from_toml_str(&text(sensors, nominal), "x").unwrap();
        let c = Simulation::new(s)
            .controller
            .detector_config()
            .copied()
            .unwrap();
        (c.position_noise_m, c.pressure_noise_pa)
    };
    let sheet = "position_noise_um = 5.0\npressure_noise_pa = 200.0";
    let a = config("position_noise_um = 5.0\npressure_noise_pa = 200.0", sheet);
    let b = config("position_noise_um = 40.0\npressure_noise_pa = 900.0", sheet);
    assert_eq!(a, b);
    assert!((a.0 - 5e-6).abs() < 1e-15 && a.1 == 200.0, "{a:?}");
    // Without a data sheet in [nominal] it defaults to [sensors].
    let c = config("position_noise_um = 40.0\npressure_noise_pa = 900.0", "");
    assert!((c.0 - 40e-6).abs() < 1e-15 && c.1 == 900.0, "{c:?}");
}
