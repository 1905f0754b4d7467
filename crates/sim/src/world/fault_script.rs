//! Scripted faults: the scenario's `[[fault]]` tables, what the simulated
//! plant and sensors do wrong and when.
//!
//! This is ground truth, known to the simulation only: the controller never
//! sees it (it detects faults from its readings, see [`crate::control::detect`]).

use serde::Deserialize;

/// What goes wrong (the `kind` of a `[[fault]]` table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// The rod position channel reads nothing (NaN).
    PositionDropout,
    /// Both chamber-pressure channels of the leg read nothing (NaN).
    PressureDropout,
    /// The rod position reading holds the value it had when the fault began.
    PositionStuck,
    /// The head-chamber pressure reading holds its value.
    PressureStuck,
    /// Extra Gaussian noise on the rod position (`magnitude` in mm, default 0.5).
    PositionNoise,
    /// Extra Gaussian noise on the head-chamber pressure (`magnitude` in kPa, default 20).
    PressureNoise,
    /// The supply pressure falls to `magnitude` of nominal (default 0.55; leg ignored).
    SupplyDrop,
    /// The leg's valve delivers at most `magnitude` V (default 0.02) whatever it is told.
    ValveSaturation,
}

impl FaultKind {
    /// Every kind, in the order of the docs.
    pub const ALL: [FaultKind; 8] = [
        FaultKind::PositionDropout,
        FaultKind::PressureDropout,
        FaultKind::PositionStuck,
        FaultKind::PressureStuck,
        FaultKind::PositionNoise,
        FaultKind::PressureNoise,
        FaultKind::SupplyDrop,
        FaultKind::ValveSaturation,
    ];

    /// The name used in scenarios and in the CSV's `fault_detected` column.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::PositionDropout => "position_dropout",
            FaultKind::PressureDropout => "pressure_dropout",
            FaultKind::PositionStuck => "position_stuck",
            FaultKind::PressureStuck => "pressure_stuck",
            FaultKind::PositionNoise => "position_noise",
            FaultKind::PressureNoise => "pressure_noise",
            FaultKind::SupplyDrop => "supply_drop",
            FaultKind::ValveSaturation => "valve_saturation",
        }
    }

    /// SI units per unit of the table's `magnitude` (mm and kPa of noise).
    pub fn si_per_unit(self) -> f64 {
        match self {
            FaultKind::PositionNoise => 1e-3,
            FaultKind::PressureNoise => 1e3,
            _ => 1.0,
        }
    }

    /// [`Self::default_magnitude`] in SI units.
    pub fn default_magnitude_si(self) -> f64 {
        self.default_magnitude() * self.si_per_unit()
    }

    /// `magnitude` when the table gives none, in the unit the table uses.
    pub fn default_magnitude(self) -> f64 {
        match self {
            FaultKind::PositionNoise => 0.5,
            FaultKind::PressureNoise => 20.0,
            FaultKind::SupplyDrop => 0.55,
            FaultKind::ValveSaturation => 0.02,
            _ => 0.0,
        }
    }
}

/// One `[[fault]]` table as written (units in the keys' docs).
#[derive(Debug, Clone, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct FaultSection {
    pub kind: FaultKind,
    /// Leg 1..=6 (ignored by `supply_drop`, which needs none).
    #[serde(default)]
    pub leg: Option<u32>,
    pub start_s: f64,
    #[serde(default)]
    pub end_s: Option<f64>,
    /// Noise in mm (`position_noise`) or kPa (`pressure_noise`), supply
    /// fraction (`supply_drop`), valve limit in V (`valve_saturation`).
    #[serde(default)]
    pub magnitude: Option<f64>,
}

/// A validated scripted fault, in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScriptedFault {
    /// What goes wrong.
    pub kind: FaultKind,
    /// Leg 0..6 (0 for `supply_drop`).
    pub leg: usize,
    /// When it begins (s).
    pub start_s: f64,
    /// When it ends (s); `None`: never.
    pub end_s: Option<f64>,
    /// Noise standard deviation (m or Pa), supply fraction, or valve limit (V).
    pub magnitude_si: f64,
}

