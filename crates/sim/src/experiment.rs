//! Running a scenario to its end and measuring it (the paper's Fig. 7 / Fig. 8).

use crate::monitor::{Problem, RunMonitor};
use crate::scenario::Scenario;
use crate::simulation::{Sample, Simulation};

/// Summary numbers of one run, over the samples after the settling time.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// RMS of `(k_realized_true - k_model) / k_model` where defined.
    pub stiffness_rms_rel_error: f64,
    /// RMS of the same with the estimated force.
    pub stiffness_est_rms_rel_error: f64,
    /// RMS of `|f_est - f_true|` over the three force components (N).
    pub force_rms_error_n: f64,
    /// RMS of the force error along the displayed axis (N).
    pub force_axis_rms_error_n: f64,
    /// Lowest model stiffness visited (N/mm).
    pub k_model_min: f64,
    /// Highest model stiffness visited (N/mm).
    pub k_model_max: f64,
    /// Fraction of samples where the realised stiffness is defined.
    pub defined_fraction: f64,
    /// Number of samples measured.
    pub samples: usize,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Run {
    /// The scenario.
    pub scenario: Scenario,
    /// One sample per control tick, the first at t = 0.
    pub samples: Vec<Sample>,
    /// Summary numbers.
    pub metrics: Metrics,
    /// What makes the run invalid ([`crate::monitor`]); empty for a valid run.
    pub problems: Vec<Problem>,
}

/// Runs `scenario` for its whole duration, one sample per tick.
pub fn run(scenario: &Scenario) -> Run {
    let mut sim = Simulation::new(scenario.clone());
    let ticks = (scenario.duration_s / sim.sample_period_s()).round() as usize;
    let mut samples = Vec::with_capacity(ticks + 1);
    samples.push(sim.sample());
    let mut monitor = RunMonitor::new();
    for _ in 0..ticks {
        sim.tick();
        monitor.observe(&sim);
        samples.push(sim.sample());
    }
    monitor.finish();
    let metrics = measure(scenario, &samples);
    Run {
        scenario: scenario.clone(),
        samples,
        metrics,
        problems: monitor.problems().to_vec(),
    }
}

/// Computes [`Metrics`] over the samples after the settling time.
pub fn measure(scenario: &Scenario, samples: &[Sample]) -> Metrics {
    let axis = scenario.displayed_axis.index().min(2);
    let kept: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.t_s >= scenario.settle_s)
        .collect();
    let rms = |v: &[f64]| {
        if v.is_empty() {
            f64::NAN
        } else {
            (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
        }
    };
    let rel = |pick: fn(&Sample) -> f64| -> Vec<f64> {
        kept.iter()
            .filter_map(|s| {
                let k = pick(s);
                k.is_finite()
                    .then(|| (k - s.k_model_n_per_mm) / s.k_model_n_per_mm)
            })
            .collect()
    };
    let e_true = rel(|s| s.k_realized_true_n_per_mm);
    let e_est = rel(|s| s.k_realized_est_n_per_mm);
    let force: Vec<f64> = kept
        .iter()
        .map(|s| {
            let d: f64 = (0..3)
                .map(|k| (s.force_est_n[k] - s.force_true_n[k]).powi(2))
                .sum();
            d.sqrt()
        })
        .collect();
    let force_axis: Vec<f64> = kept
        .iter()
        .map(|s| s.force_est_n[axis] - s.force_true_n[axis])
        .collect();
    let k_min = kept
        .iter()
        .map(|s| s.k_model_n_per_mm)
        .fold(f64::INFINITY, f64::min);
    let k_max = kept
        .iter()
        .map(|s| s.k_model_n_per_mm)
        .fold(f64::NEG_INFINITY, f64::max);
    Metrics {
        stiffness_rms_rel_error: rms(&e_true),
        stiffness_est_rms_rel_error: rms(&e_est),
        force_rms_error_n: rms(&force),
        force_axis_rms_error_n: rms(&force_axis),
        k_model_min: k_min,
        k_model_max: k_max,
        defined_fraction: if kept.is_empty() {
            0.0
        } else {
            e_true.len() as f64 / kept.len() as f64
        },
        samples: kept.len(),
    }
}
