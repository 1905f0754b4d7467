//! [`RunMonitor`]: is a simulated run valid? It watches the simulation
//! itself (the simulator's own health check, not the controller's fault
//! detection) for what makes a run's numbers meaningless: non-finite state,
//! a pose or pressure stuck at its limits, forward kinematics failing,
//! growing oscillation, a plant that never moves. Each problem is reported
//! once, with the time it began.

use crate::run::simulation::Simulation;

/// How long (s) a leg may sit on an end stop, or a pressure at its limit,
/// before the run counts as stuck there.
pub const STUCK_S: f64 = 2.0;
/// RMS hand speed (m/s) over [`WINDOW_S`] above which the run oscillates.
/// The stability map's unstable edge case rings at a 0.20 m/s peak, a
/// resting one at 0.0005 m/s; the built-in sweeps move at 2-6 mm/s.
pub const OSCILLATION_RMS_M_PER_S: f64 = 0.05;
/// Window (s) of the oscillation check: long enough that the quick move to a
/// new target (explore jumps 14 mm at its start, ~50 mm/s for 0.3 s) is not
/// taken for a sustained oscillation.
pub const WINDOW_S: f64 = 5.0;
/// The hand moving less than this (m) over the whole run, while it is
/// pressed or dragged, means the plant is frozen.
pub const FROZEN_M: f64 = 1e-6;
/// The hand turning less than this (rad) over the whole run, while it is
/// twisted and moves less than [`FROZEN_M`], means the plant is frozen.
pub const FROZEN_RAD: f64 = 1e-5;

/// What went wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum ProblemKind {
    /// A state, pose, pressure or estimate became NaN or infinite.
    NonFinite,
    /// A leg sat on an end stop for longer than [`STUCK_S`].
    AtEndStop,
    /// A chamber pressure sat at 0 or at the supply for longer than [`STUCK_S`].
    PressureAtLimit,
    /// Forward kinematics failed to converge.
    KinematicsFailed,
    /// The hand oscillates (RMS speed above [`OSCILLATION_RMS_M_PER_S`]).
    Oscillating,
    /// The hand never moved although it was pressed or dragged.
    Frozen,
    /// The controller detected a fault and reacted (held rigid or vented)
    /// in a run with no scripted fault: a false alarm, or a real problem
    /// of the simulated device.
    FaultReaction,
}

impl ProblemKind {
    /// What it means, for a summary line.
    pub fn describe(self) -> &'static str {
        match self {
            ProblemKind::NonFinite => "diverged: the state became non-finite",
            ProblemKind::AtEndStop => "a leg sat on its end stop",
            ProblemKind::PressureAtLimit => "a chamber pressure sat at its limit",
            ProblemKind::KinematicsFailed => "forward kinematics failed",
            ProblemKind::Oscillating => "the platform oscillates",
            ProblemKind::Frozen => "the platform never moved although pressed or dragged",
            ProblemKind::FaultReaction => {
                "the controller detected a fault and reacted, with no fault scripted"
            }
        }
    }
}

/// One problem and when it began.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Problem {
    /// What.
    pub kind: ProblemKind,
    /// Simulated time it began (s).
    pub since_s: f64,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} (from t = {:.2} s)",
            self.kind.describe(),
            self.since_s
        )
    }
}

/// Watches a run tick by tick.
#[derive(Debug, Clone, Default)]
pub struct RunMonitor {
    problems: Vec<Problem>,
    end_stop_since: Option<f64>,
    pressure_since: Option<f64>,
    speeds_sq: std::collections::VecDeque<f64>,
    speeds_sum: f64,
    pose_min: [f64; 6],
    pose_max: [f64; 6],
    seen: bool,
    driven_since: Option<f64>,
}

impl RunMonitor {
    /// A monitor that has seen nothing.
    pub fn new() -> Self {
        Self::default()
    }

    /// The problems found so far, in the order they began.
    pub fn problems(&self) -> &[Problem] {
        &self.problems
    }

    /// Whether the run is valid so far.
    pub fn is_valid(&self) -> bool {
        self.problems.is_empty()
    }

