//! The module's exceptions and how library errors become them.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    compliance_display,
    ScenarioError,
    PyValueError,
    "A scenario value was refused (a ValueError). `key` is the dotted key \
     (`plant.mass_kg`, `-` for the whole file), `file` where it came from, \
     `reason` what is wrong; the message is `file: key: reason`."
);

pyo3::create_exception!(
    compliance_display,
    InvalidRunError,
    PyRuntimeError,
    "A run finished but is not valid (diverged, held at its limits, \
     oscillating, frozen): `problems` lists what, each with its start time, \
     and `result` holds what the run returned, for inspection."
);

/// A [`compliance_sim::ScenarioError`] as a [`ScenarioError`] with its parts as attributes.
pub fn scenario_error(py: Python<'_>, e: &compliance_sim::ScenarioError) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    let value = err.value(py);
    for (name, v) in [("key", &e.key), ("file", &e.file), ("reason", &e.reason)] {
        // Setting a str attribute on a fresh exception cannot fail in practice;
        // if it did, the message still names the key.
        let _ = value.setattr(name, v);
    }
    err
}

/// A ValueError for a bad argument, naming it.
pub fn bad_argument(name: &str, why: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: {why}"))
}

/// A finite, non-negative number of seconds no longer than a limit.
pub fn check_seconds(name: &str, seconds: f64, max_s: f64) -> PyResult<()> {
    if !seconds.is_finite() || seconds < 0.0 {
        return Err(bad_argument(
            name,
            format!("must be a finite, non-negative number of seconds, got {seconds}"),
        ));
    }
    if seconds > max_s {
        return Err(bad_argument(
            name,
            format!("{seconds} s is beyond the {max_s} s limit"),
        ));
    }
    Ok(())
}
