//! Recordings of compliance-display runs: animated GIF, APNG and H.264 MP4
//! (through `ffmpeg`), written atomically, from frames rendered headless.
//!
//! * [`Recorder`] encodes RGBA frames of one size at a fixed rate into the
//!   format of the output's extension ([`Format`]). The file appears only
//!   when [`Recorder::finish`] succeeds ([`AtomicFile`]): an error or a
//!   dropped recorder removes the temporary file (and stops `ffmpeg`).
//! * [`record_frames`] is the frame loop of `compliance-display record` and
//!   of the Python module's `record`: frame `k` of a [`FramePlan`] is the
//!   [`Source`] (a simulation or a logged run) at `start_s + k / fps`, drawn
//!   by `compliance-render`; a GIF's palette is trained on frames spread over
//!   the recording; a [`Watcher`] can stop it (Ctrl-C) and see progress.
//!
//! ```no_run
//! use compliance_record::{FramePlan, Recorder, Source, record_frames};
//! use compliance_sim::{Scenario, Simulation};
//!
//! let scenario = Scenario::load("fig7")?;
//! let plan = FramePlan::new(30, (640, 360), 3.0);
//! let recorder = Recorder::create("fig7.gif".as_ref(), plan.width, plan.height, plan.fps)?;
//! let gpu = compliance_render::Gpu::headless()?;
//! let mut renderer = gpu.renderer(gpu.sample_count_from_env())?;
//! let source = Source::Live(Box::new(Simulation::new(scenario)));
//! let done = record_frames(&gpu, &mut renderer, source, &plan, recorder, None, &mut ())?;
//! println!("{} frames, {} bytes", done.finished.frames, done.finished.bytes);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The crate knows no command line and no window; the binary keeps its
//! argument checks, progress bar and report, the Python module its own.
#![warn(missing_docs)]

mod apng;
mod atomic;
pub mod cancel;
mod changed;
mod error;
mod format;
mod frame_loop;
mod frames_dir;
mod gif;
mod mp4;
mod plan;
mod recorder;
mod source;

pub use atomic::{AtomicFile, PARTIAL_PREFIX, remove_stale_partials, write_atomic};
pub use error::{EncodeError, RecordError};
pub use format::Format;
pub use frame_loop::{Recorded, Stats, Watcher, record_frames};
pub use frames_dir::FramesDir;
pub use plan::{
    DEFAULT_MAX_DURATION_S, FramePlan, MAX_DURATION_S, MAX_FPS, MAX_PIXELS, frame_count,
};
pub use recorder::{Finished, Recorder};
pub use source::Source;
