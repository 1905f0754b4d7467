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

/// At most this many samples are kept for a run's figure; longer runs keep
/// every k-th (fig7's 100 s, 10 001 samples, keeps all).
pub const MAX_PLOT_SAMPLES: usize = 20_001;

/// A run whose samples went to a sink instead of memory.
#[derive(Debug, Clone)]
pub struct Streamed {
    /// Summary numbers.
    pub metrics: Metrics,
    /// What makes the run invalid; empty for a valid run.
    pub problems: Vec<Problem>,
    /// Every k-th sample (at most [`MAX_PLOT_SAMPLES`]) for a figure, as a
    /// [`Run`] (its `metrics` and `problems` are the whole run's).
    pub plot: Run,
}

/// Runs `scenario` for its whole duration and hands each sample (one per
/// tick, the first at t = 0) to `each`, stopping at its first error. Memory
/// stays flat however long the run.
pub fn run_streaming<E>(
    scenario: &Scenario,
    mut each: impl FnMut(&Sample) -> Result<(), E>,
) -> Result<Streamed, E> {
    let mut sim = Simulation::new(scenario.clone());
    let ticks = (scenario.duration_s / sim.sample_period_s()).round() as usize;
    let stride = (ticks + 1).div_ceil(MAX_PLOT_SAMPLES).max(1);
    let mut plot = Vec::with_capacity((ticks + 1).min(MAX_PLOT_SAMPLES));
    let mut acc = MetricsAcc::new(scenario);
    let mut monitor = RunMonitor::new();
    let mut take = |k: usize, s: Sample| -> Result<(), E> {
        each(&s)?;
        acc.push(&s);
        if k.is_multiple_of(stride) {
            plot.push(s);
        }
        Ok(())
    };
    take(0, sim.sample())?;
    for k in 1..=ticks {
        sim.tick();
        let sample = sim.sample();
        monitor.observe(&sim, &sample);
        take(k, sample)?;
    }
    monitor.finish();
    let metrics = acc.finish();
    let problems = monitor.problems().to_vec();
    Ok(Streamed {
        metrics,
        problems: problems.clone(),
        plot: Run {
            scenario: scenario.clone(),
            samples: plot,
            metrics,
            problems,
        },
    })
}

/// Runs `scenario` for its whole duration, one sample per tick, all kept.
pub fn run(scenario: &Scenario) -> Run {
    let mut samples = Vec::new();
    let streamed = run_streaming(scenario, |s| {
        samples.push(*s);
        Ok::<(), std::convert::Infallible>(())
    });
    let Ok(streamed) = streamed;
    Run {
        scenario: scenario.clone(),
        samples,
        metrics: streamed.metrics,
        problems: streamed.problems,
    }
}

/// [`Metrics`] accumulated one sample at a time, in the order
/// [`measure`] sums them (so both give the same bits).
#[derive(Debug, Clone)]
pub struct MetricsAcc {
    settle_s: f64,
    axis: usize,
    e_true: (f64, usize),
    e_est: (f64, usize),
    force: f64,
    force_axis: f64,
    k_min: f64,
    k_max: f64,
    kept: usize,
}

impl MetricsAcc {
    /// An empty accumulator for `scenario`.
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            settle_s: scenario.settle_s,
            axis: scenario.displayed_axis.index().min(2),
            e_true: (0.0, 0),
            e_est: (0.0, 0),
            force: 0.0,
            force_axis: 0.0,
            k_min: f64::INFINITY,
            k_max: f64::NEG_INFINITY,
            kept: 0,
        }
    }

    /// Adds one sample (ignored before the settling time).
    pub fn push(&mut self, s: &Sample) {
        if s.t_s < self.settle_s {
            return;
        }
        self.kept += 1;
        let rel = |k: f64| (k - s.k_model_n_per_mm) / s.k_model_n_per_mm;
        if s.k_realized_true_n_per_mm.is_finite() {
            let e = rel(s.k_realized_true_n_per_mm);
            self.e_true.0 += e * e;
            self.e_true.1 += 1;
        }
        if s.k_realized_est_n_per_mm.is_finite() {
            let e = rel(s.k_realized_est_n_per_mm);
            self.e_est.0 += e * e;
            self.e_est.1 += 1;
        }
        let d: f64 = (0..3)
            .map(|k| (s.force_est_n[k] - s.force_true_n[k]).powi(2))
            .sum();
        let d = d.sqrt();
        self.force += d * d;
        let a = s.force_est_n[self.axis] - s.force_true_n[self.axis];
        self.force_axis += a * a;
        self.k_min = self.k_min.min(s.k_model_n_per_mm);
        self.k_max = self.k_max.max(s.k_model_n_per_mm);
    }

    /// The metrics of everything pushed.
    pub fn finish(&self) -> Metrics {
        let rms = |(sum, n): (f64, usize)| {
            if n == 0 {
                f64::NAN
            } else {
                (sum / n as f64).sqrt()
            }
        };
        Metrics {
            stiffness_rms_rel_error: rms(self.e_true),
            stiffness_est_rms_rel_error: rms(self.e_est),
            force_rms_error_n: rms((self.force, self.kept)),
            force_axis_rms_error_n: rms((self.force_axis, self.kept)),
            k_model_min: self.k_min,
            k_model_max: self.k_max,
            defined_fraction: if self.kept == 0 {
                0.0
            } else {
                self.e_true.1 as f64 / self.kept as f64
            },
            samples: self.kept,
        }
    }
}

/// Computes [`Metrics`] over the samples after the settling time.
pub fn measure(scenario: &Scenario, samples: &[Sample]) -> Metrics {
    let mut acc = MetricsAcc::new(scenario);
    for s in samples {
        acc.push(s);
    }
    acc.finish()
}
