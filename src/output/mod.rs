//! Output helpers shared by the commands and the app: files that are never
//! left half-written, the experiment CSV, the figures (the recorders are the
//! `compliance-record` crate).
//!
//! Nothing here knows about a subcommand or the window; commands and the app
//! depend on this module, never the other way round.

pub mod atomic;
pub mod csv;
pub mod interrupt;
pub mod paths;
pub mod plot;
pub mod stdio;

pub use atomic::{AtomicFile, ensure_dir, write_atomic};
pub use paths::{Named, check_paths, scenario_input};
