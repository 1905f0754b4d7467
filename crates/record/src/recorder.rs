//! [`Recorder`]: takes RGBA frames at a fixed frame rate and finishes into an
//! animated GIF (`.gif`), an APNG (`.png`) or an H.264 MP4 (`.mp4`, through
//! `ffmpeg`).
//!
//! The output goes through [`AtomicFile`]: frames are encoded into a
//! temporary file in the destination folder, which is renamed into place only
//! by [`Recorder::finish`]. Dropping a recorder (an error, Ctrl-C, a Stop that
//! discards) removes the temporary file and stops `ffmpeg`, so a broken output
//! file is never left behind.
//!
//! The recorder is independent of the simulation and the renderer: the
//! frame loop ([`crate::record_frames`]) feeds it headless frames, and the
//! desktop app its viewport frames.

use std::path::{Path, PathBuf};

use crate::plan::MAX_FPS;
use crate::{AtomicFile, EncodeError, Format, RecordError, apng, gif, mp4};

/// What a finished recording wrote.
#[derive(Debug, Clone)]
pub struct Finished {
    /// The output file.
    pub path: PathBuf,
    /// Its format.
    pub format: Format,
    /// Frames in it.
    pub frames: u64,
    /// Its size in bytes.
    pub bytes: u64,
}

/// One encoder behind a [`Recorder`].
enum Sink {
    Gif(gif::GifSink),
    Apng(apng::ApngSink),
    Mp4(mp4::Mp4Sink),
}

/// Encodes RGBA frames of one size at a fixed frame rate into a file that
/// appears only when [`Recorder::finish`] succeeds.
///
/// ```ignore
/// let mut rec = Recorder::create(Path::new("demo.gif"), 640, 360, 30)?;
/// for frame in frames { rec.push(&frame)?; } // 640 * 360 * 4 bytes each
/// let done = rec.finish()?; // renamed into place; dropping instead discards
/// ```
pub struct Recorder {
    // Field order matters for Drop: the sink (which may hold an ffmpeg process
    // writing the temporary path) goes before the temporary file is removed.
    sink: Sink,
    file: AtomicFile,
    path: PathBuf,
    format: Format,
    width: u32,
    height: u32,
    fps: u32,
    frames: u64,
}

impl Recorder {
    /// Starts a recording into `path`, whose extension picks the format (see
    /// [`Format::from_path`]). The folder must exist and be writable; for MP4
    /// `ffmpeg` must be on `PATH` (checked here, before any frame).
    pub fn create(path: &Path, width: u32, height: u32, fps: u32) -> Result<Self, RecordError> {
        let format = Format::from_path(path)?;
        if !(1..=MAX_FPS).contains(&fps) {
            return Err(RecordError::FrameRate(fps));
        }
        if width == 0 || height == 0 {
            return Err(RecordError::EmptyFrame(width, height));
        }
        if format == Format::Gif && (width > u16::MAX as u32 || height > u16::MAX as u32) {
            return Err(RecordError::GifTooLarge(width, height));
        }
        if path.is_dir() {
            return Err(RecordError::IsFolder(path.to_path_buf()));
        }
        let mut file = AtomicFile::create(path)?;
        let sink = match format {
            Format::Gif => Sink::Gif(
                gif::GifSink::new(file.writer(), width, height, fps).map_err(RecordError::Start)?,
            ),
            Format::Apng => Sink::Apng(
                apng::ApngSink::new(file.writer(), width, height, fps)
                    .map_err(RecordError::Start)?,
            ),
            Format::Mp4 => Sink::Mp4(mp4::Mp4Sink::spawn(file.temp_path(), width, height, fps)?),
        };
        Ok(Self {
            sink,
            file,
            path: path.to_path_buf(),
            format,
            width,
            height,
            fps,
            frames: 0,
        })
    }

    /// The output file (written only by [`Self::finish`]).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The output format.
    pub fn format(&self) -> Format {
        self.format
    }

    /// Frame size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Frames per second.
    pub fn fps(&self) -> u32 {
        self.fps
    }

    /// Frames pushed so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// GIF only (a no-op otherwise): trains the global palette on `frames`
    /// (RGBA, e.g. a few frames spread over the recording) instead of on the
    /// first frame, so colours that appear only later are in it. Before the
    /// first [`Self::push`].
    pub fn train_palette(&mut self, frames: &[&[u8]]) {
        if let Sink::Gif(s) = &mut self.sink {
            s.train_palette(frames);
        }
    }

    /// Adds the next frame: `width * height` RGBA pixels, rows top to bottom
    /// (sRGB, as [`compliance_render::Gpu::render_rgba`] returns them). Each
    /// frame is shown for `1 / fps` s. On an error the recording is broken:
    /// drop it (which removes the temporary file).
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), RecordError> {
        let expected = self.width as usize * self.height as usize * 4;
        if rgba.len() != expected {
            return Err(RecordError::FrameBytes {
                frame: self.frames,
                len: rgba.len(),
                width: self.width,
                height: self.height,
                expected,
            });
        }
        let index = self.frames;
        match &mut self.sink {
            Sink::Gif(s) => s.push(rgba, index),
            Sink::Apng(s) => s.push(rgba),
            Sink::Mp4(s) => s.push(rgba),
        }
        .map_err(|source| RecordError::Encode {
            path: self.path.clone(),
            format: self.format.name(),
            frame: index,
            source,
        })?;
        self.frames += 1;
        Ok(())
    }

    /// Completes the file and renames it into place.
    pub fn finish(self) -> Result<Finished, RecordError> {
        let Self {
            sink,
            mut file,
            path,
            format,
            frames,
            ..
        } = self;
        if frames == 0 {
            return Err(RecordError::NoFrames(path));
        }
        let context = |source: EncodeError| RecordError::Finish {
            path: path.clone(),
            format: format.name(),
            source,
        };
        match sink {
            Sink::Gif(s) => s.finish().map_err(context)?,
            Sink::Apng(s) => s.finish(file.writer(), frames).map_err(context)?,
            Sink::Mp4(s) => s.finish().map_err(context)?,
        }
        file.commit()?;
        let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        Ok(Finished {
            path,
            format,
            frames,
            bytes,
        })
    }
}
