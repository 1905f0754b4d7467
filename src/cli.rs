//! Command-line interface.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use compliance_render::{CameraChoice, View};

/// Simulate and show a pneumatic Stewart-platform compliance display whose
/// fingertip force is estimated by a disturbance observer.
#[derive(Debug, Parser)]
#[command(name = "compliance-display", version, about)]
pub struct Cli {
    /// What to do; without one, the desktop app opens.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run an experiment (fig7, fig8, another built-in or a TOML path) and write CSV + PNG.
    Experiment {
        /// Built-in name or scenario TOML path.
        scenario: String,
        /// Output folder (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Identify the plant first (as `identify` does) and run with the fitted nominal model.
        #[arg(long)]
        identified: bool,
    },
    /// Run every variant of a family file (e.g. docs/families/physical.toml) on every motion and print the table.
    Family {
        /// The family file (TOML; motions relative to it).
        file: PathBuf,
        /// Also identify each variant's plant and run it again with the fitted nominal model.
        #[arg(long)]
        identified: bool,
        /// Instead: inject each scripted fault kind into every run and print the detector's latencies.
        #[arg(long, conflicts_with = "identified")]
        faults: bool,
    },
    /// Simulate to a time and write one frame of the device as PNG (headless GPU).
    /// 4x MSAA on GPUs, 1x on a software rasteriser; COMPLIANCE_MSAA=1 or 4 overrides.
    Render {
        /// Built-in name or scenario TOML path (default fig7; with --replay,
        /// the built-in named like the CSV, e.g. fig7.csv: fig7).
        #[arg(long)]
        scenario: Option<String>,
        /// Draw this logged run (a CSV of `experiment` or the app's export)
        /// instead of simulating.
        #[arg(long)]
        replay: Option<PathBuf>,
        /// Simulated (or logged) time of the frame (s).
        #[arg(long, default_value_t = 20.0)]
        time: f64,
        /// Image size, WIDTHxHEIGHT.
        #[arg(long, value_parser = parse_size, default_value = "1280x720")]
        size: (u32, u32),
        /// Output PNG path.
        #[arg(long)]
        out: PathBuf,
        /// Camera and field map.
        #[command(flatten)]
        view: ViewOpts,
    },
    /// Fit the nominal model (m, b, friction law, T_p, k_p, k_v) from sensor data, check it on held-out data and compare with the plant.
    Identify {
        /// Built-in name or scenario TOML path.
        #[arg(long, default_value = "fig7-mismatch")]
        scenario: String,
        /// Instead: identify every plant of the built-in plant family and print the tables of docs/RESULTS.md.
        #[arg(long, conflicts_with = "scenario")]
        family: bool,
        /// Instead: the sensor study, each family plant with its true model at each A/D resolution.
        #[arg(long, conflicts_with_all = ["scenario", "family"])]
        sensor_study: bool,
        /// The sensor study's resolutions (bits, comma-separated, 8..=24).
        #[arg(long, value_delimiter = ',', default_values_t = [10u32, 12, 14, 16], requires = "sensor_study")]
        bits: Vec<u32>,
    },
    /// Map the stable range of displayed stiffness over T_s and T_q (CSV + PNG).
    Stability {
        /// Built-in name or scenario TOML path (device and controller).
        #[arg(long, default_value = "fig7")]
        scenario: String,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Stiffness of the fingertip's coupling to the platform (N/mm).
        #[arg(long, default_value_t = 1.0)]
        coupling_n_per_mm: f64,
        /// Instead of the map: the renderable range of every axis (Z-width),
        /// axes.csv and axes.png.
        #[arg(long)]
        axes: bool,
    },
    /// Long run with a seeded random fingertip: bounds, NaN and memory.
    Soak {
        /// Simulated hours.
        #[arg(long, default_value_t = 1.0)]
        hours: f64,
        /// Seed of the random fingertip.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Record an animation headless (simulated time, bit-for-bit repeatable): GIF, APNG (.png) or MP4.
    ///
    /// Frame k shows the simulation at t = k / fps. MP4 pipes raw frames to
    /// ffmpeg (must be on PATH). COMPLIANCE_MSAA=4 forces 4x MSAA on a software
    /// rasteriser (default there: 1x).
    Record {
        /// Built-in name or scenario TOML path (default explore; with
        /// --replay, the built-in named like the CSV).
        #[arg(long)]
        scenario: Option<String>,
        /// Record this logged run (a CSV of `experiment` or the app's export)
        /// instead of simulating; frame k shows the row at k / fps.
        #[arg(long)]
        replay: Option<PathBuf>,
        /// Output file: .gif (animated GIF), .png (APNG) or .mp4 (H.264 via ffmpeg).
        #[arg(long)]
        out: PathBuf,
        /// Frames per second of simulated time (1..=120).
        #[arg(long, default_value_t = 30)]
        fps: u32,
        /// Frame size, WIDTHxHEIGHT.
        #[arg(long, value_parser = parse_size, default_value = "640x360")]
        size: (u32, u32),
        /// Simulated seconds (> 0, <= 600); default: the scenario's duration, at most 20 s.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Also write every frame as a PNG into this folder (frame_00000.png, ...; created if missing).
        #[arg(long)]
        frames: Option<PathBuf>,
        /// Camera and field map.
        #[command(flatten)]
        view: ViewOpts,
    },
    /// Serve the app to browsers: the same UI streamed over a WebSocket, with input (docs/SERVE.md).
    Serve {
        /// Built-in scenario name or TOML path.
        #[arg(long, default_value = "free")]
        scenario: String,
        /// Port to listen on (0: any free one; the URL is printed).
        #[arg(long, default_value_t = 8080)]
        port: u16,
        /// Address to listen on; any other than loopback requires the printed token.
        #[arg(long, default_value = "127.0.0.1")]
        host: String,
        /// Frame size, WIDTHxHEIGHT (at least 640x400).
        #[arg(long, value_parser = parse_size, default_value = "1280x720")]
        size: (u32, u32),
        /// Browsers at most at once (1..=64); beyond, the answer is 503.
        #[arg(long, default_value_t = 8)]
        max_clients: usize,
        /// Frames per second at most (1..=60).
        #[arg(long, default_value_t = 30)]
        fps: u32,
    },
    /// Open the desktop app (the default); with --frames, run a scripted drag and exit.
    Gui {
        /// Run this many frames with a scripted drag (deterministic, 1/60 s each), then exit.
        #[arg(long)]
        frames: Option<u64>,
        /// With --frames: save the final window frame here (PNG); otherwise where screenshots go.
        #[arg(long)]
        screenshot: Option<PathBuf>,
        /// Built-in scenario name or TOML path (default: free).
        #[arg(long)]
        scenario: Option<String>,
        /// Window size in pixels, WIDTHxHEIGHT.
        #[arg(long, value_parser = parse_size, default_value = "1280x720")]
        size: (u32, u32),
        /// With --frames: record the 3D view of the run (the Record button's path) to this file.
        #[arg(long)]
        record: Option<PathBuf>,
        /// Open this logged run (CSV) on the timeline instead of a live simulation.
        #[arg(long)]
        replay: Option<PathBuf>,
        /// Overlay this second logged run (CSV) on the plots and as a ghost in the 3D view.
        #[arg(long)]
        compare: Option<PathBuf>,
        /// Start fresh: do not restore (nor save) the camera, layout and last scenario.
        #[arg(long)]
        no_restore: bool,
    },
}

/// The camera and the field map inset of `render` and `record`.
#[derive(Debug, Clone, Copy, Args)]
pub struct ViewOpts {
    /// Camera: iso (the device under the field's relief), top, side, or
    /// contact (a close-up of the fingertip on the relief).
    #[arg(long, value_parser = View::parse, default_value = "iso", conflicts_with = "camera")]
    pub view: View,
    /// Any other camera: AZIMUTH_DEG,ELEVATION_DEG,DISTANCE_MM around the iso
    /// view's target (azimuth 0 = eye on +x), e.g. --camera=-35,30,200.
    #[arg(long, value_parser = CameraChoice::parse_orbit, allow_hyphen_values = true)]
    pub camera: Option<CameraChoice>,
    /// Leave out the 2D field map inset (bottom left).
    #[arg(long)]
    pub no_map: bool,
}

/// Parses `WIDTHxHEIGHT`, each 1..=16384.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size '{s}' is not WIDTHxHEIGHT, e.g. 1280x720"))?;
    let parse = |v: &str, what: &str| -> Result<u32, String> {
        let n: u32 = v
            .trim()
            .parse()
            .map_err(|_| format!("size '{s}': {what} '{v}' is not a whole number"))?;
        if n == 0 || n > 16384 {
            return Err(format!("size '{s}': {what} must be between 1 and 16384"));
        }
        Ok(n)
    };
    Ok((parse(w, "width")?, parse(h, "height")?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("1280x720"), Ok((1280, 720)));
        assert!(parse_size("0x10").is_err());
        assert!(parse_size("100000x10").is_err());
        assert!(parse_size("12x").is_err());
        assert!(parse_size("abc").is_err());
    }
}
