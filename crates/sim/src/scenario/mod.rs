//! Scenario files: TOML with the unit of every quantity in its key.
//!
//! Loading never panics. Every value is checked (finite, positive where
//! physical, reachable poses, unknown keys rejected with the closest valid key
//! suggested) and an error names the file, the key and the reason.
//!
//! One file per TOML section ([`experiment`], [`geometry`], [`plant`],
//! [`nominal`], [`sensors`], [`control`], [`stiffness`], [`operator`]), each
//! with its section as written and the checks that turn it into SI;
//! [`file`] is the whole file as written, [`checks`] the shared checks and
//! error messages; this file is the validated [`Scenario`] and its loading.
//!
//! May use: `device/`, `world/`, `control/` (the parameter types it fills in).

mod checks;
pub mod control;
pub mod edited;
pub mod experiment;
pub mod file;
pub mod geometry;
pub mod loop_model;
pub mod nominal;
pub mod operator;
pub mod plant;
pub mod ranges;
pub mod sensors;
pub mod stiffness;

pub use control::ControlSection;
pub use experiment::ExperimentSection;
pub use file::ScenarioFile;
pub use geometry::GeometrySection;
pub use nominal::NominalSection;
pub use operator::{MotionSection, OperatorSection};
pub use plant::{PlantModel, PlantSection};
pub use sensors::{SensorConfig, SensorSection};
pub use stiffness::{BumpSection, StiffnessSection};

pub use checks::{MAX_ECHO_CHARS, MAX_NAME_LEN, ScenarioError};
use checks::{Validator, check_name};
use nominal::{nominal_params, nominal_static_load};
use operator::operator_from;
use plant::{physics_from, plant_params};
use stiffness::field_from;

use std::path::Path;

use nalgebra::Vector3;

use crate::control::controller::{ControlParams, StaticLoadModel};
use crate::device::chamber::PhysicalCylinder;
use crate::device::kinematics::{Geometry, GeometryParams, Hand};
use crate::device::pneumatics::CylinderParams;
use crate::world::field::{Axis, Plane, StiffnessField};
use crate::world::operator::OperatorParams;

