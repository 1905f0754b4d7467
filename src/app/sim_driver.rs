//! [`SimDriver`]: runs the simulation at its own fixed rate, independent of the
//! frame rate.
//!
//! Each frame hands the driver an amount of time (wall time in the interactive
//! app, exactly 1/60 s per frame under `--frames`); the driver multiplies it by
//! the speed, adds it to an accumulator and runs whole control ticks of the
//! scenario's sample period out of it. A cap on ticks per frame keeps the UI
//! responsive when the simulation cannot keep up; hitting it drops the backlog
//! and is reported so the UI can say so.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use compliance_sim::run::timeline::{DEFAULT_CAPACITY_TICKS, Timeline};
use compliance_sim::{Sample, Scenario, Simulation, Snapshot};

/// Slowest and fastest simulation speed (x real time).
pub const SPEED_RANGE: (f64, f64) = (0.1, 10.0);
/// Most control ticks run in one frame.
pub const MAX_TICKS_PER_FRAME: u32 = 600;
/// In the interactive app, stop ticking once a frame has spent this long on the
/// simulation (ignored under `--frames`, which must be deterministic).
const TICK_BUDGET: Duration = Duration::from_millis(8);
/// Ticks kept on the session's timeline for scrubbing, plotting and CSV
/// export (66.7 min at 100 Hz; see `Timeline` for the bytes per tick).
pub const HISTORY_CAPACITY: usize = DEFAULT_CAPACITY_TICKS;
/// Window over which the rates shown are measured (s of wall time).
const RATE_WINDOW_S: f64 = 0.5;

/// What the operator's hand does, set by the UI every frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatorInput {
    /// Target of the fingertip in hand coordinates (m), `None` for the scenario's own.
    pub target_m: Option<[f64; 3]>,
    /// Pressing force (N, positive pushes down).
    pub press_n: f64,
    /// Twisting torque about the hand's z axis (N m, positive turns
    /// counter-clockwise seen from above).
    pub twist_n_m: f64,
}

/// Rates measured over the last window.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Rates {
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Control ticks per wall-clock second.
    pub ticks_per_s: f64,
}

/// The simulation plus its clock, inputs and recorded history.
pub struct SimDriver {
    /// The simulation (rebuilt by [`SimDriver::rebuild`]).
    pub sim: Simulation,
    /// Paused: only [`SimDriver::step_once`] advances it.
    pub paused: bool,
    /// Simulated seconds per real second, within [`SPEED_RANGE`].
    pub speed: f64,
    /// Every tick since the last rebuild (oldest dropped beyond
    /// [`HISTORY_CAPACITY`]), or a logged run's rows.
    pub timeline: Timeline,
    /// The stored tick shown instead of the live simulation (scrubbed back
    /// or replaying), `None` while live. See `playback.rs`.
    pub cursor: Option<usize>,
    /// A logged run with no live simulation behind it (`gui --replay`).
    pub log_only: bool,
    /// Whether the last frame hit the tick cap (the backlog was dropped).
    pub capped_last_frame: bool,
    /// Frames in which the cap was hit since the last rebuild.
    pub capped_frames: u64,
    pub(super) accumulator_s: f64,
    pub(super) pending_steps: u32,
    rate_window_start: Option<Instant>,
    rate_window_sim_s: f64,
    rate_window_ticks: u64,
    rates: Rates,
}

impl SimDriver {
    /// A driver for a fresh simulation of `scenario`, running at 1x.
    pub fn new(scenario: Scenario) -> Self {
        let mut sim = Simulation::new(scenario);
        let mut timeline = Timeline::new(&sim, HISTORY_CAPACITY);
        timeline.push_sim(&mut sim);
        Self {
            sim,
            paused: false,
            speed: 1.0,
            timeline,
            cursor: None,
            log_only: false,
            capped_last_frame: false,
            capped_frames: 0,
            accumulator_s: 0.0,
            pending_steps: 0,
            rate_window_start: None,
            rate_window_sim_s: 0.0,
            rate_window_ticks: 0,
            rates: Rates::default(),
        }
    }