impl ScriptedFault {
    /// Active at simulated time `t_s` (start inclusive, end exclusive).
    pub fn active_at(&self, t_s: f64) -> bool {
        t_s >= self.start_s && self.end_s.is_none_or(|e| t_s < e)
    }
}

/// Checks table `index` of `[[fault]]`; an error is `(key, reason)`.
pub fn validate(
    index: usize,
    f: &FaultSection,
    duration_s: f64,
) -> Result<ScriptedFault, (String, String)> {
    let key = |k: &str| format!("fault[{index}].{k}");
    let leg = match (f.kind, f.leg) {
        (FaultKind::SupplyDrop, _) => 0,
        (_, Some(l)) if (1..=6).contains(&l) => l as usize - 1,
        (_, Some(l)) => return Err((key("leg"), format!("must be 1..6, got {l}"))),
        (_, None) => {
            return Err((
                key("leg"),
                format!("missing: `{}` needs the leg 1..6", f.kind.name()),
            ));
        }
    };
    if !f.start_s.is_finite() || f.start_s < 0.0 || f.start_s > duration_s {
        return Err((
            key("start_s"),
            format!(
                "must lie in [0, duration_s = {duration_s}], got {}",
                f.start_s
            ),
        ));
    }
    if let Some(e) = f.end_s
        && (!e.is_finite() || e <= f.start_s)
    {
        return Err((
            key("end_s"),
            format!(
                "must be a finite time after start_s ({}), got {e}",
                f.start_s
            ),
        ));
    }
    let m = f.magnitude.unwrap_or(f.kind.default_magnitude());
    let (lo, hi) = match f.kind {
        FaultKind::PositionNoise => (1e-3, 25.0),
        FaultKind::PressureNoise => (0.01, 400.0),
        FaultKind::SupplyDrop => (0.0, 0.999),
        FaultKind::ValveSaturation => (0.0, 1e3),
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    };
    if f.magnitude.is_some() && lo == f64::NEG_INFINITY {
        return Err((
            key("magnitude"),
            format!("`{}` takes no magnitude", f.kind.name()),
        ));
    }
    if !m.is_finite() || m < lo || m > hi {
        return Err((
            key("magnitude"),
            format!("must lie in [{lo}, {hi}] for `{}`, got {m}", f.kind.name()),
        ));
    }
    Ok(ScriptedFault {
        kind: f.kind,
        leg,
        start_s: f.start_s,
        end_s: f.end_s,
        magnitude_si: m * f.kind.si_per_unit(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section(kind: FaultKind, leg: Option<u32>) -> FaultSection {
        FaultSection {
            kind,
            leg,
            start_s: 1.0,
            end_s: Some(2.0),
            magnitude: None,
        }
    }

    #[test]
    fn legs_are_one_based_and_checked() {
        let f = validate(0, &section(FaultKind::PositionStuck, Some(3)), 10.0).unwrap();
        assert_eq!(f.leg, 2);
        assert!(f.active_at(1.0) && f.active_at(1.99) && !f.active_at(2.0));
        let e = validate(0, &section(FaultKind::PositionStuck, Some(7)), 10.0).unwrap_err();
        assert_eq!(e.0, "fault[0].leg");
        assert!(validate(0, &section(FaultKind::PositionStuck, None), 10.0).is_err());
        assert!(validate(0, &section(FaultKind::SupplyDrop, None), 10.0).is_ok());
    }

    #[test]
    fn magnitudes_are_checked_and_converted() {
        let mut s = section(FaultKind::PositionNoise, Some(1));
        assert!((validate(0, &s, 10.0).unwrap().magnitude_si - 0.5e-3).abs() < 1e-15);
        s.magnitude = Some(-1.0);
        assert_eq!(validate(0, &s, 10.0).unwrap_err().0, "fault[0].magnitude");
        let mut s = section(FaultKind::PositionDropout, Some(1));
        s.magnitude = Some(1.0);
        assert!(validate(0, &s, 10.0).is_err());
        let mut s = section(FaultKind::PositionDropout, Some(1));
        s.end_s = Some(0.5);
        assert_eq!(validate(0, &s, 10.0).unwrap_err().0, "fault[0].end_s");
        s.end_s = None;
        s.start_s = 11.0;
        assert_eq!(validate(0, &s, 10.0).unwrap_err().0, "fault[0].start_s");
    }
}
