//! The Python module `compliance_display`: the simulator, the renderer and
//! the analyses of compliance-display, driven from Python.
//!
//! A thin layer over `compliance-sim`, `compliance-render` and
//! `compliance-record`: the scenario loader's checks, the CSV's columns
//! (`compliance_sim::run::columns`), the CLI's renderer set-up and its recorders
//! are theirs, not copies. Long calls release the GIL.
#![warn(missing_docs)]

mod analyses;
mod convert;
mod errors;
mod record;
mod render;
mod scenario;
mod simulation;
mod sweep;

use pyo3::prelude::*;

/// Simulate and show a pneumatic Stewart-platform compliance display (a
/// six-cylinder platform whose fingertip force is estimated by a disturbance
/// observer), from Python.
///
/// Classes: `Scenario` (a scenario file, its keys as attributes with units in
/// their names), `Simulation` (step it, run it into NumPy arrays with the CSV's
/// columns, steer the fingertip), `Snapshot` (one instant, what a frame shows).
///
/// Functions: `render` (a frame as an (h, w, 4) uint8 array, headless GPU),
/// `record` (a GIF, APNG or MP4 as the CLI's `record` writes it),
/// `experiment`, `identify`, `stability` (the CLI's analyses), `sweep` (many
/// scenarios on a thread pool), `metric_names`.
///
/// Constants: `COLUMNS` (the per-tick log's column names, units in the
/// names) and `COLUMN_DECIMALS` (the decimals the CSV writes each numeric
/// column with, in order: every column but `fault_detected`).
///
/// Long calls (`Simulation.run`, `render`, `record`, the analyses, `sweep`) release
/// the GIL, so Python threads run scenarios in parallel.
///
/// Example::
///
///     import compliance_display as cd
///     s = cd.Scenario.load("fig7")
///     s.control_observer_time_constant_ms = 20.0
///     log = cd.Simulation(s).run(10.0)      # dict of numpy arrays
///     print(log["k_realized_est_n_per_mm"][-1])
#[pymodule]
fn compliance_display(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_class::<simulation::PySnapshot>()?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(render::adapter, m)?)?;
    m.add_function(wrap_pyfunction!(record::record, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::experiment, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::identify, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::stability, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(metric_names, m)?)?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("InvalidRunError", py.get_type::<errors::InvalidRunError>())?;
    m.add("COLUMNS", compliance_sim::run::columns::COLUMNS.to_vec())?;
    // The decimals of every numeric column, in order (all but the text
    // column `fault_detected`).
    let mut decimals = compliance_sim::run::columns::DECIMALS.to_vec();
    decimals.extend(compliance_sim::run::columns::CHANNEL_DECIMALS);
    m.add("COLUMN_DECIMALS", decimals)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // A Snapshot is a read-only mapping.
    py.import("collections.abc")?
        .getattr("Mapping")?
        .call_method1("register", (py.get_type::<simulation::PySnapshot>(),))?;
    Ok(())
}

/// The names of the metrics `experiment` and `sweep` report.
#[pyfunction]
fn metric_names() -> Vec<String> {
    analyses::metric_names()
}
