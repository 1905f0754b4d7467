//! [`FramePlan`]: which frames a recording has (rate, size, count, start
//! time, camera) and the limits every front end applies.

use compliance_render::CameraChoice;

/// Longest recording accepted (s of simulated time).
pub const MAX_DURATION_S: f64 = 600.0;
/// Without a duration: the scenario's duration, at most this (s).
pub const DEFAULT_MAX_DURATION_S: f64 = 20.0;
/// Highest frame rate accepted.
pub const MAX_FPS: u32 = 120;
/// Most pixels per frame (3840x2160): several frames are in memory at once.
pub const MAX_PIXELS: u64 = 3840 * 2160;

/// Frames in `duration_s` at `fps`: frame `k` at `k / fps` for `k / fps < duration_s`
/// (at least one).
pub fn frame_count(duration_s: f64, fps: u32) -> u64 {
    ((duration_s * fps as f64 - 1e-9).ceil() as u64).max(1)
}

/// The frames of one recording: frame `k` shows the source at
/// `start_s + k / fps`, drawn `width` x `height` through `camera`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FramePlan {
    /// Frames per second of simulated time.
    pub fps: u32,
    /// Frame width (px).
    pub width: u32,
    /// Frame height (px).
    pub height: u32,
    /// Frames in all.
    pub frames: u64,
    /// Simulated time of frame 0 (s).
    pub start_s: f64,
    /// The camera (a named view or an orbit).
    pub camera: CameraChoice,
    /// Whether the field map inset is drawn.
    pub map: bool,
}

impl FramePlan {
    /// `duration_s` of frames at `fps` from t = 0, `size` = (width, height),
    /// the iso view with the map inset.
    pub fn new(fps: u32, size: (u32, u32), duration_s: f64) -> Self {
        Self {
            fps,
            width: size.0,
            height: size.1,
            frames: frame_count(duration_s, fps),
            start_s: 0.0,
            camera: CameraChoice::default(),
            map: true,
        }
    }

    /// Simulated time of frame `k` (s).
    pub fn frame_time(&self, k: u64) -> f64 {
        self.start_s + k as f64 / self.fps as f64
    }

    /// The simulated time the frames span (s): `frames / fps`.
    pub fn span_s(&self) -> f64 {
        self.frames as f64 / self.fps as f64
    }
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
    fn frame_times_from_the_start() {
        let mut p = FramePlan::new(30, (64, 36), 1.0);
        assert_eq!(p.frames, 30);
        assert_eq!(p.frame_time(3), 0.1);
        assert_eq!(p.span_s(), 1.0);
        p.start_s = 2.0;
        assert!((p.frame_time(3) - 2.1).abs() < 1e-12);
    }
}
