//! Ctrl-C, SIGTERM and SIGHUP caught as a flag (`ctrlc`'s `termination`
//! feature), so that long commands stop between steps and drop their
//! temporary files instead of dying with them on disk. The same flag stops
//! a recording's waits on `ffmpeg` ([`compliance_record::cancel`]) and the
//! app's scripted run (`gui --frames`).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A flag that Ctrl-C, SIGTERM and SIGHUP set. Call once per process.
pub fn catch_interrupts() -> Arc<AtomicBool> {
    let interrupted = Arc::new(AtomicBool::new(false));
    let flag = interrupted.clone();
    let handler = move || {
        flag.store(true, Ordering::SeqCst);
        // Waits on ffmpeg poll this one (compliance_record::cancel).
        compliance_record::cancel::request();
    };
    if let Err(e) = ctrlc::set_handler(handler) {
        log::warn!("cannot catch Ctrl-C ({e}); an interrupted run may leave a .partial- file");
    }
    interrupted
}

/// Whether `flag` was set.
pub fn is_set(flag: &AtomicBool) -> bool {
    flag.load(Ordering::SeqCst)
}
