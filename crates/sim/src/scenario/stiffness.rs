//! `[stiffness]` and `[[stiffness.bump]]`: the field K(h) to display.

use nalgebra::{Matrix6, Vector3};
use serde::{Deserialize, Serialize};

use crate::world::field::{Axis, Bump, Plane, StiffnessField};

use super::checks::{ScenarioError, Validator};

/// `[[stiffness.bump]]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct BumpSection {
    pub axis: Axis,
    pub amplitude_n_per_mm: Option<f64>,
    pub amplitude_n_m_per_rad: Option<f64>,
    #[serde(default)]
    pub centre_mm: [f64; 3],
    pub width_mm2: f64,
    pub plane: Plane,
}

/// `[stiffness]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct StiffnessSection {
    pub x_n_per_mm: f64,
    pub y_n_per_mm: f64,
    pub z_n_per_mm: f64,
    pub rotational_n_m_per_rad: f64,
    /// A full symmetric positive-definite 6x6 base matrix in SI units (rows map
    /// `[m, m, m, rad, rad, rad]` to `[N, N, N, N m, N m, N m]`); replaces the four
    /// keys above.
    pub matrix_si: Option<[[f64; 6]; 6]>,
    pub bump: Vec<BumpSection>,
}

impl Default for StiffnessSection {
    fn default() -> Self {
        Self {
            x_n_per_mm: 0.1,
            y_n_per_mm: 0.1,
            z_n_per_mm: 0.5,
            rotational_n_m_per_rad: 50.0,
            matrix_si: None,
            bump: Vec::new(),
        }
    }
}

pub(super) fn field_from(
    v: &Validator,
    s: &StiffnessSection,
) -> Result<StiffnessField, ScenarioError> {
    let mut field = if let Some(m) = &s.matrix_si {
        for (r, row) in m.iter().enumerate() {
            for (c, x) in row.iter().enumerate() {
                v.finite(&format!("stiffness.matrix_si[{r}][{c}]"), *x)?;
            }
        }
        StiffnessField {
            base_si: Matrix6::from_fn(|r, c| m[r][c]),
            bumps: Vec::new(),
        }
    } else {
        v.pos("stiffness.x_n_per_mm", s.x_n_per_mm)?;
        v.pos("stiffness.y_n_per_mm", s.y_n_per_mm)?;
        v.pos("stiffness.z_n_per_mm", s.z_n_per_mm)?;
        v.pos("stiffness.rotational_n_m_per_rad", s.rotational_n_m_per_rad)?;
        let r = s.rotational_n_m_per_rad;
        StiffnessField::diagonal([
            s.x_n_per_mm * 1e3,
            s.y_n_per_mm * 1e3,
            s.z_n_per_mm * 1e3,
            r,
            r,
            r,
        ])
    };
    for (i, b) in s.bump.iter().enumerate() {
        let key = |k: &str| format!("stiffness.bump[{i}].{k}");
        let amplitude_si =
            match (
                b.axis.is_translation(),
                b.amplitude_n_per_mm,
                b.amplitude_n_m_per_rad,
            ) {
                (true, Some(a), None) => {
                    v.finite(&key("amplitude_n_per_mm"), a)?;
                    a * 1e3
                }
                (false, None, Some(a)) => {
                    v.finite(&key("amplitude_n_m_per_rad"), a)?;
                    a
                }
                (true, _, _) => return Err(v.err(
                    &key("amplitude_n_per_mm"),
                    "a translation axis needs amplitude_n_per_mm (and no amplitude_n_m_per_rad)",
                )),
                (false, _, _) => {
                    return Err(v.err(
                        &key("amplitude_n_m_per_rad"),
                        "a rotation axis needs amplitude_n_m_per_rad (and no amplitude_n_per_mm)",
                    ));
                }
            };
        v.pos(&key("width_mm2"), b.width_mm2)?;
        for (k, c) in b.centre_mm.iter().enumerate() {
            v.finite(&format!("stiffness.bump[{i}].centre_mm[{k}]"), *c)?;
        }
        field.bumps.push(Bump {
            axis: b.axis,
            amplitude_si,
            centre_m: Vector3::from(b.centre_mm) * 1e-3,
            width_m2: b.width_mm2 * 1e-6,
            plane: b.plane,
        });
    }
    field.validate().map_err(|r| v.err("stiffness", &r))?;
    Ok(field)
}
