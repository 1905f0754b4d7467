//! Scenario files: TOML with the unit of every quantity in its key.
//!
//! Loading never panics. Every value is checked (finite, positive where
//! physical, reachable poses, unknown keys rejected with the closest valid key
//! suggested) and an error names the file, the key and the reason.

use std::path::Path;

use nalgebra::{Matrix6, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::control::ControlParams;
use crate::field::{Axis, Bump, Plane, StiffnessField};
use crate::kinematics::{Geometry, GeometryParams, Hand};
use crate::operator::{Motion, OperatorParams};
use crate::pneumatics::CylinderParams;

/// The sections that are one table each (`[[stiffness.bump]]` is a list).
const SINGLE_TABLES: [&str; 9] = [
    "experiment",
    "geometry",
    "plant",
    "nominal",
    "sensors",
    "control",
    "stiffness",
    "operator",
    "operator.motion",
];

/// Longest simulated run accepted (s): `experiment` streams its samples, so
/// memory stays flat, but its CSV grows by 16 MB per 1000 s.
pub const MAX_DURATION_S: f64 = 1e5;
/// Largest scenario file accepted (bytes): a real one is a few kB; a 50 MB
/// description took minutes to parse.
pub const MAX_SCENARIO_BYTES: usize = 1 << 20;
/// Longest key or reason an error message echoes (characters).
pub const MAX_ECHO_CHARS: usize = 400;

/// `text` cut to [`MAX_ECHO_CHARS`] characters (with "..." when cut).
fn clip(text: &str) -> String {
    if text.chars().count() <= MAX_ECHO_CHARS {
        text.to_string()
    } else {
        let cut: String = text.chars().take(MAX_ECHO_CHARS).collect();
        format!("{cut}...")
    }
}

/// Longest scenario `name` accepted (characters).
pub const MAX_NAME_LEN: usize = 64;

/// A scenario's `name` names its output files (`NAME.csv`, `NAME.png`), so
/// it must be a plain file stem: letters, digits, `-`, `_` and `.`, not
/// starting with a dot, at most [`MAX_NAME_LEN`] characters. Outputs then
/// always land inside the folder the user named.
fn check_name(v: &Validator, name: &str) -> Result<(), ScenarioError> {
    let shown: String = name.chars().take(40).collect();
    let shown = format!(
        "{shown:?}{}",
        if name.chars().count() > 40 { "..." } else { "" }
    );
    if name.is_empty() {
        return Err(v.err("name", "must not be empty"));
    }
    if name.chars().count() > MAX_NAME_LEN {
        return Err(v.err(
            "name",
            &format!("{shown} is longer than {MAX_NAME_LEN} characters"),
        ));
    }
    let plain = name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if !plain || name.starts_with('.') {
        return Err(v.err(
            "name",
            &format!(
                "{shown} is not a plain file stem (it names the output files): use letters, \
                 digits, '-', '_' and '.', not starting with '.'"
            ),
        ));
    }
    Ok(())
}

/// The built-in scenarios, by name, with their TOML text.
pub const BUILT_INS: &[(&str, &str)] = &[
    ("fig7", include_str!("../../../assets/scenarios/fig7.toml")),
    ("fig8", include_str!("../../../assets/scenarios/fig8.toml")),
    (
        "fig7-mismatch",
        include_str!("../../../assets/scenarios/fig7-mismatch.toml"),
    ),
    (
        "explore",
        include_str!("../../../assets/scenarios/explore.toml"),
    ),
    ("free", include_str!("../../../assets/scenarios/free.toml")),
    (
        "fig7-rotated",
        include_str!("../../../assets/scenarios/fig7-rotated.toml"),
    ),
    (
        "twist",
        include_str!("../../../assets/scenarios/twist.toml"),
    ),
];

/// A scenario could not be loaded.
#[derive(Debug, Clone, Error, PartialEq)]
#[error("{file}: {key}: {reason}")]
pub struct ScenarioError {
    /// The file (or built-in name) it came from.
    pub file: String,
    /// The offending key, dotted (`plant.mass_kg`), or `-` for the whole file.
    pub key: String,
    /// What is wrong.
    pub reason: String,
}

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

/// `[plant]`: the true cylinders.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct PlantSection {
    pub bore_mm: f64,
    pub rod_mm: f64,
    pub mass_kg: f64,
    pub viscous_n_s_per_m: f64,
    pub coulomb_friction_n: f64,
    pub friction_velocity_scale_mm_per_s: f64,
    /// Breakaway friction (N); above `coulomb_friction_n` it is stiction.
    pub static_friction_n: f64,
    pub stribeck_velocity_mm_per_s: f64,
    pub pressure_time_constant_ms: f64,
    pub pressure_gain_kpa_per_v: f64,
    pub velocity_length_mm: f64,
    pub supply_pressure_kpa: f64,
    pub operating_pressure_kpa: f64,
    pub valve_limit_v: f64,
}

