//! `[geometry]`: the platform's joints and stroke.

use serde::{Deserialize, Serialize};

/// `[geometry]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct GeometrySection {
    pub base_radius_mm: f64,
    pub base_half_angle_deg: f64,
    pub platform_radius_mm: f64,
    pub platform_half_angle_deg: f64,
    pub standard_height_mm: f64,
    pub stroke_mm: f64,
}

impl Default for GeometrySection {
    fn default() -> Self {
        Self {
            base_radius_mm: 50.0,
            base_half_angle_deg: 15.0,
            platform_radius_mm: 30.0,
            platform_half_angle_deg: 45.0,
            standard_height_mm: 60.0,
            stroke_mm: 50.0,
        }
    }
}