/// The sections that are one table each (`[[stiffness.bump]]` is a list).
pub const SINGLE_TABLES: [&str; 9] = [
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
/// The built-in scenarios, by name, with their TOML text.
pub const BUILT_INS: &[(&str, &str)] = &[
    (
        "fig7",
        include_str!("../../../../assets/scenarios/fig7.toml"),
    ),
    (
        "fig8",
        include_str!("../../../../assets/scenarios/fig8.toml"),
    ),
    (
        "fig7-mismatch",
        include_str!("../../../../assets/scenarios/fig7-mismatch.toml"),
    ),
    (
        "explore",
        include_str!("../../../../assets/scenarios/explore.toml"),
    ),
    (
        "free",
        include_str!("../../../../assets/scenarios/free.toml"),
    ),
    (
        "fig7-rotated",
        include_str!("../../../../assets/scenarios/fig7-rotated.toml"),
    ),
    (
        "twist",
        include_str!("../../../../assets/scenarios/twist.toml"),
    ),
];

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
    /// The true plant's air and gravity (`[plant] model = "physical"`);
    /// `None`: the linear Eq. (3) with `plant`'s T_p, k_p, k_v.
    pub plant_physics: Option<PhysicalCylinder>,
    /// RMS calibration error of the device's joints (m): the plant's geometry
    /// differs from `geometry`, which the controller keeps.
    pub joint_error_m: f64,
    /// The static loads (weight, atmosphere) the controller's model knows of.
    pub nominal_static: Option<StaticLoadModel>,
    /// Controller's nominal model.
    pub nominal: CylinderParams,
    /// Sensors.
    pub sensors: SensorConfig,
    /// Controller settings.
    pub control: ControlParams,
    /// Plant integration substeps per control tick.
    pub plant_substeps: u32,
    /// Control periods between a reading and the command computed from it.
    pub computation_delay_samples: u32,
    /// Whether the controller runs its fault detector.
    pub fault_detection: bool,
    /// Stiffness field.
    pub field: StiffnessField,
    /// Operator.
    pub operator: OperatorParams,
    /// Scripted faults, in the file's order.
    pub faults: Vec<crate::world::fault_script::ScriptedFault>,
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
        let file = crate::text::path(path);
        let text =
            crate::input::read_text_bounded(path, MAX_SCENARIO_BYTES as u64).map_err(|e| {
                ScenarioError {
                    file: file.clone(),
                    key: "-".into(),
                    reason: format!("cannot read: {e}"),
                }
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
        ranges::check_shape(&Validator { file }, text)?;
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
        let plant_physics = physics_from(&v, &f.plant, &plant, &geometry)?;
        v.range("plant.joint_error_mm", f.plant.joint_error_mm, 0.0, 5.0)?;
        let linearised = plant_physics.map(|ph| {
            let (t_p, k_p, k_v) = ph.linearised_mid(&plant);
            (
                t_p * 1e3,
                k_p / plant.valve_limit_v * 1e-3,
                t_p * plant.operating_pressure_pa / k_v * 1e3,
            )
        });
        let nominal = nominal_params(&v, &f.plant, &f.nominal, linearised)?;
        let nominal_static = nominal_static_load(&v, &f.plant, &f.nominal)?;

        let s = &f.sensors;
        v.range("sensors.adc_bits", s.adc_bits as f64, 0.0, 24.0)?;
        let position_bits = s.position_bits.unwrap_or(s.adc_bits);
        let pressure_bits = s.pressure_bits.unwrap_or(s.adc_bits);
        v.range("sensors.position_bits", position_bits as f64, 0.0, 24.0)?;
        v.range("sensors.pressure_bits", pressure_bits as f64, 0.0, 24.0)?;
        v.range("sensors.dac_bits", s.dac_bits as f64, 0.0, 24.0)?;
        v.nonneg("sensors.position_noise_um", s.position_noise_um)?;
        v.nonneg("sensors.pressure_noise_pa", s.pressure_noise_pa)?;
        let nominal_position_noise_um = f.nominal.position_noise_um.unwrap_or(s.position_noise_um);
        let nominal_pressure_noise_pa = f.nominal.pressure_noise_pa.unwrap_or(s.pressure_noise_pa);
        v.range(
            "nominal.position_noise_um",
            nominal_position_noise_um,
            0.0,
            1e4,
        )?;
        v.range(
            "nominal.pressure_noise_pa",
            nominal_pressure_noise_pa,
            0.0,
            1e6,
        )?;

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
        // The same for the physical valve's spool (0.2 ms at a 2 ms step made
        // fig7 diverge numerically, not physically).
        if plant_physics.is_some() && f.plant.spool_time_constant_ms < step_ms {
            return Err(v.err(
                "plant.spool_time_constant_ms",
                &format!(
                    "{} ms is shorter than the plant's integration step ({step_ms} ms = \
                     control.sample_period_ms / control.plant_substeps): raise plant_substeps",
                    f.plant.spool_time_constant_ms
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
        let computation_delay_samples = c
            .computation_delay_samples
            .unwrap_or(if plant_physics.is_some() { 1 } else { 0 });
        v.range(
            "control.computation_delay_samples",
            computation_delay_samples as f64,
            0.0,
            2.0,
        )?;
        let control = ControlParams {
            sample_period_s: c.sample_period_ms * 1e-3,
            force_time_constant_s: c.force_time_constant_ms * 1e-3,
            reference_poles_rad_per_s: c.reference_poles_rad_per_s,
            observer_time_constant_s: c.observer_time_constant_ms * 1e-3,
            compliance_enabled: true,
            feedforward_enabled: true,
            reference_velocity_filter_s: c.reference_velocity_filter_ms * 1e-3,
            // Left out, the controller designs them from its nominal model
            // once the scenario is whole (`loop_model::design_rotation_loop`).
            rotation_poles_rad_per_s: c
                .rotation_poles_rad_per_s
                .unwrap_or(crate::control::controller::ROTATION_POLES_RAD_PER_S),
            rotation_observer_time_constant_s: c.rotation_observer_time_constant_ms * 1e-3,
            rotation_ramp_observer: c.rotation_ramp_observer,
        };

        let field = field_from(&v, &f.stiffness)?;
        let operator = operator_from(&v, &f.operator)?;
        let faults = f
            .fault
            .iter()
            .enumerate()
            .map(|(i, t)| crate::world::fault_script::validate(i, t, f.duration_s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|(key, reason)| v.err(&key, &reason))?;

        ranges::check_plausible(&v, &f)?;
        let mut scenario = Scenario {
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
            plant_physics,
            joint_error_m: f.plant.joint_error_mm * 1e-3,
            nominal,
            nominal_static,
            sensors: SensorConfig {
                adc_bits: s.adc_bits,
                position_bits,
                pressure_bits,
                dac_bits: s.dac_bits,
                position_noise_m: s.position_noise_um * 1e-6,
                pressure_noise_pa: s.pressure_noise_pa,
                nominal_position_noise_m: nominal_position_noise_um * 1e-6,
                nominal_pressure_noise_pa,
            },
            control,
            plant_substeps: c.plant_substeps,
            computation_delay_samples,
            fault_detection: c.fault_detection,
            field,
            operator,
            faults,
        };
        scenario.check_reachable(&v)?;
        if c.rotation_poles_rad_per_s.is_none() {
            scenario.control = loop_model::design_rotation_loop(
                &scenario.geometry,
                &scenario.nominal,
                &scenario.control,
                scenario.field.matrix_at(&Hand::zeros()),
                scenario.computation_delay_samples,
            );
        }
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

#[cfg(test)]
mod ranges_tests;
#[cfg(test)]
mod tests;
