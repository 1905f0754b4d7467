//! A torque ramped in about one axis on fig7's device: peak and settled
//! rotation against tau/K, and the scatter after the ramp.
//!
//! `cargo run --release -p compliance-sim --example torque_ramp -- [k=50]
//! [tau=0.2] [ramp=1] [run=S] [p=RAD_PER_S] [tq=S] [ramp_observer=BOOL]
//! [per_link] [bits=N] [dac=N] [full] [verbose]`
//!
//! `full`: fig7's whole operator (2 N press, dragged along y); otherwise a
//! fingertip that only presses 1 N down and twists. `p`, `tq`,
//! `ramp_observer`: the rotations' poles, T_q and ramp feed-forward;
//! `per_link`: the paper's loop on every axis. `bits`, `dac`: the A/D and
//! D/A resolution. The scatter is the SD from 2 s after the ramp (or the
//! last 2 s) to the end of the run.

use compliance_sim::world::operator::{Motion, OperatorParams};
use compliance_sim::{Axis, Scenario, Simulation};
use nalgebra::Vector3;

fn main() {
    let (mut k, mut tau, mut ramp, mut full, mut verbose) = (50.0, 0.2, 1.0, false, false);
    let mut bits: Option<u32> = None;
    let mut run_s: Option<f64> = None;
    let mut dac: Option<u32> = None;
    let mut control = compliance_sim::Scenario::load("fig7").unwrap().control;
    for arg in std::env::args().skip(1) {
        match arg.split_once('=') {
            Some(("k", v)) => k = v.parse().unwrap(),
            Some(("tau", v)) => tau = v.parse().unwrap(),
            Some(("ramp", v)) => ramp = v.parse().unwrap(),
            Some(("p", v)) => control.rotation_poles_rad_per_s = [v.parse().unwrap(); 3],
            Some(("tq", v)) => control.rotation_observer_time_constant_s = v.parse().unwrap(),
            Some(("ramp_observer", v)) => control.rotation_ramp_observer = v.parse().unwrap(),
            _ if arg == "per_link" => control = control.per_link(),
            Some(("run", v)) => run_s = Some(v.parse::<f64>().unwrap()),
            Some(("bits", v)) => bits = Some(v.parse::<u32>().unwrap()),
            Some(("dac", v)) => dac = Some(v.parse::<u32>().unwrap()),
            _ if arg == "full" => full = true,
            _ if arg == "verbose" => verbose = true,
            _ => panic!("unknown {arg}"),
        }
    }
    for axis in [Axis::Phi, Axis::Theta, Axis::Psi] {
        let mut s = Scenario::load("fig7").unwrap();
        s.control = control;
        if let Some(b) = bits {
            s.sensors.adc_bits = b;
        }
        if let Some(b) = dac {
            s.sensors.dac_bits = b;
        }
        for r in 3..6 {
            s.field.base_si[(r, r)] = k;
        }
        let mut torque = Vector3::zeros();
        torque[axis.index() - 3] = tau;
        if full {
            s.operator.press_torque_n_m = torque;
            s.operator.ramp_s = ramp;
        } else {
            s.operator = OperatorParams {
                press_force_n: Vector3::new(0.0, 0.0, -1.0),
                press_torque_n_m: torque,
                ramp_s: ramp,
                motion: Motion::Hold,
                ..Default::default()
            };
            s.field.bumps.clear();
        }
        let mut sim = Simulation::new(s);
        let want = tau / k;
        let (mut peak, mut t_peak) = (0.0f64, 0.0);
        let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
        let (mut ramp_err, mut cross) = (0.0f64, 0.0f64);
        let mut trans = 0.0f64;
        let end = run_s.unwrap_or(ramp + 4.0);
        while sim.time_s() < end - 1e-9 {
            sim.tick();
            let t = sim.time_s();
            let a = sim.pose()[axis.index()];
            if a.abs() > peak.abs() {
                peak = a;
                t_peak = t;
            }
            // Error against the quasi-static tau(t)/K (true torque).
            let quasi = sim.wrench_true()[axis.index()] / k;
            ramp_err = ramp_err.max((a - quasi).abs());
            trans = trans.max(sim.pose().fixed_rows::<3>(0).norm());
            for c in 3..6 {
                if c != axis.index() {
                    cross = cross.max(sim.pose()[c].abs());
                }
            }
            if verbose && sim.ticks().is_multiple_of(5) && t < ramp + 1.0 {
                let c = &sim.controller;
                println!(
                    "t {t:.2} rot {:8.3} mrad quasi {:7.3} tau_true {:.4} tau_est {:.4} ref {:8.3} mrad",
                    a * 1e3,
                    quasi * 1e3,
                    sim.wrench_true()[axis.index()],
                    c.wrench_estimate[axis.index()],
                    c.pose_reference[axis.index()] * 1e3
                );
            }
            if t > (ramp + 2.0).min(end - 2.0) {
                sum += a;
                sum2 += a * a;
                n += 1.0;
            }
        }
        let mean = sum / n;
        let sd = (sum2 / n - mean * mean).max(0.0).sqrt();
        println!(
            "{}: K {k} N m/rad, tau {tau} N m over {ramp} s: tau/K {:.3} mrad, peak {:.3} mrad at {t_peak:.2} s, \
             worst |rot - tau(t)/K| {:.3} mrad, settled {:.3} mrad ({:+.1} %), scatter (SD) {:.3} mrad, cross peak {:.3} mrad, translation peak {:.3} mm",
            axis.name(),
            want * 1e3,
            peak * 1e3,
            ramp_err * 1e3,
            mean * 1e3,
            100.0 * (mean / want - 1.0),
            sd * 1e3,
            cross * 1e3,
            trans * 1e3
        );
    }
}
