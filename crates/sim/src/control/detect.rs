//! Fault detection from what a real controller sees: the quantised readings,
//! its own valve commands and the nominal model. Nothing here can read the
//! plant's state or the injection flags: [`FaultDetector::update`] takes a
//! [`Measurement`] and the previous command, and nothing else.
//!
//! Two model redundancies do the work, both exact for the nominal model of
//! Eq. (3): each chamber obeys `T_p p' = -p +/- k_p s u -/+ k_v l'` (s the
//! measured supply fraction), so
//! - the chamber sum `p1 + p2` decays to zero whatever the valve does: a
//!   pressure channel that disagrees with its partner is stuck or noisy;
//! - the half difference `d = (p1 - p2) / 2` gives the rod velocity,
//!   `l' = ((1-a) k_p s u + a d[k-1] - d[k]) / ((1-a) k_v)` with
//!   `a = exp(-T_s/T_p)`: a rod position that does not move as the pressures
//!   say is stuck, and a leg whose pressures lag their command has a valve
//!   that does not deliver it. The true valve differs from the nominal one,
//!   so each leg learns its velocity scale and gain ratio
//!   (`VelocityModel`), and a reading is judged against everything the
//!   pressures can mean over a stated model-uncertainty band (k_p +-35 %,
//!   T_p 0.65x to 2x nominal with k_v in proportion), not against one plant.
//!
//! Thresholds and the latencies they give (measured, see
//! docs/FAULTS.md and [`stated_latency_s`]): a missing or out-of-range
//! reading is caught on the tick it arrives; the others need their
//! evidence to build up.

use std::collections::VecDeque;

use crate::control::fault::Fault;
use crate::control::measurement::Measurement;
use crate::device::kinematics::Links;
use crate::device::pneumatics::CylinderParams;
use crate::device::sensors::Quantizer;

