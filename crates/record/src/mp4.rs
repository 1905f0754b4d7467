//! H.264 MP4 through `ffmpeg`: raw RGBA frames are piped to its stdin and it
//! writes the recorder's temporary file.

use std::io::{Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, sync_channel};
use std::thread::JoinHandle;

use crate::{EncodeError, RecordError};

/// The program run (looked up on `PATH`).
const FFMPEG: &str = "ffmpeg";

/// Longest time `ffmpeg` may take to accept one frame or to finish the
/// file before the recording fails (it has stopped reading).
pub const FFMPEG_STALL_S: f64 = 60.0;

/// How often a wait on `ffmpeg` looks at [`crate::cancel::requested`].
const POLL: std::time::Duration = std::time::Duration::from_millis(20);

/// The MP4 encoder of a [`crate::Recorder`]: a running `ffmpeg`, fed by a
/// writer thread so that no wait on it is a blocking write the process
/// cannot leave (a stalled `ffmpeg` is killed on a stop request or after
/// [`FFMPEG_STALL_S`], which ends the blocked write with a broken pipe).
pub struct Mp4Sink {
    out: std::path::PathBuf,
    child: Option<Child>,
    frames: Option<SyncSender<Vec<u8>>>,
    written: Option<Receiver<std::io::Result<()>>>,
    writer: Option<JoinHandle<()>>,
    stderr: Option<JoinHandle<String>>,
}

/// Writes each frame it receives to `stdin`, answering each on `written`.
fn writer(
    mut stdin: ChildStdin,
    frames: Receiver<Vec<u8>>,
    written: SyncSender<std::io::Result<()>>,
) {
    for frame in frames {
        let result = stdin.write_all(&frame);
        let failed = result.is_err();
        if written.send(result).is_err() || failed {
            break;
        }
    }
    // Dropping stdin ends ffmpeg's input.
}

