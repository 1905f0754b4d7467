//! `compliance-display record`: render a scenario headless at a fixed frame
//! rate and write an animated GIF, APNG or MP4.
//!
//! The frame loop is `compliance-record`'s ([`record_frames`]): frame `k`
//! shows the simulation at `k / fps`, so the same command writes the same
//! file bit for bit, however fast the machine renders. This file checks the
//! arguments (in the CLI's option names), shows a progress bar, stops on
//! Ctrl-C and prints what was written and where the time went.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use compliance_record::{
    DEFAULT_MAX_DURATION_S, FramePlan, FramesDir, MAX_DURATION_S, MAX_FPS, MAX_PIXELS, RecordError,
    Recorded, Recorder, Source, Watcher, record_frames,
};
use compliance_sim::run::replay::LoggedRun;
use compliance_sim::{Scenario, Simulation};
use indicatif::{ProgressBar, ProgressStyle};

use super::headless::{open_gpu, sample_count};
use super::view::ViewArgs;
use crate::output::interrupt::is_set;
use crate::output::{Named, check_paths};

/// What `record` was asked to do.
#[derive(Debug, Clone)]
pub struct RecordArgs {
    /// Built-in scenario name or TOML path (`None`: explore, or with
    /// `replay` the built-in named like the CSV).
    pub scenario: Option<String>,
    /// A logged run (CSV) to record instead of simulating.
    pub replay: Option<PathBuf>,
    /// Output file (.gif, .png or .mp4).
    pub out: PathBuf,
    /// Frames per second.
    pub fps: u32,
    /// Frame size.
    pub size: (u32, u32),
    /// Simulated seconds; `None`: the scenario's, capped.
    pub duration_s: Option<f64>,
    /// Also write numbered PNG frames here.
    pub frames_dir: Option<PathBuf>,
    /// Camera and map inset.
    pub view: ViewArgs,
}

/// Checks `--fps`.
pub fn check_fps(fps: u32) -> Result<()> {
    if !(1..=MAX_FPS).contains(&fps) {
        bail!("--fps must be between 1 and {MAX_FPS}, got {fps}");
    }
    Ok(())
}

/// Checks `--duration`.
pub fn check_duration(d: f64) -> Result<()> {
    if !d.is_finite() || d <= 0.0 || d > MAX_DURATION_S {
        bail!("--duration must be more than 0 and at most {MAX_DURATION_S} s, got {d}");
    }
    Ok(())
}

/// Checks `--size` beyond what `cli::parse_size` checks.
pub fn check_size((w, h): (u32, u32)) -> Result<()> {
    if w as u64 * h as u64 > MAX_PIXELS {
        bail!("--size {w}x{h} is more than {MAX_PIXELS} pixels (3840x2160) per frame");
    }
    Ok(())
}

/// "2.79 MB", "14.2 kB".
fn human_size(bytes: u64) -> String {
    if bytes >= 1_000_000 {
        format!("{:.2} MB", bytes as f64 / 1e6)
    } else {
        format!("{:.1} kB", bytes as f64 / 1e3)
    }
}

fn ms_per(d: Duration, n: u64) -> f64 {
    d.as_secs_f64() * 1e3 / n.max(1) as f64
}

/// Runs `record`: check the arguments, open the output and the GPU, record
/// every frame (the GIF palette first) while a second thread encodes, then
/// report. On any error the `--frames` PNGs written so far are removed too.
pub fn run(args: &RecordArgs) -> Result<()> {
    let started = Instant::now();
    // First, so that no Ctrl-C can leave the temporary file behind.
    let interrupted = crate::output::interrupt::catch_interrupts();
    let plan = Plan::new(args)?;
    let frames_dir = match &args.frames_dir {
        Some(dir) => Some(FramesDir::prepare(dir)?),
        None => None,
    };
    let frames = plan.frames.frames;
    let result = record(args, plan, frames_dir.as_ref(), &interrupted, started);
    if result.is_err()
        && let Some(dir) = &frames_dir
    {
        dir.remove(frames);
    }
    result
}

/// The recording itself, once the arguments are checked.
fn record(
    args: &RecordArgs,
    plan: Plan,
    frames_dir: Option<&FramesDir>,
    interrupted: &AtomicBool,
    started: Instant,
) -> Result<()> {
    let Plan {
        source,
        frames: frame_plan,
        ..
    } = plan;
    // Opens the temporary output (and ffmpeg) before the GPU, so a bad folder
    // or a missing ffmpeg is reported at once.
    let recorder = Recorder::create(&args.out, frame_plan.width, frame_plan.height, args.fps)?;
    let gpu = open_gpu()?;
    let samples = sample_count(&gpu);
    let mut renderer = gpu.renderer(samples)?;
    let mut watch = Progress {
        interrupted,
        bar: None,
    };
    let recorded = record_frames(
        &gpu,
        &mut renderer,
        source,
        &frame_plan,
        recorder,
        frames_dir,
        &mut watch,
    );
    watch.finish();
    let recorded = recorded.map_err(|e| match e {
        RecordError::Interrupted { done, .. } => stopped(args, frame_plan.frames, done),
        e => e.into(),
    })?;
    report(
        args,
        &frame_plan,
        &recorded,
        started.elapsed().as_secs_f64(),
        &gpu,
        samples,
    );
    Ok(())
}

/// The error of a recording interrupted after `done` of `total` frames.
fn stopped(args: &RecordArgs, total: u64, done: u64) -> anyhow::Error {
    anyhow::anyhow!(
        "interrupted after {done} of {total} frames; nothing written to {}{}",
        args.out.display(),
        if args.frames_dir.is_some() {
            " nor to the --frames folder"
        } else {
            ""
        }
    )
}

