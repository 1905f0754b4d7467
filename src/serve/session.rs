//! The app thread and the encoder thread of a `serve` session.
//!
//! The app thread owns the app ([`Offscreen`]): each tick it takes the
//! queued input, advances the simulation by the wall time since the last
//! tick (so simulated time keeps up with real time however slow a frame
//! is), publishes the state and, while anyone watches, draws a frame. The
//! encoder thread turns the newest drawn frame into JPEG (or PNG once the
//! picture is still) while the app thread draws the next; a frame the
//! encoder had no time for is replaced by the newer one, never queued.
//! Clients never block either thread: they read the latest encoded frame.

use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow};

use super::hub::{Frame, Hub};
use super::protocol::ImageKind;
use crate::app::offscreen::Offscreen;

/// No new frame drawn for this long: the picture is still, and the last
/// frame goes out once more as a lossless PNG.
const STILL_AFTER: Duration = Duration::from_millis(300);

/// JPEG quality of the moving frames (1..=100).
const JPEG_QUALITY: u8 = 80;

/// What the session runs.
#[derive(Debug, Clone)]
pub struct SessionArgs {
    /// Built-in scenario name or TOML path.
    pub scenario: String,
    /// Frame size (px).
    pub size_px: (u32, u32),
    /// Most frames drawn per second.
    pub fps: u32,
}

/// A drawn frame waiting for the encoder.
struct Job {
    number: u64,
    t_s: f64,
    image: image::RgbaImage,
    applied: std::collections::HashMap<u64, u64>,
}

/// The one-frame hand-over from the app thread to the encoder: a newer
/// frame replaces one not yet taken (the latest wins).
#[derive(Default)]
struct Handover {
    job: Mutex<Option<Job>>,
    ready: Condvar,
    /// Frames replaced before the encoder took them.
    replaced: std::sync::atomic::AtomicU64,
}

/// The running threads.
pub struct Session {
    app: JoinHandle<Result<u64>>,
    encoder: JoinHandle<()>,
    handover: Arc<Handover>,
    /// The adapter and painter in use.
    pub adapter: String,
}

impl Session {
    /// Opens the GPU and the app on a new thread and starts drawing into
    /// `hub`; returns once both are open, or why not (no adapter: one line).
    pub fn start(hub: Arc<Hub>, args: SessionArgs) -> Result<Self> {
        let handover = Arc::new(Handover::default());
        let (opened_tx, opened_rx) = std::sync::mpsc::channel::<Result<String>>();
        let app = {
            let (hub, handover) = (hub.clone(), handover.clone());
            std::thread::Builder::new()
                .name("serve-app".into())
                .spawn(move || {
                    let opened = crate::commands::headless::open_gpu()
                        .and_then(|gpu| Offscreen::open(&args.scenario, args.size_px, gpu));
                    let mut app = match opened {
                        Ok(app) => {
                            let _ = opened_tx.send(Ok(app.adapter().to_string()));
                            app
                        }
                        Err(e) => {
                            let _ = opened_tx.send(Err(e));
                            return Ok(0);
                        }
                    };
                    let result = app_loop(&mut app, &hub, &handover, args.fps);
                    hub.request_stop();
                    handover.ready.notify_all();
                    result
                })
                .context("cannot start the app thread")?
        };
        let adapter = match opened_rx.recv() {
            Ok(Ok(adapter)) => adapter,
            Ok(Err(e)) => return Err(e),
            Err(_) => return Err(anyhow!("the app thread ended before it opened")),
        };
        let encoder = {
            let (hub, handover) = (hub.clone(), handover.clone());
            std::thread::Builder::new()
                .name("serve-encoder".into())
                .spawn(move || encoder_loop(&hub, &handover))
                .context("cannot start the encoder thread")?
        };
        Ok(Self {
            app,
            encoder,
            handover,
            adapter,
        })
    }

    /// Waits for both threads after [`Hub::request_stop`]; the number of
    /// frames drawn, or the app thread's failure.
    pub fn join(self) -> Result<u64> {
        self.handover.ready.notify_all();
        let frames = self
            .app
            .join()
            .map_err(|_| anyhow!("the app thread panicked"))?;
        self.handover.ready.notify_all();
        self.encoder
            .join()
            .map_err(|_| anyhow!("the encoder thread panicked"))?;
        frames
    }
}

