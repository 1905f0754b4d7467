//! Detection latencies on any scenario: each scripted fault kind injected
//! once, on a fixed leg, into an otherwise healthy run, and the time until
//! the detector names it (`family --faults`, docs/PLANT.md).

use crate::control::detect::stated_latency_s;
use crate::control::fault::Reaction;
use crate::run::simulation::Simulation;
use crate::scenario::Scenario;
use crate::world::fault_script::{FaultKind, ScriptedFault};

/// Each kind and the leg it is injected on (0-based; ignored by the supply).
pub const INJECTED: [(FaultKind, usize); 8] = [
    (FaultKind::PositionDropout, 2),
    (FaultKind::PressureDropout, 0),
    (FaultKind::PositionStuck, 4),
    (FaultKind::PressureStuck, 3),
    (FaultKind::PositionNoise, 1),
    (FaultKind::PressureNoise, 5),
    (FaultKind::SupplyDrop, 0),
    (FaultKind::ValveSaturation, 1),
];

/// What one injection gave.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// The kind injected.
    pub kind: FaultKind,
    /// Time from the fault's start to the expected code (s); `None`: not
    /// named within the window.
    pub latency_s: Option<f64>,
    /// A fault other than the expected one reported first, with its time
    /// from the fault's start (s); before the start it is a false alarm.
    pub wrong_first: Option<(f64, String)>,
}

/// The code the detector should report for `kind` on `leg`.
pub fn expected_code(kind: FaultKind, leg: usize) -> String {
    match kind {
        FaultKind::SupplyDrop => kind.name().to_string(),
        k => format!("{}:{}", k.name(), leg + 1),
    }
}

/// Injects `kind` on `leg` at `start_s` (default magnitude) and runs until
/// the expected code is reported or `window_s` after the start.
pub fn detect(
    scenario: &Scenario,
    kind: FaultKind,
    leg: usize,
    start_s: f64,
    window_s: f64,
) -> Detection {
    let mut s = scenario.clone();
    s.fault_detection = true;
    s.faults = vec![ScriptedFault {
        kind,
        leg,
        start_s,
        end_s: None,
        magnitude_si: kind.default_magnitude_si(),
    }];
    let want = expected_code(kind, leg);
    let mut sim = Simulation::new(s);
    let end = (start_s + window_s).min(scenario.duration_s);
    let mut out = Detection {
        kind,
        latency_s: None,
        wrong_first: None,
    };
    while sim.time_s() < end - 1e-9 {
        sim.tick();
        let t = sim.time_s() - start_s;
        let faults = sim.faults();
        if faults.iter().any(|f| f.code() == want) && t >= 0.0 {
            out.latency_s = Some(t);
            return out;
        }
        if out.wrong_first.is_none()
            && let Some(f) = faults.iter().find(|f| f.reaction() != Reaction::None)
        {
            out.wrong_first = Some((t, f.code()));
        }
    }
    out
}

/// Every kind of [`INJECTED`] on `scenario`.
pub fn detect_all(scenario: &Scenario, start_s: f64, window_s: f64) -> Vec<Detection> {
    INJECTED
        .iter()
        .map(|&(kind, leg)| detect(scenario, kind, leg, start_s, window_s))
        .collect()
}

/// The detector's stated latency for `kind` (s).
pub fn stated(kind: FaultKind) -> f64 {
    stated_latency_s(kind)
}
