//! `record`: an animation of a simulation, scenario or logged run, written
//! by `compliance-record` as `compliance-display record` writes it.

use std::path::{Path, PathBuf};

use compliance_record::{
    DEFAULT_MAX_DURATION_S, Format, FramePlan, FramesDir, MAX_DURATION_S, MAX_FPS, MAX_PIXELS,
    RecordError, Recorded, Recorder, Source, Watcher, record_frames,
};
use compliance_sim::run::replay::LoggedRun;
use compliance_sim::{Scenario, Simulation};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{bad_argument, scenario_error};
use crate::render::{camera_choice, with_headless};
use crate::scenario::PyScenario;
use crate::simulation::PySimulation;

/// Largest frame side accepted (px), as the CLI's `--size`.
const MAX_SIDE_PX: i64 = 16384;

/// Records an animation headless, as `compliance-display record` does, and
/// returns ``{"path", "format", "frames", "bytes", "fps", "size", "duration_s"}``.
///
/// `source` is a `Scenario` or a scenario name or TOML path (simulated from
/// t = 0: frame k shows t = k / fps, the frames of the CLI's `record`), or a
/// `Simulation` (recorded from its current time on a copy; the simulation
/// itself does not move). With `replay` (a run's CSV, from `experiment` or the
/// app), the logged run is recorded instead, drawn with `source` as its
/// scenario (`None`: the built-in named like the file).
///
/// `path` ends in `.gif` (animated GIF, palette trained over the recording),
/// `.png` (APNG, lossless) or `.mp4` (H.264 through `ffmpeg`, which must be on
/// PATH). The file appears only when complete: frames go to a temporary file
/// in the same folder, removed on any error or Ctrl-C. `duration_s`: simulated
/// seconds (default: the scenario's duration, at most 20 s; a replay's logged
/// span); `fps`: 1..=120; `size`: (width, height) px; `view`, `camera` and
/// `map` as in `render`; `frames_dir`: also write every frame there as
/// `frame_00000.png`, ... (removed again on an error).
///
/// The GIL is released while recording; Ctrl-C stops it (KeyboardInterrupt,
/// nothing written). Raises ValueError naming the argument (`path`, `fps`,
/// `size`, `duration_s`, `view`, `camera`), ScenarioError for a bad scenario,
/// FileNotFoundError or OSError when the folder cannot be written, and
/// RuntimeError when there is no GPU adapter or, for `.mp4`, no ffmpeg.
#[pyfunction]
#[pyo3(signature = (
    source, path, duration_s = None, fps = 30, size = (640, 360), view = "iso",
    camera = None, map = true, frames_dir = None, replay = None
))]
#[allow(clippy::too_many_arguments)] // the CLI's options, as keywords
pub fn record<'py>(
    py: Python<'py>,
    source: Option<&Bound<'py, PyAny>>,
    path: PathBuf,
    duration_s: Option<f64>,
    fps: i64,
    size: (i64, i64),
    view: &str,
    camera: Option<(f32, f32, f32)>,
    map: bool,
    frames_dir: Option<PathBuf>,
    replay: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let format = Format::from_path(&path).map_err(|e| bad_argument("path", e))?;
    if path.is_dir() {
        return Err(bad_argument(
            "path",
            format!("{} is a folder, not a file name", path.display()),
        ));
    }
    let fps = check_fps(fps)?;
    let size = check_size(size)?;
    if let Some(d) = duration_s {
        check_duration(d)?;
    }
    let (source, start_s, default_s) = frames_source(py, source, replay.as_deref(), &path)?;
    let duration_s = duration_s.unwrap_or(default_s);
    if let Source::Replay(_) = &source
        && duration_s > default_s + 1e-9
    {
        return Err(bad_argument(
            "duration_s",
            format!("{duration_s} s is longer than the logged run ({default_s:.3} s)"),
        ));
    }
    let mut plan = FramePlan::new(fps, size, duration_s);
    plan.start_s = start_s;
    plan.camera = camera_choice(view, camera)?;
    plan.map = map;
    let frames_dir = match &frames_dir {
        Some(dir) => Some(FramesDir::prepare(dir).map_err(|e| os_error("frames_dir", &e))?),
        None => None,
    };
    let outcome = py.detach(|| {
        let mut watch = Signals { raised: None };
        let result = run(&path, source, &plan, frames_dir.as_ref(), &mut watch);
        // A signal seen at any point wins, even where the frame loop then
        // ended normally (it was seen in CI: the run returned Ok and the
        // KeyboardInterrupt was lost): Ctrl-C leaves no file.
        if let Some(raised) = watch.raised.take() {
            if let Ok(done) = &result {
                let _ = std::fs::remove_file(&done.finished.path);
            }
            if let Some(dir) = &frames_dir {
                dir.remove(plan.frames);
            }
            return Err(raised);
        }
        if result.is_err()
            && let Some(dir) = &frames_dir
        {
            dir.remove(plan.frames);
        }
        // Exceptions are made lazily: no GIL needed here. A signal's own
        // exception (KeyboardInterrupt) goes before the error it caused.
        result.map_err(|e| match (watch.raised, e) {
            (Some(raised), _) => raised,
            (None, Failure::Gpu(why)) => PyRuntimeError::new_err(why),
            (None, Failure::Record(e)) => record_error(&e),
        })
    });
    let done = outcome?;
    let d = PyDict::new(py);
    d.set_item("path", done.finished.path.display().to_string())?;
    d.set_item("format", format.id())?;
    d.set_item("frames", done.finished.frames)?;
    d.set_item("bytes", done.finished.bytes)?;
    d.set_item("fps", fps)?;
    d.set_item("size", size)?;
    d.set_item("duration_s", plan.span_s())?;
    Ok(d)
}

