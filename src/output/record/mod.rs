//! Recording animations: a [`Recorder`] takes RGBA frames at a fixed frame
//! rate and finishes into an animated GIF (`.gif`), an APNG (`.png`) or an
//! H.264 MP4 (`.mp4`, through `ffmpeg`).
//!
//! The output goes through [`AtomicFile`]: frames are encoded into a
//! temporary file in the destination folder, which is renamed into place only
//! by [`Recorder::finish`]. Dropping a recorder (an error, Ctrl-C, a Stop that
//! discards) removes the temporary file and stops `ffmpeg`, so a broken output
//! file is never left behind.
//!
//! The recorder is independent of the simulation and the renderer: the CLI
//! (`compliance-display record`) feeds it headless frames, and the desktop app
//! can feed it its viewport frames.

mod apng;
mod gif;
mod mp4;

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};

use crate::output::AtomicFile;

/// Highest frame rate accepted.
pub const MAX_FPS: u32 = 120;

/// The container chosen by the output file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Animated GIF (256 colours, lossless in time, small).
    Gif,
    /// Animated PNG (lossless colours, larger).
    Apng,
    /// H.264 in MP4 through `ffmpeg` (smallest for long recordings).
    Mp4,
}

impl Format {
    /// The format for `path`'s extension (case-insensitive), or a clear error.
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("gif") => Ok(Self::Gif),
            Some("png" | "apng") => Ok(Self::Apng),
            Some("mp4") => Ok(Self::Mp4),
            Some(other) => bail!(
                "{}: unknown extension '.{other}': use .gif (animated GIF), .png (APNG) or .mp4 (H.264 through ffmpeg)",
                path.display()
            ),
            None => bail!(
                "{}: no file extension: use .gif (animated GIF), .png (APNG) or .mp4 (H.264 through ffmpeg)",
                path.display()
            ),
        }
    }

    /// A short name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Gif => "GIF",
            Self::Apng => "APNG",
            Self::Mp4 => "MP4 (H.264)",
        }
    }
}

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
    pub fn create(path: &Path, width: u32, height: u32, fps: u32) -> Result<Self> {
        let format = Format::from_path(path)?;
        if !(1..=MAX_FPS).contains(&fps) {
            bail!("frame rate must be 1..={MAX_FPS} frames/s, got {fps}");
        }
        if width == 0 || height == 0 {
            bail!("frame size {width}x{height} is empty");
        }
        if format == Format::Gif && (width > u16::MAX as u32 || height > u16::MAX as u32) {
            bail!(
                "GIF frames are at most {0}x{0} pixels, got {width}x{height}",
                u16::MAX
            );
        }
        if path.is_dir() {
            bail!("{}: is a folder, not a file name", path.display());
        }
        let mut file = AtomicFile::create(path)?;
        let sink = match format {
            Format::Gif => Sink::Gif(gif::GifSink::new(file.writer(), width, height, fps)?),
            Format::Apng => Sink::Apng(apng::ApngSink::new(file.writer(), width, height, fps)?),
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

    /// The output format.
    #[allow(dead_code)] // for the desktop app's Record button, like size() and fps()
    pub fn format(&self) -> Format {
        self.format
    }

    /// Frame size in pixels.
    #[allow(dead_code)]
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Frames per second.
    #[allow(dead_code)]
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
    /// frame is shown for `1 / fps` s.
    pub fn push(&mut self, rgba: &[u8]) -> Result<()> {
        let expected = self.width as usize * self.height as usize * 4;
        if rgba.len() != expected {
            bail!(
                "frame {} has {} bytes, a {}x{} RGBA frame has {expected}",
                self.frames,
                rgba.len(),
                self.width,
                self.height
            );
        }
        let index = self.frames;
        match &mut self.sink {
            Sink::Gif(s) => s.push(rgba, index),
            Sink::Apng(s) => s.push(rgba),
            Sink::Mp4(s) => s.push(rgba),
        }
        .map_err(|e| {
            e.context(format!(
                "{}: {} encoding failed at frame {index}",
                self.path.display(),
                self.format.name()
            ))
        })?;
        self.frames += 1;
        Ok(())
    }

    /// Completes the file and renames it into place.
    pub fn finish(self) -> Result<Finished> {
        let Self {
            sink,
            mut file,
            path,
            format,
            frames,
            ..
        } = self;
        if frames == 0 {
            bail!("{}: no frames were recorded", path.display());
        }
        let context = |e: anyhow::Error| {
            e.context(format!(
                "{}: finishing the {} failed",
                path.display(),
                format.name()
            ))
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

/// The bounding box `(x, y, w, h)` of the pixels where `a` and `b` (rows of
/// `width` items of `N` bytes) differ, or `None` when they are equal.
fn changed_box<const N: usize>(
    a: &[u8],
    b: &[u8],
    width: usize,
) -> Option<(usize, usize, usize, usize)> {
    let row = width * N;
    let rows = a.len() / row;
    let differs = |y: usize| a[y * row..(y + 1) * row] != b[y * row..(y + 1) * row];
    let top = (0..rows).find(|&y| differs(y))?;
    let bottom = (top..rows).rev().find(|&y| differs(y)).unwrap_or(top);
    let (mut left, mut right) = (width, 0);
    for y in top..=bottom {
        let (ra, rb) = (&a[y * row..(y + 1) * row], &b[y * row..(y + 1) * row]);
        let same = |x: &usize| ra[x * N..(x + 1) * N] == rb[x * N..(x + 1) * N];
        // Only columns outside the box so far can widen it.
        if let Some(l) = (0..left).find(|x| !same(x)) {
            left = l;
        }
        if let Some(r) = (right.max(left)..width).rev().find(|x| !same(x)) {
            right = right.max(r);
        }
    }
    Some((left, top, right - left + 1, bottom - top + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension() {
        assert_eq!(Format::from_path(Path::new("a.gif")).unwrap(), Format::Gif);
        assert_eq!(Format::from_path(Path::new("a.GIF")).unwrap(), Format::Gif);
        assert_eq!(
            Format::from_path(Path::new("dir/a.png")).unwrap(),
            Format::Apng
        );
        assert_eq!(Format::from_path(Path::new("a.mp4")).unwrap(), Format::Mp4);
        let e = Format::from_path(Path::new("a.avi"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(".avi") && e.contains(".gif"), "{e}");
        assert!(Format::from_path(Path::new("a")).is_err());
    }

    #[test]
    fn changed_boxes() {
        let w = 5;
        let a = vec![0u8; w * 4];
        assert_eq!(changed_box::<1>(&a, &a, w), None);
        let mut b = a.clone();
        b[2 * w + 3] = 1; // (3, 2)
        assert_eq!(changed_box::<1>(&a, &b, w), Some((3, 2, 1, 1)));
        b[1] = 1; // (1, 0)
        assert_eq!(changed_box::<1>(&a, &b, w), Some((1, 0, 3, 3)));
        let a4 = vec![0u8; 4 * 3 * 4];
        let mut b4 = a4.clone();
        b4[(4 + 2) * 4 + 3] = 9; // pixel (2, 1) of a 4-wide image, alpha byte
        assert_eq!(changed_box::<4>(&a4, &b4, 4), Some((2, 1, 1, 1)));
    }
}
