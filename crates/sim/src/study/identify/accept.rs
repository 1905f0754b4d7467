//! Closed-loop acceptance: a fitted part that passed the held-out check is
//! used only where the display it gives is better, not merely its one-step
//! residual (issue 26: on fig8's matched plant the fit lowered both residuals
//! by 1-5 % and then displayed 31 % stiffness error against 2.3 %).
//!
//! Each candidate model (nominal; the fitted rod; the fitted valve; both,
//! among the parts the held-out check allowed) drives a *calibration run*:
//! the scenario's device and field under a motion that is not the scenario's
//! own (see [`calibration_scenario`]), scored with the reference force sensor
//! a lab calibrates against (the run's true fingertip force). A candidate
//! replaces the nominal model only if neither its stiffness error nor its
//! force-estimate error is worse; the best of those by the sum of both
//! errors relative to the nominal model's is used.

use crate::scenario::Scenario;
use crate::study::experiment;
use crate::world::operator::Motion;

use super::Identification;

/// Longest calibration run (s of simulated time).
const CALIBRATION_S: f64 = 30.0;
/// A candidate's error may exceed the nominal model's by this fraction and
/// still count as "not worse" (a run's numbers move this much with its seed).
const NOT_WORSE_FRACTION: f64 = 0.02;

/// The displayed result of one candidate on the calibration run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ClosedLoop {
    /// Realised stiffness RMS error (fraction).
    pub stiffness_rms_rel_error: f64,
    /// Force-estimate RMS error (N).
    pub force_rms_error_n: f64,
}

/// The closed-loop choice: each candidate's result and which parts are used.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Acceptance {
    /// (rod used, valve used, result), nominal first.
    pub candidates: Vec<(bool, bool, ClosedLoop)>,
    /// The fitted rod part is used.
    pub rod: bool,
    /// The fitted valve part is used.
    pub valve: bool,
}

/// The calibration run for `s`: its device, controller and field, its press,
/// another seed, a reciprocating drag at 0.7x the amplitude and half the
/// period (other motions as they are), at most [`CALIBRATION_S`] long, no
/// scripted faults.
pub fn calibration_scenario(s: &Scenario) -> Scenario {
    let mut c = s.clone();
    c.name = format!("{}-calibration", s.name);
    c.seed = s.seed.wrapping_add(0x5eed);
    c.faults.clear();
    c.duration_s = s.duration_s.min(CALIBRATION_S);
    c.settle_s = s.settle_s.min(c.duration_s / 3.0);
    if let Motion::Reciprocate {
        axis,
        amplitude_m,
        period_s,
    } = s.operator.motion
    {
        c.operator.motion = Motion::Reciprocate {
            axis,
            amplitude_m: 0.7 * amplitude_m,
            period_s: 0.5 * period_s,
        };
    }
    c
}

fn closed_loop(s: &Scenario) -> ClosedLoop {
    let run = experiment::run(s);
    let bad = !run.problems.is_empty();
    let or_inf = |x: f64| {
        if bad || !x.is_finite() {
            f64::INFINITY
        } else {
            x
        }
    };
    ClosedLoop {
        stiffness_rms_rel_error: or_inf(run.metrics.stiffness_rms_rel_error),
        force_rms_error_n: or_inf(run.metrics.force_rms_error_n),
    }
}

/// Runs the calibration with every candidate `ident`'s held-out check
/// allowed and records the choice in it (see [`Identification::rod_kept`]).
pub fn accept_closed_loop(scenario: &Scenario, ident: &mut Identification) -> Acceptance {
    ident.closed_loop = None;
    let (rod_ok, valve_ok) = (ident.rod_kept(), ident.valve_kept());
    let base = calibration_scenario(scenario);
    let mut candidates = Vec::new();
    for (rod, valve) in [(false, false), (true, false), (false, true), (true, true)] {
        if (rod && !rod_ok) || (valve && !valve_ok) {
            continue;
        }
        let mut s = base.clone();
        s.nominal = ident.model_with(&scenario.nominal, rod, valve);
        candidates.push((rod, valve, closed_loop(&s)));
    }
    let nominal = candidates[0].2;
    let not_worse = |x: f64, n: f64| x <= n * (1.0 + NOT_WORSE_FRACTION) || x <= n + 1e-12;
    let score = |c: &ClosedLoop| {
        let rel = |x: f64, n: f64| if n > 0.0 { x / n } else { x };
        rel(c.stiffness_rms_rel_error, nominal.stiffness_rms_rel_error)
            + rel(c.force_rms_error_n, nominal.force_rms_error_n)
    };
    let mut best = (false, false, score(&nominal));
    for (rod, valve, c) in candidates.iter().skip(1) {
        let ok = not_worse(c.stiffness_rms_rel_error, nominal.stiffness_rms_rel_error)
            && not_worse(c.force_rms_error_n, nominal.force_rms_error_n);
        if ok && score(c) < best.2 {
            best = (*rod, *valve, score(c));
        }
    }
    let acceptance = Acceptance {
        candidates,
        rod: best.0,
        valve: best.1,
    };
    ident.closed_loop = Some((acceptance.rod, acceptance.valve));
    acceptance
}

impl Acceptance {
    /// One line per candidate, and the choice.
    pub fn lines(&self) -> Vec<String> {
        let name = |rod: bool, valve: bool| match (rod, valve) {
            (false, false) => "nominal",
            (true, false) => "fitted rod",
            (false, true) => "fitted valve",
            (true, true) => "fitted rod and valve",
        };
        let num = |x: f64, k: f64, d: usize, u: &str| {
            if x.is_finite() {
                format!("{:.d$}{u}", x * k)
            } else {
                "not valid".into()
            }
        };
        let mut out: Vec<String> = self
            .candidates
            .iter()
            .map(|(r, v, c)| {
                format!(
                    "closed-loop calibration, {}: stiffness {}, force estimate {}",
                    name(*r, *v),
                    num(c.stiffness_rms_rel_error, 100.0, 2, " %"),
                    num(c.force_rms_error_n, 1.0, 4, " N")
                )
            })
            .collect();
        out.push(format!(
            "closed-loop choice: {} model used",
            name(self.rod, self.valve)
        ));
        out
    }
}