/// Ticks of the window over which the pressure-implied rod travel is
/// compared with the measured one (0.5 s at 10 ms).
const TRAVEL_WINDOW_TICKS: usize = 50;
/// Rod travel short of the least the band allows over that window that
/// raises a fault (m): 82 steps of a 12-bit 50 mm stroke. 0.3 mm (against
/// one plant's prediction) raised a false valve saturation with
/// fig7-mismatch's identified model (tests/detection.rs); a saturated
/// valve leaves millimetres unexplained within the window.
const TRAVEL_THRESHOLD_M: f64 = 1.0e-3;
/// A position reading unchanged this many ticks counts as frozen.
const FROZEN_TICKS: u32 = 3;
/// Least rod travel the pressures must imply (over the whole band) while the
/// position reading is frozen to make it stuck, in position converter steps
/// (a healthy frozen reading hides less than one).
const STUCK_TRAVEL_STEPS: f64 = 4.0;
/// Ticks over which the median third difference of a position is taken.
pub const NOISE_WINDOW_TICKS: usize = 20;
/// Smallest median |third difference| of a position reading that is noise
/// (m): 8 converter steps; white noise of std s gives 0.674 sqrt(20) s.
pub const NOISE_MIN_THRESHOLD_M: f64 = 0.1e-3;
/// Second differences correlated below minus this are noise.
const NOISE_CORRELATION: f64 = 0.3;
/// Smallest chamber-sum disagreement that counts, in pressure converter
/// steps (a healthy sum is within one: the converter is symmetric about 0).
pub const SUM_THRESHOLD_STEPS: f64 = 3.5;
/// Time over which the chamber sum's healthy level is followed (s). Eq. (3)'s
/// sum decays to zero; a real cylinder and valve hold it at a level set by
/// the load and the valve's operating point (within 3.3 kPa on the physical
/// plant's tuning set, docs/PLANT.md), which moves only as fast as the load
/// and the motion do. A noisy channel moves the sum within a tick, a stuck
/// one as fast as its partner chamber: both faster than this.
const SUM_LEVEL_TIME_S: f64 = 1.0;
/// Largest healthy chamber-sum level, as a fraction of `p_0` (10 kPa at the
/// design's 200 kPa, 3x the tuning set's largest): the followed level stays
/// inside it, so a sum held beyond it (a channel stuck far from its
/// partner) is a fault however slowly it got there.
const SUM_LEVEL_BAND_FRACTION: f64 = 0.05;
/// Chance a live, noisy reading repeats its code as long as the frozen-code
/// test asks, per leg and tick: over a 100 s run of six legs, 6e-5 false
/// alarms.
const FROZEN_CODE_FALSE_ALARM: f64 = 1e-9;
/// Data-sheet noise, in converter steps, below which a repeated code is no
/// evidence (a quiet sensor at rest repeats its code for ever).
const FROZEN_CODE_MIN_NOISE_STEPS: f64 = 0.25;
/// How far a partner channel (the chamber pressures' half difference for a
/// position, the other chamber or the position for a pressure) must have
/// moved during a frozen run for it to count: this many converter steps,
/// or [`FROZEN_PARTNER_SIGMAS`] data-sheet standard deviations if more.
const FROZEN_PARTNER_STEPS: f64 = 4.0;
/// See [`FROZEN_PARTNER_STEPS`].
const FROZEN_PARTNER_SIGMAS: f64 = 8.0;
/// A chamber-sum disagreement above this many steps suspends the inferences
/// that rely on the pressures (rod travel, valve delivery).
const SUM_SUSPECT_STEPS: f64 = 1.5;
/// Consecutive ticks of disagreement, or of a limit, before a fault is raised.
pub const CONFIRM_TICKS: u32 = 3;
/// A pressure this close to its bound (in converter steps) is at the limit.
const LIMIT_STEPS: f64 = 2.0;
/// Supply fraction below which the supply is low.
const SUPPLY_LOW_FRACTION: f64 = 0.9;
/// The supply is judged against the one read at power-up (the regulator as
/// installed), averaged over this many ticks, when that lies within
/// [`SUPPLY_INSTALLED_BAND`] of the data sheet's: a drop is a fall from it.
const SUPPLY_REFERENCE_TICKS: u32 = 10;
/// The installed supply, as a fraction of the nominal, that is taken as the
/// reference (the family's 350-450 kPa at 400 kPa nominal lies inside);
/// outside it the nominal stays the reference, so a supply already far too
/// low at power-up is reported.
const SUPPLY_INSTALLED_BAND: (f64, f64) = (0.8, 1.2);
/// Fraction of a leg's capacity beyond which its estimated load is too much.
const CAPACITY_FRACTION: f64 = 0.9;
/// Ticks a D/A command may sit at its limit before the valve counts as saturated.
const DAC_SATURATION_TICKS: u32 = 10;
/// The stated model-uncertainty band the detector must stay quiet over,
/// as bounds of the two learned velocity-model weights (see [`VelocityModel`]):
/// valve gain k_p +-35 %, time constant T_p 0.65x to 2x nominal with k_v
/// in proportion to it (k_v = T_p p_0 / L_c). With the nominal model the
/// weights are [1, 1, 1]; the family's slow valve (T_p 2x) is
/// [0.45, 0.5, 0.92].
const WEIGHT_BOUNDS: [(f64, f64); 2] = [
    (
        VELOCITY_SCALE_BAND.0 * GAIN_RATIO_BAND.0,
        VELOCITY_SCALE_BAND.1 * GAIN_RATIO_BAND.1,
    ),
    VELOCITY_SCALE_BAND,
];
/// The band of `k_v / k_v'` (T_p 0.65x to 2x nominal, 10 % margin).
const VELOCITY_SCALE_BAND: (f64, f64) = (0.45, 1.6);
/// The band of `k_p' / k_p` (+-35 %, 5 % margin).
const GAIN_RATIO_BAND: (f64, f64) = (0.6, 1.4);
/// Prior standard deviation of each learned weight (a third of the band).
const WEIGHT_PRIOR_STD: [f64; 2] = [0.6, 0.38];
/// Largest error of the fixed rate weight over the band: 1 - 0.923 at
/// T_p 2x nominal, 1.088 - 1 at 0.65x (10 ms period, nominal T_p 30 ms;
/// [`VelocityModel`]).
const RATE_WEIGHT_ERROR: f64 = 0.09;
/// Ticks summed into one learning sample: summing the model over 0.1 s
/// cancels the pressure converter's rounding in the rate term (it
/// telescopes to the window's ends) that biased a per-tick fit.
const LEARN_WINDOW_TICKS: u32 = 10;
/// Memory of the learning (s): recursive least squares with forgetting.
const LEARN_MEMORY_S: f64 = 30.0;
/// A learning sample this many predicted standard deviations off is not
/// learned from (a fault beginning, or a jolt the model does not describe).
const LEARN_OUTLIER_SIGMAS: f64 = 8.0;
/// Smallest eigenvalue of the weights' covariance, relative to the prior's.
const COVARIANCE_FLOOR: f64 = 1e-8;
/// Standard deviations of the predicted travel the stuck and valve tests allow.
const PREDICTION_SIGMAS: f64 = 4.0;
/// Relative error of the drive term that remains whatever is learned
/// (unmodelled effects: the valve's exponential averaging of the rod
/// velocity, the supply read once a tick); the stuck test allows for it.
const RESIDUAL_MODEL_ERROR: f64 = 0.02;
/// Warm-up after start (s): the inferences from the pressures (stuck
/// position, valve) wait for the bias to be learned.
const WARMUP_S: f64 = 2.0;
/// Changes of a stuck position reading that show it is alive again.
const ALIVE_CHANGES: u32 = 5;
/// Ticks a fault stays reported after its evidence is gone (0.5 s).
const CLEAR_TICKS: u32 = 50;
/// Correction towards the reading of the model estimates of a trusted channel.
const TRACK_GAIN: f64 = 0.3;
/// Correction towards the reading of a trusted pressure's model estimate.
const PRESSURE_TRACK_GAIN: f64 = 0.5;
/// Correction of a noisy position's estimate towards its reading.
const NOISY_TRACK_GAIN: f64 = 0.005;
/// Distance of the last stroke millimetre (m): a reading there is at an end stop.
const END_STOP_M: f64 = 1e-3;

/// The stated detection latency of each scripted fault kind (s): the
/// longest time from the fault's start to its report that the detector
/// promises over the model-uncertainty band. Measured (docs/FAULTS.md,
/// `examples/fault_eval.rs`): dropouts on the tick they arrive; noise
/// within 0.11 s; a low supply in 0.03 s; a saturated valve within 0.16 s on
/// the family, 2.7 s on `tune-stiction` (its rod stalls, the stuck test
/// answers first and the valve is named once that clears); a stuck reading
/// once the rod has moved far enough that the pressures contradict it over
/// the whole band (0.04 to 7.95 s over fig7 and fig8 on the family), a
/// stuck pressure once the other chamber has moved (0.07 to 8.82 s).
pub fn stated_latency_s(kind: crate::world::fault_script::FaultKind) -> f64 {
    use crate::world::fault_script::FaultKind as K;
    match kind {
        K::PositionDropout | K::PressureDropout => 0.02,
        K::PositionStuck | K::PressureStuck => 10.0,
        K::PositionNoise => 0.15,
        K::PressureNoise | K::SupplyDrop => 0.05,
        K::ValveSaturation => 3.0,
    }
}

