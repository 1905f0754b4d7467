//! H.264 MP4 through `ffmpeg`: raw RGBA frames are piped to its stdin and it
//! writes the recorder's temporary file.

use std::io::{Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::thread::JoinHandle;

use crate::{EncodeError, RecordError};

/// The program run (looked up on `PATH`).
const FFMPEG: &str = "ffmpeg";

/// The MP4 encoder of a [`crate::Recorder`]: a running `ffmpeg`.
pub struct Mp4Sink {
    out: std::path::PathBuf,
    child: Option<Child>,
    stdin: Option<ChildStdin>,
    stderr: Option<JoinHandle<String>>,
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
        Ok(Self {
            out: out.to_path_buf(),
            child: Some(child),
            stdin,
            stderr,
        })
    }

    /// Writes the next frame (RGBA) to ffmpeg.
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), EncodeError> {
        let stdin = self
            .stdin
            .as_mut()
            .ok_or_else(|| EncodeError::Other("ffmpeg's input is closed".into()))?;
        if let Err(e) = stdin.write_all(rgba) {
            let why = self.stop_and_explain();
            return Err(EncodeError::Other(format!(
                "writing to ffmpeg failed ({e}){why}"
            )));
        }
        Ok(())
    }

    /// Kills ffmpeg and returns ": <its messages>" (or nothing).
    fn stop_and_explain(&mut self) -> String {
        self.stdin = None;
        if let Some(mut child) = self.child.take() {
            // Give it a moment to report why it stopped reading.
            let deadline = std::time::Instant::now() + std::time::Duration::from_secs(2);
            while std::time::Instant::now() < deadline {
                if let Ok(Some(_)) = child.try_wait() {
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
        self.stderr_text()
    }

    fn stderr_text(&mut self) -> String {
        let text = self
            .stderr
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        let text = text.trim();
        if text.is_empty() {
            String::new()
        } else {
            format!(": ffmpeg says: {}", tail(text, 800))
        }
    }

    /// Ends ffmpeg's input and waits for it to write the file.
    pub fn finish(mut self) -> Result<(), EncodeError> {
        drop(self.stdin.take()); // end of input
        let mut child = self
            .child
            .take()
            .ok_or_else(|| EncodeError::Other("ffmpeg is not running".into()))?;
        let status = child.wait().map_err(|source| EncodeError::IoDoing {
            what: "waiting for ffmpeg",
            source,
        })?;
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
        self.stdin = None;
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
        if let Some(h) = self.stderr.take() {
            let _ = h.join();
        }
    }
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
