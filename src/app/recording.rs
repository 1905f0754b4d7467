//! The app's Record button: frames of the 3D view, at the simulation's fixed
//! frame times, encoded on a worker thread by the same [`Recorder`] as the
//! `record` command (GIF, APNG or MP4 by the file's extension).

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;

use anyhow::{Result, anyhow, bail};

use compliance_record::{Finished, Recorder};

/// Frame rate of in-app recordings: each frame advances the simulation 1/30 s.
pub const APP_RECORD_FPS: u32 = 30;

/// A recording in progress.
pub struct AppRecording {
    sender: Option<SyncSender<Vec<u8>>>,
    /// Set when the recording is dropped unfinished: the worker then drops
    /// its recorder (removing the temporary file) instead of finishing it.
    abandoned: Arc<AtomicBool>,
    worker: Option<JoinHandle<Result<Finished>>>,
    /// Frame size (px); the 3D view is held at this size while recording.
    pub size: (u32, u32),
    /// Frames sent so far.
    pub frames: u64,
}

impl AppRecording {
    /// Starts recording `size` frames into `path` (checked before any frame).
    pub fn start(path: &Path, size: (u32, u32)) -> Result<Self> {
        let mut recorder = Recorder::create(path, size.0, size.1, APP_RECORD_FPS)?;
        let (sender, frames) = sync_channel::<Vec<u8>>(4);
        let abandoned = Arc::new(AtomicBool::new(false));
        let gone = abandoned.clone();
        let worker = std::thread::Builder::new()
            .name("app-recorder".into())
            .spawn(move || -> Result<Finished> {
                for frame in frames {
                    if gone.load(Ordering::SeqCst) {
                        break;
                    }
                    recorder.push(&frame)?;
                }
                if gone.load(Ordering::SeqCst) {
                    bail!("the recording was abandoned; nothing written");
                }
                Ok(recorder.finish()?)
            })?;
        Ok(Self {
            sender: Some(sender),
            abandoned,
            worker: Some(worker),
            size,
            frames: 0,
        })
    }

    /// Adds one frame (RGBA, `size`); a frame of another size is an error.
    pub fn push(&mut self, image: image::RgbaImage) -> Result<()> {
        if image.dimensions() != self.size {
            bail!(
                "the 3D view changed size ({}x{} -> {}x{}) during the recording",
                self.size.0,
                self.size.1,
                image.width(),
                image.height()
            );
        }
        let sender = self
            .sender
            .as_ref()
            .ok_or_else(|| anyhow!("recording already stopped"))?;
        if sender.send(image.into_raw()).is_err() {
            // The worker stopped early: its error says why.
            return Err(self
                .join()
                .err()
                .unwrap_or_else(|| anyhow!("the encoder stopped")));
        }
        self.frames += 1;
        Ok(())
    }

    /// Stops and finishes the file.
    pub fn stop(mut self) -> Result<Finished> {
        self.join()
    }

    fn join(&mut self) -> Result<Finished> {
        self.sender = None; // closes the channel: the worker finishes the file
        let worker = self
            .worker
            .take()
            .ok_or_else(|| anyhow!("recording already stopped"))?;
        worker
            .join()
            .map_err(|_| anyhow!("the encoder thread panicked"))?
    }
}

impl Drop for AppRecording {
    fn drop(&mut self) {
        // Dropped without `stop` (an error, a signal, the window closed): the
        // worker drops its recorder, so no file and no temporary file remain.
        if self.worker.is_some() {
            self.abandoned.store(true, Ordering::SeqCst);
            let _ = self.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_frames_to_gif_and_refuses_a_size_change() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("app.gif");
        let mut rec = AppRecording::start(&path, (8, 4)).expect("starts");
        for k in 0..3u8 {
            rec.push(image::RgbaImage::from_pixel(
                8,
                4,
                image::Rgba([k * 60, 20, 200, 255]),
            ))
            .expect("frame");
        }
        assert!(rec.push(image::RgbaImage::new(4, 4)).is_err());
        let done = rec.stop().expect("finishes");
        assert_eq!(done.frames, 3);
        let frames = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
            std::fs::File::open(&path).unwrap(),
        ))
        .unwrap();
        use image::AnimationDecoder;
        assert_eq!(frames.into_frames().count(), 3);
    }

    #[test]
    fn a_dropped_recording_leaves_no_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("dropped.gif");
        let mut rec = AppRecording::start(&path, (6, 6)).expect("starts");
        rec.push(image::RgbaImage::new(6, 6)).expect("frame");
        drop(rec);
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "{left:?}");
    }

    #[test]
    fn bad_path_is_refused_before_any_frame() {
        assert!(AppRecording::start(Path::new("/nonexistent-dir/a.gif"), (8, 4)).is_err());
        assert!(AppRecording::start(Path::new("/tmp/a.bmp"), (8, 4)).is_err());
    }
}