/// The checked arguments: the source and the frames.
struct Plan {
    source: Source,
    frames: FramePlan,
}

impl Plan {
    fn new(args: &RecordArgs) -> Result<Self> {
        check_fps(args.fps)?;
        check_size(args.size)?;
        compliance_record::Format::from_path(&args.out)?;
        let mut inputs: Vec<Named> = args
            .scenario
            .as_deref()
            .and_then(crate::output::scenario_input)
            .map(|p| Named::new("--scenario", p))
            .into_iter()
            .collect();
        inputs.extend(args.replay.as_ref().map(|p| Named::new("--replay", p)));
        let frames = args.frames_dir.as_ref().map(|d| Named::new("--frames", d));
        check_paths(&inputs, &[Named::new("--out", &args.out)], frames.as_ref())?;
        if let Some(d) = args.duration_s {
            check_duration(d)?;
        }
        let (source, duration_s) = match &args.replay {
            Some(csv) => {
                let run = LoggedRun::open(csv, args.scenario.as_deref())?;
                let (t0, t1) = run.span_s();
                let logged_s = t1 - t0.min(0.0) + run.scenario.control.sample_period_s;
                let d = args
                    .duration_s
                    .unwrap_or_else(|| logged_s.min(DEFAULT_MAX_DURATION_S));
                if d > logged_s + 1e-9 {
                    bail!(
                        "{}: --duration {d} s is longer than the logged run ({t0:.3}..{t1:.3} s)",
                        csv.display()
                    );
                }
                (Source::Replay(Box::new(run)), d)
            }
            None => {
                let scenario = Scenario::load(args.scenario.as_deref().unwrap_or("explore"))?;
                let d = args
                    .duration_s
                    .unwrap_or(scenario.duration_s.min(DEFAULT_MAX_DURATION_S));
                (Source::Live(Box::new(Simulation::new(scenario))), d)
            }
        };
        let mut frames = FramePlan::new(args.fps, args.size, duration_s);
        frames.camera = args.view.choice;
        frames.map = args.view.map;
        Ok(Self { source, frames })
    }
}

/// Ctrl-C and the progress bar (frames, frames per second, ETA), shown from
/// the first frame of the loop (after the GIF palette) to its end.
struct Progress<'a> {
    interrupted: &'a AtomicBool,
    bar: Option<ProgressBar>,
}

impl Progress<'_> {
    fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

impl Watcher for Progress<'_> {
    fn stop(&mut self) -> bool {
        is_set(self.interrupted)
    }

    fn loop_started(&mut self, frames: u64) {
        self.bar = Some(progress_bar(frames));
    }

    fn rendered(&mut self, _k: u64) {
        if let Some(bar) = &self.bar {
            bar.inc(1);
        }
    }

    fn loop_done(&mut self) {
        self.finish();
    }
}

/// The progress bar of the frame loop: frames, frames per second, ETA.
fn progress_bar(n: u64) -> ProgressBar {
    let bar = ProgressBar::new(n);
    bar.set_style(
        ProgressStyle::with_template("recording {bar:30} {pos}/{len} frames  {fps}  eta {eta}")
            .map(|s| {
                s.with_key(
                    "fps",
                    |st: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                        let _ = write!(w, "{:.1} frames/s", st.per_sec());
                    },
                )
            })
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// Prints what was written and where the time went.
fn report(
    args: &RecordArgs,
    plan: &FramePlan,
    recorded: &Recorded,
    wall_s: f64,
    gpu: &compliance_render::Gpu,
    samples: u32,
) {
    let (done, t) = (&recorded.finished, &recorded.stats);
    let (n, fps) = (plan.frames, plan.fps);
    println!(
        "wrote {} ({}, {} frames, {}x{} at {fps} fps = {:.2} s simulated, {})",
        done.path.display(),
        done.format.name(),
        done.frames,
        plan.width,
        plan.height,
        n as f64 / fps as f64,
        human_size(done.bytes),
    );
    if let Some(dir) = &args.frames_dir {
        println!(
            "frames: {}/frame_00000.png .. frame_{:05}.png",
            dir.display(),
            n - 1
        );
    }
    println!(
        "timing: {:.1} s wall in all, {:.1} frames/s over the {:.1} s frame loop; per frame: sim {:.1} ms, render {:.1} ms \
         (incl. readback), encode {:.1} ms{} (second thread); palette {:.2} s, finish {:.2} s; {} MSAA {samples}x",
        wall_s,
        n as f64 / t.loop_s,
        t.loop_s,
        ms_per(t.sim, n),
        ms_per(t.render, n),
        ms_per(t.encode, n),
        if args.frames_dir.is_some() {
            format!(" + frame PNG {:.1} ms", ms_per(t.frames_png, n))
        } else {
            String::new()
        },
        t.palette_s,
        t.finish_s,
        gpu.adapter_name(),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits() {
        assert!(
            check_fps(0).is_err()
                && check_fps(121).is_err()
                && check_fps(1).is_ok()
                && check_fps(120).is_ok()
        );
        assert!(
            check_duration(0.0).is_err()
                && check_duration(-1.0).is_err()
                && check_duration(f64::NAN).is_err()
        );
        assert!(check_duration(600.0).is_ok() && check_duration(600.1).is_err());
        assert!(check_size((3840, 2160)).is_ok() && check_size((4000, 4000)).is_err());
    }
}
