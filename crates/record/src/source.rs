//! [`Source`]: where a recording's frames come from, a simulation run
//! forward or a logged run read back.

use compliance_sim::run::replay::LoggedRun;
use compliance_sim::{Simulation, Snapshot};

/// Where the frames come from.
#[derive(Debug, Clone)]
pub enum Source {
    /// A simulation, run forward to each frame's time.
    Live(Box<Simulation>),
    /// A logged run: each frame shows the row nearest to its time.
    Replay(Box<LoggedRun>),
}

impl Source {
    /// The snapshot at `t_s` (a live simulation only moves forward: a time
    /// before its current one shows the current state).
    pub fn snapshot_at(&mut self, t_s: f64) -> Snapshot {
        match self {
            Source::Live(sim) => {
                sim.run_until(t_s);
                sim.snapshot()
            }
            Source::Replay(run) => run
                .snapshot_at(t_s)
                .expect("a loaded run has at least one row"),
        }
    }
}
