//! `Scenario`: a scenario file in Python, its keys as attributes.
//!
//! The object keeps the whole file as a TOML table (every key, defaults
//! filled in) and the validated scenario. Setting a key edits the table and
//! runs the loader on it again, so the checks are the loader's own and a
//! refused value leaves the object as it was.

use compliance_sim::scenario::{BUILT_INS, ScenarioFile};
use pyo3::exceptions::PyAttributeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{from_py, table_to_py, to_py};
use crate::errors::scenario_error;

/// A validated scenario: the device, the controller, the stiffness field and
/// the fingertip, as in a scenario TOML file.
///
/// Every key of the file is an attribute, its dotted name with `_` for `.`
/// and its unit in the name: `s.duration_s`, `s.plant_mass_kg`,
/// `s.control_observer_time_constant_ms`, `s.operator_motion_period_s`.
/// Setting one runs the same checks as loading a file: a bad value raises
/// `ScenarioError` (a `ValueError`) whose message names the key, and leaves
/// the scenario unchanged. `keys()` lists the dotted keys; `get`/`set` take
/// them; `replace(**attrs)` returns a changed copy.
#[pyclass(module = "compliance_display", name = "Scenario")]
#[derive(Clone)]
pub struct PyScenario {
    /// The whole file, every key written (defaults included).
    table: toml::Table,
    /// Where it came from (named in errors).
    source: String,
    /// The validated scenario.
    pub(crate) scenario: compliance_sim::Scenario,
}

impl PyScenario {
    /// Validates `text` (named `source` in errors).
    pub(crate) fn parse(py: Python<'_>, text: &str, source: &str) -> PyResult<Self> {
        let scenario = compliance_sim::Scenario::from_toml_str(text, source)
            .map_err(|e| scenario_error(py, &e))?;
        let file = ScenarioFile::from_toml_str(text, source).map_err(|e| scenario_error(py, &e))?;
        let table = toml::Table::try_from(&file).map_err(|e| {
            scenario_error(
                py,
                &compliance_sim::ScenarioError {
                    file: source.into(),
                    key: "-".into(),
                    reason: format!("cannot be written as TOML: {e}"),
                },
            )
        })?;
        Ok(Self {
            table,
            source: source.into(),
            scenario,
        })
    }

    /// The same scenario with `key` (dotted) set to `value`.
    fn with_key(&self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<Self> {
        let refuse = |reason: String| {
            scenario_error(
                py,
                &compliance_sim::ScenarioError {
                    file: self.source.clone(),
                    key: key.into(),
                    reason,
                },
            )
        };
        let mut table = self.table.clone();
        let (parents, leaf) = match key.rsplit_once('.') {
            Some((p, l)) => (p.split('.').collect::<Vec<_>>(), l),
            None => (Vec::new(), key),
        };
        let mut t = &mut table;
        for p in parents {
            t = t
                .entry(p)
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .ok_or_else(|| refuse(format!("`{p}` is a value, not a section")))?;
        }
        let v = from_py(value, t.get(leaf)).map_err(refuse)?;
        t.insert(leaf.to_string(), v);
        let text = toml::to_string(&table)
            .map_err(|e| refuse(format!("cannot be written as TOML: {e}")))?;
        Self::parse(py, &text, &self.source)
    }

    /// Every dotted path of the table (sections and values), sorted.
    fn paths(&self) -> Vec<(String, bool)> {
        fn walk(prefix: &str, t: &toml::Table, out: &mut Vec<(String, bool)>) {
            for (k, v) in t {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                if let toml::Value::Table(sub) = v {
                    out.push((path.clone(), true));
                    walk(&path, sub, out);
                } else {
                    out.push((path, false));
                }
            }
        }
        let mut out = Vec::new();
        walk("", &self.table, &mut out);
        out
    }

    /// The dotted key an attribute name stands for: a present key, else a key
    /// under the longest section whose name starts it (`nominal_mass_kg` is
    /// `nominal.mass_kg` even while that optional key is unset).
    fn key_of(&self, attr: &str) -> Option<String> {
        let paths = self.paths();
        if let Some((p, _)) = paths.iter().find(|(p, _)| p.replace('.', "_") == attr) {
            return Some(p.clone());
        }
        paths
            .iter()
            .filter(|(p, is_table)| {
                *is_table && attr.starts_with(&format!("{}_", p.replace('.', "_")))
            })
            .max_by_key(|(p, _)| p.len())
            .map(|(p, _)| format!("{p}.{}", &attr[p.len() + 1..]))
    }

    /// The value at a dotted key, if present.
    fn value_at(&self, key: &str) -> Option<&toml::Value> {
        let mut parts = key.split('.');
        let mut v = self.table.get(parts.next()?)?;
        for p in parts {
            v = v.as_table()?.get(p)?;
        }
        Some(v)
    }

    /// An AttributeError for an unknown name, with the closest attribute.
    fn no_attribute(&self, name: &str) -> PyErr {
        let attrs = self.attribute_names();
        let close = attrs
            .iter()
            .map(|a| (strsim_distance(a, name), a))
            .min_by_key(|(d, _)| *d)
            .filter(|(d, _)| *d <= 3)
            .map(|(_, a)| format!(" (did you mean `{a}`?)"))
            .unwrap_or_default();
        PyAttributeError::new_err(format!("Scenario has no attribute `{name}`{close}"))
    }

    /// Attribute names of the present keys.
    fn attribute_names(&self) -> Vec<String> {
        self.paths()
            .into_iter()
            .map(|(p, _)| p.replace('.', "_"))
            .collect()
    }
}

/// Levenshtein distance (short strings only: attribute names).
fn strsim_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[pymethods]
impl PyScenario {
    /// Loads a built-in scenario by name (`fig7`, `fig8`, `fig7-mismatch`,
    /// `explore`, `free`, see `Scenario.built_ins()`) or else a TOML file by path.
    #[staticmethod]
    fn load(py: Python<'_>, name_or_path: &str) -> PyResult<Self> {
        if let Some((name, text)) = BUILT_INS.iter().find(|(n, _)| *n == name_or_path) {
            return Self::parse(py, text, &format!("built-in '{name}'"));
        }
        // The loader's own checks and messages (missing file, size limit).
        compliance_sim::Scenario::load(name_or_path).map_err(|e| scenario_error(py, &e))?;
        let text = compliance_sim::input::read_text_bounded(
            std::path::Path::new(name_or_path),
            compliance_sim::scenario::MAX_SCENARIO_BYTES as u64,
        )
        .map_err(|e| {
            scenario_error(
                py,
                &compliance_sim::ScenarioError {
                    file: name_or_path.into(),
                    key: "-".into(),
                    reason: format!("cannot read: {e}"),
                },
            )
        })?;
        Self::parse(py, &text, name_or_path)
    }

