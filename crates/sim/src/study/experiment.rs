//! Running a scenario to its end and measuring it (the paper's Fig. 7 / Fig. 8).

use nalgebra::{Matrix6, Vector3};

use crate::device::kinematics::Hand;
use crate::run::monitor::{Problem, RunMonitor};
use crate::run::simulation::{Sample, Simulation};
use crate::scenario::Scenario;
use crate::world::field::StiffnessField;

/// Summary numbers of one run, over the samples after the settling time.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// RMS of `(k_realized_true - k_model) / k_model` where defined.
    pub stiffness_rms_rel_error: f64,
    /// RMS of the same with the estimated force.
    pub stiffness_est_rms_rel_error: f64,
    /// RMS of `|f_est - f_true|` over the three force components (N).
    pub force_rms_error_n: f64,
    /// RMS of the wrench error on the displayed axis: the force along x, y,
    /// z (N) or the torque about phi, theta, psi (N m).
    pub force_axis_rms_error_n: f64,
    /// RMS of `|tau_est - tau_true|` over the three torque components (N m).
    pub torque_rms_error_n_m: f64,
    /// The realised compliance against the model's: RMS over the samples of
    /// `|d| / |K(h)^-1 w| - 1` for the translational displacement `d` from
    /// `h_0` and the translational part of `K(h)^-1 w` (true wrench `w`),
    /// where the model's displacement is at least the scenario's
    /// `min_displacement_mm`. NaN when no sample qualifies.
    pub compliance_magnitude_rms_rel_error: f64,
    /// RMS angle (deg) between `d` and the translational part of
    /// `K(h)^-1 w`, over the same samples: off the force's own direction
    /// when K is coupled, so a display that ignores the coupling shows here.
    pub compliance_direction_rms_deg: f64,
    /// Like [`Self::compliance_magnitude_rms_rel_error`] for the rotation and
    /// the rotational part of `K(h)^-1 w`, where that is at least
    /// [`MIN_ROTATION_RAD`].
    pub rotation_magnitude_rms_rel_error: f64,
    /// RMS angle (deg) between the rotation and its model.
    pub rotation_direction_rms_deg: f64,
    /// Samples the translational compliance figures are over.
    pub compliance_samples: usize,
    /// Samples the rotational compliance figures are over.
    pub rotation_samples: usize,
    /// Lowest model stiffness visited (N/mm).
    pub k_model_min: f64,
    /// Highest model stiffness visited (N/mm).
    pub k_model_max: f64,
    /// Fraction of samples where the realised stiffness is defined.
    pub defined_fraction: f64,
    /// Number of samples measured.
    pub samples: usize,
    /// Per hand axis (x, y, z, phi, theta, psi): RMS of the pose error
    /// `h - K(h)^-1 w` (m, rad, true wrench `w`), over the samples before
    /// the first detected fault (its reaction holds the platform rigid).
    pub axis_error_rms_si: [f64; 6],
    /// Per hand axis: the largest `|h - K(h)^-1 w|` (m, rad).
    pub axis_error_peak_si: [f64; 6],
    /// Per hand axis: RMS of the model's `K(h)^-1 w` itself (m, rad), what
    /// the error is relative to.
    pub axis_model_rms_si: [f64; 6],
}

/// One JND of stiffness: a displayed axis whose RMS pose error exceeds this
/// fraction of its model displacement is not rendered.
pub const AXIS_RENDERED_FRACTION: f64 = 0.15;

impl Metrics {
    /// The axes the run displays (the model's RMS displacement at least the
    /// scenario's `min_displacement_mm`, or [`MIN_ROTATION_RAD`]) with their
    /// RMS pose error relative to it: `(axis index, relative error)`.
    pub fn displayed_axes(&self, min_displacement_m: f64) -> Vec<(usize, f64)> {
        (0..6)
            .filter(|&a| {
                let min = if a < 3 {
                    min_displacement_m
                } else {
                    MIN_ROTATION_RAD
                };
                self.axis_model_rms_si[a].is_finite() && self.axis_model_rms_si[a] >= min
            })
            .map(|a| (a, self.axis_error_rms_si[a] / self.axis_model_rms_si[a]))
            .collect()
    }

    /// The displayed axes whose relative RMS error misses
    /// [`AXIS_RENDERED_FRACTION`] (or is not finite).
    pub fn axes_not_rendered(&self, min_displacement_m: f64) -> Vec<(usize, f64)> {
        self.displayed_axes(min_displacement_m)
            .into_iter()
            .filter(|(_, e)| !(e.is_finite() && *e <= AXIS_RENDERED_FRACTION))
            .collect()
    }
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
    /// What makes the run invalid ([`crate::run::monitor`]); empty for a valid run.
    pub problems: Vec<Problem>,
}

/// Smallest model rotation (rad, 0.06 deg) the rotational compliance
/// figures are taken over: below it the 12-bit position sensors' step (about
/// 0.012 mm on a 30 mm lever, 4e-4 rad) dominates the angle.
pub const MIN_ROTATION_RAD: f64 = 1e-3;

