//! [`record_frames`]: render every frame of a [`FramePlan`] from a
//! [`Source`] headless and encode it, the loop behind
//! `compliance-display record` and the Python module's `record`.
//!
//! Time is simulated time only: frame `k` shows the source at
//! `plan.frame_time(k)` (the control ticks in between are run first), so the
//! same plan writes the same file bit for bit, however fast the machine
//! renders. Rendering (the calling thread) and encoding (a second thread, fed
//! through a bounded channel) overlap. A GIF's global palette is trained
//! first, on frames spread over the recording.

use std::sync::mpsc::{SyncSender, sync_channel};
use std::time::{Duration, Instant};

use compliance_render::{Gpu, Renderer};
use compliance_sim::Snapshot;

use crate::{Finished, Format, FramePlan, FramesDir, RecordError, Recorder, Source};

/// Frames rendered ahead of the encoder at most.
const QUEUE_FRAMES: usize = 3;
/// Frames (spread over the recording) a GIF palette is trained on.
const PALETTE_SAMPLES: u64 = 5;

/// What the caller sees of a recording in progress: a stop check (Ctrl-C)
/// and a progress report.
pub trait Watcher {
    /// Polled before each frame, during palette training and once after the
    /// last frame: `true` stops the recording, which then writes nothing and
    /// fails with [`RecordError::Interrupted`].
    fn stop(&mut self) -> bool;

    /// The frame loop starts (after the GIF palette): `frames` frames to come.
    fn loop_started(&mut self, _frames: u64) {}

    /// Frame `k` was rendered and handed to the encoder.
    fn rendered(&mut self, _k: u64) {}

    /// The frame loop ended (the encoder may still be finishing).
    fn loop_done(&mut self) {}
}

/// A watcher that never stops and shows nothing.
impl Watcher for () {
    fn stop(&mut self) -> bool {
        false
    }
}

/// Where the time of a recording went.
#[derive(Debug, Default, Clone, Copy)]
pub struct Stats {
    /// Training the GIF palette (s; 0 for other formats).
    pub palette_s: f64,
    /// The frame loop, rendering and encoding overlapped (s).
    pub loop_s: f64,
    /// Simulating up to the frames' times.
    pub sim: Duration,
    /// Rendering, read-back included.
    pub render: Duration,
    /// Encoding (the second thread).
    pub encode: Duration,
    /// Writing the PNG frames of a [`FramesDir`] (the second thread).
    pub frames_png: Duration,
    /// Finishing the file (s).
    pub finish_s: f64,
}

/// A finished recording and its timing.
#[derive(Debug, Clone)]
pub struct Recorded {
    /// What was written.
    pub finished: Finished,
    /// Where the time went.
    pub stats: Stats,
}

/// Records `plan`'s frames of `source` into `recorder` (which must have the
/// plan's size and rate) with `renderer` on `gpu`, and finishes the file;
/// with `frames_dir`, every frame is also written there as a PNG. On any
/// error nothing is left at the recorder's path (the caller removes the PNG
/// frames: [`FramesDir::remove`]).
pub fn record_frames(
    gpu: &Gpu,
    renderer: &mut Renderer,
    source: Source,
    plan: &FramePlan,
    mut recorder: Recorder,
    frames_dir: Option<&FramesDir>,
    watcher: &mut dyn Watcher,
) -> Result<Recorded, RecordError> {
    let path = recorder.path().to_path_buf();
    let stopped = |done: u64| RecordError::Interrupted {
        done,
        total: plan.frames,
        path: path.clone(),
    };
    renderer.set_map_inset(plan.map);
    let mut frames = Frames {
        gpu,
        renderer,
        source,
        plan,
    };
    if watcher.stop() {
        return Err(stopped(0));
    }
    let palette_s = train_palette(&mut frames, &mut recorder, watcher)?;
    let (tx, encoder) = spawn_encoder(recorder, frames_dir.cloned())?;
    let rendered = render_all(&mut frames, tx, watcher);
    watcher.loop_done();
    let (recorder, encoded) = encoder.join().map_err(|_| RecordError::EncoderPanicked)?;
    // Dropping `recorder` on the error paths removes its temporary file.
    if rendered.interrupted || watcher.stop() {
        drop(recorder);
        return Err(stopped(rendered.frames));
    }
    if let Some(e) = rendered.error {
        return Err(e);
    }
    let encoded = encoded?;
    if recorder.frames() != plan.frames {
        return Err(RecordError::Incomplete {
            encoded: recorder.frames(),
            total: plan.frames,
        });
    }
    let t_finish = Instant::now();
    let finished = recorder.finish()?;
    Ok(Recorded {
        finished,
        stats: Stats {
            palette_s,
            loop_s: rendered.loop_s,
            sim: rendered.sim,
            render: rendered.render,
            encode: encoded.encode,
            frames_png: encoded.frames_png,
            finish_s: t_finish.elapsed().as_secs_f64(),
        },
    })
}