impl Default for PlantSection {
    fn default() -> Self {
        Self {
            bore_mm: 10.0,
            rod_mm: 3.0,
            mass_kg: 0.3,
            viscous_n_s_per_m: 3.0,
            coulomb_friction_n: 0.0,
            friction_velocity_scale_mm_per_s: 5.0,
            static_friction_n: 0.0,
            stribeck_velocity_mm_per_s: 1.0,
            pressure_time_constant_ms: 30.0,
            pressure_gain_kpa_per_v: 40.0,
            velocity_length_mm: 20.0,
            supply_pressure_kpa: 400.0,
            operating_pressure_kpa: 200.0,
            valve_limit_v: 10.0,
        }
    }
}

/// `[nominal]`: the controller's model; every key defaults to the plant's value.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct NominalSection {
    pub bore_mm: Option<f64>,
    pub rod_mm: Option<f64>,
    pub mass_kg: Option<f64>,
    pub viscous_n_s_per_m: Option<f64>,
    pub coulomb_friction_n: Option<f64>,
    pub pressure_time_constant_ms: Option<f64>,
    pub pressure_gain_kpa_per_v: Option<f64>,
    pub velocity_length_mm: Option<f64>,
}

/// `[sensors]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct SensorSection {
    pub adc_bits: u32,
    pub dac_bits: u32,
    pub position_noise_um: f64,
    pub pressure_noise_pa: f64,
}

impl Default for SensorSection {
    fn default() -> Self {
        Self {
            adc_bits: 12,
            dac_bits: 12,
            position_noise_um: 0.0,
            pressure_noise_pa: 0.0,
        }
    }
}

/// `[control]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct ControlSection {
    pub sample_period_ms: f64,
    pub plant_substeps: u32,
    pub force_time_constant_ms: f64,
    pub reference_poles_rad_per_s: [f64; 3],
    pub observer_time_constant_ms: f64,
    /// Time constant of the filtered `l_r'` fed forward through the
    /// position loop's velocity gain (ms); 0, the default, is the paper's
    /// Eq. (5) without it.
    pub reference_velocity_filter_ms: f64,
}

impl Default for ControlSection {
    fn default() -> Self {
        Self {
            sample_period_ms: 10.0,
            plant_substeps: 5,
            force_time_constant_ms: 20.0,
            reference_poles_rad_per_s: [30.0; 3],
            observer_time_constant_ms: 30.0,
            reference_velocity_filter_ms: 0.0,
        }
    }
}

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

/// `[operator.motion]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
#[allow(missing_docs)]
pub enum MotionSection {
    Hold,
    Reciprocate {
        axis: Axis,
        amplitude_mm: f64,
        period_s: f64,
    },
    Raster {
        fast_axis: Axis,
        slow_axis: Axis,
        half_extent_fast_mm: f64,
        half_extent_slow_mm: f64,
        lines: u32,
        pass_s: f64,
    },
    Random {
        half_extent_mm: [f64; 3],
        interval_s: f64,
        seed: u64,
    },
}

/// `[operator]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct OperatorSection {
    pub press_force_n: [f64; 3],
    /// Torque about the hand's x, y, z axes at the platform centre (N m).
    pub press_torque_n_m: [f64; 3],
    pub ramp_s: f64,
    pub coupling_stiffness_n_per_mm: f64,
    pub coupling_damping_n_s_per_m: f64,
    pub coupled_axes: Vec<Axis>,
    pub centre_mm: [f64; 3],
    pub motion: MotionSection,
}

impl Default for OperatorSection {
    fn default() -> Self {
        Self {
            press_force_n: [0.0; 3],
            press_torque_n_m: [0.0; 3],
            ramp_s: 1.0,
            coupling_stiffness_n_per_mm: 0.0,
            coupling_damping_n_s_per_m: 0.0,
            coupled_axes: Vec::new(),
            centre_mm: [0.0; 3],
            motion: MotionSection::Hold,
        }
    }
}

/// The whole file as written.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ScenarioFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub duration_s: f64,
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub experiment: ExperimentSection,
    #[serde(default)]
    pub geometry: GeometrySection,
    #[serde(default)]
    pub plant: PlantSection,
    #[serde(default)]
    pub nominal: NominalSection,
    #[serde(default)]
    pub sensors: SensorSection,
    #[serde(default)]
    pub control: ControlSection,
    #[serde(default)]
    pub stiffness: StiffnessSection,
    #[serde(default)]
    pub operator: OperatorSection,
    /// `[[fault]]`: scripted faults (ground truth of the simulation).
    #[serde(default)]
    pub fault: Vec<crate::fault_script::FaultSection>,
}

impl ScenarioFile {
    /// Parses TOML text into the file as written (defaults filled in), without
    /// validating it; `file` names it in errors. [`Scenario::from_file`] validates.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| parse_error(file, text, &e))
    }

    /// The file as TOML text with every key written out (defaults included):
    /// loading it gives the same [`Scenario`].
    pub fn to_toml_string(&self) -> Result<String, ScenarioError> {
        toml::to_string(self).map_err(|e| ScenarioError {
            file: self.name.clone(),
            key: "-".into(),
            reason: format!("cannot be written as TOML: {e}"),
        })
    }
}

