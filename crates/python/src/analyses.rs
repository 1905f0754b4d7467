//! `experiment`, `identify` and `stability`: the CLI's analyses, returning
//! NumPy arrays and the numbers the CLI prints, with the GIL released.

use compliance_sim::study::experiment::{self as sim_experiment, Metrics};
use compliance_sim::study::stability::{
    LoopModel, MAP_OBSERVER_S, MAP_PERIODS_S, design_point_checks, stability_map,
};
use compliance_sim::world::perception::{STIFFNESS_WEBER_FRACTION, distinguishable_levels};
use compliance_sim::{Axis, Scenario};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{InvalidRunError, bad_argument};
use crate::scenario::PyScenario;
use crate::simulation::{columns_of, columns_to_dict};

/// The metrics' names and values (`compliance_sim::study::experiment::Metrics`),
/// a value that is not finite as None (a summary never shows NaN).
pub fn metric_pairs(m: &Metrics) -> Vec<(String, Option<f64>)> {
    let table = toml::Table::try_from(m).unwrap_or_default();
    table
        .into_iter()
        .map(|(k, v)| {
            let x = match v {
                toml::Value::Float(f) => Some(f),
                toml::Value::Integer(i) => Some(i as f64),
                _ => None,
            };
            (k, x.filter(|f| f.is_finite()))
        })
        .collect()
}

/// The names `metric_pairs` gives (those of an empty measurement of fig7).
pub fn metric_names() -> Vec<String> {
    Scenario::load("fig7")
        .map(|s| {
            metric_pairs(&sim_experiment::measure(&s, &[]))
                .into_iter()
                .map(|(k, _)| k)
                .collect()
        })
        .unwrap_or_default()
}

/// The metrics as a dict (`samples` as an int).
pub fn metrics_dict<'py>(py: Python<'py>, m: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in metric_pairs(m) {
        if k == "samples" {
            d.set_item(k, m.samples)?;
        } else {
            d.set_item(k, v)?;
        }
    }
    Ok(d)
}

/// Runs `scenario` to its end, as `compliance-display experiment` does, with
/// the GIL released, and returns a dict: `columns` (the CSV's columns as
/// float64 arrays, every tick from t = 0), `metrics` (the summary's numbers:
/// `stiffness_rms_rel_error`, `stiffness_est_rms_rel_error`,
/// `force_rms_error_n`, `force_axis_rms_error_n`, `k_model_min`,
/// `k_model_max`, `defined_fraction`, `samples`; None where undefined),
/// `perceivable_levels`, `field_range_n_per_mm`, `valid` and `problems`.
///
/// A run that is not valid (diverged, held at its limits, oscillating,
/// frozen) raises `InvalidRunError` (its `result` holds the dict) unless
/// `check=False`.
#[pyfunction]
#[pyo3(signature = (scenario, check = true))]
pub fn experiment<'py>(
    py: Python<'py>,
    scenario: PyRef<'py, PyScenario>,
    check: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario.scenario.clone();
    let (cols, metrics, problems, wall_s) = py.detach(|| {
        let started = std::time::Instant::now();
        let run = sim_experiment::run(&s);
        let n = run.samples.len();
        let cols = columns_of(run.samples, n);
        let problems: Vec<String> = run.problems.iter().map(|p| p.to_string()).collect();
        (cols, run.metrics, problems, started.elapsed().as_secs_f64())
    });
    let d = PyDict::new(py);
    d.set_item("name", &s.name)?;
    d.set_item("columns", columns_to_dict(py, cols)?)?;
    d.set_item("metrics", metrics_dict(py, &metrics)?)?;
    let (lo, hi) = s.field.axis_range(s.displayed_axis);
    let scale = if s.displayed_axis.is_translation() {
        1e-3
    } else {
        1.0
    };
    d.set_item("field_range_n_per_mm", (lo * scale, hi * scale))?;
    d.set_item(
        "perceivable_levels",
        distinguishable_levels(lo, hi, STIFFNESS_WEBER_FRACTION),
    )?;
    d.set_item("valid", problems.is_empty())?;
    d.set_item("problems", PyList::new(py, &problems)?)?;
    d.set_item("wall_s", wall_s)?;
    if check && !problems.is_empty() {
        let err = InvalidRunError::new_err(format!(
            "the run of {} is not valid: {}",
            s.name,
            problems.join("; ")
        ));
        let _ = err.value(py).setattr("problems", problems);
        let _ = err.value(py).setattr("result", &d);
        return Err(err);
    }
    Ok(d)
}