/// Repeats of one code (ticks after the first) beyond which a reading with
/// data-sheet noise `noise` (std) on a converter of step `step` is frozen:
/// with Gaussian noise the likeliest code of a live reading comes up with
/// chance at most `p = erf(step / (2 sqrt(2) noise))` (the true value at
/// the code's centre), independently each tick, so `n` repeats have chance
/// at most `p^n`; `n` is the least with `p^n <= FROZEN_CODE_FALSE_ALARM`.
/// `None` below [`FROZEN_CODE_MIN_NOISE_STEPS`]. At the data sheet's 5 um
/// on a 12-bit 50 mm stroke (12.2 um): p = 0.78, 83 repeats (0.83 s at
/// 10 ms); 200 Pa on 97.7 Pa: p = 0.19, 13 repeats.
pub fn frozen_code_repeats(noise: f64, step: f64) -> Option<u32> {
    if !(noise > 0.0 && step > 0.0) || noise < FROZEN_CODE_MIN_NOISE_STEPS * step {
        return None;
    }
    let p = erf(step / (2.0 * std::f64::consts::SQRT_2 * noise));
    if !(p > 0.0 && p < 1.0) {
        return None;
    }
    Some((FROZEN_CODE_FALSE_ALARM.ln() / p.ln()).ceil() as u32)
}

/// The error function (Abramowitz and Stegun 7.1.26, |error| < 1.5e-7).
pub fn erf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let y = 1.0 - poly * (-x * x).exp();
    if x < 0.0 { -y } else { y }
}

/// What the detector knows: the converters and the nominal model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectorConfig {
    /// Control period (s).
    pub sample_period_s: f64,
    /// The rod position A/D (its range is the stroke).
    pub position_adc: Quantizer,
    /// The chamber pressure A/D.
    pub pressure_adc: Quantizer,
    /// The supply pressure A/D (absolute Pa).
    pub supply_adc: Quantizer,
    /// The valve D/A.
    pub dac: Quantizer,
    /// Datasheet noise of a position sensor (m, std).
    pub position_noise_m: f64,
    /// Datasheet noise of a pressure sensor (Pa, std).
    pub pressure_noise_pa: f64,
}

/// Per-leg detector state.
#[derive(Debug, Clone, Default)]
struct Leg {
    prev: Option<(f64, f64, f64)>,
    positions: VecDeque<f64>,
    third_diffs: VecDeque<f64>,
    /// Products of successive second differences, and their squares.
    second_diff_products: VecDeque<(f64, f64)>,
    /// Per tick: the measured travel (m) and the regressors times the
    /// period (m), over the last window.
    travel_residuals: VecDeque<(f64, [f64; 3])>,
    position_same: u32,
    p1_same: u32,
    p2_same: u32,
    /// The half difference (Pa) when the position reading last changed.
    position_run_partner: f64,
    /// The other chamber (Pa) and the position (m) when each pressure
    /// reading last changed.
    p1_run_partner: (f64, f64),
    p2_run_partner: (f64, f64),
    moved_since_change_m: f64,
    /// Rounding bias and noise allowed for since the reading froze (m).
    frozen_allowance_m: f64,
    /// Regressors times the period summed while the reading is frozen (m).
    frozen_regressor: [f64; 3],
    /// The leg's velocity model, learned from its readings.
    model: VelocityModel,
    /// The learning sample being summed.
    learn: LearnWindow,
    sum_model_pa: f64,
    /// The healthy level the chamber sum is followed to (Pa).
    sum_level_pa: f64,
    sum_bad: u32,
    sum_off_pa: f64,
    sum_jump_ticks: u32,
    at_limit: u32,
    over_capacity: u32,
    dac_saturated: u32,
    undelivered: u32,
    changes_while_reported: u32,
    onset_tick: u64,
    position_hat_m: f64,
    p1_hat_pa: f64,
    p2_hat_pa: f64,
    /// The fault reported for this leg and the ticks since its evidence.
    reported: Option<(Fault, u32)>,
    /// The fault reported on the previous tick.
    last_reported: Option<Fault>,
}

/// What the controller may use this tick: the readings with every
/// distrusted channel replaced by its model estimate, and the faults.
#[derive(Debug, Clone, PartialEq)]
pub struct Cleaned {
    /// Readings (substituted where distrusted).
    pub measurement: Measurement,
    /// Measured supply as a fraction of the installed one (the power-up
    /// reading where it lies within [`SUPPLY_INSTALLED_BAND`] of nominal,
    /// else nominal; 1 when unreadable): what the valve command is
    /// compensated for. A supply installed at 350 kPa against the data
    /// sheet's 400 kPa compensated as a 12.5 % drop displayed 297 % stiffness
    /// error on the physical plant (docs/PLANT.md).
    pub supply_fraction: f64,
    /// Faults reported now, leg faults first.
    pub faults: Vec<Fault>,
}

/// One leg's velocity model, learned from its readings.
///
/// Each chamber obeys `T_p p' = -p +/- k_p s u -/+ k_v l'`; over one period
/// the half difference `d = (p1 - p2) / 2` then gives the rod velocity
/// `l' = k_p s u / k_v - d[k-1] / k_v - (d[k] - d[k-1]) / ((1 - a) k_v)`,
/// `a = exp(-T_s / T_p)`. The three terms, computed with the nominal
/// model, are the regressors; for a true valve (k_p', T_p', k_v') their
/// weights are `(k_p'/k_p)(k_v/k_v')`, `k_v/k_v'` and
/// `(1-a) k_v / ((1-a') k_v')` (all 1 for the nominal model).
///
/// The first two are learned (recursive least squares on 0.1 s sums, from
/// the prior [`WEIGHT_PRIOR_STD`] around the nominal model, inside
/// [`WEIGHT_BOUNDS`]); its covariance says how far a prediction can be
/// trusted. The third is not: the rate term is mostly the pressure
/// converter's rounding at fig7's speeds, and a fit of it was biased
/// (0.63 on fig7, whose model is exact). With `k_v = T_p p_0 / L_c` it
/// stays within [`RATE_WEIGHT_ERROR`] of 1 over the whole band of T_p.
#[derive(Debug, Clone, Copy, PartialEq)]
struct VelocityModel {
    weights: [f64; 2],
    /// Covariance of the weights.
    covariance: [[f64; 2]; 2],
}

impl Default for VelocityModel {
    fn default() -> Self {
        Self {
            weights: [1.0; 2],
            covariance: [
                [WEIGHT_PRIOR_STD[0].powi(2), 0.0],
                [0.0, WEIGHT_PRIOR_STD[1].powi(2)],
            ],
        }
    }
}