/// Sensor settings in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// A/D resolution (bits).
    pub adc_bits: u32,
    /// D/A resolution (bits).
    pub dac_bits: u32,
    /// Position noise standard deviation (m).
    pub position_noise_m: f64,
    /// Pressure noise standard deviation (Pa).
    pub pressure_noise_pa: f64,
}

/// A validated scenario, in SI units: everything a simulation needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Length of a run (s).
    pub duration_s: f64,
    /// Seed of every random stream.
    pub seed: u64,
    /// Axis of the realised-stiffness measurement.
    pub displayed_axis: Axis,
    /// Plane on which the field is drawn.
    pub field_plane: Plane,
    /// Time excluded from the metrics at the start (s).
    pub settle_s: f64,
    /// Displacement below which stiffness is undefined (m).
    pub min_displacement_m: f64,
    /// Geometry parameters.
    pub geometry: GeometryParams,
    /// True plant.
    pub plant: CylinderParams,
    /// Controller's nominal model.
    pub nominal: CylinderParams,
    /// Sensors.
    pub sensors: SensorConfig,
    /// Controller settings.
    pub control: ControlParams,
    /// Plant integration substeps per control tick.
    pub plant_substeps: u32,
    /// Stiffness field.
    pub field: StiffnessField,
    /// Operator.
    pub operator: OperatorParams,
    /// Scripted faults, in the file's order.
    pub faults: Vec<crate::fault_script::ScriptedFault>,
}