/// Fits the nominal model from a multi-sine excitation of the scenario's
/// plant (sensor readings and valve commands only), as
/// `compliance-display identify` does, with the GIL released. Returns a
/// dict: `fitted`, `plant` (the true values) and `nominal` (the scenario's
/// model), each with `mass_kg`, `viscous_n_s_per_m`, `coulomb_friction_n`,
/// `pressure_time_constant_ms`, `pressure_gain_kpa_per_v`,
/// `velocity_coefficient_kpa_s_per_m`; `force_fit_rms_n`, `samples`, and
/// `non_physical` (None, or why the fit is not a physical model).
#[pyfunction]
pub fn identify<'py>(
    py: Python<'py>,
    scenario: PyRef<'py, PyScenario>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario.scenario.clone();
    let fit = py.detach(|| compliance_sim::study::identify::identify(&s));
    let params = |m: f64,
                  b: f64,
                  fc: f64,
                  tp_s: f64,
                  kp_pa: f64,
                  kv_pa: f64|
     -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("mass_kg", m)?;
        d.set_item("viscous_n_s_per_m", b)?;
        d.set_item("coulomb_friction_n", fc)?;
        d.set_item("pressure_time_constant_ms", tp_s * 1e3)?;
        d.set_item("pressure_gain_kpa_per_v", kp_pa * 1e-3)?;
        d.set_item("velocity_coefficient_kpa_s_per_m", kv_pa * 1e-3)?;
        Ok(d)
    };
    let (p, n) = (&s.plant, &s.nominal);
    let d = PyDict::new(py);
    d.set_item(
        "fitted",
        params(
            fit.mass_kg,
            fit.viscous_n_s_per_m,
            fit.coulomb_friction_n,
            fit.pressure_time_constant_s,
            fit.pressure_gain_pa_per_v,
            fit.velocity_coefficient_pa_s_per_m,
        )?,
    )?;
    for (name, c) in [("plant", p), ("nominal", n)] {
        d.set_item(
            name,
            params(
                c.mass_kg,
                c.viscous_n_s_per_m,
                c.coulomb_friction_n,
                c.pressure_time_constant_s,
                c.pressure_gain_pa_per_v,
                c.velocity_coefficient_pa_s_per_m,
            )?,
        )?;
    }
    d.set_item("force_fit_rms_n", fit.force_fit_rms_n)?;
    d.set_item("samples", fit.samples)?;
    d.set_item("non_physical", fit.non_physical(n))?;
    Ok(d)
}

fn positive_list(name: &str, v: Option<Vec<f64>>, default: &[f64]) -> PyResult<Vec<f64>> {
    let v = v.unwrap_or_else(|| default.to_vec());
    if v.is_empty() || v.len() > 100 {
        return Err(bad_argument(name, "must hold 1 to 100 values"));
    }
    for x in &v {
        if !x.is_finite() || *x <= 0.0 || *x > 1.0 {
            return Err(bad_argument(name, format!("{x} is not a time in (0, 1] s")));
        }
    }
    Ok(v)
}