impl Mp4Sink {
    /// Starts `ffmpeg` writing an MP4 to `out` (an existing temporary file).
    /// ([`RecordError::FfmpegMissing`] when it cannot be started).
    pub fn spawn(out: &Path, width: u32, height: u32, fps: u32) -> Result<Self, RecordError> {
        let mut cmd = Command::new(FFMPEG);
        cmd.args(["-hide_banner", "-loglevel", "error", "-y"])
            .args([
                "-f",
                "rawvideo",
                "-pix_fmt",
                "rgba",
                "-s",
                &format!("{width}x{height}"),
                "-r",
                &fps.to_string(),
                "-i",
                "-",
            ])
            .arg("-an")
            // yuv420p needs even sizes: pad odd ones by a pixel.
            .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
            .args([
                "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "20", "-preset", "medium",
            ])
            .args([
                "-movflags",
                "+faststart",
                "-fflags",
                "+bitexact",
                "-f",
                "mp4",
            ])
            .arg(out)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        // Its own process group: Ctrl-C reaches only us, and we stop it and
        // remove its output ourselves.
        #[cfg(unix)]
        std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
        let mut child = cmd.spawn().map_err(RecordError::FfmpegMissing)?;
        let stdin = child.stdin.take();
        let stderr = child.stderr.take().map(|mut s| {
            std::thread::spawn(move || {
                let mut text = String::new();
                let _ = s.read_to_string(&mut text);
                text
            })
        });
        let (frames, frames_rx) = sync_channel::<Vec<u8>>(1);
        let (written_tx, written) = sync_channel(1);
        let writer = stdin.map(|stdin| {
            std::thread::Builder::new()
                .name("ffmpeg-input".into())
                .spawn(move || writer(stdin, frames_rx, written_tx))
        });
        let writer = match writer {
            Some(Ok(handle)) => Some(handle),
            Some(Err(e)) => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(RecordError::FfmpegMissing(e));
            }
            None => None,
        };
        Ok(Self {
            out: out.to_path_buf(),
            child: Some(child),
            frames: Some(frames),
            written: Some(written),
            writer,
            stderr,
        })
    }

    /// Writes the next frame (RGBA) to ffmpeg; fails on a stop request
    /// ([`crate::cancel`]) or when ffmpeg takes [`FFMPEG_STALL_S`] to accept it.
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), EncodeError> {
        let closed = || EncodeError::Other("ffmpeg's input is closed".into());
        let frames = self.frames.as_ref().ok_or_else(closed)?;
        if frames.send(rgba.to_vec()).is_err() {
            let why = self.stop_and_explain();
            return Err(EncodeError::Other(format!("ffmpeg's input is closed{why}")));
        }
        let written = self.written.as_ref().ok_or_else(closed)?;
        let started = std::time::Instant::now();
        loop {
            match written.recv_timeout(POLL) {
                Ok(Ok(())) => return Ok(()),
                Ok(Err(e)) => {
                    let why = self.stop_and_explain();
                    return Err(EncodeError::Other(format!(
                        "writing to ffmpeg failed ({e}){why}"
                    )));
                }
                Err(RecvTimeoutError::Disconnected) => {
                    let why = self.stop_and_explain();
                    return Err(EncodeError::Other(format!("ffmpeg's input is closed{why}")));
                }
                Err(RecvTimeoutError::Timeout) => {}
            }
            if crate::cancel::requested() {
                self.kill();
                return Err(EncodeError::Other(
                    "stopped by a signal while ffmpeg took a frame".into(),
                ));
            }
            if started.elapsed().as_secs_f64() > FFMPEG_STALL_S {
                self.kill();
                return Err(EncodeError::Other(format!(
                    "ffmpeg has not taken a frame for {FFMPEG_STALL_S} s: it stopped reading"
                )));
            }
        }
    }

    /// Kills ffmpeg (which ends a write blocked on its input) and joins the
    /// writer thread.
    fn kill(&mut self) {
        self.frames = None;
        if let Some(mut child) = self.child.take() {
            kill_group(&mut child);
        }
        // Not joined: a write still blocked ends with the group's pipes; a
        // join here could wait on a program that ignores its pipe.
        self.writer = None;
        self.written = None;
    }

    /// Kills ffmpeg and returns ": <its messages>" (or nothing).
    fn stop_and_explain(&mut self) -> String {
        self.frames = None;
        if let Some(child) = self.child.as_mut() {
            // Give it a moment to report why it stopped reading.
            let deadline = std::time::Instant::now() + std::time::Duration::from_secs(2);
            while std::time::Instant::now() < deadline && !crate::cancel::requested() {
                if let Ok(Some(_)) = child.try_wait() {
                    break;
                }
                std::thread::sleep(POLL);
            }
        }
        self.kill();
        self.stderr_text()
    }

    fn stderr_text(&mut self) -> String {
        // ffmpeg (its group) has exited or been killed: the pipe is closed.
        let text = self
            .stderr
            .take()
            .filter(|h| {
                let deadline = std::time::Instant::now() + std::time::Duration::from_secs(2);
                while !h.is_finished() && std::time::Instant::now() < deadline {
                    std::thread::sleep(POLL);
                }
                h.is_finished()
            })
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        let text = text.trim();
        if text.is_empty() {
            String::new()
        } else {
            format!(": ffmpeg says: {}", tail(text, 800))
        }
    }

    /// Ends ffmpeg's input and waits for it to write the file (a stop
    /// request or [`FFMPEG_STALL_S`] without an end kills it instead).
    pub fn finish(mut self) -> Result<(), EncodeError> {
        self.frames = None; // end of input: the writer thread drops stdin
        if let Some(h) = self.writer.take() {
            let _ = h.join();
        }
        let mut child = self
            .child
            .take()
            .ok_or_else(|| EncodeError::Other("ffmpeg is not running".into()))?;
        let started = std::time::Instant::now();
        let status = loop {
            match child.try_wait() {
                Ok(Some(status)) => break status,
                Ok(None) => {}
                Err(source) => {
                    return Err(EncodeError::IoDoing {
                        what: "waiting for ffmpeg",
                        source,
                    });
                }
            }
            let stalled = started.elapsed().as_secs_f64() > FFMPEG_STALL_S;
            if crate::cancel::requested() || stalled {
                kill_group(&mut child);
                return Err(EncodeError::Other(if stalled {
                    format!("ffmpeg did not finish the MP4 within {FFMPEG_STALL_S} s")
                } else {
                    "stopped by a signal while ffmpeg finished the MP4".into()
                }));
            }
            std::thread::sleep(POLL);
        };
        if !status.success() {
            let why = self.stderr_text();
            return Err(EncodeError::Other(format!("ffmpeg failed ({status}){why}")));
        }
        if std::fs::metadata(&self.out).map(|m| m.len()).unwrap_or(0) == 0 {
            return Err(EncodeError::Other(format!(
                "ffmpeg exited without writing the MP4{}",
                self.stderr_text()
            )));
        }
        Ok(())
    }
}

impl Drop for Mp4Sink {
    fn drop(&mut self) {
        self.kill();
        // The stderr reader ends with the pipe; not waited for (see `kill`).
        self.stderr = None;
    }
}

/// Kills `child` and everything it started (its own process group, see
/// [`Mp4Sink::spawn`]: a wrapper script's children hold the pipes too), and
/// reaps it.
fn kill_group(child: &mut Child) {
    #[cfg(unix)]
    if let Ok(pid) = libc::pid_t::try_from(child.id()) {
        // SAFETY: kill(2) with a negative pid signals the process group
        // `pid` that `spawn` created for this child; no memory is involved.
        unsafe {
            libc::kill(-pid, libc::SIGKILL);
        }
    }
    let _ = child.kill();
    let _ = child.wait();
}

/// The last `max` bytes of `s` (on a character boundary).
fn tail(s: &str, max: usize) -> &str {
    if s.len() <= max {
        return s;
    }
    let mut start = s.len() - max;
    while !s.is_char_boundary(start) {
        start += 1;
    }
    &s[start..]
}
