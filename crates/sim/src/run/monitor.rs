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
    use crate::device::kinematics::Hand;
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

    /// A monitor fed `sim` at each of `times_s`, `set` overwriting the
    /// truth first (no tick: the states are made by hand).
    fn feed(
        sim: &mut Simulation,
        m: &mut RunMonitor,
        times_s: impl Iterator<Item = f64>,
        mut set: impl FnMut(f64, crate::run::simulation::TruthForTest<'_>),
    ) {
        for t in times_s {
            sim.overwrite_truth_for_test(t, |truth| set(t, truth));
            let sample = sim.sample();
            m.observe(sim, &sample);
        }
    }

    fn ticks(from_s: f64, to_s: f64) -> impl Iterator<Item = f64> {
        let n = ((to_s - from_s) / 0.01).round() as usize;
        (0..n).map(move |k| from_s + 0.01 * k as f64)
    }

    fn fig7_sim() -> Simulation {
        Simulation::new(Scenario::from_toml_str(fig7(), "fig7.toml").expect("valid"))
    }

    #[test]
    fn each_problem_is_described_and_shown_with_its_start() {
        let all = [
            (
                ProblemKind::NonFinite,
                "diverged: the state became non-finite",
            ),
            (ProblemKind::AtEndStop, "a leg sat on its end stop"),
            (
                ProblemKind::PressureAtLimit,
                "a chamber pressure sat at its limit",
            ),
            (ProblemKind::KinematicsFailed, "forward kinematics failed"),
            (ProblemKind::Oscillating, "the platform oscillates"),
            (
                ProblemKind::Frozen,
                "the platform never moved although pressed or dragged",
            ),
            (
                ProblemKind::FaultReaction,
                "the controller detected a fault and reacted, with no fault scripted",
            ),
        ];
        for (kind, text) in all {
            assert_eq!(kind.describe(), text);
            let p = Problem {
                kind,
                since_s: 1.236,
            };
            assert_eq!(p.to_string(), format!("{text} (from t = 1.24 s)"));
        }
    }

    #[test]
    fn any_non_finite_value_is_a_problem_at_once() {
        for which in 0..5 {
            let mut sim = fig7_sim();
            let mut m = RunMonitor::new();
            assert!(m.is_valid());
            feed(&mut sim, &mut m, ticks(0.0, 0.05), |_, _| {});
            assert!(m.is_valid(), "{:?}", m.problems());
            sim.overwrite_truth_for_test(0.05, |t| match which {
                0 => t.pose[1] = f64::NAN,
                1 => t.velocity[2] = f64::INFINITY,
                2 => t.cylinders[3].p1_pa = f64::NAN,
                3 => t.cylinders[4].p2_pa = f64::NAN,
                _ => {}
            });
            let mut sample = sim.sample();
            if which == 4 {
                sample.force_est_n[1] = f64::NAN;
            }
            m.observe(&sim, &sample);
            // Nothing else is judged on a non-finite state.
            sim.controller.flags.fk_failed = true;
            m.observe(&sim, &sample);
            assert_eq!(
                m.problems(),
                &[Problem {
                    kind: ProblemKind::NonFinite,
                    since_s: 0.05
                }],
                "case {which}"
            );
            assert!(!m.is_valid());
        }
    }

    #[test]
    fn failed_kinematics_is_a_problem() {
        let mut sim = fig7_sim();
        let mut m = RunMonitor::new();
        feed(&mut sim, &mut m, ticks(0.0, 0.1), |_, _| {});
        sim.controller.flags.fk_failed = true;
        feed(&mut sim, &mut m, ticks(0.1, 0.3), |_, _| {});
        assert_eq!(
            m.problems(),
            &[Problem {
                kind: ProblemKind::KinematicsFailed,
                since_s: 0.1
            }]
        );
    }

    #[test]
    fn a_limit_counts_after_sitting_there_for_stuck_s() {
        for pressure in [false, true] {
            let kind = if pressure {
                ProblemKind::PressureAtLimit
            } else {
                ProblemKind::AtEndStop
            };
            let mut sim = fig7_sim();
            let (p_lo, _) = sim.plant.pressure_bounds();
            let at = move |on: bool, t: crate::run::simulation::TruthForTest<'_>| {
                if pressure {
                    t.cylinders[2].p1_pa = if on { p_lo } else { 0.0 };
                } else {
                    t.end_stop[2] = on;
                }
            };
            let mut m = RunMonitor::new();
            // At the limit from 1 s to 2.99 s, off, then again from 4 s on.
            feed(&mut sim, &mut m, ticks(0.0, 1.0), |_, t| at(false, t));
            feed(&mut sim, &mut m, ticks(1.0, 2.99), |_, t| at(true, t));
            feed(&mut sim, &mut m, ticks(2.99, 4.0), |_, t| at(false, t));
            assert!(
                m.is_valid(),
                "{kind:?} 1.99 s is not stuck: {:?}",
                m.problems()
            );
            feed(&mut sim, &mut m, ticks(4.0, 5.99), |_, t| at(true, t));
            assert!(m.is_valid(), "{kind:?}: {:?}", m.problems());
            feed(&mut sim, &mut m, ticks(5.99, 6.5), |_, t| at(true, t));
            assert_eq!(m.problems().len(), 1, "{:?}", m.problems());
            assert_eq!(m.problems()[0].kind, kind);
            assert!((m.problems()[0].since_s - 4.0).abs() < 1e-9);
        }
    }

    #[test]
    fn a_fast_hand_over_the_window_oscillates() {
        let speed = |v: f64| {
            move |_: f64, t: crate::run::simulation::TruthForTest<'_>| {
                // A unit direction with all three components.
                *t.velocity = Hand::new(0.48 * v, 0.6 * v, 0.64 * v, 0.0, 0.0, 0.0);
            }
        };
        let mut sim = fig7_sim();
        let mut m = RunMonitor::new();
        // Just under the RMS limit for two windows (the running sum must
        // forget what left the window), then just over it.
        let under = 0.99 * OSCILLATION_RMS_M_PER_S;
        feed(&mut sim, &mut m, ticks(0.0, 10.0), speed(under));
        feed(&mut sim, &mut m, ticks(10.0, 11.0), speed(0.5 * under));
        assert!(m.is_valid(), "{:?}", m.problems());
        // A rotation is no oscillation of the hand's position.
        feed(&mut sim, &mut m, ticks(11.0, 17.0), |_, t| {
            *t.velocity = Hand::new(0.0, 0.0, 0.0, 1.0, 1.0, 1.0)
        });
        assert!(m.is_valid(), "{:?}", m.problems());
        // At 2.02 times the limit the window's RMS passes it once 123 of its
        // 500 samples are fast (500 / 2.02^2 = 122.5).
        let over = 2.02 * OSCILLATION_RMS_M_PER_S;
        feed(&mut sim, &mut m, ticks(17.0, 18.22), speed(over));
        assert!(m.is_valid(), "122 fast samples: {:?}", m.problems());
        feed(&mut sim, &mut m, ticks(18.22, 18.3), speed(over));
        let p = m.problems();
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].kind, ProblemKind::Oscillating);
        assert!((p[0].since_s - (18.22 - WINDOW_S)).abs() < 1e-9, "{p:?}");
    }

    #[test]
    fn a_driven_platform_that_never_moves_is_frozen() {
        // (translation, rotation) extents over the run.
        for (dx_m, dr_rad, frozen) in [
            (0.5 * FROZEN_M, 0.5 * FROZEN_RAD, true),
            (2.0 * FROZEN_M, 0.0, false),
            (0.0, 2.0 * FROZEN_RAD, false),
        ] {
            let mut sim = fig7_sim();
            let mut m = RunMonitor::new();
            feed(&mut sim, &mut m, ticks(0.5, 1.5), |t, truth| {
                let s = ((t - 0.5) * 3.0).sin();
                *truth.pose = Hand::new(0.001 + dx_m * s, -0.002, 0.0, dr_rad * s, 0.1, 0.0);
                *truth.velocity = Hand::zeros();
            });
            m.finish();
            let expected: &[Problem] = if frozen {
                &[Problem {
                    kind: ProblemKind::Frozen,
                    since_s: 0.5,
                }]
            } else {
                &[]
            };
            assert_eq!(m.problems(), expected, "{dx_m} m, {dr_rad} rad");
        }
        // Not driven (no press, no twist, no motion): never frozen.
        let mut s = Scenario::from_toml_str(fig7(), "fig7.toml").expect("valid");
        s.operator = crate::world::operator::OperatorParams::default();
        let mut sim = Simulation::new(s);
        let mut m = RunMonitor::new();
        feed(&mut sim, &mut m, ticks(0.0, 1.0), |_, _| {});
        m.finish();
        assert!(m.is_valid(), "{:?}", m.problems());
    }

    #[test]
    fn problems_are_reported_once_in_the_order_they_began() {
        let mut sim = fig7_sim();
        let mut m = RunMonitor::new();
        // Fast from 0 s (found at 4.99 s), on an end stop from 1 s
        // (found at 3 s), kinematics failing from 2 s.
        feed(&mut sim, &mut m, ticks(0.0, 2.0), |t, truth| {
            *truth.velocity = Hand::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
            truth.pose[0] = t * 1e-3;
            truth.end_stop[0] = t >= 1.0;
        });
        sim.controller.flags.fk_failed = true;
        feed(&mut sim, &mut m, ticks(2.0, 6.0), |t, truth| {
            *truth.velocity = Hand::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
            truth.pose[0] = t * 1e-3;
            truth.end_stop[0] = true;
        });
        let kinds = |m: &RunMonitor| m.problems().iter().map(|p| p.kind).collect::<Vec<_>>();
        assert_eq!(
            kinds(&m),
            [
                ProblemKind::KinematicsFailed,
                ProblemKind::AtEndStop,
                ProblemKind::Oscillating
            ]
        );
        m.finish();
        assert_eq!(
            kinds(&m),
            [
                ProblemKind::Oscillating,
                ProblemKind::AtEndStop,
                ProblemKind::KinematicsFailed
            ]
        );
        let since: Vec<f64> = m.problems().iter().map(|p| p.since_s).collect();
        // The oscillation is dated a window before the tick that filled it
        // (the 500th, at 4.99 s).
        assert!((since[0] - (4.99 - WINDOW_S)).abs() < 1e-9, "{since:?}");
        assert!((since[1] - 1.0).abs() < 1e-9, "{since:?}");
        assert!((since[2] - 2.0).abs() < 1e-9, "{since:?}");
    }

    /// The frozen check's edges: extents of exactly [`FROZEN_M`] or
    /// [`FROZEN_RAD`] are movement; a press, twist or motion counts as
    /// driving only beyond its threshold, and any one of them alone does.
    #[test]
    fn frozen_needs_a_drive_and_less_than_the_extents() {
        use crate::world::operator::{Motion, OperatorParams};
        let frozen = |op: Option<OperatorParams>, dx_m: f64, dr_rad: f64| {
            let mut s = Scenario::from_toml_str(fig7(), "fig7.toml").expect("valid");
            if let Some(op) = op {
                s.operator = op;
            }
            let mut sim = Simulation::new(s);
            let mut m = RunMonitor::new();
            feed(&mut sim, &mut m, ticks(0.0, 0.2), |t, truth| {
                let far = (t * 100.0).round() as i64 % 2 == 1;
                let k = if far { 1.0 } else { 0.0 };
                *truth.pose = Hand::new(k * dx_m, 0.0, 0.0, 0.0, k * dr_rad, 0.0);
            });
            m.finish();
            m.problems().iter().any(|p| p.kind == ProblemKind::Frozen)
        };
        // fig7 presses: exactly the extents is movement, just under is not.
        assert!(!frozen(None, FROZEN_M, 0.0));
        assert!(!frozen(None, 0.0, FROZEN_RAD));
        assert!(frozen(None, 0.99 * FROZEN_M, 0.99 * FROZEN_RAD));
        let op = |f_n: f64, tau_n_m: f64, motion: Motion| OperatorParams {
            press_force_n: nalgebra::Vector3::new(0.0, 0.0, f_n),
            press_torque_n_m: nalgebra::Vector3::new(tau_n_m, 0.0, 0.0),
            motion,
            ..OperatorParams::default()
        };
        let reciprocate = |amplitude_m: f64| Motion::Reciprocate {
            axis: crate::world::field::Axis::X,
            amplitude_m,
            period_s: 2.0,
        };
        for (what, params, driven) in [
            ("press at 1e-3 N", op(1e-3, 0.0, Motion::Hold), false),
            ("press at 2e-3 N", op(2e-3, 0.0, Motion::Hold), true),
            ("twist at 1e-4 N m", op(0.0, 1e-4, Motion::Hold), false),
            ("twist at 2e-4 N m", op(0.0, 2e-4, Motion::Hold), true),
            ("motion of 0 m", op(0.0, 0.0, reciprocate(0.0)), false),
            ("motion of 1 mm", op(0.0, 0.0, reciprocate(1e-3)), true),
        ] {
            assert_eq!(frozen(Some(params), 0.0, 0.0), driven, "{what}");
        }
    }
}