/// The model's displacement `K(h)^-1 w` at pose `h` under wrench `w`
/// (m, rad): what a perfect display of `field` would settle to.
pub fn model_displacement(field: &StiffnessField, h: &Hand, w: &Hand) -> Hand {
    let k: Matrix6<f64> = field.matrix_at(h);
    crate::control::controller::compliance_solve(&k, w)
}

/// Relative magnitude error and angle (deg) of `actual` against `model`.
fn magnitude_and_angle(actual: &Vector3<f64>, model: &Vector3<f64>) -> (f64, f64) {
    let (a, m) = (actual.norm(), model.norm());
    let cos = if a > 0.0 {
        (actual.dot(model) / (a * m)).clamp(-1.0, 1.0)
    } else {
        1.0
    };
    (a / m - 1.0, cos.acos().to_degrees())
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
    field: StiffnessField,
    min_displacement_m: f64,
    e_true: (f64, usize),
    e_est: (f64, usize),
    force: f64,
    force_axis: f64,
    torque: f64,
    /// Sums of squared magnitude errors and angles, and their count:
    /// translation, rotation.
    compliance: [(f64, f64, usize); 2],
    k_min: f64,
    k_max: f64,
    kept: usize,
    /// Per axis: sum of squared pose errors, the peak, sum of squared model
    /// displacements.
    axis_error: [(f64, f64, f64); 6],
    /// Samples the per-axis errors are over (none after a detected fault).
    axis_kept: usize,
    /// A fault was detected at or before the last sample pushed.
    faulted: bool,
}

impl MetricsAcc {
    /// An empty accumulator for `scenario`.
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            settle_s: scenario.settle_s,
            axis: scenario.displayed_axis.index(),
            field: scenario.field.clone(),
            min_displacement_m: scenario.min_displacement_m,
            e_true: (0.0, 0),
            e_est: (0.0, 0),
            force: 0.0,
            force_axis: 0.0,
            torque: 0.0,
            compliance: [(0.0, 0.0, 0); 2],
            k_min: f64::INFINITY,
            k_max: f64::NEG_INFINITY,
            kept: 0,
            axis_error: [(0.0, 0.0, 0.0); 6],
            axis_kept: 0,
            faulted: false,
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
        let a = s.wrench_est()[self.axis] - s.wrench_true()[self.axis];
        self.force_axis += a * a;
        let t: f64 = (0..3)
            .map(|k| (s.torque_est_n_m[k] - s.torque_true_n_m[k]).powi(2))
            .sum();
        self.torque += t;
        // The displacement from h_0 (the controller's home, the standard
        // posture) against the model's K(h)^-1 w.
        let h = Hand::from(s.pose);
        let model = model_displacement(&self.field, &h, &Hand::from(s.wrench_true()));
        // Once the controller reacts to a fault it holds the pose and
        // ramps to rigid on purpose: K no longer applies, and after the
        // reaction clears the fingertip's spring, stretched meanwhile, asks
        // for displacements beyond the stroke. The per-axis errors stop at
        // the first detected fault.
        self.faulted |= s.fault_detected.is_some();
        let axes = if self.faulted {
            &mut []
        } else {
            &mut self.axis_error[..]
        };
        self.axis_kept += usize::from(!self.faulted);
        for (a, acc) in axes.iter_mut().enumerate() {
            let e = h[a] - model[a];
            acc.0 += e * e;
            acc.1 = acc.1.max(if e.is_finite() {
                e.abs()
            } else {
                f64::INFINITY
            });
            acc.2 += model[a] * model[a];
        }
        let halves = [(0, self.min_displacement_m), (3, MIN_ROTATION_RAD)];
        for (acc, (first, min)) in self.compliance.iter_mut().zip(halves) {
            let m = model.fixed_rows::<3>(first).into_owned();
            let d = h.fixed_rows::<3>(first).into_owned();
            if m.norm() >= min && m.norm().is_finite() && d.norm().is_finite() {
                let (e, deg) = magnitude_and_angle(&d, &m);
                acc.0 += e * e;
                acc.1 += deg * deg;
                acc.2 += 1;
            }
        }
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
            torque_rms_error_n_m: rms((self.torque, self.kept)),
            compliance_magnitude_rms_rel_error: rms((self.compliance[0].0, self.compliance[0].2)),
            compliance_direction_rms_deg: rms((self.compliance[0].1, self.compliance[0].2)),
            rotation_magnitude_rms_rel_error: rms((self.compliance[1].0, self.compliance[1].2)),
            rotation_direction_rms_deg: rms((self.compliance[1].1, self.compliance[1].2)),
            compliance_samples: self.compliance[0].2,
            rotation_samples: self.compliance[1].2,
            k_model_min: self.k_min,
            k_model_max: self.k_max,
            defined_fraction: if self.kept == 0 {
                0.0
            } else {
                self.e_true.1 as f64 / self.kept as f64
            },
            samples: self.kept,
            axis_error_rms_si: self.axis_error.map(|a| rms((a.0, self.axis_kept))),
            axis_error_peak_si: self
                .axis_error
                .map(|a| if self.axis_kept == 0 { f64::NAN } else { a.1 }),
            axis_model_rms_si: self.axis_error.map(|a| rms((a.2, self.axis_kept))),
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
