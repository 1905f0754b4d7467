//! A process-wide request to stop recording ([`request`]), set by the
//! binary's signal handler (Ctrl-C, SIGTERM, SIGHUP): every wait of the
//! crate that can block on another program (writing a frame to `ffmpeg`,
//! waiting for it to finish) polls it, so a stalled `ffmpeg` can never make
//! a recording deaf to signals.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks every recording of this process to stop (from a signal handler).
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Whether [`request`] was called.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