    /// A driver playing a logged run from its first row at 1x, with no live
    /// simulation behind it.
    pub fn from_log(run: compliance_sim::run::replay::LoggedRun) -> Self {
        let mut d = Self::new(run.scenario);
        d.timeline = run.timeline;
        d.cursor = Some(0);
        d.log_only = true;
        d
    }

    /// Every stored sample, oldest first.
    pub fn history(&self) -> &VecDeque<Sample> {
        self.timeline.samples()
    }

    /// Whether the oldest ticks have been dropped from the timeline.
    pub fn history_truncated(&self) -> bool {
        self.timeline.truncated()
    }

    /// What the 3D view and the panels show now: the stored tick under the
    /// cursor, or the live simulation.
    pub fn snapshot(&mut self) -> Snapshot {
        match self.cursor.and_then(|i| self.timeline.snapshot(i)) {
            Some(s) => s,
            None => self.sim.snapshot(),
        }
    }

    /// Samples the plots show: all up to the cursor's tick (all while live).
    pub fn shown_len(&self) -> usize {
        self.cursor.map_or(self.timeline.len(), |i| i + 1)
    }

    /// Replaces the simulation by a fresh one of `scenario` (keeps speed and
    /// pause), live.
    pub fn rebuild(&mut self, scenario: Scenario) {
        let (paused, speed) = (self.paused && !self.log_only, self.speed);
        *self = Self::new(scenario);
        self.paused = paused;
        self.speed = speed;
    }

    /// Restarts the current scenario from rest, with the field now shown.
    pub fn reset(&mut self) {
        let mut scenario = self.sim.scenario.clone();
        scenario.field = self.sim.field().clone();
        self.rebuild(scenario);
    }

    /// Runs exactly one control tick at the next [`SimDriver::advance`].
    pub fn step_once(&mut self) {
        self.pending_steps = self.pending_steps.saturating_add(1);
    }

    /// Sets the speed, clamped to [`SPEED_RANGE`] (non-finite values ignored).
    pub fn set_speed(&mut self, speed: f64) {
        if speed.is_finite() {
            self.speed = speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
        }
    }

    /// Whether nothing advances the simulation now (paused, no step pending).
    pub fn is_idle(&self) -> bool {
        self.paused && self.pending_steps == 0
    }

    /// The rates measured over the last window.
    pub fn rates(&self) -> Rates {
        self.rates
    }

    /// Applies the operator input to the simulation.
    pub fn apply_input(&mut self, input: &OperatorInput) {
        let op = &mut self.sim.operator;
        op.external_target_m = input.target_m.map(Into::into);
        let press = if input.press_n.is_finite() {
            input.press_n.max(0.0)
        } else {
            0.0
        };
        op.extra_force_n = [0.0, 0.0, -press].into();
        let twist = super::interaction::clamp_twist(input.twist_n_m);
        op.extra_torque_n_m = [0.0, 0.0, twist].into();
    }

    /// Advances by `frame_dt_s` of real time. `deterministic` drops the wall-clock
    /// tick budget so a scripted run gives the same result on every machine.
    /// Returns the number of ticks run.
    pub fn advance(&mut self, frame_dt_s: f64, deterministic: bool) -> u32 {
        let period = self.sim.sample_period_s();
        let dt = if frame_dt_s.is_finite() {
            frame_dt_s.clamp(0.0, 0.25)
        } else {
            0.0
        };
        if let Some(i) = self.cursor {
            return self.advance_replay(i, dt);
        }
        let mut wanted: u64 = 0;
        if self.paused {
            self.accumulator_s = 0.0;
        } else {
            self.accumulator_s += dt * self.speed;
            // The epsilon keeps 60 frames of 1/60 s at exactly 100 ticks of 10 ms.
            wanted = (self.accumulator_s / period + 1e-6).floor().max(0.0) as u64;
            self.accumulator_s -= wanted as f64 * period;
        }
        wanted += u64::from(std::mem::take(&mut self.pending_steps));

        let start = Instant::now();
        let mut ran: u32 = 0;
        let mut capped = false;
        while u64::from(ran) < wanted {
            if ran >= MAX_TICKS_PER_FRAME || (!deterministic && start.elapsed() > TICK_BUDGET) {
                capped = true;
                break;
            }
            self.sim.tick();
            self.timeline.push_sim(&mut self.sim);
            ran += 1;
        }
        if capped {
            // Drop the backlog: running late is shown, not caught up.
            self.accumulator_s = 0.0;
            self.capped_frames += 1;
        }
        self.capped_last_frame = capped;
        self.measure(ran, ran as f64 * period);
        ran
    }