/// Why a recording failed, before it is a Python exception.
enum Failure {
    /// No GPU adapter (or no renderer on it).
    Gpu(String),
    /// The recorder or the frame loop.
    Record(RecordError),
}

/// Opens the output (and ffmpeg) before the GPU, as the CLI does, then
/// records. Without the GIL.
fn run(
    path: &Path,
    source: Source,
    plan: &FramePlan,
    frames_dir: Option<&FramesDir>,
    watch: &mut Signals,
) -> Result<Recorded, Failure> {
    let recorder =
        Recorder::create(path, plan.width, plan.height, plan.fps).map_err(Failure::Record)?;
    with_headless(|gpu, renderer| {
        record_frames(gpu, renderer, source, plan, recorder, frames_dir, watch)
    })
    .map_err(Failure::Gpu)?
    .map_err(Failure::Record)
}

/// Stops the recording when Python has a signal to raise (Ctrl-C): checked
/// before each frame, taking the GIL for a moment. Only the main thread
/// sees signals; a recording in another thread runs to its end.
struct Signals {
    raised: Option<PyErr>,
}

impl Watcher for Signals {
    fn stop(&mut self) -> bool {
        if self.raised.is_none()
            && let Err(e) = Python::attach(|py| py.check_signals())
        {
            self.raised = Some(e);
        }
        self.raised.is_some()
    }
}

/// The frames' source, the time of frame 0 and the default duration (s).
fn frames_source(
    py: Python<'_>,
    source: Option<&Bound<'_, PyAny>>,
    replay: Option<&Path>,
    out: &Path,
) -> PyResult<(Source, f64, f64)> {
    if let Some(csv) = replay {
        refuse_overwriting(csv, out)?;
        let scenario = match source {
            None => None,
            Some(s) => Some(scenario_of(py, s, out)?),
        };
        let run = match scenario {
            Some(s) => LoggedRun::load(csv, s),
            None => LoggedRun::open(csv, None),
        }
        .map_err(|e| bad_argument("replay", e))?;
        let (t0, t1) = run.span_s();
        let logged_s = t1 - t0.min(0.0) + run.scenario.control.sample_period_s;
        return Ok((Source::Replay(Box::new(run)), 0.0, logged_s));
    }
    let Some(source) = source else {
        return Err(PyTypeError::new_err(
            "record: source must be a Simulation, a Scenario or a scenario name (None only with replay=)",
        ));
    };
    if let Ok(sim) = source.cast::<PySimulation>() {
        let sim = sim
            .try_borrow()
            .map_err(|_| {
                PyRuntimeError::new_err("record: the Simulation is being stepped by another thread")
            })?
            .clone_sim();
        let default_s = sim.scenario.duration_s.min(DEFAULT_MAX_DURATION_S);
        let start_s = sim.time_s();
        return Ok((Source::Live(Box::new(sim)), start_s, default_s));
    }
    let scenario = scenario_of(py, source, out)?;
    let default_s = scenario.duration_s.min(DEFAULT_MAX_DURATION_S);
    Ok((
        Source::Live(Box::new(Simulation::new(scenario))),
        0.0,
        default_s,
    ))
}

