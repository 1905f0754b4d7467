//! `compliance-display record`: render a scenario headless at a fixed frame
//! rate and write an animated GIF, APNG or MP4 (see [`crate::record`]).
//!
//! Time is simulated time only: frame `k` shows the simulation at `k / fps`
//! (the control ticks in between are run first), so the same command writes
//! the same file bit for bit, however fast the machine renders. Rendering (this
//! thread) and encoding (a second thread, fed through a bounded channel)
//! overlap.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use compliance_sim::replay::LoggedRun;
use compliance_sim::{Scenario, Simulation, Snapshot};
use indicatif::{ProgressBar, ProgressStyle};

use super::headless::{open_gpu, sample_count};
use super::view::{ViewArgs, ViewChoice};
use crate::output::record::{Format, MAX_FPS, Recorder};
use crate::output::{ensure_dir, write_atomic};

/// Longest recording accepted (s).
pub const MAX_DURATION_S: f64 = 600.0;
/// Without `--duration`: the scenario's duration, at most this (s).
pub const DEFAULT_MAX_DURATION_S: f64 = 20.0;
/// Frames rendered ahead of the encoder at most.
const QUEUE_FRAMES: usize = 3;
/// Frames (spread over the recording) a GIF palette is trained on.
const PALETTE_SAMPLES: u64 = 5;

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

/// Most pixels per frame (3840x2160): several frames are in memory at once.
pub const MAX_PIXELS: u64 = 3840 * 2160;

/// Checks `--size` beyond what `cli::parse_size` checks.
pub fn check_size((w, h): (u32, u32)) -> Result<()> {
    if w as u64 * h as u64 > MAX_PIXELS {
        bail!("--size {w}x{h} is more than {MAX_PIXELS} pixels (3840x2160) per frame");
    }
    Ok(())
}

/// Frames in `duration_s` at `fps`: frame `k` at `k / fps` for `k / fps < duration_s`.
pub fn frame_count(duration_s: f64, fps: u32) -> u64 {
    ((duration_s * fps as f64 - 1e-9).ceil() as u64).max(1)
}

/// A frame as a PNG (fast compression: these are for looking at).
fn frame_png(image: &image::RgbaImage) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, image.width(), image.height());
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    enc.set_compression(png::Compression::Fast);
    let mut w = enc.write_header()?;
    w.write_image_data(image.as_raw())?;
    w.finish()?;
    Ok(out)
}

/// Creates `dir` if needed and checks that files can be written in it.
fn check_frames_dir(dir: &Path) -> Result<()> {
    ensure_dir(dir)?;
    tempfile::tempfile_in(dir)
        .with_context(|| format!("{}: cannot write frames in this folder", dir.display()))?;
    Ok(())
}

