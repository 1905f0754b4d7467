//! `[experiment]`: what a run measures (the displayed axis, the field's plane, the settling time).

use serde::{Deserialize, Serialize};

use crate::world::field::{Axis, Plane};

/// `[experiment]`: what is measured.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ExperimentSection {
    /// Axis along which realised stiffness is measured.
    pub displayed_axis: Axis,
    /// Plane on which the field is drawn.
    pub field_plane: Plane,
    /// Time excluded from the metrics at the start (s).
    pub settle_s: f64,
    /// Displacements smaller than this give NaN stiffness (mm).
    pub min_displacement_mm: f64,
}

impl Default for ExperimentSection {
    fn default() -> Self {
        Self {
            displayed_axis: Axis::Z,
            field_plane: Plane::Xy,
            settle_s: 5.0,
            min_displacement_mm: 0.05,
        }
    }
}
