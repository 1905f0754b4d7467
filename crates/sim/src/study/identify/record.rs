//! The excitation experiment: what the identifier is given.
//!
//! The simulator runs the scenario's plant (this module is the only part of
//! identification that holds a [`Simulation`]) under a multi-sine pose
//! reference with the position loop on, no fingertip and compliance off, and
//! keeps exactly what the controller saw and sent each tick: the 12-bit
//! readings and the valve command. The fit never sees anything else.

use crate::control::velocity_filter::SensorSteps;
use crate::device::kinematics::Hand;
use crate::device::kinematics::Links;
use crate::run::simulation::Simulation;
use crate::scenario::Scenario;
use crate::world::operator::OperatorParams;

/// Which excitation to run: the one the fit is made on, or a second one with
/// other frequencies and phases that the fit is checked on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Excitation {
    /// 30 s, the fit's data.
    Training,
    /// 20 s of other sines, for the held-out comparison.
    HeldOut,
    /// 40 s of slow sines (0.05-0.2 Hz, rod speeds mostly below 2 mm/s,
    /// many reversals): the motion a fingertip exploring a field makes, on
    /// which the friction law's speeds are chosen.
    Slow,
}

impl Excitation {
    /// Length of the run (s).
    pub fn duration_s(self) -> f64 {
        match self {
            Excitation::Training => 30.0,
            Excitation::HeldOut => 20.0,
            Excitation::Slow => 40.0,
        }
    }

    /// The pose reference at `t_s`: sums of sines in every axis.
    pub fn pose(self, t_s: f64) -> Hand {
        let (fs, ps) = match self {
            Excitation::Training => (1.0, 0.0),
            Excitation::HeldOut => (0.79, 1.9),
            Excitation::Slow => return slow_pose(t_s),
        };
        let s = |a: f64, f_hz: f64, ph: f64| {
            a * (std::f64::consts::TAU * f_hz * fs * t_s + ph + ps * f_hz).sin()
        };
        Hand::new(
            s(2.0e-3, 0.31, 0.0) + s(0.8e-3, 2.3, 1.0),
            s(2.0e-3, 0.43, 0.5) + s(0.8e-3, 3.1, 2.0),
            s(3.0e-3, 0.23, 1.2) + s(1.0e-3, 1.7, 0.3) + s(0.5e-3, 4.3, 0.7),
            s(0.03, 0.37, 0.2) + s(0.01, 2.9, 1.5),
            s(0.03, 0.53, 2.2) + s(0.01, 3.7, 0.4),
            s(0.03, 0.29, 1.1) + s(0.01, 2.1, 2.6),
        )
    }

    /// The home pose the excitation sets at `t_s`: [`Excitation::pose`]
    /// ramped in over the first 2 s.
    pub fn reference(self, t_s: f64) -> Hand {
        self.pose(t_s) * (t_s / 2.0).clamp(0.0, 1.0)
    }
}

/// The slow excitation's pose reference at `t_s`.
fn slow_pose(t_s: f64) -> Hand {
    let s = |a: f64, f_hz: f64, ph: f64| a * (std::f64::consts::TAU * f_hz * t_s + ph).sin();
    Hand::new(
        s(1.5e-3, 0.11, 0.4),
        s(1.5e-3, 0.13, 1.3),
        s(2.5e-3, 0.07, 0.0) + s(1.0e-3, 0.19, 2.1),
        s(0.015, 0.09, 0.7),
        s(0.015, 0.17, 2.5),
        s(0.015, 0.05, 1.6),
    )
}

/// What the controller read and commanded, tick by tick: the identifier's
/// only input besides the nominal model.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Control period T_s (s).
    pub sample_period_s: f64,
    /// Measured rod displacements (m), a NaN reading replaced by the last valid one.
    pub displacement_m: Vec<Links>,
    /// Measured head-chamber pressures (Pa).
    pub p1_pa: Vec<Links>,
    /// Measured rod-chamber pressures (Pa).
    pub p2_pa: Vec<Links>,
    /// Valve command applied over the period that follows the reading (V).
    pub valve_v: Vec<Links>,
    /// The static loads the controller's model puts on each rod (N), per
    /// tick (weight and atmosphere; all zero without a static-load model).
    pub static_load_n: Vec<Links>,
    /// Ticks at the start to leave out (the reference's ramp and its transient).
    pub skip: usize,
    /// The A/D steps the controller knows its readings by (its friction's
    /// speed estimate weighs them so; the replay does the same).
    pub sensor_steps: SensorSteps,
}

impl Recording {
    /// Number of ticks.
    pub fn len(&self) -> usize {
        self.displacement_m.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.displacement_m.is_empty()
    }
}

/// Runs `excitation` on the scenario's plant and records the sensor readings
/// and valve commands.
pub fn record(scenario: &Scenario, excitation: Excitation) -> Recording {
    let mut s = scenario.clone();
    s.operator = OperatorParams::default();
    // The identification runs on the healthy device: the scenario's scripted
    // faults belong to its experiment, not to the excitation.
    s.faults.clear();
    // The rods are driven by the paper's loop, one per link: the rotations'
    // stiffer loop is there to render torques, and on the multi-sine its
    // response to the rods' friction would change what the fit sees.
    s.control = s.control.per_link();
    let mut sim = Simulation::new(s);
    sim.controller.params.compliance_enabled = false;
    // Its multi-sine pushes the valves and pressures hard on purpose: with
    // the fault reactions on, a vent would leave nothing to fit.
    sim.controller.disable_detection();
    let ts = sim.sample_period_s();
    let n = (excitation.duration_s() / ts) as usize;
    let mut rec = Recording {
        sample_period_s: ts,
        displacement_m: Vec::with_capacity(n),
        p1_pa: Vec::with_capacity(n),
        p2_pa: Vec::with_capacity(n),
        valve_v: Vec::with_capacity(n),
        static_load_n: Vec::with_capacity(n),
        skip: (3.0 / ts) as usize,
        sensor_steps: sim.controller.sensor_steps(),
    };
    let mut held = (Links::zeros(), Links::zeros(), Links::zeros());
    let delay = scenario.computation_delay_samples as usize;
    let mut in_flight = std::collections::VecDeque::with_capacity(delay + 1);
    for _ in 0..n {
        let t = sim.time_s();
        sim.controller.home = excitation.reference(t);
        sim.tick();
        // The readings this period's command was computed from, and the command.
        let m = *sim.last_measurement();
        let hold = |x: f64, last: &mut f64| {
            if x.is_finite() {
                *last = x;
            }
            *last
        };
        for i in 0..6 {
            hold(m.displacement_m[i], &mut held.0[i]);
            hold(m.p1_pa[i], &mut held.1[i]);
            hold(m.p2_pa[i], &mut held.2[i]);
        }
        rec.displacement_m.push(held.0);
        rec.p1_pa.push(held.1);
        rec.p2_pa.push(held.2);
        // What the controller commanded (its own knowledge), not what the
        // valves got after their limit, a fault or the computation delay.
        // The command in effect over the coming period: the one computed
        // `computation_delay_samples` ticks ago (the controller's own,
        // known delay; zeros before the first).
        in_flight.push_back(sim.controller.valve_command_v);
        let applied = if in_flight.len() > delay {
            in_flight.pop_front().unwrap_or_else(Links::zeros)
        } else {
            Links::zeros()
        };
        rec.valve_v.push(applied);
        rec.static_load_n.push(sim.controller.static_load_model_n);
    }
    rec
}
