//! Playback over the session's timeline: scrubbing back, replaying at the
//! set speed, stepping by ticks and returning to live.
//!
//! While the cursor is on a stored tick the live simulation does not run:
//! play, pause, step and speed move the cursor instead, and playing into
//! the newest stored tick goes back to live (a logged run with no live
//! simulation stops at its last row). Edits of the field or the parameters
//! are refused while scrubbed back (see `Model::refuse_edit_when_scrubbed`):
//! the session is not forked.

use super::sim_driver::SimDriver;

impl SimDriver {
    /// Whether the view shows a stored tick rather than the live simulation.
    pub fn is_replaying(&self) -> bool {
        self.cursor.is_some()
    }

    /// The time shown (s): the cursor's tick or the live simulation's.
    pub fn shown_time_s(&self) -> f64 {
        self.cursor
            .and_then(|i| self.timeline.samples().get(i))
            .map_or(self.sim.time_s(), |s| s.t_s)
    }

    /// Shows stored tick `index` (clamped), paused: what dragging the
    /// timeline does. Beyond the newest tick of a live session: live.
    pub fn seek_index(&mut self, index: usize) {
        let Some(last) = self.timeline.len().checked_sub(1) else {
            return;
        };
        if index >= last && !self.log_only {
            self.go_live();
            return;
        }
        self.cursor = Some(index.min(last));
        self.paused = true;
        self.accumulator_s = 0.0;
    }

    /// Shows the stored tick nearest to `t_s` (see [`Self::seek_index`]).
    pub fn seek_time(&mut self, t_s: f64) {
        if let Some(i) = self.timeline.index_at(t_s) {
            self.seek_index(i);
        }
    }

    /// Back to the live simulation, running (a logged run: its last row).
    pub fn go_live(&mut self) {
        if self.log_only {
            self.cursor = self.timeline.len().checked_sub(1);
            return;
        }
        self.cursor = None;
        self.paused = false;
        self.accumulator_s = 0.0;
    }

    /// Moves by `ticks` (negative: back). From live, back enters replay;
    /// forward while live and paused runs that many control ticks.
    pub fn step_by(&mut self, ticks: i64) {
        match self.cursor {
            None if ticks < 0 => {
                let last = self.timeline.len().saturating_sub(1) as i64;
                self.seek_index((last + ticks).max(0) as usize);
            }
            None => {
                for _ in 0..ticks.min(i64::from(u32::MAX)) {
                    self.step_once();
                }
            }
            Some(i) => {
                let to = (i as i64 + ticks).max(0) as usize;
                let paused = self.paused;
                self.seek_index(to);
                // Stepping keeps playing if it was.
                if self.cursor.is_some() {
                    self.paused = paused;
                }
            }
        }
    }

    /// One frame of replay: `dt` of real time at the set speed moves the
    /// cursor by whole ticks; returns the ticks moved.
    pub(super) fn advance_replay(&mut self, i: usize, dt: f64) -> u32 {
        let period = self.sim.sample_period_s();
        let mut ticks = u64::from(std::mem::take(&mut self.pending_steps));
        if self.paused {
            self.accumulator_s = 0.0;
        } else {
            self.accumulator_s += dt * self.speed;
            let n = (self.accumulator_s / period + 1e-6).floor().max(0.0) as u64;
            self.accumulator_s -= n as f64 * period;
            ticks += n;
        }
        if ticks == 0 {
            return 0;
        }
        let last = self.timeline.len().saturating_sub(1);
        let to = i.saturating_add(ticks as usize);
        if to >= last {
            if self.log_only {
                self.cursor = Some(last);
                self.paused = true;
            } else {
                self.go_live();
            }
        } else {
            self.cursor = Some(to);
        }
        ticks.min(u64::from(u32::MAX)) as u32
    }
}

#[cfg(test)]
mod tests {
    use compliance_sim::Scenario;

    use super::*;

    fn driver(seconds: f64) -> SimDriver {
        let mut d = SimDriver::new(Scenario::load("fig7").expect("built-in"));
        for _ in 0..(seconds * 60.0) as usize {
            d.advance(1.0 / 60.0, true);
        }
        d
    }

    #[test]
    fn scrubbing_back_shows_the_stored_tick_and_freezes_the_live_run() {
        let mut d = driver(2.0);
        let live_ticks = d.sim.ticks();
        d.seek_time(0.5);
        assert!(d.is_replaying() && d.paused);
        assert!((d.shown_time_s() - 0.5).abs() < 1e-9);
        assert!((d.snapshot().time_s - 0.5).abs() < 1e-9);
        assert_eq!(d.shown_len(), 51);
        for _ in 0..30 {
            d.advance(1.0 / 60.0, true);
        }
        assert_eq!(d.sim.ticks(), live_ticks, "the live run waits");
        d.step_by(1);
        assert!((d.shown_time_s() - 0.51).abs() < 1e-9);
        d.step_by(-100);
        assert!((d.shown_time_s() - 0.0).abs() < 1e-9);
    }

    #[test]
    fn playing_replays_at_speed_and_returns_to_live() {
        let mut d = driver(2.0);
        d.seek_time(1.0);
        d.paused = false;
        d.set_speed(2.0);
        for _ in 0..30 {
            d.advance(1.0 / 60.0, true);
        }
        // Half a second of real time at 2x: one second of the session.
        assert!(
            (d.shown_time_s() - 2.0).abs() < 0.011 || !d.is_replaying(),
            "{}",
            d.shown_time_s()
        );
        for _ in 0..30 {
            d.advance(1.0 / 60.0, true);
        }
        assert!(!d.is_replaying(), "played into live");
        let t = d.sim.time_s();
        d.advance(0.1, true);
        assert!(d.sim.time_s() > t, "live runs again");
    }

    #[test]
    fn stepping_back_from_live_and_live_button() {
        let mut d = driver(1.0);
        d.step_by(-100);
        assert!(d.is_replaying());
        assert!((d.shown_time_s() - 0.0).abs() < 1e-9);
        d.go_live();
        assert!(!d.is_replaying() && !d.paused);
    }
}