impl VelocityModel {
    /// The regressors (m/s) of one period from the drive `s u` (V), the
    /// previous and the current half difference (Pa).
    fn regressors(nominal: &CylinderParams, a: f64, drive_v: f64, d0: f64, d: f64) -> [f64; 3] {
        let kv = nominal.velocity_coefficient_pa_s_per_m;
        [
            nominal.pressure_gain_pa_per_v * drive_v / kv,
            -d0 / kv,
            -(d - d0) / ((1.0 - a) * kv),
        ]
    }

    fn predict(&self, g: &[f64; 3]) -> f64 {
        self.weights[0] * g[0] + self.weights[1] * g[1] + g[2]
    }

    /// The travel (m) that summed regressors `x` (m) may mean. The drive
    /// and level terms are `scale (ratio x0 + x1)` with the velocity scale
    /// `k_v / k_v'` (the second weight) and the gain ratio `k_p' / k_p`
    /// (the first weight over the second); each lies within
    /// [`PREDICTION_SIGMAS`] standard deviations of what was learned (the
    /// ratio widened by [`RESIDUAL_MODEL_ERROR`]) and inside its band
    /// ([`VELOCITY_SCALE_BAND`], [`GAIN_RATIO_BAND`]). The expression is
    /// bilinear, so its extremes are at the corners; the rate weight's bound
    /// widens the result.
    fn travel_interval(&self, x: &[f64; 3]) -> (f64, f64) {
        let [w0, w1] = self.weights;
        let c = &self.covariance;
        let ratio = w0 / w1;
        // Delta method: the ratio's variance from the weights' covariance.
        let ratio_var = (c[0][0] - 2.0 * ratio * c[0][1] + ratio * ratio * c[1][1]) / (w1 * w1);
        let ratio_h = PREDICTION_SIGMAS * ratio_var.max(0.0).sqrt() + RESIDUAL_MODEL_ERROR * ratio;
        let scale_h = PREDICTION_SIGMAS * c[1][1].max(0.0).sqrt();
        let within = |centre: f64, h: f64, band: (f64, f64)| {
            let (lo, hi) = ((centre - h).max(band.0), (centre + h).min(band.1));
            if lo <= hi { (lo, hi) } else { band }
        };
        let ratios = within(ratio, ratio_h, GAIN_RATIO_BAND);
        let scales = within(w1, scale_h, VELOCITY_SCALE_BAND);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for scale in [scales.0, scales.1] {
            for r in [ratios.0, ratios.1] {
                let v = scale * (r * x[0] + x[1]);
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        let rate = RATE_WEIGHT_ERROR * x[2].abs();
        (lo + x[2] - rate, hi + x[2] + rate)
    }

    /// One learning sample: summed regressors `x` (m) and the measured
    /// travel `y` (m) with noise variance `noise_m2`; forgetting `lambda`.
    fn update(&mut self, x: &[f64; 3], y: f64, noise_m2: f64, lambda: f64) {
        let c = self.covariance;
        let px = [
            c[0][0] * x[0] + c[0][1] * x[1],
            c[1][0] * x[0] + c[1][1] * x[1],
        ];
        // The rate weight's bound and what no weights explain are noise to
        // the fit (without the latter it grew overconfident and locked onto
        // its first samples on tune-sharp).
        let variance = noise_m2
            + (RATE_WEIGHT_ERROR * x[2]).powi(2)
            + (RESIDUAL_MODEL_ERROR * (x[0].abs() + x[1].abs())).powi(2)
            + x[0] * px[0]
            + x[1] * px[1];
        let e = y - self.predict(x);
        if !(variance > 0.0) || e.abs() > LEARN_OUTLIER_SIGMAS * variance.sqrt() {
            return;
        }
        let mut p = nalgebra::Matrix2::from_fn(|i, j| c[i][j]);
        for i in 0..2 {
            let k = px[i] / variance;
            self.weights[i] =
                (self.weights[i] + k * e).clamp(WEIGHT_BOUNDS[i].0, WEIGHT_BOUNDS[i].1);
            for j in 0..2 {
                p[(i, j)] -= k * px[j];
            }
        }
        // Forget, but never become less certain than the prior; keep the
        // covariance symmetric positive definite (rounding in a direction the
        // data never excites would otherwise grow without bound).
        let p = (p + p.transpose()) * (0.5 / lambda);
        let eig = p.symmetric_eigen();
        let floor = COVARIANCE_FLOOR * WEIGHT_PRIOR_STD[1].powi(2);
        let values = eig.eigenvalues.map(|x| x.max(floor));
        let mut p = eig.eigenvectors
            * nalgebra::Matrix2::from_diagonal(&values)
            * eig.eigenvectors.transpose();
        let most = (0..2)
            .map(|i| p[(i, i)] / WEIGHT_PRIOR_STD[i].powi(2))
            .fold(0.0, f64::max);
        if most > 1.0 {
            p /= most;
        }
        for i in 0..2 {
            for j in 0..2 {
                self.covariance[i][j] = 0.5 * (p[(i, j)] + p[(j, i)]);
            }
        }
    }
}

/// A learning sample being summed over [`LEARN_WINDOW_TICKS`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct LearnWindow {
    regressor: [f64; 3],
    travel_m: f64,
    ticks: u32,
    /// Ticks on which the reading changed.
    changes: u32,
}

impl LearnWindow {
    fn add(&mut self, g: &[f64; 3], travel_m: f64, ts: f64) {
        for (acc, x) in self.regressor.iter_mut().zip(g) {
            *acc += x * ts;
        }
        self.travel_m += travel_m;
        self.ticks += 1;
        self.changes += u32::from(travel_m != 0.0);
    }
}

/// The fault detector (one per controller).
#[derive(Debug, Clone)]
pub struct FaultDetector {
    config: DetectorConfig,
    legs: [Leg; 6],
    supply_low: u32,
    /// Sum and count of the power-up supply readings (Pa), then the reference
    /// as a fraction of nominal once [`SUPPLY_REFERENCE_TICKS`] are in.
    supply_power_up: (f64, u32),
    supply_reference_fraction: f64,
    supply_reported: u32,
    supply_fraction: f64,
    supply_onset: u64,
    ticks: u64,
}

impl FaultDetector {
    /// A detector with no history.
    pub fn new(config: DetectorConfig) -> Self {
        Self {
            config,
            legs: Default::default(),
            supply_low: 0,
            supply_power_up: (0.0, 0),
            supply_reference_fraction: 1.0,
            supply_reported: 0,
            supply_fraction: 1.0,
            supply_onset: 0,
            ticks: 0,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &DetectorConfig {
        &self.config
    }

    /// Looks at one tick's readings. `command_v` is the valve command held
    /// since the previous tick, `load_estimate_n` the observer's link loads
    /// of the previous tick, `nominal` the model.
    pub fn update(
        &mut self,
        meas: &Measurement,
        command_v: &Links,
        load_estimate_n: &Links,
        nominal: &CylinderParams,
    ) -> Cleaned {
        let c = self.config;
        let ts = c.sample_period_s;
        let a = (-ts / nominal.pressure_time_constant_s).exp();
        // The supply during the step that just ended is the one read at its
        // start; then read it again (its own sensor; unreadable keeps the last).
        let s = self.supply_fraction.clamp(0.0, 1.5);
        self.ticks += 1;
        if meas.supply_pa.is_finite() && !c.supply_adc.saturates(meas.supply_pa) {
            self.supply_fraction = meas.supply_pa / nominal.supply_pressure_pa;
        }
        let s_now = self.supply_fraction.clamp(0.0, 1.5);
        if meas.supply_pa.is_finite()
            && !c.supply_adc.saturates(meas.supply_pa)
            && self.supply_power_up.1 < SUPPLY_REFERENCE_TICKS
        {
            self.supply_power_up.0 += meas.supply_pa / nominal.supply_pressure_pa;
            self.supply_power_up.1 += 1;
            if self.supply_power_up.1 == SUPPLY_REFERENCE_TICKS {
                let installed = self.supply_power_up.0 / SUPPLY_REFERENCE_TICKS as f64;
                if (SUPPLY_INSTALLED_BAND.0..=SUPPLY_INSTALLED_BAND.1).contains(&installed) {
                    self.supply_reference_fraction = installed;
                }
            }
        }
        let judged = if self.supply_power_up.1 < SUPPLY_REFERENCE_TICKS {
            // Until the installed supply is known: against the band's floor.
            s_now / SUPPLY_INSTALLED_BAND.0
        } else {
            s_now / self.supply_reference_fraction
        };
        if judged < SUPPLY_LOW_FRACTION {
            self.supply_low += 1;
        } else {
            self.supply_low = 0;
        }
        if self.supply_low >= CONFIRM_TICKS {
            self.supply_reported = CLEAR_TICKS;
        } else {
            self.supply_reported = self.supply_reported.saturating_sub(1);
        }
        let (p_lo, p_hi) = nominal.pressure_bounds();
        let p_hi =
            (nominal.supply_pressure_pa * s_now - nominal.operating_pressure_pa).clamp(p_lo, p_hi);
        let (retract, extend) = nominal.force_limits();
        let capacity = extend.abs().min(retract.abs()) * s_now.min(1.0);
        let (pq, lq) = (c.pressure_adc.step(), c.position_adc.step());
        let sum_noise = 6.0 * 2f64.sqrt() * c.pressure_noise_pa;
        let sum_threshold = (SUM_THRESHOLD_STEPS * pq).max(sum_noise);
        let sum_suspect = (SUM_SUSPECT_STEPS * pq).max(sum_noise);
        let sum_band = SUM_LEVEL_BAND_FRACTION * nominal.operating_pressure_pa;
        let level_gain = (ts / SUM_LEVEL_TIME_S).min(1.0);
        let noise_threshold =
            NOISE_MIN_THRESHOLD_M.max(4.0 * 0.674 * 20f64.sqrt() * c.position_noise_m);
        let frozen_position = frozen_code_repeats(c.position_noise_m, lq);
        let frozen_pressure = frozen_code_repeats(c.pressure_noise_pa, pq);
        let partner_pa =
            (FROZEN_PARTNER_STEPS * pq).max(FROZEN_PARTNER_SIGMAS * c.pressure_noise_pa);
        let partner_m = (FROZEN_PARTNER_STEPS * lq).max(FROZEN_PARTNER_SIGMAS * c.position_noise_m);

        let mut out = *meas;
        let mut faults = Vec::new();
        let warm = self.ticks as f64 * ts >= WARMUP_S;
        // What a learning sample's travel scatters by with the right model:
        // the position rounding and noise at its two ends, and the pressure
        // rounding and noise at the ends of the summed rate term.
        let kv = nominal.velocity_coefficient_pa_s_per_m;
        let rate_scale = ts / ((1.0 - a) * kv);
        let learn_noise_m2 = lq * lq / 6.0
            + 2.0 * c.position_noise_m.powi(2)
            + rate_scale.powi(2) * (pq * pq / 12.0 + c.pressure_noise_pa.powi(2));
        let lambda = (-(LEARN_WINDOW_TICKS as f64) * ts / LEARN_MEMORY_S).exp();
        let mut shown = Vec::new();
        let mut onsets = Vec::new();
        for (i, leg) in self.legs.iter_mut().enumerate() {
            let (l, p1, p2) = (meas.displacement_m[i], meas.p1_pa[i], meas.p2_pa[i]);
            let valid = |x: f64, q: &Quantizer| x.is_finite() && !q.saturates(x);
            let pos_ok = valid(l, &c.position_adc);
            let press_ok = valid(p1, &c.pressure_adc) && valid(p2, &c.pressure_adc);
            let u = command_v[i];
            // Model step of both chambers from the previous estimate.
            let v_meas = match (leg.prev, pos_ok) {
                (Some((l0, _, _)), true) if l0.is_finite() => (l - l0) / ts,
                _ => 0.0,
            };
            let drive = nominal.pressure_gain_pa_per_v * s * u;
            let kv = nominal.velocity_coefficient_pa_s_per_m;
            let p1_model = a * leg.p1_hat_pa + (1.0 - a) * (drive - kv * v_meas);
            let p2_model = a * leg.p2_hat_pa + (1.0 - a) * (-drive + kv * v_meas);
            let limit = |p: f64| p <= p_lo + LIMIT_STEPS * pq || p >= p_hi - LIMIT_STEPS * pq;
            let at_limit = press_ok && (limit(p1) || limit(p2));
            leg.at_limit = if at_limit { leg.at_limit + 1 } else { 0 };

            // Evidence, strongest first.
            let mut evidence: Option<Fault> = None;
            if !pos_ok {
                evidence = Some(Fault::PositionDropout { leg: i });
            } else if !press_ok {
                evidence = Some(Fault::PressureDropout { leg: i });
            }
            // Chamber sum: decays to zero unless a chamber is clamped.
            let mut pressures_consistent = press_ok;
            if press_ok {
                let sum = p1 + p2;
                if at_limit || leg.prev.is_none() {
                    leg.sum_model_pa = sum;
                    leg.sum_level_pa = sum.clamp(-sum_band, sum_band);
                    leg.sum_bad = 0;
                } else {
                    leg.sum_model_pa = a * leg.sum_model_pa + (1.0 - a) * leg.sum_level_pa;
                    let off = sum - leg.sum_model_pa;
                    // A consistent tick moves the level towards the sum.
                    if off.abs() <= sum_suspect {
                        leg.sum_level_pa = (leg.sum_level_pa
                            + level_gain * (sum - leg.sum_level_pa))
                            .clamp(-sum_band, sum_band);
                    }
                    // A disagreement that jumps by more than the threshold
                    // from one tick to the next is noise, not a frozen channel.
                    leg.sum_jump_ticks = if (off - leg.sum_off_pa).abs() > sum_threshold {
                        0
                    } else {
                        leg.sum_jump_ticks.saturating_add(1)
                    };
                    leg.sum_off_pa = off;
                    let off = off.abs();
                    pressures_consistent = off <= sum_suspect;
                    if off > sum_threshold {
                        leg.sum_bad += 1;
                    } else {
                        leg.sum_bad = 0;
                    }
                }
            }
            // Frozen readings.
            if let Some((l0, q1, q2)) = leg.prev {
                leg.position_same = if pos_ok && l == l0 {
                    leg.position_same + 1
                } else {
                    0
                };
                leg.p1_same = if press_ok && p1 == q1 {
                    leg.p1_same + 1
                } else {
                    0
                };
                leg.p2_same = if press_ok && p2 == q2 {
                    leg.p2_same + 1
                } else {
                    0
                };
            }
            // What the partner channels read when each reading last changed.
            if leg.position_same == 0 {
                leg.position_run_partner = (p1 - p2) * 0.5;
            }
            if leg.p1_same == 0 {
                leg.p1_run_partner = (p2, l);
            }
            if leg.p2_same == 0 {
                leg.p2_run_partner = (p1, l);
            }
            // A sensor that repeats its code longer than its data-sheet noise
            // allows, while its partners moved clearly, is stuck (issue 26:
            // noise makes a frozen code visible). The partners keep a quiet
            // sensor at rest, whose code repeats for ever, from counting.
            if evidence.is_none() && press_ok && pos_ok {
                let moved_pa = |x: f64, x0: f64| (x - x0).abs() >= partner_pa;
                let moved_m = |x: f64, x0: f64| (x - x0).abs() >= partner_m;
                let p1_stuck = leg.p1_same >= frozen_pressure.unwrap_or(u32::MAX)
                    && (moved_pa(p2, leg.p1_run_partner.0) || moved_m(l, leg.p1_run_partner.1));
                let p2_stuck = leg.p2_same >= frozen_pressure.unwrap_or(u32::MAX)
                    && (moved_pa(p1, leg.p2_run_partner.0) || moved_m(l, leg.p2_run_partner.1));
                if leg.position_same >= frozen_position.unwrap_or(u32::MAX)
                    && moved_pa((p1 - p2) * 0.5, leg.position_run_partner)
                {
                    evidence = Some(Fault::PositionStuck { leg: i });
                } else if p1_stuck || p2_stuck {
                    evidence = Some(Fault::PressureStuck { leg: i });
                }
            }
            if evidence.is_none() && leg.sum_bad >= CONFIRM_TICKS {
                let frozen = leg.p1_same >= 5 || leg.p2_same >= 5;
                evidence = Some(if frozen && leg.sum_jump_ticks >= 10 {
                    Fault::PressureStuck { leg: i }
                } else {
                    Fault::PressureNoise { leg: i }
                });
            }
            // Position noise: median |third difference| over a window.
            if pos_ok {
                leg.positions.push_back(l);
                if leg.positions.len() > 4 {
                    leg.positions.pop_front();
                }
                if leg.positions.len() == 4 {
                    let q = &leg.positions;
                    leg.third_diffs
                        .push_back((q[3] - 3.0 * q[2] + 3.0 * q[1] - q[0]).abs());
                    let (d2a, d2b) = (q[3] - 2.0 * q[2] + q[1], q[2] - 2.0 * q[1] + q[0]);
                    leg.second_diff_products.push_back((d2a * d2b, d2a * d2a));
                    if leg.third_diffs.len() > NOISE_WINDOW_TICKS {
                        leg.third_diffs.pop_front();
                        leg.second_diff_products.pop_front();
                    }
                }
            } else {
                leg.positions.clear();
                leg.third_diffs.clear();
                leg.second_diff_products.clear();
            }
            // Noise, not motion: large third differences, and second
            // differences that alternate (white noise: correlation -2/3;
            // a real acceleration: near +1).
            let noisy = leg.third_diffs.len() >= NOISE_WINDOW_TICKS / 2 && {
                let mut v: Vec<f64> = leg.third_diffs.iter().copied().collect();
                v.sort_by(f64::total_cmp);
                let (cross, sq) = leg
                    .second_diff_products
                    .iter()
                    .fold((0.0, 0.0), |(c, q), (a, b)| (c + a, q + b));
                v[v.len() / 2] > noise_threshold && cross < -NOISE_CORRELATION * sq
            };
            let jump = leg.third_diffs.back().is_some_and(|d| *d > noise_threshold);
            if evidence.is_none() && noisy {
                evidence = Some(Fault::PositionNoise { leg: i });
            }
            // Travel the pressures imply against the travel measured.
            let d = 0.5 * (p1 - p2);
            // The velocity the pressures imply, in the learned model's weights.
            let mut g = [0.0; 3];
            let implied_v = match leg.prev {
                Some((_, q1, q2)) if pressures_consistent && q1.is_finite() && q2.is_finite() => {
                    g = VelocityModel::regressors(nominal, a, s * u, 0.5 * (q1 - q2), d);
                    Some(leg.model.predict(&g))
                }
                _ => None,
            };
            let step_ok = matches!(
                (implied_v, leg.prev),
                (Some(_), Some((l0, _, _))) if pos_ok && l0.is_finite() && !at_limit && !jump
            );
            if step_ok {
                let l0 = leg.prev.map_or(l, |p| p.0);
                // Learn while nothing is reported, from samples in which the
                // reading changed (a reading that never changes may be stuck:
                // not learned from, nor is a rod at rest).
                if leg.reported.is_none() {
                    leg.learn.add(&g, l - l0, ts);
                    if leg.learn.ticks >= LEARN_WINDOW_TICKS {
                        let w = std::mem::take(&mut leg.learn);
                        if w.changes > 0 {
                            leg.model
                                .update(&w.regressor, w.travel_m, learn_noise_m2, lambda);
                        }
                    }
                } else {
                    leg.learn = LearnWindow::default();
                }
                leg.travel_residuals.push_back((l - l0, g.map(|x| x * ts)));
                if leg.travel_residuals.len() > TRAVEL_WINDOW_TICKS {
                    leg.travel_residuals.pop_front();
                }
            } else {
                leg.learn = LearnWindow::default();
                leg.travel_residuals.clear();
            }
            if leg.position_same == 0 || !warm {
                leg.moved_since_change_m = 0.0;
                leg.frozen_allowance_m = 0.0;
                leg.frozen_regressor = [0.0; 3];
            } else {
                leg.moved_since_change_m += implied_v.unwrap_or(0.0) * ts;
                // While the half difference reads the same, its rounding (up
                // to half a step) is a steady bias of the implied velocity;
                // the sensors' noise is allowed for on every tick.
                let d_unchanged = leg.prev.is_some_and(|(_, q1, q2)| 0.5 * (q1 - q2) == d);
                let rounding = if d_unchanged { 0.5 * pq } else { 0.0 };
                leg.frozen_allowance_m +=
                    (rounding + c.pressure_noise_pa) / kv * VELOCITY_SCALE_BAND.1 * ts;
                for (acc, gk) in leg.frozen_regressor.iter_mut().zip(g) {
                    *acc += gk * ts;
                }
            }
            let at_end = pos_ok
                && (l <= c.position_adc.min + END_STOP_M.max(lq)
                    || l >= c.position_adc.max - END_STOP_M.max(lq));
            let stuck_travel = STUCK_TRAVEL_STEPS * lq
                + 6.0 * 2f64.sqrt() * c.pressure_noise_pa * ts / ((1.0 - a) * kv)
                + leg.frozen_allowance_m;
            // The travel since the reading froze, as far as the model knows.
            let (frozen_lo, frozen_hi) = leg.model.travel_interval(&leg.frozen_regressor);
            if evidence.is_none()
                && warm
                && !at_end
                && leg.position_same >= FROZEN_TICKS
                && (frozen_lo > stuck_travel || frozen_hi < -stuck_travel)
            {
                evidence = Some(Fault::PositionStuck { leg: i });
            }
            let moved: f64 = leg.travel_residuals.iter().map(|(r, _)| r).sum();
            let window_regressor = leg.travel_residuals.iter().fold([0.0; 3], |acc, (_, x)| {
                [acc[0] + x[0], acc[1] + x[1], acc[2] + x[2]]
            });
            let (window_lo, window_hi) = leg.model.travel_interval(&window_regressor);
            // Short of even the least travel the model allows in the
            // command's direction.
            let unexplained = if u >= 0.0 {
                moved - window_lo
            } else {
                moved - window_hi
            };
            // The valve delivers less than told: the rod moves less in the
            // command's direction than the commanded drive implies, for a while.
            let undelivered = leg.travel_residuals.len() == TRAVEL_WINDOW_TICKS
                && !at_end
                && unexplained * u.signum() < -TRAVEL_THRESHOLD_M
                && leg.position_same < FROZEN_TICKS;
            leg.undelivered = if undelivered { leg.undelivered + 1 } else { 0 };
            if evidence.is_none() && warm && leg.undelivered >= 5 {
                evidence = Some(Fault::ValveSaturated { leg: i });
            }
            leg.dac_saturated = if c.dac.saturates(u) || u.abs() >= c.dac.max.abs() {
                leg.dac_saturated + 1
            } else {
                0
            };
            if evidence.is_none() && leg.dac_saturated >= DAC_SATURATION_TICKS {
                evidence = Some(Fault::ValveSaturated { leg: i });
            }
            if evidence.is_none() && leg.at_limit >= CONFIRM_TICKS {
                evidence = Some(Fault::PressureAtLimit { leg: i });
            }
            let load = load_estimate_n[i];
            leg.over_capacity = if load.abs() > CAPACITY_FRACTION * capacity {
                leg.over_capacity + 1
            } else {
                0
            };
            if evidence.is_none() && leg.over_capacity >= CONFIRM_TICKS {
                evidence = Some(Fault::ForceBeyondCapacity { leg: i });
            }

            // Report: a new fault replaces a weaker one; a fault stays
            // CLEAR_TICKS after its evidence is gone (a recovered stuck
            // position must also agree with its estimate again).
            leg.reported = match (leg.reported, evidence) {
                (prev, Some(f)) => {
                    if prev.is_none_or(|(p, _)| p != f) {
                        leg.onset_tick = self.ticks;
                    }
                    leg.changes_while_reported = 0;
                    Some((f, 0))
                }
                (Some((f, n)), None) => {
                    // A stuck reading is back once it has changed a few times.
                    if pos_ok && leg.position_same == 0 {
                        leg.changes_while_reported += 1;
                    }
                    let still_stuck = matches!(f, Fault::PositionStuck { .. })
                        && leg.changes_while_reported < ALIVE_CHANGES;
                    if still_stuck {
                        Some((f, 0))
                    } else if n + 1 >= CLEAR_TICKS {
                        None
                    } else {
                        Some((f, n + 1))
                    }
                }
                (None, None) => None,
            };
            let reported = leg.reported.map(|(f, _)| f);

            // Model estimates of the channels; substitute the distrusted ones.
            let position_distrusted = matches!(
                reported,
                Some(Fault::PositionDropout { .. } | Fault::PositionStuck { .. })
            );
            let noisy_position = matches!(reported, Some(Fault::PositionNoise { .. }));
            let pressure_distrusted = matches!(
                reported,
                Some(
                    Fault::PressureDropout { .. }
                        | Fault::PressureStuck { .. }
                        | Fault::PressureNoise { .. }
                )
            );
            let step_m = implied_v.unwrap_or(0.0) * ts;
            let newly_stuck = matches!(evidence, Some(Fault::PositionStuck { .. }))
                && !matches!(leg.last_reported, Some(Fault::PositionStuck { .. }));
            leg.position_hat_m = if leg.prev.is_none() && pos_ok {
                l
            } else if newly_stuck {
                l + leg.moved_since_change_m
            } else if position_distrusted || !pos_ok {
                leg.position_hat_m + step_m
            } else {
                let g = if noisy_position {
                    NOISY_TRACK_GAIN
                } else {
                    TRACK_GAIN
                };
                let predicted = leg.position_hat_m + step_m;
                predicted + g * (l - predicted)
            };
            leg.position_hat_m = leg
                .position_hat_m
                .clamp(c.position_adc.min, c.position_adc.max);
            if pressure_distrusted || !press_ok {
                leg.p1_hat_pa = p1_model.clamp(p_lo, p_hi);
                leg.p2_hat_pa = p2_model.clamp(p_lo, p_hi);
            } else {
                leg.p1_hat_pa = p1_model + PRESSURE_TRACK_GAIN * (p1 - p1_model);
                leg.p2_hat_pa = p2_model + PRESSURE_TRACK_GAIN * (p2 - p2_model);
                if leg.prev.is_none() || at_limit {
                    (leg.p1_hat_pa, leg.p2_hat_pa) = (p1, p2);
                }
            }
            if position_distrusted || noisy_position {
                out.displacement_m[i] = leg.position_hat_m;
            }
            if pressure_distrusted {
                out.p1_pa[i] = leg.p1_hat_pa;
                out.p2_pa[i] = leg.p2_hat_pa;
            }
            leg.last_reported = reported;
            // Remember the readings (NaN stays NaN: the next tick knows).
            leg.prev = Some((
                if pos_ok { l } else { f64::NAN },
                if press_ok { p1 } else { f64::NAN },
                if press_ok { p2 } else { f64::NAN },
            ));
            if at_end {
                shown.push(Fault::EndStop { leg: i });
            }
            if let Some(f) = reported {
                onsets.push((leg.onset_tick, f));
            }
        }
        if self.supply_reported > 0 {
            if self.supply_low == CONFIRM_TICKS {
                self.supply_onset = self.ticks;
            }
            onsets.push((self.supply_onset, Fault::SupplyLow));
        }
        // Oldest first: the first is the one the reaction answers.
        onsets.sort_by_key(|(t, _)| *t);
        faults.extend(onsets.into_iter().map(|(_, f)| f));
        faults.extend(shown);
        Cleaned {
            measurement: out,
            supply_fraction: s_now / self.supply_reference_fraction,
            faults,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erf_matches_tabulated_values() {
        for (x, want) in [
            (0.0, 0.0),
            (0.5, 0.520_499_9),
            (1.0, 0.842_700_8),
            (2.0, 0.995_322_3),
        ] {
            assert!((erf(x) - want).abs() < 2e-7, "erf({x}) = {}", erf(x));
            assert!((erf(-x) + want).abs() < 2e-7);
        }
    }

    /// Hand-computed: 5 um on 50 mm / 4096: p = erf(0.8632) = 0.7776,
    /// ln(1e-9) / ln(p) = 82.4; 200 Pa on 400 kPa / 4096: p = erf(0.1726)
    /// = 0.1929, 12.6 repeats.
    #[test]
    fn frozen_code_repeats_follow_the_noise() {
        assert_eq!(frozen_code_repeats(5e-6, 0.05 / 4096.0), Some(83));
        assert_eq!(frozen_code_repeats(200.0, 400e3 / 4096.0), Some(13));
        // Quieter than a quarter step, or no noise: no evidence.
        assert_eq!(frozen_code_repeats(2e-6, 0.05 / 4096.0), None);
        assert_eq!(frozen_code_repeats(0.0, 1.0), None);
        // Exactly a quarter step is noisy enough: p = erf(sqrt 2) = 0.9545,
        // ln(1e-9) / ln(p) = 445.01 (by hand).
        assert_eq!(frozen_code_repeats(0.25, 1.0), Some(446));
    }
}