/// The source and the renderer that make the frames.
struct Frames<'a> {
    gpu: &'a Gpu,
    renderer: &'a mut Renderer,
    source: Source,
    plan: &'a FramePlan,
}

impl Frames<'_> {
    /// Renders `snapshot` through the plan's camera.
    fn render(
        &mut self,
        snapshot: &Snapshot,
    ) -> Result<image::RgbaImage, compliance_render::RenderError> {
        let camera = self.plan.camera.camera(snapshot);
        self.gpu.render_rgba(
            self.renderer,
            snapshot,
            &camera,
            self.plan.width,
            self.plan.height,
        )
    }
}

/// A GIF's global palette: trained on frames spread over the recording (a
/// copy of the source runs ahead), so colours that appear later (force
/// arrows, trail) are in it. Returns the seconds it took (0 for other formats).
fn train_palette(
    frames: &mut Frames<'_>,
    recorder: &mut Recorder,
    watcher: &mut dyn Watcher,
) -> Result<f64, RecordError> {
    let t = Instant::now();
    let plan = frames.plan;
    let n = plan.frames;
    if recorder.format() != Format::Gif {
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
        let t_s = plan.frame_time(k);
        let snapshot = probe.snapshot_at(t_s);
        let image = frames.render(&snapshot).map_err(RecordError::Palette)?;
        samples_rgba.push(image);
        if watcher.stop() {
            return Err(RecordError::Interrupted {
                done: 0,
                total: n,
                path: recorder.path().to_path_buf(),
            });
        }
    }
    let refs: Vec<&[u8]> = samples_rgba.iter().map(|i| i.as_raw().as_slice()).collect();
    recorder.train_palette(&refs);
    Ok(t.elapsed().as_secs_f64())
}

/// Time spent by the encoder thread.
#[derive(Debug, Default, Clone, Copy)]
struct EncodeStats {
    encode: Duration,
    frames_png: Duration,
}

/// The encoder thread's result: the recorder (to finish or drop) and its timing.
type EncoderThread = std::thread::JoinHandle<(Recorder, Result<EncodeStats, RecordError>)>;

/// Starts the thread that encodes frames (and writes the PNG frames) as they come.
fn spawn_encoder(
    mut recorder: Recorder,
    frames_dir: Option<FramesDir>,
) -> Result<(SyncSender<(u64, image::RgbaImage)>, EncoderThread), RecordError> {
    let (tx, rx) = sync_channel::<(u64, image::RgbaImage)>(QUEUE_FRAMES);
    let encoder = std::thread::Builder::new()
        .name("record-encoder".into())
        .spawn(move || {
            let mut stats = EncodeStats::default();
            let result = (|| {
                for (k, image) in rx {
                    let t = Instant::now();
                    recorder.push(image.as_raw())?;
                    stats.encode += t.elapsed();
                    if let Some(dir) = &frames_dir {
                        let t = Instant::now();
                        dir.write(k, &image)?;
                        stats.frames_png += t.elapsed();
                    }
                }
                Ok(stats)
            })();
            (recorder, result)
        })
        .map_err(RecordError::ThreadSpawn)?;
    Ok((tx, encoder))
}

/// What the frame loop did.
struct Rendered {
    frames: u64,
    interrupted: bool,
    error: Option<RecordError>,
    loop_s: f64,
    sim: Duration,
    render: Duration,
}

/// Renders every frame in order and hands it to the encoder.
fn render_all(
    frames: &mut Frames<'_>,
    tx: SyncSender<(u64, image::RgbaImage)>,
    watcher: &mut dyn Watcher,
) -> Rendered {
    let plan = frames.plan;
    watcher.loop_started(plan.frames);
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
        if watcher.stop() {
            out.interrupted = true;
            break;
        }
        let t = Instant::now();
        let t_s = plan.frame_time(k);
        let snapshot = frames.source.snapshot_at(t_s);
        let t_render = Instant::now();
        out.sim += t_render - t;
        let image = match frames.render(&snapshot) {
            Ok(i) => i,
            Err(source) => {
                out.error = Some(RecordError::Render {
                    frame: k,
                    t_s,
                    source,
                });
                break;
            }
        };
        out.render += t_render.elapsed();
        if tx.send((k, image)).is_err() {
            break; // the encoder stopped: its error is reported by the caller
        }
        out.frames += 1;
        watcher.rendered(k);
    }
    drop(tx);
    out.loop_s = started.elapsed().as_secs_f64();
    out
}