/// The stable range of displayed stiffness over sampling periods and
/// observer time constants (the linearised sampled-data loop), as
/// `compliance-display stability` computes it, with the GIL released.
///
/// `coupling_n_per_mm` is the fingertip's coupling stiffness; `periods_s`
/// and `observer_s` the grid (default: the CLI's 7 x 6); `steps` the
/// bisection steps. Returns a dict: `axis`; `map` with float64 arrays
/// `sample_period_ms`, `observer_time_constant_ms`, `k_min_n_per_mm`,
/// `k_max_n_per_mm` and bool arrays `open_above`, `open_below` (one entry per
/// grid point); `design` (the scenario's own T_s, T_q: `k_min_n_per_mm`,
/// `k_max_n_per_mm`, `open_above`, `open_below`); `checks` (the design
/// point's lower edge simulated at 0.7x and 1.4x: `k_n_per_mm`,
/// `predicted_stable`, `peak_speed_m_per_s`, `at_rest`, `agrees`); `agrees`
/// (all checks agree, the CLI fails otherwise); `map_s` (wall time).
#[pyfunction]
#[pyo3(signature = (scenario, coupling_n_per_mm = 1.0, periods_s = None, observer_s = None, steps = 40))]
pub fn stability<'py>(
    py: Python<'py>,
    scenario: PyRef<'py, PyScenario>,
    coupling_n_per_mm: f64,
    periods_s: Option<Vec<f64>>,
    observer_s: Option<Vec<f64>>,
    steps: usize,
) -> PyResult<Bound<'py, PyDict>> {
    if !coupling_n_per_mm.is_finite() || coupling_n_per_mm < 0.0 {
        return Err(bad_argument(
            "coupling_n_per_mm",
            format!("must be a finite, non-negative number, got {coupling_n_per_mm}"),
        ));
    }
    if !(2..=200).contains(&steps) {
        return Err(bad_argument(
            "steps",
            format!("must be 2..=200, got {steps}"),
        ));
    }
    let periods = positive_list("periods_s", periods_s, &MAP_PERIODS_S)?;
    let observers = positive_list("observer_s", observer_s, &MAP_OBSERVER_S)?;
    let s = scenario.scenario.clone();
    let axis = if s.displayed_axis.is_translation() {
        s.displayed_axis
    } else {
        Axis::Z
    };
    let coupling = coupling_n_per_mm * 1e3;
    let (map, design, checks, map_s) = py.detach(|| {
        let base = LoopModel::from_scenario(&s, axis, coupling);
        let started = std::time::Instant::now();
        let map = stability_map(&base, axis, &periods, &observers, steps);
        let map_s = started.elapsed().as_secs_f64();
        let (design, checks) = design_point_checks(&s, &map, &base, axis, coupling);
        (map, design, checks, map_s)
    });
    let col = |f: &dyn Fn(&compliance_sim::study::stability::MapPoint) -> f64| {
        PyArray1::from_vec(py, map.iter().map(f).collect())
    };
    let m = PyDict::new(py);
    m.set_item("sample_period_ms", col(&|p| p.sample_period_s * 1e3))?;
    m.set_item(
        "observer_time_constant_ms",
        col(&|p| p.observer_time_constant_s * 1e3),
    )?;
    m.set_item("k_min_n_per_mm", col(&|p| p.range.k_min_n_per_mm))?;
    m.set_item("k_max_n_per_mm", col(&|p| p.range.k_max_n_per_mm))?;
    m.set_item(
        "open_above",
        PyArray1::from_vec(py, map.iter().map(|p| p.range.open_above).collect()),
    )?;
    m.set_item(
        "open_below",
        PyArray1::from_vec(py, map.iter().map(|p| p.range.open_below).collect()),
    )?;
    let dd = PyDict::new(py);
    dd.set_item("k_min_n_per_mm", design.k_min_n_per_mm)?;
    dd.set_item("k_max_n_per_mm", design.k_max_n_per_mm)?;
    dd.set_item("open_above", design.open_above)?;
    dd.set_item("open_below", design.open_below)?;
    let cl = PyList::empty(py);
    for c in &checks {
        let x = PyDict::new(py);
        x.set_item("k_n_per_mm", c.k_n_per_mm)?;
        x.set_item("predicted_stable", c.predicted_stable)?;
        x.set_item("peak_speed_m_per_s", c.peak_speed_m_per_s)?;
        x.set_item("at_rest", c.at_rest())?;
        x.set_item("agrees", c.agrees())?;
        cl.append(x)?;
    }
    let d = PyDict::new(py);
    d.set_item("axis", axis.name())?;
    d.set_item("map", m)?;
    d.set_item("design", dd)?;
    d.set_item("agrees", checks.iter().all(|c| c.agrees()))?;
    d.set_item("checks", cl)?;
    d.set_item("map_s", map_s)?;
    Ok(d)
}