/// A `Scenario`, or a name or path loaded as one.
fn scenario_of(py: Python<'_>, source: &Bound<'_, PyAny>, out: &Path) -> PyResult<Scenario> {
    if let Ok(s) = source.cast::<PyScenario>() {
        return Ok(s.borrow().scenario.clone());
    }
    if let Ok(name) = source.extract::<String>() {
        refuse_overwriting(Path::new(&name), out)?;
        return Scenario::load(&name).map_err(|e| scenario_error(py, &e));
    }
    Err(PyTypeError::new_err(
        "record: source must be a Simulation, a Scenario or a scenario name or path",
    ))
}

/// A ValueError when `out` is the file `input` (a scenario or a log).
fn refuse_overwriting(input: &Path, out: &Path) -> PyResult<()> {
    if let (Ok(a), Ok(b)) = (input.canonicalize(), out.canonicalize())
        && a == b
    {
        return Err(bad_argument(
            "path",
            format!(
                "{}: the recording would overwrite the file it is made from",
                out.display()
            ),
        ));
    }
    Ok(())
}

/// `fps` within 1..=MAX_FPS.
fn check_fps(fps: i64) -> PyResult<u32> {
    if !(1..=MAX_FPS as i64).contains(&fps) {
        return Err(bad_argument(
            "fps",
            format!("must be between 1 and {MAX_FPS} frames/s, got {fps}"),
        ));
    }
    Ok(fps as u32)
}

/// `size` with each side 1..=16384 px and at most `MAX_PIXELS` pixels.
fn check_size((w, h): (i64, i64)) -> PyResult<(u32, u32)> {
    if !(1..=MAX_SIDE_PX).contains(&w) || !(1..=MAX_SIDE_PX).contains(&h) {
        return Err(bad_argument(
            "size",
            format!("({w}, {h}): each side must be 1..={MAX_SIDE_PX} pixels"),
        ));
    }
    if (w * h) as u64 > MAX_PIXELS {
        return Err(bad_argument(
            "size",
            format!("({w}, {h}) is more than {MAX_PIXELS} pixels (3840x2160) per frame"),
        ));
    }
    Ok((w as u32, h as u32))
}

/// `duration_s` in (0, MAX_DURATION_S].
fn check_duration(d: f64) -> PyResult<()> {
    if !d.is_finite() || d <= 0.0 || d > MAX_DURATION_S {
        return Err(bad_argument(
            "duration_s",
            format!("must be more than 0 and at most {MAX_DURATION_S} s, got {d}"),
        ));
    }
    Ok(())
}

/// An error and its sources, `outer: inner: ...`.
fn with_sources(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

/// A filesystem error about `argument` as FileNotFoundError or OSError.
fn os_error(argument: &str, e: &RecordError) -> PyErr {
    let text = format!("{argument}: {}", with_sources(e));
    match e {
        RecordError::NoFolder { .. } => PyFileNotFoundError::new_err(text),
        _ => PyOSError::new_err(text),
    }
}

/// The exception of a failed recording.
fn record_error(e: &RecordError) -> PyErr {
    match e {
        RecordError::UnknownExtension { .. }
        | RecordError::NoExtension(_)
        | RecordError::IsFolder(_) => bad_argument("path", with_sources(e)),
        RecordError::FrameRate(_) => bad_argument("fps", with_sources(e)),
        RecordError::EmptyFrame(..) | RecordError::GifTooLarge(..) => {
            bad_argument("size", with_sources(e))
        }
        RecordError::NoFolder { .. }
        | RecordError::CannotWrite { .. }
        | RecordError::Write { .. }
        | RecordError::Flush { .. }
        | RecordError::Rename { .. } => os_error("path", e),
        RecordError::FramesFolder { .. } | RecordError::FramesNotWritable { .. } => {
            os_error("frames_dir", e)
        }
        // No ffmpeg (the message says so), rendering, encoding.
        _ => PyRuntimeError::new_err(with_sources(e)),
    }
}