/// Ticks the app at most `fps` times a second until the session stops.
fn app_loop(app: &mut Offscreen, hub: &Hub, handover: &Handover, fps: u32) -> Result<u64> {
    let interval = Duration::from_secs_f64(1.0 / f64::from(fps.max(1)));
    let mut next = Instant::now();
    let mut number = 0u64;
    let mut window = StageTimes::new("drawn (layout, 3D view, UI, read-back)");
    while !hub.stopping() {
        let (events, applied) = hub.take_input(Instant::now());
        app.advance();
        let state = app.state();
        hub.set_state(state);
        // Paused and untouched: the last frame stands (and goes out as PNG).
        if hub.clients() > 0 && (!events.is_empty() || app.wants_frame()) {
            let t0 = Instant::now();
            let image = app.frame(events).context("drawing a served frame failed")?;
            window.add(t0.elapsed());
            number += 1;
            let job = Job {
                number,
                t_s: state.t_s,
                image,
                applied,
            };
            let mut slot = handover.job.lock().unwrap_or_else(|p| p.into_inner());
            if slot.replace(job).is_some() {
                handover
                    .replaced
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
            drop(slot);
            handover.ready.notify_one();
        }
        next += interval;
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else {
            next = now;
        }
    }
    Ok(number)
}

/// Encodes each frame handed over and publishes it to the clients.
fn encoder_loop(hub: &Hub, handover: &Handover) {
    // The last frame encoded, kept to go out again as PNG once still.
    let mut previous: Option<Job> = None;
    let mut still_sent = false;
    let mut window = StageTimes::new("encoded");
    loop {
        let job = {
            let mut slot = handover.job.lock().unwrap_or_else(|p| p.into_inner());
            let waiting_since = Instant::now();
            loop {
                if hub.stopping() {
                    return;
                }
                if let Some(job) = slot.take() {
                    break Some(job);
                }
                if !still_sent && previous.is_some() && waiting_since.elapsed() >= STILL_AFTER {
                    break None; // nothing new drawn: the picture is still
                }
                slot = handover
                    .ready
                    .wait_timeout(slot, Duration::from_millis(50))
                    .unwrap_or_else(|p| p.into_inner())
                    .0;
            }
        };
        let (job, still) = match job {
            Some(job) => {
                let still = previous
                    .as_ref()
                    .is_some_and(|p| p.image.as_raw() == job.image.as_raw());
                (job, still)
            }
            None => match previous.take() {
                Some(job) => (job, true),
                None => continue,
            },
        };
        let same_inputs = hub
            .frames
            .borrow()
            .as_ref()
            .is_some_and(|f| f.applied == job.applied);
        if still && still_sent && same_inputs {
            previous = Some(job);
            continue; // nothing new to show
        }
        let t0 = Instant::now();
        let encoded = if still {
            encode_png(&job.image).map(|b| (ImageKind::Png, b))
        } else {
            encode_jpeg(&job.image).map(|b| (ImageKind::Jpeg, b))
        };
        window.add(t0.elapsed());
        match encoded {
            Ok((kind, image)) => {
                still_sent = still;
                hub.frames.send_replace(Some(Arc::new(Frame {
                    number: job.number,
                    t_s: job.t_s,
                    kind,
                    image,
                    applied: job.applied.clone(),
                })));
            }
            Err(e) => log::error!("encoding frame {} failed: {e:#}", job.number),
        }
        previous = Some(job);
    }
}

/// Mean time of a stage over windows of [`StageTimes::WINDOW`], logged
/// (`RUST_LOG=info`) at the end of each.
struct StageTimes {
    what: &'static str,
    start: Instant,
    n: u32,
    total: Duration,
}

impl StageTimes {
    const WINDOW: Duration = Duration::from_secs(10);

    fn new(what: &'static str) -> Self {
        Self {
            what,
            start: Instant::now(),
            n: 0,
            total: Duration::ZERO,
        }
    }

    fn add(&mut self, took: Duration) {
        self.n += 1;
        self.total += took;
        let wall = self.start.elapsed();
        if wall >= Self::WINDOW {
            log::info!(
                "serve: {} frames {} in {:.1} s, {:.1} ms each",
                self.n,
                self.what,
                wall.as_secs_f64(),
                self.total.as_secs_f64() * 1e3 / f64::from(self.n)
            );
            *self = Self::new(self.what);
        }
    }
}

/// The frame as JPEG (RGB, 4:2:0 as the encoder's default).
pub fn encode_jpeg(img: &image::RgbaImage) -> Result<Vec<u8>> {
    let (w, h) = img.dimensions();
    let (w16, h16) = (
        u16::try_from(w).context("frame too wide for JPEG")?,
        u16::try_from(h).context("frame too tall for JPEG")?,
    );
    let mut out = Vec::with_capacity(img.as_raw().len() / 10);
    jpeg_encoder::Encoder::new(&mut out, JPEG_QUALITY)
        .encode(img.as_raw(), w16, h16, jpeg_encoder::ColorType::Rgba)
        .map_err(|e| anyhow!("JPEG encoding failed: {e}"))?;
    Ok(out)
}

/// The frame as PNG, fast compression (sent once the picture is still).
pub fn encode_png(img: &image::RgbaImage) -> Result<Vec<u8>> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut out,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    )
    .write_image(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ExtendedColorType::Rgba8,
    )
    .context("PNG encoding failed")?;
    Ok(out)
}
