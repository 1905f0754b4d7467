//! What the app keeps between sessions: the camera, the layout (panel
//! sizes, 3D resolution, the numbers in the 3D view, window size, playback
//! speed), the last scenario and
//! the output folder, in `settings.toml` in the user's config folder
//! (found by the `directories` crate: `$XDG_CONFIG_HOME/compliance-display`
//! on Linux). A file that cannot be read, is corrupt or of another version
//! is ignored with a one-line warning. `--no-restore` neither reads nor
//! writes it; scripted runs (`--frames`) never do.

use std::path::{Path, PathBuf};

use compliance_render::OrbitCamera;
use serde::{Deserialize, Serialize};

/// The file's format version; a file of another version is ignored.
pub const VERSION: u32 = 1;

/// The saved camera (see [`OrbitCamera`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraSettings {
    /// Point looked at (world, m).
    pub target_m: [f32; 3],
    /// Yaw (rad).
    pub yaw_rad: f32,
    /// Pitch (rad).
    pub pitch_rad: f32,
    /// Eye-to-target distance (m).
    pub distance_m: f32,
    /// Vertical field of view (rad).
    pub fov_y_rad: f32,
}

impl From<&OrbitCamera> for CameraSettings {
    fn from(c: &OrbitCamera) -> Self {
        Self {
            target_m: c.target.into(),
            yaw_rad: c.yaw_rad,
            pitch_rad: c.pitch_rad,
            distance_m: c.distance_m,
            fov_y_rad: c.fov_y_rad,
        }
    }
}

impl CameraSettings {
    /// The camera, `None` when a value is not finite or out of range.
    pub fn camera(&self) -> Option<OrbitCamera> {
        let finite = self.target_m.iter().all(|v| v.is_finite())
            && [
                self.yaw_rad,
                self.pitch_rad,
                self.distance_m,
                self.fov_y_rad,
            ]
            .iter()
            .all(|v| v.is_finite());
        let sane = self.distance_m > 1e-4
            && self.distance_m < 100.0
            && self.fov_y_rad > 0.01
            && self.fov_y_rad < 3.0
            && self.pitch_rad.abs() < 1.6;
        (finite && sane).then(|| OrbitCamera {
            target: self.target_m.into(),
            yaw_rad: self.yaw_rad,
            pitch_rad: self.pitch_rad,
            distance_m: self.distance_m,
            fov_y_rad: self.fov_y_rad,
        })
    }
}

/// The layout: panel sizes (points) and view options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LayoutSettings {
    /// Width of the left (setup) panel.
    pub setup_width_pt: f32,
    /// Width of the right (readouts) panel.
    pub readouts_width_pt: f32,
    /// Height of the plots panel.
    pub plots_height_pt: f32,
    /// 3D resolution (0.5..1).
    pub render_scale: f32,
    /// Numbers block in the 3D view.
    pub hud_numbers: bool,
    /// Window size (physical pixels); absent in files of older builds.
    #[serde(default)]
    pub window_px: Option<[u32; 2]>,
    /// Playback speed (1 = real time); absent in files of older builds.
    #[serde(default = "real_time")]
    pub speed: f64,
}

fn real_time() -> f64 {
    1.0
}

/// Everything saved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// [`VERSION`].
    pub version: u32,
    /// The 3D camera.
    pub camera: CameraSettings,
    /// Panel sizes and view options.
    pub layout: LayoutSettings,
    /// Built-in name or TOML path of the last scenario.
    pub last_scenario: String,
    /// Folder screenshots go to.
    pub output_folder: String,
}

/// Largest settings file read (bytes): a real one is under 1 kB.
pub const MAX_SETTINGS_BYTES: u64 = 64 << 10;

/// `settings.toml` in the user's config folder, `None` where there is none
/// (no home directory).
pub fn default_path() -> Option<PathBuf> {
    directories::ProjectDirs::from("", "", "compliance-display")
        .map(|d| d.config_dir().join("settings.toml"))
}

impl Settings {
    /// Reads `path`: `Ok(None)` when there is no file, `Err(reason)` when it
    /// cannot be used (the caller prints one warning line and starts fresh).
    pub fn load(path: &Path) -> Result<Option<Self>, String> {
        use compliance_sim::input::{ReadError, read_text_bounded};
        let text = match read_text_bounded(path, MAX_SETTINGS_BYTES) {
            Ok(t) => t,
            Err(ReadError::Io(e)) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(format!("cannot read it ({e})")),
        };
        let s: Settings = toml::from_str(&text).map_err(|e| {
            format!(
                "not a settings file of this version ({})",
                e.message().trim()
            )
        })?;
        if s.version != VERSION {
            return Err(format!(
                "version {} (this program writes {VERSION})",
                s.version
            ));
        }
        if s.camera.camera().is_none() {
            return Err("the camera has values out of range".into());
        }
        Ok(Some(s))
    }

    /// Writes `path` atomically, creating its folder.
    pub fn save(&self, path: &Path) -> anyhow::Result<()> {
        if let Some(dir) = path.parent() {
            crate::output::ensure_dir(dir)?;
        }
        let text = toml::to_string_pretty(self)?;
        crate::output::write_atomic(path, text.as_bytes())
    }

    /// [`Self::load`], printing the one-line warning on failure.
    pub fn load_or_warn(path: &Path) -> Option<Self> {
        match Self::load(path) {
            Ok(s) => s,
            Err(reason) => {
                crate::output::stdio::warning_line(&format!(
                    "ignoring settings file {}: {reason}",
                    compliance_sim::text::path(path)
                ));
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> Settings {
        Settings {
            version: VERSION,
            camera: CameraSettings::from(&OrbitCamera::default()),
            layout: LayoutSettings {
                setup_width_pt: 300.0,
                readouts_width_pt: 260.0,
                plots_height_pt: 180.0,
                render_scale: 0.75,
                hud_numbers: true,
                window_px: Some([1600, 900]),
                speed: 0.5,
            },
            last_scenario: "fig8".into(),
            output_folder: "/tmp/shots".into(),
        }
    }

    #[test]
    fn round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/settings.toml");
        assert_eq!(Settings::load(&path), Ok(None), "no file yet");
        let mut s = settings();
        s.camera.yaw_rad = 0.123;
        s.save(&path).unwrap();
        assert_eq!(Settings::load(&path), Ok(Some(s.clone())));
        let cam = s.camera.camera().expect("sane");
        assert_eq!(cam.yaw_rad, 0.123);
    }

    #[test]
    fn corrupt_or_old_files_are_ignored_with_a_reason() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("settings.toml");
        std::fs::write(&path, "this is = = not toml").unwrap();
        let e = Settings::load(&path).unwrap_err();
        assert!(e.contains("not a settings file"), "{e}");
        assert!(Settings::load_or_warn(&path).is_none());
        let mut old = settings();
        old.version = 0;
        std::fs::write(&path, toml::to_string(&old).unwrap()).unwrap();
        assert!(Settings::load(&path).unwrap_err().contains("version 0"));
        let mut bad = settings();
        bad.camera.distance_m = -1.0;
        std::fs::write(&path, toml::to_string(&bad).unwrap()).unwrap();
        assert!(Settings::load(&path).unwrap_err().contains("camera"));
        // A missing key (an older layout) is refused, not half-applied.
        std::fs::write(&path, "version = 1\n").unwrap();
        assert!(Settings::load(&path).is_err());
    }
}