    fn report(&mut self, kind: ProblemKind, since_s: f64) {
        if !self.problems.iter().any(|p| p.kind == kind) {
            self.problems.push(Problem { kind, since_s });
        }
    }

    /// Looks at `sim` after a tick; `sample` is its [`Simulation::sample`]
    /// now (the caller has it already).
    pub fn observe(&mut self, sim: &Simulation, sample: &crate::run::simulation::Sample) {
        let t = sim.time_s();
        let pose = sim.pose();
        let vel = sim.velocity();
        let finite = pose.iter().all(|v| v.is_finite())
            && vel.iter().all(|v| v.is_finite())
            && sim
                .cylinders()
                .iter()
                .all(|c| c.p1_pa.is_finite() && c.p2_pa.is_finite())
            && sample.force_est_n.iter().all(|v| v.is_finite());
        if !finite {
            self.report(ProblemKind::NonFinite, t);
            return;
        }
        if sim.controller.flags.fk_failed {
            self.report(ProblemKind::KinematicsFailed, t);
        }
        if sim.scenario.faults.is_empty()
            && sim.controller.reaction != crate::control::fault::Reaction::None
        {
            self.report(ProblemKind::FaultReaction, t);
        }
        let stuck = |since: &mut Option<f64>, now: bool| -> Option<f64> {
            match (now, *since) {
                (true, None) => {
                    *since = Some(t);
                    None
                }
                (true, Some(s)) if t - s >= STUCK_S => Some(s),
                (false, _) => {
                    *since = None;
                    None
                }
                _ => None,
            }
        };
        if let Some(s) = stuck(
            &mut self.end_stop_since,
            sim.plant_at_end_stop().iter().any(|b| *b),
        ) {
            self.report(ProblemKind::AtEndStop, s);
        }
        if let Some(s) = stuck(
            &mut self.pressure_since,
            sim.plant_pressure_at_limit().iter().any(|b| *b),
        ) {
            self.report(ProblemKind::PressureAtLimit, s);
        }
        // Oscillation: RMS translational speed over the last window.
        let n = (WINDOW_S / sim.sample_period_s()).round().max(1.0) as usize;
        let v2 = vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2];
        self.speeds_sq.push_back(v2);
        self.speeds_sum += v2;
        if self.speeds_sq.len() > n {
            self.speeds_sum -= self.speeds_sq.pop_front().unwrap_or(0.0);
        }
        if self.speeds_sq.len() == n {
            let rms = (self.speeds_sum.max(0.0) / n as f64).sqrt();
            if rms > OSCILLATION_RMS_M_PER_S {
                self.report(ProblemKind::Oscillating, t - WINDOW_S);
            }
        }
        // Frozen: track the pose's extent while the operator drives it.
        let params = &sim.scenario.operator;
        let driven = params.press_force_n.norm() > 1e-3
            || params.press_torque_n_m.norm() > 1e-4
            || params.motion.reach_m().is_some_and(|r| r.norm() > 0.0);
        if driven {
            self.driven_since.get_or_insert(t);
            for k in 0..6 {
                if !self.seen {
                    self.pose_min[k] = pose[k];
                    self.pose_max[k] = pose[k];
                }
                self.pose_min[k] = self.pose_min[k].min(pose[k]);
                self.pose_max[k] = self.pose_max[k].max(pose[k]);
            }
            self.seen = true;
        }
    }

    /// Ends the run: adds the checks that need all of it (a frozen plant).
    pub fn finish(&mut self) {
        if self.seen {
            let range = |ks: std::ops::Range<usize>| {
                ks.map(|k| self.pose_max[k] - self.pose_min[k])
                    .fold(0.0, f64::max)
            };
            if range(0..3) < FROZEN_M && range(3..6) < FROZEN_RAD {
                let since = self.driven_since.unwrap_or(0.0);
                self.report(ProblemKind::Frozen, since);
            }
        }
        self.problems
            .sort_by(|a, b| a.since_s.total_cmp(&b.since_s));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{BUILT_INS, Scenario};

    fn run(text: &str, seconds: f64) -> Vec<Problem> {
        run_scenario(
            Scenario::from_toml_str(text, "test.toml").expect("valid"),
            seconds,
        )
    }

    /// `run` of a scenario changed past its file's checks.
    fn run_scenario(scenario: Scenario, seconds: f64) -> Vec<Problem> {
        let mut sim = Simulation::new(scenario);
        let mut m = RunMonitor::new();
        while sim.time_s() < seconds {
            sim.tick();
            m.observe(&sim, &sim.sample());
        }
        m.finish();
        m.problems().to_vec()
    }

    fn fig7() -> &'static str {
        BUILT_INS.iter().find(|(n, _)| *n == "fig7").unwrap().1
    }

    #[test]
    fn a_fault_reaction_is_a_problem_only_where_no_fault_is_scripted() {
        // A sensor lost by hand: the scenario expects a healthy device.
        let scenario = Scenario::from_toml_str(fig7(), "fig7.toml").expect("valid");
        let mut sim = Simulation::new(scenario);
        let mut m = RunMonitor::new();
        while sim.time_s() < 3.0 {
            if sim.time_s() >= 2.0 {
                sim.inject_sensor_fault(
                    2,
                    crate::run::simulation::SensorKind::Position,
                    crate::device::sensors::SensorFault::Dropout,
                );
            }
            sim.tick();
            m.observe(&sim, &sim.sample());
        }
        m.finish();
        let p = m.problems();
        assert!(
            p.iter()
                .any(|p| p.kind == ProblemKind::FaultReaction && (p.since_s - 2.0).abs() < 0.05),
            "{p:?}"
        );
        // The same fault scripted: the reaction is what the scenario asks for.
        let text = format!(
            "{}\n[[fault]]\nkind = \"position_dropout\"\nleg = 3\nstart_s = 2.0\n",
            fig7()
        );
        let p = run(&text, 3.0);
        assert!(
            !p.iter().any(|p| p.kind == ProblemKind::FaultReaction),
            "{p:?}"
        );
    }

    #[test]
    fn healthy_built_ins_raise_nothing() {
        for (name, text) in BUILT_INS {
            let problems = run(text, 30.0);
            assert!(problems.is_empty(), "{name}: {problems:?}");
        }
    }

    #[test]
    fn a_pushed_off_platform_sits_on_its_end_stops() {
        // 60 N against 0.1 N/mm along y: 600 mm, far beyond the stroke.
        let text = fig7().replacen(
            "press_force_n = [0.0, 0.0, -2.0]",
            "press_force_n = [0.0, 60.0, -2.0]",
            1,
        );
        let problems = run(&text, 10.0);
        assert!(
            problems.iter().any(|p| p.kind == ProblemKind::AtEndStop),
            "{problems:?}"
        );
    }

    #[test]
    fn absurd_plants_are_caught() {
        // Beyond the file's plausible ranges: set past them.
        let mut heavy = Scenario::from_toml_str(fig7(), "fig7.toml").expect("valid");
        heavy.plant.mass_kg = 1e308;
        let p = run_scenario(heavy, 5.0);
        assert!(!p.is_empty(), "1e308 kg rods: {p:?}");
        // Without fig7's ridge, so that nowhere along the sweep does the
        // field hold the 2 N press: with it (1 N/mm at y = 0) the platform
        // leaves the stops each time the sweep crosses the ridge, and the
        // legs' 2 s on a stop came or not by how they rattled there.
        let low_k = fig7()
            .replacen("z_n_per_mm = 0.5", "z_n_per_mm = 1e-9", 1)
            .replacen("amplitude_n_per_mm = 1.0", "amplitude_n_per_mm = 0.0", 1);
        let p = run(&low_k, 20.0);
        assert!(!p.is_empty(), "K_z = 1e-9 N/mm: {p:?}");
    }

    #[test]
    fn an_unstable_loop_is_caught() {
        // The case: 100 ms sampling with a 100 N/mm finger.
        let text = fig7()
            .replacen("sample_period_ms = 10.0", "sample_period_ms = 100.0", 1)
            .replacen(
                "coupling_stiffness_n_per_mm = 1.0",
                "coupling_stiffness_n_per_mm = 100.0",
                1,
            );
        let p = run(&text, 30.0);
        assert!(!p.is_empty(), "{p:?}");
        eprintln!("{p:?}");
    }
}
