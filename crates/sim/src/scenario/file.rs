//! [`ScenarioFile`]: the whole TOML file as written, before any check.

use serde::{Deserialize, Serialize};

use super::checks::{ScenarioError, parse_error};
use super::{
    ControlSection, ExperimentSection, GeometrySection, NominalSection, OperatorSection,
    PlantSection, SensorSection, StiffnessSection,
};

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
    pub fault: Vec<crate::world::fault_script::FaultSection>,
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