/// Time spent by the encoder thread.
#[derive(Debug, Default, Clone, Copy)]
struct EncodeStats {
    encode: Duration,
    frames_png: Duration,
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

/// Runs `record`: check the arguments, open the output and the GPU, train
/// the GIF palette, render every frame while a second thread encodes, then
/// finish the file and report.
pub fn run(args: &RecordArgs) -> Result<()> {
    let started = Instant::now();
    // First, so that no Ctrl-C can leave the temporary file behind.
    let interrupted = super::interrupt::catch_interrupts();
    let plan = Plan::new(args)?;
    let created_frames_dir = args.frames_dir.as_ref().is_some_and(|d| !d.exists());
    if let Some(dir) = &args.frames_dir {
        check_frames_dir(dir)?;
    }
    let result = record(args, &plan, &interrupted, started);
    if result.is_err()
        && let Some(dir) = &args.frames_dir
    {
        remove_frames(dir, plan.frames, created_frames_dir);
    }
    result
}

/// Removes the frame PNGs a failed or interrupted run wrote into `dir` (and
/// `dir` itself when this run created it and it is left empty), so that
/// "nothing written" is true of `--frames` too.
fn remove_frames(dir: &Path, frames: u64, created: bool) {
    for k in 0..frames {
        let _ = std::fs::remove_file(dir.join(format!("frame_{k:05}.png")));
    }
    if created {
        let _ = std::fs::remove_dir(dir);
    }
}

/// The recording itself, once the arguments are checked.
fn record(
    args: &RecordArgs,
    plan: &Plan,
    interrupted: &Arc<AtomicBool>,
    started: Instant,
) -> Result<()> {
    // Opens the temporary output (and ffmpeg) before the GPU, so a bad folder
    // or a missing ffmpeg is reported at once.
    let mut recorder = Recorder::create(&args.out, plan.width, plan.height, args.fps)?;
    let gpu = open_gpu()?;
    let samples = sample_count(&gpu);
    let mut frames = FrameSource {
        renderer: gpu.renderer(samples)?,
        gpu: &gpu,
        source: plan.source.clone(),
        plan,
    };
    frames.renderer.set_map_inset(args.view.map);
    if interrupted.load(Ordering::SeqCst) {
        return Err(plan.stopped(0));
    }
    let palette_s = train_palette(&mut frames, &mut recorder, interrupted)?;
    let (tx, encoder) = spawn_encoder(recorder, args.frames_dir.clone())?;
    let rendered = render_frames(&mut frames, tx, interrupted);
    let (recorder, encoded) = encoder
        .join()
        .map_err(|_| anyhow::anyhow!("the encoder thread panicked"))?;
    // Dropping `recorder` on the error paths removes its temporary file.
    if rendered.interrupted || interrupted.load(Ordering::SeqCst) {
        drop(recorder);
        return Err(plan.stopped(rendered.frames));
    }
    if let Some(e) = rendered.error {
        return Err(e);
    }
    let stats = encoded?;
    let encoded_frames = recorder.frames();
    if encoded_frames != plan.frames {
        bail!(
            "only {encoded_frames} of {} frames were encoded",
            plan.frames
        );
    }
    let t_finish = Instant::now();
    let done = recorder.finish()?;
    let timing = Timing {
        wall_s: started.elapsed().as_secs_f64(),
        loop_s: rendered.loop_s,
        sim: rendered.sim,
        render: rendered.render,
        encode: stats,
        palette_s,
        finish_s: t_finish.elapsed().as_secs_f64(),
    };
    report(args, plan, &done, &timing, &gpu, samples);
    Ok(())
}

/// Where the frames come from.
#[derive(Clone)]
enum Source {
    /// A simulation, run forward to each frame's time.
    Live(Box<Simulation>),
    /// A logged run: each frame shows the row nearest to its time.
    Replay(Box<LoggedRun>),
}

impl Source {
    /// The snapshot at `t_s` (a live simulation only moves forward).
    fn snapshot_at(&mut self, t_s: f64) -> Snapshot {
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

/// The checked arguments: scenario, size, duration and frame count.
struct Plan {
    source: Source,
    format: Format,
    out: PathBuf,
    fps: u32,
    width: u32,
    height: u32,
    frames: u64,
    view: ViewChoice,
    has_frames_dir: bool,
}

impl Plan {
    fn new(args: &RecordArgs) -> Result<Self> {
        check_fps(args.fps)?;
        check_size(args.size)?;
        let format = Format::from_path(&args.out)?;
        if let Some(s) = &args.scenario {
            crate::output::refuse_overwriting_input(s, &args.out)?;
        }
        if let Some(d) = args.duration_s {
            check_duration(d)?;
        }
        let (source, duration_s) = match &args.replay {
            Some(csv) => {
                crate::output::refuse_overwriting_input(&csv.display().to_string(), &args.out)?;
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
        Ok(Self {
            source,
            format,
            out: args.out.clone(),
            fps: args.fps,
            width: args.size.0,
            height: args.size.1,
            frames: frame_count(duration_s, args.fps),
            view: args.view.choice,
            has_frames_dir: args.frames_dir.is_some(),
        })
    }

    /// Simulated time of frame `k` (s).
    fn frame_time(&self, k: u64) -> f64 {
        k as f64 / self.fps as f64
    }

    /// The error of a recording interrupted after `done` frames.
    fn stopped(&self, done: u64) -> anyhow::Error {
        anyhow::anyhow!(
            "interrupted after {done} of {} frames; nothing written to {}{}",
            self.frames,
            self.out.display(),
            if self.has_frames_dir {
                " nor to the --frames folder"
            } else {
                ""
            }
        )
    }
}

/// The simulation (or log) and the renderer that make the frames.
struct FrameSource<'a> {
    gpu: &'a compliance_render::Gpu,
    renderer: compliance_render::Renderer,
    source: Source,
    plan: &'a Plan,
}

impl FrameSource<'_> {
    /// Renders `snapshot`.
    fn render(
        gpu: &compliance_render::Gpu,
        renderer: &mut compliance_render::Renderer,
        plan: &Plan,
        snapshot: &Snapshot,
    ) -> Result<image::RgbaImage, compliance_render::RenderError> {
        let camera = plan.view.camera(snapshot);
        gpu.render_rgba(renderer, snapshot, &camera, plan.width, plan.height)
    }
}

/// A GIF's global palette: trained on frames spread over the recording (a
/// copy of the simulation runs ahead), so colours that appear later (force
/// arrows, trail) are in it. Returns the seconds it took (0 for other formats).
fn train_palette(
    frames: &mut FrameSource<'_>,
    recorder: &mut Recorder,
    interrupted: &AtomicBool,
) -> Result<f64> {
    let t = Instant::now();
    let (plan, n) = (frames.plan, frames.plan.frames);
    if plan.format != Format::Gif {
        return Ok(0.0);
    }
    let mut probe = frames.source.clone();
    let mut samples_rgba = Vec::new();
    let count = PALETTE_SAMPLES.min(n);
    for j in 0..count {
        let k = if count > 1 {
            j * (n - 1) / (count - 1)
        } else {
            0
        };
        samples_rgba.push(FrameSource::render(
            frames.gpu,
            &mut frames.renderer,
            plan,
            &probe.snapshot_at(plan.frame_time(k)),
        )?);
        if interrupted.load(Ordering::SeqCst) {
            return Err(plan.stopped(0));
        }
    }
    let refs: Vec<&[u8]> = samples_rgba.iter().map(|i| i.as_raw().as_slice()).collect();
    recorder.train_palette(&refs);
    Ok(t.elapsed().as_secs_f64())
}

/// The encoder thread's result: the recorder (to finish or drop) and its timing.
type EncoderThread = std::thread::JoinHandle<(Recorder, Result<EncodeStats>)>;

/// Starts the thread that encodes frames (and writes the PNG frames) as they come.
fn spawn_encoder(
    mut recorder: Recorder,
    frames_dir: Option<PathBuf>,
) -> Result<(SyncSender<(u64, image::RgbaImage)>, EncoderThread)> {
    let (tx, rx) = sync_channel::<(u64, image::RgbaImage)>(QUEUE_FRAMES);
    let encoder = std::thread::Builder::new()
        .name("record-encoder".into())
        .spawn(move || -> (Recorder, Result<EncodeStats>) {
            let mut stats = EncodeStats::default();
            let result = (|| {
                for (k, image) in rx {
                    let t = Instant::now();
                    recorder.push(image.as_raw())?;
                    stats.encode += t.elapsed();
                    if let Some(dir) = &frames_dir {
                        let t = Instant::now();
                        write_atomic(&dir.join(format!("frame_{k:05}.png")), &frame_png(&image)?)?;
                        stats.frames_png += t.elapsed();
                    }
                }
                Ok(stats)
            })();
            (recorder, result)
        })
        .context("cannot start the encoder thread")?;
    Ok((tx, encoder))
}

/// What the frame loop did.
struct Rendered {
    frames: u64,
    interrupted: bool,
    error: Option<anyhow::Error>,
    loop_s: f64,
    sim: Duration,
    render: Duration,
}

/// Renders every frame in order and hands it to the encoder, with a progress bar.
fn render_frames(
    frames: &mut FrameSource<'_>,
    tx: SyncSender<(u64, image::RgbaImage)>,
    interrupted: &AtomicBool,
) -> Rendered {
    let plan = frames.plan;
    let bar = progress_bar(plan.frames);
    let started = Instant::now();
    let mut out = Rendered {
        frames: 0,
        interrupted: false,
        error: None,
        loop_s: 0.0,
        sim: Duration::ZERO,
        render: Duration::ZERO,
    };
    for k in 0..plan.frames {
        if interrupted.load(Ordering::SeqCst) {
            out.interrupted = true;
            break;
        }
        let t = Instant::now();
        let snapshot = frames.source.snapshot_at(plan.frame_time(k));
        let t_render = Instant::now();
        out.sim += t_render - t;
        let image = match FrameSource::render(frames.gpu, &mut frames.renderer, plan, &snapshot) {
            Ok(i) => i,
            Err(e) => {
                out.error = Some(anyhow::Error::new(e).context(format!(
                    "rendering frame {k} (t = {:.3} s)",
                    plan.frame_time(k)
                )));
                break;
            }
        };
        out.render += t_render.elapsed();
        if tx.send((k, image)).is_err() {
            break; // the encoder stopped: its error is reported by the caller
        }
        out.frames += 1;
        bar.inc(1);
    }
    drop(tx);
    out.loop_s = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    out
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

/// Where the time went.
struct Timing {
    wall_s: f64,
    loop_s: f64,
    sim: Duration,
    render: Duration,
    encode: EncodeStats,
    palette_s: f64,
    finish_s: f64,
}

/// Prints what was written and where the time went.
fn report(
    args: &RecordArgs,
    plan: &Plan,
    done: &crate::output::record::Finished,
    t: &Timing,
    gpu: &compliance_render::Gpu,
    samples: u32,
) {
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
        t.wall_s,
        n as f64 / t.loop_s,
        t.loop_s,
        ms_per(t.sim, n),
        ms_per(t.render, n),
        ms_per(t.encode.encode, n),
        if args.frames_dir.is_some() {
            format!(" + frame PNG {:.1} ms", ms_per(t.encode.frames_png, n))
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
    fn frame_counts() {
        assert_eq!(frame_count(1.0, 5), 5);
        assert_eq!(frame_count(10.0, 30), 300);
        assert_eq!(frame_count(0.01, 5), 1);
        assert_eq!(frame_count(1.01, 5), 6);
        assert_eq!(frame_count(20.0, 15), 300);
    }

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