impl Scenario {
    /// Loads a built-in by name, or else a TOML file by path.
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        if let Some((name, text)) = BUILT_INS.iter().find(|(n, _)| *n == name_or_path) {
            return Self::from_toml_str(text, &format!("built-in '{name}'"));
        }
        let path = Path::new(name_or_path);
        if !name_or_path.ends_with(".toml") && !path.exists() {
            let names: Vec<&str> = BUILT_INS.iter().map(|(n, _)| *n).collect();
            return Err(ScenarioError {
                file: name_or_path.to_string(),
                key: "-".into(),
                reason: format!(
                    "no built-in of that name ({}) and no such file",
                    names.join(", ")
                ),
            });
        }
        Self::from_path(path)
    }

    /// Loads a TOML file (at most [`MAX_SCENARIO_BYTES`]).
    pub fn from_path(path: &Path) -> Result<Self, ScenarioError> {
        let file = path.display().to_string();
        if let Ok(meta) = std::fs::metadata(path)
            && meta.len() > MAX_SCENARIO_BYTES as u64
        {
            return Err(ScenarioError {
                file,
                key: "-".into(),
                reason: format!(
                    "{} bytes: a scenario file may hold at most {MAX_SCENARIO_BYTES} bytes",
                    meta.len()
                ),
            });
        }
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            file: file.clone(),
            key: "-".into(),
            reason: format!("cannot read: {e}"),
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// Parses and validates TOML text; `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ScenarioError> {
        // `[[plant]]` (an array of tables) where `[plant]` is meant gets
        // serde's "invalid type: map, expected f64": say what it is.
        for (i, line) in text.lines().enumerate() {
            let t = line.trim();
            if let Some(name) = t.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
                let name = name.trim();
                if SINGLE_TABLES.contains(&name) {
                    return Err(ScenarioError {
                        file: file.to_string(),
                        key: format!("{name} (line {})", i + 1),
                        reason: format!(
                            "`[[{name}]]` declares a list of tables; this section is one table: write `[{name}]`"
                        ),
                    });
                }
            }
        }
        if text.len() > MAX_SCENARIO_BYTES {
            return Err(ScenarioError {
                file: file.to_string(),
                key: "-".into(),
                reason: format!(
                    "{} bytes: a scenario may hold at most {MAX_SCENARIO_BYTES} bytes",
                    text.len()
                ),
            });
        }
        let parsed = ScenarioFile::from_toml_str(text, file)?;
        Self::from_file(parsed, file)
    }

    /// Validates a parsed file and converts it to SI.
    pub fn from_file(f: ScenarioFile, file: &str) -> Result<Self, ScenarioError> {
        let v = Validator { file };
        check_name(&v, &f.name)?;
        v.pos("duration_s", f.duration_s)?;
        if f.duration_s > MAX_DURATION_S {
            return Err(v.err(
                "duration_s",
                &format!(
                    "{} s is longer than the {MAX_DURATION_S} s limit (about 15 min of \
                     computing and a 1.6 GB CSV)",
                    f.duration_s
                ),
            ));
        }

        let e = &f.experiment;
        v.nonneg("experiment.settle_s", e.settle_s)?;
        if e.settle_s >= f.duration_s {
            return Err(v.err(
                "experiment.settle_s",
                &format!(
                    "{} s leaves nothing to measure: it must be shorter than duration_s ({} s)",
                    e.settle_s, f.duration_s
                ),
            ));
        }
        v.pos("experiment.min_displacement_mm", e.min_displacement_mm)?;

        let g = &f.geometry;
        v.pos("geometry.base_radius_mm", g.base_radius_mm)?;
        v.range(
            "geometry.base_half_angle_deg",
            g.base_half_angle_deg,
            0.5,
            59.5,
        )?;
        v.pos("geometry.platform_radius_mm", g.platform_radius_mm)?;
        v.range(
            "geometry.platform_half_angle_deg",
            g.platform_half_angle_deg,
            0.5,
            59.5,
        )?;
        v.pos("geometry.standard_height_mm", g.standard_height_mm)?;
        v.pos("geometry.stroke_mm", g.stroke_mm)?;
        if (g.base_half_angle_deg - g.platform_half_angle_deg).abs() < 1.0 {
            return Err(v.err("geometry.platform_half_angle_deg", "equal to the base half angle: the legs would be parallel pairs and the platform singular"));
        }
        let geometry = GeometryParams {
            base_radius_m: g.base_radius_mm * 1e-3,
            base_half_angle_rad: g.base_half_angle_deg.to_radians(),
            platform_radius_m: g.platform_radius_mm * 1e-3,
            platform_half_angle_rad: g.platform_half_angle_deg.to_radians(),
            standard_height_m: g.standard_height_mm * 1e-3,
            stroke_m: g.stroke_mm * 1e-3,
        };

        let plant = plant_params(&v, &f.plant)?;
        let nominal = nominal_params(&v, &f.plant, &f.nominal)?;

        let s = &f.sensors;
        v.range("sensors.adc_bits", s.adc_bits as f64, 0.0, 24.0)?;
        v.range("sensors.dac_bits", s.dac_bits as f64, 0.0, 24.0)?;
        v.nonneg("sensors.position_noise_um", s.position_noise_um)?;
        v.nonneg("sensors.pressure_noise_pa", s.pressure_noise_pa)?;

        let c = &f.control;
        v.range("control.sample_period_ms", c.sample_period_ms, 0.1, 100.0)?;
        v.range(
            "control.plant_substeps",
            c.plant_substeps as f64,
            1.0,
            1000.0,
        )?;
        // The plant's pressure response is integrated in steps of
        // T_s / substeps: a time constant shorter than one step cannot be
        // resolved (1e-300 ms froze the pose while the estimate read 163 N).
        let step_ms = c.sample_period_ms / c.plant_substeps.max(1) as f64;
        if f.plant.pressure_time_constant_ms < step_ms {
            return Err(v.err(
                "plant.pressure_time_constant_ms",
                &format!(
                    "{:e} ms is shorter than the plant's integration step ({step_ms} ms = \
                     control.sample_period_ms / control.plant_substeps)",
                    f.plant.pressure_time_constant_ms
                ),
            ));
        }
        v.pos("control.force_time_constant_ms", c.force_time_constant_ms)?;
        v.pos(
            "control.observer_time_constant_ms",
            c.observer_time_constant_ms,
        )?;
        for (i, p) in c.reference_poles_rad_per_s.iter().enumerate() {
            v.pos(&format!("control.reference_poles_rad_per_s[{i}]"), *p)?;
        }
        v.range(
            "control.reference_velocity_filter_ms",
            c.reference_velocity_filter_ms,
            0.0,
            10_000.0,
        )?;
        let control = ControlParams {
            sample_period_s: c.sample_period_ms * 1e-3,
            force_time_constant_s: c.force_time_constant_ms * 1e-3,
            reference_poles_rad_per_s: c.reference_poles_rad_per_s,
            observer_time_constant_s: c.observer_time_constant_ms * 1e-3,
            compliance_enabled: true,
            feedforward_enabled: true,
            reference_velocity_filter_s: c.reference_velocity_filter_ms * 1e-3,
        };

        let field = field_from(&v, &f.stiffness)?;
        let operator = operator_from(&v, &f.operator)?;
        let faults = f
            .fault
            .iter()
            .enumerate()
            .map(|(i, t)| crate::fault_script::validate(i, t, f.duration_s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|(key, reason)| v.err(&key, &reason))?;

        let scenario = Scenario {
            name: f.name.clone(),
            description: f.description.clone(),
            duration_s: f.duration_s,
            seed: f.seed,
            displayed_axis: e.displayed_axis,
            field_plane: e.field_plane,
            settle_s: e.settle_s,
            min_displacement_m: e.min_displacement_mm * 1e-3,
            geometry,
            plant,
            nominal,
            sensors: SensorConfig {
                adc_bits: s.adc_bits,
                dac_bits: s.dac_bits,
                position_noise_m: s.position_noise_um * 1e-6,
                pressure_noise_pa: s.pressure_noise_pa,
            },
            control,
            plant_substeps: c.plant_substeps,
            field,
            operator,
            faults,
        };
        scenario.check_reachable(&v)?;
        Ok(scenario)
    }

    /// The extreme target points of the operator's script must be reachable.
    fn check_reachable(&self, v: &Validator) -> Result<(), ScenarioError> {
        let geometry = Geometry::new(&self.geometry);
        let c = self.operator.centre_m;
        let mut points = vec![c];
        // The corners of the box the motion reaches (its extremes: the two
        // ends of a reciprocation, the four of a raster, the eight of a box).
        let mut ext: Vec<Vector3<f64>> = Vec::new();
        if let Some(r) = self.operator.motion.reach_m() {
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        let d = Vector3::new(sx, sy, sz).component_mul(&r);
                        if !ext.contains(&d) {
                            ext.push(d);
                        }
                    }
                }
            }
        }
        points.extend(ext.into_iter().map(|d| c + d));
        for p in points {
            let h = Hand::new(p.x, p.y, p.z, 0.0, 0.0, 0.0);
            if let Err(e) = geometry.inverse(&h) {
                return Err(v.err(
                    "operator",
                    &format!(
                        "target point ({:.1}, {:.1}, {:.1}) mm is unreachable: {e}",
                        p.x * 1e3,
                        p.y * 1e3,
                        p.z * 1e3
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Names of the built-in scenarios.
    pub fn built_in_names() -> Vec<&'static str> {
        BUILT_INS.iter().map(|(n, _)| *n).collect()
    }
}

struct Validator<'a> {
    file: &'a str,
}

impl Validator<'_> {
    fn err(&self, key: &str, reason: &str) -> ScenarioError {
        ScenarioError {
            file: self.file.to_string(),
            key: key.to_string(),
            reason: reason.to_string(),
        }
    }
    fn finite(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        if x.is_finite() {
            Ok(())
        } else {
            Err(self.err(key, &format!("must be a finite number, got {x}")))
        }
    }
    fn pos(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.finite(key, x)?;
        if x > 0.0 {
            Ok(())
        } else {
            Err(self.err(key, &format!("must be positive, got {x}")))
        }
    }
    fn nonneg(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.finite(key, x)?;
        if x >= 0.0 {
            Ok(())
        } else {
            Err(self.err(key, &format!("must not be negative, got {x}")))
        }
    }
    fn range(&self, key: &str, x: f64, lo: f64, hi: f64) -> Result<(), ScenarioError> {
        self.finite(key, x)?;
        if (lo..=hi).contains(&x) {
            Ok(())
        } else {
            Err(self.err(key, &format!("must lie in [{lo}, {hi}], got {x}")))
        }
    }
}

fn areas(
    v: &Validator,
    section: &str,
    bore_mm: f64,
    rod_mm: f64,
) -> Result<(f64, f64), ScenarioError> {
    v.pos(&format!("{section}.bore_mm"), bore_mm)?;
    v.pos(&format!("{section}.rod_mm"), rod_mm)?;
    if rod_mm >= bore_mm {
        return Err(v.err(
            &format!("{section}.rod_mm"),
            "must be smaller than the bore",
        ));
    }
    let a1 = std::f64::consts::PI * (bore_mm * 1e-3).powi(2) / 4.0;
    let a2 = a1 - std::f64::consts::PI * (rod_mm * 1e-3).powi(2) / 4.0;
    Ok((a1, a2))
}

fn plant_params(v: &Validator, p: &PlantSection) -> Result<CylinderParams, ScenarioError> {
    let (a1, a2) = areas(v, "plant", p.bore_mm, p.rod_mm)?;
    v.pos("plant.mass_kg", p.mass_kg)?;
    v.nonneg("plant.viscous_n_s_per_m", p.viscous_n_s_per_m)?;
    v.nonneg("plant.coulomb_friction_n", p.coulomb_friction_n)?;
    v.pos(
        "plant.friction_velocity_scale_mm_per_s",
        p.friction_velocity_scale_mm_per_s,
    )?;
    v.nonneg("plant.static_friction_n", p.static_friction_n)?;
    if p.static_friction_n > 0.0 && p.static_friction_n < p.coulomb_friction_n {
        return Err(v.err(
            "plant.static_friction_n",
            "must be 0 (no stiction) or at least coulomb_friction_n",
        ));
    }
    v.pos(
        "plant.stribeck_velocity_mm_per_s",
        p.stribeck_velocity_mm_per_s,
    )?;
    v.pos(
        "plant.pressure_time_constant_ms",
        p.pressure_time_constant_ms,
    )?;
    v.pos("plant.pressure_gain_kpa_per_v", p.pressure_gain_kpa_per_v)?;
    v.pos("plant.velocity_length_mm", p.velocity_length_mm)?;
    v.pos("plant.supply_pressure_kpa", p.supply_pressure_kpa)?;
    v.pos("plant.operating_pressure_kpa", p.operating_pressure_kpa)?;
    if p.operating_pressure_kpa >= p.supply_pressure_kpa {
        return Err(v.err(
            "plant.operating_pressure_kpa",
            "must be below the supply pressure",
        ));
    }
    v.pos("plant.valve_limit_v", p.valve_limit_v)?;
    let t_p = p.pressure_time_constant_ms * 1e-3;
    let p0 = p.operating_pressure_kpa * 1e3;
    Ok(CylinderParams {
        area_head_m2: a1,
        area_rod_m2: a2,
        mass_kg: p.mass_kg,
        viscous_n_s_per_m: p.viscous_n_s_per_m,
        coulomb_friction_n: p.coulomb_friction_n,
        friction_velocity_scale_m_per_s: p.friction_velocity_scale_mm_per_s * 1e-3,
        static_friction_n: p.static_friction_n,
        stribeck_velocity_m_per_s: p.stribeck_velocity_mm_per_s * 1e-3,
        pressure_time_constant_s: t_p,
        pressure_gain_pa_per_v: p.pressure_gain_kpa_per_v * 1e3,
        velocity_coefficient_pa_s_per_m: t_p * p0 / (p.velocity_length_mm * 1e-3),
        supply_pressure_pa: p.supply_pressure_kpa * 1e3,
        operating_pressure_pa: p0,
        valve_limit_v: p.valve_limit_v,
    })
}

fn nominal_params(
    v: &Validator,
    p: &PlantSection,
    n: &NominalSection,
) -> Result<CylinderParams, ScenarioError> {
    let merged = PlantSection {
        bore_mm: n.bore_mm.unwrap_or(p.bore_mm),
        rod_mm: n.rod_mm.unwrap_or(p.rod_mm),
        mass_kg: n.mass_kg.unwrap_or(p.mass_kg),
        viscous_n_s_per_m: n.viscous_n_s_per_m.unwrap_or(p.viscous_n_s_per_m),
        coulomb_friction_n: n.coulomb_friction_n.unwrap_or(0.0),
        // The model's friction law is its own (the design default), never the
        // plant's: no stiction, and the default smoothing speed.
        static_friction_n: 0.0,
        friction_velocity_scale_mm_per_s: PlantSection::default().friction_velocity_scale_mm_per_s,
        stribeck_velocity_mm_per_s: PlantSection::default().stribeck_velocity_mm_per_s,
        pressure_time_constant_ms: n
            .pressure_time_constant_ms
            .unwrap_or(p.pressure_time_constant_ms),
        pressure_gain_kpa_per_v: n
            .pressure_gain_kpa_per_v
            .unwrap_or(p.pressure_gain_kpa_per_v),
        velocity_length_mm: n.velocity_length_mm.unwrap_or(p.velocity_length_mm),
        ..p.clone()
    };
    plant_params(v, &merged).map_err(|mut e| {
        e.key = e.key.replacen("plant.", "nominal.", 1);
        e
    })
}

fn field_from(v: &Validator, s: &StiffnessSection) -> Result<StiffnessField, ScenarioError> {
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

fn operator_from(v: &Validator, o: &OperatorSection) -> Result<OperatorParams, ScenarioError> {
    for (k, x) in o.press_force_n.iter().enumerate() {
        v.finite(&format!("operator.press_force_n[{k}]"), *x)?;
        if x.abs() > crate::operator::MAX_FORCE_N {
            return Err(v.err(
                &format!("operator.press_force_n[{k}]"),
                &format!("more than a fingertip's {} N", crate::operator::MAX_FORCE_N),
            ));
        }
    }
    for (k, x) in o.press_torque_n_m.iter().enumerate() {
        let key = format!("operator.press_torque_n_m[{k}]");
        v.finite(&key, *x)?;
        if x.abs() > crate::operator::MAX_TORQUE_N_M {
            return Err(v.err(
                &key,
                &format!(
                    "more than a fingertip's {} N m",
                    crate::operator::MAX_TORQUE_N_M
                ),
            ));
        }
    }
    v.nonneg("operator.ramp_s", o.ramp_s)?;
    v.nonneg(
        "operator.coupling_stiffness_n_per_mm",
        o.coupling_stiffness_n_per_mm,
    )?;
    v.nonneg(
        "operator.coupling_damping_n_s_per_m",
        o.coupling_damping_n_s_per_m,
    )?;
    for (k, x) in o.centre_mm.iter().enumerate() {
        v.finite(&format!("operator.centre_mm[{k}]"), *x)?;
    }
    let mut coupled = [false; 3];
    for a in &o.coupled_axes {
        if !a.is_translation() {
            return Err(v.err(
                "operator.coupled_axes",
                &format!("only x, y, z can be coupled, got {}", a.name()),
            ));
        }
        coupled[a.index()] = true;
    }
    if coupled.iter().any(|c| *c) && o.coupling_stiffness_n_per_mm <= 0.0 {
        return Err(v.err(
            "operator.coupling_stiffness_n_per_mm",
            "must be positive when coupled_axes is not empty",
        ));
    }
    let motion = match &o.motion {
        MotionSection::Hold => Motion::Hold,
        MotionSection::Reciprocate {
            axis,
            amplitude_mm,
            period_s,
        } => {
            if !axis.is_translation() {
                return Err(v.err("operator.motion.axis", "must be x, y or z"));
            }
            v.nonneg("operator.motion.amplitude_mm", *amplitude_mm)?;
            v.pos("operator.motion.period_s", *period_s)?;
            Motion::Reciprocate {
                axis: *axis,
                amplitude_m: amplitude_mm * 1e-3,
                period_s: *period_s,
            }
        }
        MotionSection::Raster {
            fast_axis,
            slow_axis,
            half_extent_fast_mm,
            half_extent_slow_mm,
            lines,
            pass_s,
        } => {
            if !fast_axis.is_translation() || !slow_axis.is_translation() || fast_axis == slow_axis
            {
                return Err(v.err(
                    "operator.motion.slow_axis",
                    "fast_axis and slow_axis must be two different translation axes",
                ));
            }
            v.nonneg("operator.motion.half_extent_fast_mm", *half_extent_fast_mm)?;
            v.nonneg("operator.motion.half_extent_slow_mm", *half_extent_slow_mm)?;
            v.range("operator.motion.lines", *lines as f64, 1.0, 1000.0)?;
            v.pos("operator.motion.pass_s", *pass_s)?;
            Motion::Raster {
                fast_axis: *fast_axis,
                slow_axis: *slow_axis,
                half_extent_fast_m: half_extent_fast_mm * 1e-3,
                half_extent_slow_m: half_extent_slow_mm * 1e-3,
                lines: *lines,
                pass_s: *pass_s,
            }
        }
        MotionSection::Random {
            half_extent_mm,
            interval_s,
            seed,
        } => {
            for (k, x) in half_extent_mm.iter().enumerate() {
                v.nonneg(&format!("operator.motion.half_extent_mm[{k}]"), *x)?;
            }
            v.pos("operator.motion.interval_s", *interval_s)?;
            Motion::Random {
                half_extent_m: Vector3::from(*half_extent_mm) * 1e-3,
                interval_s: *interval_s,
                seed: *seed,
            }
        }
    };
    Ok(OperatorParams {
        press_force_n: Vector3::from(o.press_force_n),
        press_torque_n_m: Vector3::from(o.press_torque_n_m),
        ramp_s: o.ramp_s,
        coupling_stiffness_n_per_m: o.coupling_stiffness_n_per_mm * 1e3,
        coupling_damping_n_s_per_m: o.coupling_damping_n_s_per_m,
        coupled,
        centre_m: Vector3::from(o.centre_mm) * 1e-3,
        motion,
    })
}

/// Turns a TOML/serde error into a [`ScenarioError`] naming the key, with the
/// closest valid key suggested for an unknown one.
fn parse_error(file: &str, text: &str, e: &toml::de::Error) -> ScenarioError {
    let message = e.message().to_string();
    let mut key = "-".to_string();
    if let Some(span) = e.span() {
        // The dotted path is not in the error: rebuild it from the line the span
        // points at and the section header above it.
        let start = span.start.min(text.len());
        let line_no = text[..start].matches('\n').count() + 1;
        let line_start = text[..start].rfind('\n').map(|i| i + 1).unwrap_or(0);
        let line_end = text[start..]
            .find('\n')
            .map(|i| start + i)
            .unwrap_or(text.len());
        let line = text[line_start..line_end].trim();
        let header = |l: &str| {
            let t = l.trim();
            (t.starts_with('[') && t.ends_with(']'))
                .then(|| t.trim_matches(|c| c == '[' || c == ']').trim().to_string())
        };
        let section = text[..line_start].lines().rev().find_map(header);
        let name = if header(line).is_some() {
            String::new()
        } else {
            line.split('=')
                .next()
                .unwrap_or("")
                .trim()
                .trim_matches('"')
                .to_string()
        };
        // A missing field is named by the message, not by the line: the
        // span points at its table (or the whole file for a top-level one).
        let missing = message
            .strip_prefix("missing field `")
            .and_then(|m| m.split('`').next())
            .map(str::to_string);
        key = match (section, name.is_empty()) {
            _ if missing.is_some() => {
                let field = missing.clone().unwrap_or_default();
                match header(line) {
                    Some(sec) if start > 0 => format!("{sec}.{field}"),
                    _ => field,
                }
            }
            (_, true) if header(line).is_some() => {
                format!("{} (line {line_no})", header(line).unwrap_or_default())
            }
            (Some(s), false) => format!("{s}.{name} (line {line_no})"),
            (None, false) => format!("{name} (line {line_no})"),
            (Some(s), true) => format!("{s} (line {line_no})"),
            (None, true) => format!("line {line_no}"),
        };
    }
    let mut reason = clip(message.trim());
    if let Some(suggestion) = suggest_unknown(&message) {
        reason.push_str(&format!("; did you mean `{suggestion}`?"));
    }
    ScenarioError {
        file: file.to_string(),
        key: clip(&key),
        reason,
    }
}

/// From serde's "unknown field `x`, expected one of `a`, `b`" picks the
/// closest (Levenshtein distance; the alphabetically first on a tie), if it
/// is close enough.
fn suggest_unknown(message: &str) -> Option<String> {
    let unknown = message.split("unknown field `").nth(1)?.split('`').next()?;
    let expected = message.split("expected").nth(1)?;
    let candidates: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    candidates
        .into_iter()
        .map(|c| (strsim::levenshtein(unknown, c), c))
        .min()
        .filter(|(d, c)| *d <= c.len().max(unknown.len()) / 2 + 1)
        .map(|(_, c)| c.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_ins_load() {
        for name in Scenario::built_in_names() {
            Scenario::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }

    /// serde's message for each key of each built-in scenario with a few
    /// typos (a character dropped, doubled, swapped with the next, replaced,
    /// appended): `(key, typo, message)`.
    fn typo_messages() -> Vec<(String, String, String)> {
        let typos = |k: &str| -> Vec<String> {
            let c: Vec<char> = k.chars().collect();
            let n = c.len();
            let s = |v: Vec<char>| v.into_iter().collect::<String>();
            let mut out = vec![
                s(c[..n - 1].to_vec()),
                s([&c[..1], &c[..]].concat()),
                format!("{k}x"),
            ];
            if n >= 2 {
                let mut w = c.clone();
                w.swap(n / 2 - 1, n / 2);
                out.push(s(w));
                let mut r = c.clone();
                r[n / 2] = 'q';
                out.push(s(r));
            }
            out
        };
        let mut found = Vec::new();
        for (_, text) in BUILT_INS {
            let lines: Vec<&str> = text.lines().collect();
            for (i, line) in lines.iter().enumerate() {
                let t = line.trim();
                let key = if t.starts_with('#') || t.is_empty() {
                    continue;
                } else if t.starts_with('[') {
                    t.trim_matches(|c| c == '[' || c == ']').rsplit('.').next()
                } else {
                    t.split('=').next().map(str::trim)
                };
                let Some(key) = key.filter(|k| !k.is_empty()) else {
                    continue;
                };
                for typo in typos(key) {
                    let edited: Vec<String> = lines
                        .iter()
                        .enumerate()
                        .map(|(j, l)| {
                            if j == i {
                                l.replacen(key, &typo, 1)
                            } else {
                                l.to_string()
                            }
                        })
                        .collect();
                    if let Err(e) = toml::from_str::<ScenarioFile>(&edited.join("\n"))
                        && e.message().contains("unknown field")
                    {
                        found.push((key.to_string(), typo, e.message().to_string()));
                    }
                }
            }
        }
        found
    }

    /// Parses `text` and returns the suggestion for its unknown key.
    fn suggestion_for(text: &str) -> Option<String> {
        let e = toml::from_str::<ScenarioFile>(text).expect_err(text);
        suggest_unknown(e.message())
    }

    #[test]
    fn unknown_keys_get_the_key_they_are_a_typo_of() {
        // Checked before strsim replaced the hand-written Levenshtein
        // distance: both gave the same suggestion for all 884 typos.
        let messages = typo_messages();
        assert!(messages.len() > 800, "{} typos", messages.len());
        let wrong: Vec<String> = messages
            .iter()
            .filter(|(key, _, m)| suggest_unknown(m).as_deref() != Some(key.as_str()))
            .map(|(key, typo, m)| format!("{typo} ({key}): {:?}", suggest_unknown(m)))
            .collect();
        assert!(wrong.is_empty(), "{wrong:#?}");
    }

    #[test]
    fn hand_picked_suggestions() {
        let fig7 = BUILT_INS[0].1;
        let cases = [
            ("mass_kg = 0.3", "mass_kgg = 0.3", Some("mass_kg")),
            ("mass_kg = 0.3", "mas_kg = 0.3", Some("mass_kg")),
            ("[sensors]", "[sensorz]", Some("sensors")),
            ("adc_bits = 12", "adcbits = 12", Some("adc_bits")),
            (
                "pressure_noise_pa = 0.0",
                "presure_noise_pa = 0.0",
                Some("pressure_noise_pa"),
            ),
            ("settle_s = 5.0", "setle_time_s = 5.0", Some("settle_s")),
            // x_, y_ and z_n_per_mm are all one edit away: the first wins.
            ("x_n_per_mm = 0.1", "q_n_per_mm = 0.1", Some("x_n_per_mm")),
            ("seed = 7", "random_seed = 7", None),
            ("mass_kg = 0.3", "weight = 0.3", None),
        ];
        for (old, new, expected) in cases {
            assert!(fig7.contains(old), "{old}");
            let text = fig7.replacen(old, new, 1);
            assert_eq!(suggestion_for(&text).as_deref(), expected, "{new}");
        }
    }
}
