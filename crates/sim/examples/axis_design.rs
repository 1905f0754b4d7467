//! The rotational axes' design side by side in the linear loop model and the
//! nonlinear simulation: for the paper's per-link loop and a few choices of
//! the rotations' poles and T_q (with the ramp feed-forward), a 0.2 N m
//! torque ramped in over 1 s about roll and yaw on fig7's device at
//! 50 N m/rad (tau/K = 4 mrad): the model's and the simulation's peak, the
//! simulation's scatter once settled, the loop model's spectral radius
//! (and with the rods' mass at 0.67 of the nominal), and fig7-mismatch run
//! with its true model (0.8 N Coulomb friction compensated), where too fast
//! a rotation loop sets the rods into a limit cycle.
//!
//! `cargo run --release -p compliance-sim --example axis_design`

use compliance_sim::control::controller::ControlParams;
use compliance_sim::study::experiment::run;
use compliance_sim::study::stability::LoopModel;
use compliance_sim::world::operator::{Motion, OperatorParams};
use compliance_sim::{Axis, Hand, Scenario, Simulation, StiffnessField};
use nalgebra::Vector3;

/// The operator's smooth 0..1 ramp (world::operator).
fn smoothstep(t: f64) -> f64 {
    let x = t.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

const TAU_N_M: f64 = 0.2;
const K_N_M_PER_RAD: f64 = 50.0;

/// Peak |rotation| about `axis` in the linear model (rad).
fn model_peak(m: &LoopModel, axis: Axis) -> f64 {
    let a = axis.index();
    m.wrench_response(
        &|t| {
            let mut w = Hand::zeros();
            w[a] = TAU_N_M * smoothstep(t);
            w
        },
        4.0,
    )
    .iter()
    .map(|h| h[a].abs())
    .fold(0.0, f64::max)
}

/// Peak |rotation| and the scatter (SD over 3..13 s) in the simulation (rad).
fn sim_peak(s: &Scenario, axis: Axis) -> (f64, f64) {
    let mut s = s.clone();
    let a = axis.index();
    s.field = StiffnessField::diagonal([100.0, 100.0, 500.0, 50.0, 50.0, 50.0]);
    let mut torque = Vector3::zeros();
    torque[a - 3] = TAU_N_M;
    s.operator = OperatorParams {
        press_force_n: Vector3::new(0.0, 0.0, -1.0),
        press_torque_n_m: torque,
        ramp_s: 1.0,
        motion: Motion::Hold,
        ..Default::default()
    };
    let mut sim = Simulation::new(s);
    let (mut peak, mut sum, mut sum2, mut n) = (0.0f64, 0.0, 0.0, 0.0);
    while sim.time_s() < 13.0 - 1e-9 {
        sim.tick();
        let r = sim.pose()[a];
        peak = peak.max(r.abs());
        if sim.time_s() > 3.0 {
            sum += r;
            sum2 += r * r;
            n += 1.0;
        }
    }
    let mean = sum / n;
    (peak, (sum2 / n - mean * mean).max(0.0).sqrt())
}

fn main() {
    let fig7 = Scenario::load("fig7").unwrap();
    let mismatch = Scenario::load("fig7-mismatch").unwrap();
    let default = fig7.control;
    let design = |p: f64, tq: f64| ControlParams {
        rotation_poles_rad_per_s: [p; 3],
        rotation_observer_time_constant_s: tq,
        ..default
    };
    let designs = [
        ("per link (paper)", default.per_link()),
        ("45 rad/s, 30 ms", design(45.0, 0.030)),
        ("50 rad/s, 30 ms (default)", default),
        ("50 rad/s, 35 ms", design(50.0, 0.035)),
        ("55 rad/s, 30 ms", design(55.0, 0.030)),
        ("60 rad/s, 45 ms", design(60.0, 0.045)),
    ];
    println!(
        "| rotations | radius (m x 0.67) | roll peak model / sim | yaw peak model / sim | yaw \
         scatter sim | fig7-mismatch, true model: stiffness |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    for (name, control) in designs {
        let mut s = fig7.clone();
        s.control = control;
        let mut m = LoopModel::from_scenario(&s, Axis::Z, 1000.0);
        for r in 3..6 {
            m.stiffness_si[(r, r)] = K_N_M_PER_RAD;
        }
        let mut light = m.clone();
        light.plant.mass_kg *= 0.67;
        let (roll, _) = sim_peak(&s, Axis::Phi);
        let (yaw, scatter) = sim_peak(&s, Axis::Psi);
        let mut f = mismatch.clone();
        f.nominal = f.plant;
        f.control = control;
        let friction = run(&f).metrics.stiffness_rms_rel_error;
        println!(
            "| {name} | {:.3} ({:.3}) | {:.1} / {:.1} mrad | {:.1} / {:.1} mrad | {:.2} mrad | {:.1} % |",
            m.spectral_radius(),
            light.spectral_radius(),
            model_peak(&m, Axis::Phi) * 1e3,
            roll * 1e3,
            model_peak(&m, Axis::Psi) * 1e3,
            yaw * 1e3,
            scatter * 1e3,
            100.0 * friction
        );
    }
}