    fn measure(&mut self, ticks: u32, sim_s: f64) {
        let now = Instant::now();
        let start = *self.rate_window_start.get_or_insert(now);
        self.rate_window_ticks += u64::from(ticks);
        self.rate_window_sim_s += sim_s;
        let wall = now.duration_since(start).as_secs_f64();
        if wall >= RATE_WINDOW_S {
            self.rates = Rates {
                real_time_factor: self.rate_window_sim_s / wall,
                ticks_per_s: self.rate_window_ticks as f64 / wall,
            };
            self.rate_window_start = Some(now);
            self.rate_window_ticks = 0;
            self.rate_window_sim_s = 0.0;
        }
    }

    /// The recorded history as one contiguous slice copy (for CSV export).
    pub fn history_vec(&self) -> Vec<Sample> {
        self.history().iter().copied().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn driver() -> SimDriver {
        SimDriver::new(Scenario::load("free").expect("built-in free loads"))
    }

    #[test]
    fn fixed_rate_independent_of_frame_rate() {
        let mut a = driver();
        let mut b = driver();
        for _ in 0..60 {
            a.advance(1.0 / 60.0, true);
        }
        for _ in 0..30 {
            b.advance(1.0 / 30.0, true);
        }
        assert_eq!(a.sim.ticks(), b.sim.ticks());
        assert!((a.sim.time_s() - 1.0).abs() <= a.sim.sample_period_s());
    }

    #[test]
    fn pause_and_single_step() {
        let mut d = driver();
        d.paused = true;
        assert_eq!(d.advance(1.0, true), 0);
        d.step_once();
        assert_eq!(d.advance(1.0, true), 1);
        assert_eq!(d.sim.ticks(), 1);
    }

    #[test]
    fn cap_is_reported_and_backlog_dropped() {
        let mut d = driver();
        d.set_speed(1e9);
        assert_eq!(d.speed, SPEED_RANGE.1);
        // 10x of 0.25 s (the clamp) at 10 ms = 250 ticks: under the cap.
        assert!(!d.capped_last_frame);
        d.advance(0.25, true);
        assert!(!d.capped_last_frame);
        let mut small = SimDriver::new({
            let mut s = Scenario::load("free").expect("free");
            s.control.sample_period_s = 1e-4;
            s
        });
        small.set_speed(10.0);
        assert_eq!(small.advance(0.25, true), MAX_TICKS_PER_FRAME);
        assert!(small.capped_last_frame);
        assert_eq!(small.capped_frames, 1);
    }

    #[test]
    fn real_time_factor_is_measured() {
        let mut d = driver();
        let mut last = Instant::now();
        let start = last;
        while start.elapsed().as_secs_f64() < 0.7 {
            std::thread::sleep(Duration::from_millis(15));
            let now = Instant::now();
            d.advance(now.duration_since(last).as_secs_f64(), false);
            last = now;
        }
        let r = d.rates();
        assert!((r.real_time_factor - 1.0).abs() < 0.1, "{r:?}");
        assert!((r.ticks_per_s - 100.0).abs() < 10.0, "{r:?}");
    }

    #[test]
    fn deterministic_runs_match() {
        let run = || {
            let mut d = driver();
            for f in 0..90 {
                let a = f as f64 * 0.05;
                d.apply_input(&OperatorInput {
                    target_m: Some([0.008 * a.cos(), 0.008 * a.sin(), 0.0]),
                    press_n: 2.0,
                    twist_n_m: 0.01 * a.sin(),
                });
                d.advance(1.0 / 60.0, true);
            }
            d.sim.sample()
        };
        assert_eq!(run(), run());
    }
}
