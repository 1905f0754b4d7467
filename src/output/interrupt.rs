//! Ctrl-C, SIGTERM and SIGHUP caught as a flag (`ctrlc`'s `termination`
//! feature), so that long commands stop between steps and drop their
//! temporary files instead of dying with them on disk.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A flag that Ctrl-C, SIGTERM and SIGHUP set. Call once per process.
pub fn catch_interrupts() -> Arc<AtomicBool> {
    let interrupted = Arc::new(AtomicBool::new(false));
    let flag = interrupted.clone();
    if let Err(e) = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst)) {
        log::warn!("cannot catch Ctrl-C ({e}); an interrupted run may leave a .partial- file");
    }
    interrupted
}

/// Whether `flag` was set.
pub fn is_set(flag: &AtomicBool) -> bool {
    flag.load(Ordering::SeqCst)
}