    /// Parses and validates scenario TOML text; `source` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, source = "<string>"))]
    fn from_toml(py: Python<'_>, text: &str, source: &str) -> PyResult<Self> {
        Self::parse(py, text, source)
    }

    /// The names of the built-in scenarios.
    #[staticmethod]
    fn built_ins() -> Vec<&'static str> {
        compliance_sim::Scenario::built_in_names()
    }

    /// The scenario as TOML text, every key written (defaults included);
    /// `Scenario.from_toml(s.to_toml())` is the same scenario.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.table).map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!("cannot write TOML: {e}"))
        })
    }

    /// The dotted keys of every value (`plant.mass_kg`, ...), sorted.
    fn keys(&self) -> Vec<String> {
        self.paths()
            .into_iter()
            .filter(|(_, t)| !t)
            .map(|(p, _)| p)
            .collect()
    }

    /// The value at a dotted key (a section reads as a dict).
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.value_at(key) {
            Some(v) => to_py(py, v),
            None => Err(pyo3::exceptions::PyKeyError::new_err(key.to_string())),
        }
    }

    /// Sets the value at a dotted key, with the loader's checks (raises
    /// `ScenarioError` naming the key and changes nothing when refused).
    fn set(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        *self = self.with_key(py, key, value)?;
        Ok(())
    }

    /// A copy with the given attributes changed, e.g.
    /// `s.replace(control_observer_time_constant_ms=20.0, stiffness_z_n_per_mm=1.0)`.
    #[pyo3(signature = (**changes))]
    fn replace(&self, py: Python<'_>, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut out = self.clone();
        if let Some(changes) = changes {
            for (k, v) in changes.iter() {
                let name: String = k.extract()?;
                let key = out.key_of(&name).ok_or_else(|| out.no_attribute(&name))?;
                out = out.with_key(py, &key, &v)?;
            }
        }
        Ok(out)
    }

    /// The whole scenario as a nested dict (sections as dicts).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        table_to_py(py, &self.table)
    }

    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.key_of(name).and_then(|k| self.value_at(&k)) {
            Some(v) => to_py(py, v),
            None => Err(self.no_attribute(name)),
        }
    }

    fn __setattr__(
        &mut self,
        py: Python<'_>,
        name: &str,
        value: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let key = self.key_of(name).ok_or_else(|| self.no_attribute(name))?;
        *self = self.with_key(py, &key, value)?;
        Ok(())
    }

    fn __dir__(&self) -> Vec<String> {
        let mut names = self.attribute_names();
        names.extend(
            [
                "load",
                "from_toml",
                "built_ins",
                "to_toml",
                "keys",
                "get",
                "set",
                "replace",
                "to_dict",
            ]
            .map(String::from),
        );
        names
    }

    /// Pickles as its TOML text (so a scenario travels to other processes,
    /// e.g. Dask workers).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let this = slf.borrow();
        Ok((
            slf.get_type().getattr("from_toml")?,
            (this.to_toml()?, this.source.clone()),
        ))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyScenario>()
            .map(|o| o.borrow().scenario == self.scenario)
            .unwrap_or(false)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, duration_s={}, from {})",
            self.scenario.name, self.scenario.duration_s, self.source
        )
    }
}
