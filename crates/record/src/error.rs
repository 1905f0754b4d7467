//! The crate's errors: [`RecordError`] for what a caller did or what went
//! wrong around the file, [`EncodeError`] for an encoder's own failure (the
//! source of [`RecordError::Encode`], [`RecordError::Start`] and
//! [`RecordError::Finish`]).
//!
//! Each message names the file and says what to do where there is something
//! to do; printed with its sources (`{:#}` of `anyhow`), the messages are the
//! ones the CLI has always printed.

use std::path::PathBuf;

use crate::plan::MAX_FPS;

/// Why a recording could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The output's extension names no format.
    #[error(
        "{}: unknown extension '.{ext}': use .gif (animated GIF), .png (APNG) or .mp4 (H.264 through ffmpeg)",
        path.display()
    )]
    UnknownExtension {
        /// The output file.
        path: PathBuf,
        /// Its extension (lower case).
        ext: String,
    },
    /// The output has no extension.
    #[error(
        "{}: no file extension: use .gif (animated GIF), .png (APNG) or .mp4 (H.264 through ffmpeg)",
        .0.display()
    )]
    NoExtension(PathBuf),
    /// The frame rate is outside `1..=MAX_FPS`.
    #[error("frame rate must be 1..={MAX_FPS} frames/s, got {0}")]
    FrameRate(u32),
    /// A frame of no pixels.
    #[error("frame size {0}x{1} is empty")]
    EmptyFrame(u32, u32),
    /// GIF sizes are 16-bit.
    #[error("GIF frames are at most {max}x{max} pixels, got {0}x{1}", max = u16::MAX)]
    GifTooLarge(u32, u32),
    /// The output path is a folder.
    #[error("{}: is a folder, not a file name", .0.display())]
    IsFolder(PathBuf),
    /// The output's folder does not exist.
    #[error("{}: folder {} does not exist", path.display(), dir.display())]
    NoFolder {
        /// The output file.
        path: PathBuf,
        /// Its folder.
        dir: PathBuf,
    },
    /// No temporary file could be made in the output's folder.
    #[error("{}: cannot write in {}", path.display(), dir.display())]
    CannotWrite {
        /// The output file.
        path: PathBuf,
        /// Its folder.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Writing the temporary file failed.
    #[error("{}: write failed", path.display())]
    Write {
        /// The output file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Flushing the temporary file failed.
    #[error("{}: flush failed", path.display())]
    Flush {
        /// The output file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The finished temporary file could not be renamed to the output.
    #[error("{}: cannot rename into place: {error}", path.display())]
    Rename {
        /// The output file.
        path: PathBuf,
        /// Why (part of the message).
        error: std::io::Error,
    },
    /// `ffmpeg` could not be started for an MP4.
    #[error(
        "MP4 recording needs ffmpeg, which could not be started ({0}): install it (Debian/Ubuntu: `apt-get install ffmpeg`) \
         or record to .gif or .png (APNG) instead"
    )]
    FfmpegMissing(std::io::Error),
    /// An encoder could not be set up.
    #[error(transparent)]
    Start(EncodeError),
    /// A frame of the wrong size was pushed.
    #[error("frame {frame} has {len} bytes, a {width}x{height} RGBA frame has {expected}")]
    FrameBytes {
        /// Its index.
        frame: u64,
        /// Its length in bytes.
        len: usize,
        /// The recording's width.
        width: u32,
        /// The recording's height.
        height: u32,
        /// The length of a frame.
        expected: usize,
    },
    /// Encoding a frame failed.
    #[error("{}: {format} encoding failed at frame {frame}", path.display())]
    Encode {
        /// The output file.
        path: PathBuf,
        /// The format's name ([`crate::Format::name`]).
        format: &'static str,
        /// The frame.
        frame: u64,
        /// Why.
        source: EncodeError,
    },
    /// `finish` on a recording without frames.
    #[error("{}: no frames were recorded", .0.display())]
    NoFrames(PathBuf),
    /// Completing the file failed.
    #[error("{}: finishing the {format} failed", path.display())]
    Finish {
        /// The output file.
        path: PathBuf,
        /// The format's name.
        format: &'static str,
        /// Why.
        source: EncodeError,
    },
    /// Rendering a frame failed.
    #[error("rendering frame {frame} (t = {t_s:.3} s)")]
    Render {
        /// The frame.
        frame: u64,
        /// Its simulated time (s).
        t_s: f64,
        /// Why.
        source: compliance_render::RenderError,
    },
    /// Rendering a frame to train the GIF palette on failed.
    #[error(transparent)]
    Palette(compliance_render::RenderError),
    /// The caller's stop check said stop.
    #[error("interrupted after {done} of {total} frames; nothing written to {}", path.display())]
    Interrupted {
        /// Frames rendered before it stopped.
        done: u64,
        /// Frames planned.
        total: u64,
        /// The output file (not written).
        path: PathBuf,
    },
    /// Fewer frames than planned reached the encoder.
    #[error("only {encoded} of {total} frames were encoded")]
    Incomplete {
        /// Frames encoded.
        encoded: u64,
        /// Frames planned.
        total: u64,
    },
    /// The folder of the PNG frames cannot be created.
    #[error("{}: cannot create output folder", dir.display())]
    FramesFolder {
        /// The folder.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// No file can be written in the folder of the PNG frames.
    #[error("{}: cannot write frames in this folder", dir.display())]
    FramesNotWritable {
        /// The folder.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A PNG frame could not be encoded.
    #[error(transparent)]
    FramePng(png::EncodingError),
    /// The encoder thread could not be started.
    #[error("cannot start the encoder thread")]
    ThreadSpawn(std::io::Error),
    /// The encoder thread panicked.
    #[error("the encoder thread panicked")]
    EncoderPanicked,
}

/// An encoder's failure (GIF, APNG, ffmpeg), the source of a [`RecordError`].
#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    /// A read or write of the temporary file.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// A read or write, with what was being done.
    #[error("{what}")]
    IoDoing {
        /// What was being done.
        what: &'static str,
        /// Why it failed.
        source: std::io::Error,
    },
    /// The GIF encoder's error.
    #[error(transparent)]
    Gif(#[from] gif::EncodingError),
    /// The PNG encoder's error.
    #[error(transparent)]
    Png(#[from] png::EncodingError),
    /// Anything else, said in words (ffmpeg's own messages included).
    #[error("{0}")]
    Other(String),
}
