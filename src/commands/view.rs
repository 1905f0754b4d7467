//! The camera and map-inset choice `render` and `record` share
//! (`--view`, `--camera`, `--no-map`).

use compliance_render::{CameraChoice, OrbitCamera};
use compliance_sim::Snapshot;

/// Which camera frames a snapshot.
pub type ViewChoice = CameraChoice;

/// The view options of one command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ViewArgs {
    /// The camera: a named view or an orbit.
    pub choice: ViewChoice,
    /// Whether the field map inset is drawn.
    pub map: bool,
}

impl ViewArgs {
    /// From the command line's `--view`, `--camera` and `--no-map`
    /// (clap refuses `--view` and `--camera` together).
    pub fn from_cli(opts: &crate::cli::ViewOpts) -> Self {
        let choice = match opts.camera {
            Some(orbit) => orbit,
            None => CameraChoice::View(opts.view),
        };
        Self {
            choice,
            map: !opts.no_map,
        }
    }

    /// The camera for `snapshot`.
    pub fn camera(&self, snapshot: &Snapshot) -> OrbitCamera {
        self.choice.camera(snapshot)
    }
}
