//! `Simulation` and `Snapshot`: stepping a scenario from Python.

use compliance_sim::run::columns::{
    CHANNEL_COLUMNS, COLUMNS, NUMERIC_COLUMNS, channel_values, values,
};
use compliance_sim::scenario::MAX_DURATION_S;
use compliance_sim::{Axis, Sample, Simulation};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{bad_argument, check_seconds};
use crate::scenario::PyScenario;

/// Steps above which `step` releases the GIL (below, the hand-over would cost
/// more than it frees).
const DETACH_ABOVE_TICKS: u64 = 64;

/// The per-tick log column by column: the numeric columns, the text column
/// (`fault_detected`: empty, or a detected fault's code such as
/// `position_stuck:3`), then the per-leg channel columns.
pub struct Columns {
    numeric: Vec<Vec<f64>>,
    faults: Vec<String>,
    channels: Vec<Vec<f64>>,
}

/// Samples as one `Vec` per CSV column (`compliance_sim::run::columns`).
pub fn columns_of(samples: impl IntoIterator<Item = Sample>, capacity: usize) -> Columns {
    let mut numeric: Vec<Vec<f64>> = (0..NUMERIC_COLUMNS)
        .map(|_| Vec::with_capacity(capacity))
        .collect();
    let mut faults = Vec::with_capacity(capacity);
    let mut channels: Vec<Vec<f64>> = (0..CHANNEL_COLUMNS)
        .map(|_| Vec::with_capacity(capacity))
        .collect();
    for s in samples {
        for (c, v) in numeric.iter_mut().zip(values(&s)) {
            c.push(v);
        }
        faults.push(fault_code(&s));
        for (c, v) in channels.iter_mut().zip(channel_values(&s)) {
            c.push(v);
        }
    }
    Columns {
        numeric,
        faults,
        channels,
    }
}

/// A sample's `fault_detected` cell, as the CSV writes it.
fn fault_code(s: &Sample) -> String {
    s.fault_detected.map(|f| f.code()).unwrap_or_default()
}

/// Columns as a dict keyed by the CSV's column names, in their order: 1-D
/// float64 arrays, and a NumPy string array for `fault_detected`.
pub fn columns_to_dict(py: Python<'_>, cols: Columns) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for (name, c) in COLUMNS.iter().zip(cols.numeric) {
        d.set_item(*name, PyArray1::from_vec(py, c))?;
    }
    let faults = py
        .import("numpy")?
        .call_method1("asarray", (PyList::new(py, cols.faults)?, "U"))?;
    d.set_item(COLUMNS[NUMERIC_COLUMNS], faults)?;
    for (name, c) in COLUMNS[NUMERIC_COLUMNS + 1..].iter().zip(cols.channels) {
        d.set_item(*name, PyArray1::from_vec(py, c))?;
    }
    Ok(d)
}

/// A running simulation of a scenario, one control tick (`sample_period_s`,
/// 10 ms by default) at a time, in simulated time.
///
/// `run(seconds)` returns the per-tick log as a dict of NumPy arrays with the
/// CSV's columns (`COLUMNS`); `step(n)` advances without logging;
/// `snapshot()` is what a renderer draws. The fingertip can be steered from
/// outside with `set_target_mm` and `set_press_n`.
#[pyclass(module = "compliance_display", name = "Simulation")]
pub struct PySimulation {
    sim: Simulation,
    scenario: PyScenario,
    /// The tick whose row `run` returned last (it is not returned twice).
    logged_tick: Option<u64>,
}

impl PySimulation {
    /// The snapshot of the current state.
    pub(crate) fn snapshot_now(&mut self) -> compliance_sim::Snapshot {
        self.sim.snapshot()
    }

    /// A copy of the simulation in its current state.
    pub(crate) fn clone_sim(&self) -> Simulation {
        self.sim.clone()
    }
}

#[pymethods]
impl PySimulation {
    /// A simulation of `scenario` at rest in the standard posture, t = 0.
    #[new]
    fn new(scenario: PyRef<'_, PyScenario>) -> Self {
        Self {
            sim: Simulation::new(scenario.scenario.clone()),
            scenario: scenario.clone(),
            logged_tick: None,
        }
    }

    /// Advances `n` control ticks (no log; see `run`).
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) {
        if n > DETACH_ABOVE_TICKS {
            let sim = &mut self.sim;
            py.detach(|| (0..n).for_each(|_| sim.tick()));
        } else {
            for _ in 0..n {
                self.sim.tick();
            }
        }
    }

    /// Runs `seconds` of simulated time (rounded to whole ticks) with the GIL
    /// released, and returns the log: a dict of float64 arrays, one per CSV
    /// column (`t_s`, `x_mm`, ..., `k_realized_est_n_per_mm`), one row per
    /// state from the current one (unless an earlier `run` returned it) to the
    /// last. `Simulation(s).run(s.duration_s)` gives the rows of
    /// `compliance-display experiment`'s CSV, bit for bit.
    fn run<'py>(&mut self, py: Python<'py>, seconds: f64) -> PyResult<Bound<'py, PyDict>> {
        check_seconds("seconds", seconds, MAX_DURATION_S)?;
        let ticks = (seconds / self.sim.sample_period_s()).round() as u64;
        let include_now = self.logged_tick != Some(self.sim.ticks());
        let sim = &mut self.sim;
        let cols = py.detach(|| {
            let rows = ticks as usize + usize::from(include_now);
            let first = include_now.then(|| sim.sample());
            let rest = (0..ticks).map(|_| {
                sim.tick();
                sim.sample()
            });
            columns_of(first.into_iter().chain(rest), rows)
        });
        self.logged_tick = Some(self.sim.ticks());
        columns_to_dict(py, cols)
    }

    /// The current state's row of the log as a dict of floats (the CSV's columns).
    fn sample<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let sample = self.sim.sample();
        for (name, v) in COLUMNS.iter().zip(values(&sample)) {
            d.set_item(*name, v)?;
        }
        d.set_item(COLUMNS[NUMERIC_COLUMNS], fault_code(&sample))?;
        for (name, v) in COLUMNS[NUMERIC_COLUMNS + 1..]
            .iter()
            .zip(channel_values(&sample))
        {
            d.set_item(*name, v)?;
        }
        Ok(d)
    }

    /// Everything a frame shows, as a `Snapshot` (a read-only mapping; `dict(snap)`
    /// or `snap.to_dict()` for a plain dict). `render` draws it.
    fn snapshot(&mut self) -> PySnapshot {
        PySnapshot {
            inner: self.sim.snapshot(),
        }
    }

    /// Holds the fingertip's target at (x, y, z) mm in hand coordinates, in
    /// place of the scenario's motion (as the app's drag does).
    fn set_target_mm(&mut self, x: f64, y: f64, z: f64) -> PyResult<()> {
        for (name, v) in [("x", x), ("y", y), ("z", z)] {
            if !v.is_finite() || v.abs() > 1000.0 {
                return Err(bad_argument(
                    name,
                    format!("must be finite and within 1000 mm, got {v}"),
                ));
            }
        }
        self.sim.operator.external_target_m = Some([x * 1e-3, y * 1e-3, z * 1e-3].into());
        Ok(())
    }

    /// Gives the target back to the scenario's motion.
    fn release_target(&mut self) {
        self.sim.operator.external_target_m = None;
    }

    /// Presses with (fx, fy, fz) N from now on, in place of the scenario's
    /// ramped press force (the coupling spring, if any, still acts). Each
    /// component at most 100 N in magnitude.
    fn set_press_n(&mut self, fx: f64, fy: f64, fz: f64) -> PyResult<()> {
        for (name, v) in [("fx", fx), ("fy", fy), ("fz", fz)] {
            if !v.is_finite() || v.abs() > 100.0 {
                return Err(bad_argument(
                    name,
                    format!("must be finite and within 100 N, got {v}"),
                ));
            }
        }
        self.sim.operator.params.press_force_n = nalgebra::Vector3::zeros();
        self.sim.operator.extra_force_n = [fx, fy, fz].into();
        Ok(())
    }

    /// The displayed stiffness field at `points_mm` ((n, 3) array-like of
    /// hand positions, mm; one point may be given as (x, y, z)): an (n,) float64 array along `axis` (default: the
    /// scenario's displayed axis) in N/mm, or N m/rad for a rotational axis.
    #[pyo3(signature = (points_mm, axis = None))]
    fn stiffness_at<'py>(
        &self,
        py: Python<'py>,
        points_mm: &Bound<'py, PyAny>,
        axis: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        // Any array-like (a list of points, one point) as an (n, 3) float64 array.
        let np = py.import("numpy")?;
        let points = np.call_method1(
            "atleast_2d",
            (np.call_method1("asarray", (points_mm, "float64"))?,),
        )?;
        let points = points
            .cast::<PyArray2<f64>>()
            .map_err(|_| bad_argument("points_mm", "must be an (n, 3) array of numbers"))?;
        let points_mm: PyReadonlyArray2<'py, f64> = points.readonly();
        let axis = match axis {
            None => self.sim.scenario.displayed_axis,
            Some(a) => parse_axis(a)?,
        };
        let p = points_mm.as_array();
        if p.ncols() != 3 {
            return Err(bad_argument(
                "points_mm",
                format!("must have shape (n, 3), got {:?}", p.shape()),
            ));
        }
        let scale = if axis.is_translation() { 1e-3 } else { 1.0 };
        let field = self.sim.field();
        let out: Vec<f64> = p
            .rows()
            .into_iter()
            .map(|r| {
                field.axis_value_at(axis, &[r[0] * 1e-3, r[1] * 1e-3, r[2] * 1e-3].into()) * scale
            })
            .collect();
        Ok(PyArray1::from_vec(py, out))
    }

    /// Simulated time (s).
    #[getter]
    fn time_s(&self) -> f64 {
        self.sim.time_s()
    }

    /// Control ticks run so far.
    #[getter]
    fn ticks(&self) -> u64 {
        self.sim.ticks()
    }

    /// The control period T_s (s).
    #[getter]
    fn sample_period_s(&self) -> f64 {
        self.sim.sample_period_s()
    }

    /// The scenario it was made from (a copy).
    #[getter]
    fn scenario(&self) -> PyScenario {
        self.scenario.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation({:?}, t = {:.3} s)",
            self.sim.scenario.name,
            self.sim.time_s()
        )
    }
}

/// `x`, `y`, `z`, `phi`, `theta` or `psi`.
pub fn parse_axis(name: &str) -> PyResult<Axis> {
    Ok(match name {
        "x" => Axis::X,
        "y" => Axis::Y,
        "z" => Axis::Z,
        "phi" => Axis::Phi,
        "theta" => Axis::Theta,
        "psi" => Axis::Psi,
        _ => {
            return Err(bad_argument(
                "axis",
                format!("{name:?} is not one of x, y, z, phi, theta, psi"),
            ));
        }
    })
}

/// The state of a simulation at one instant, as plain data: what `render`
/// draws. A read-only mapping (`snap["force_est_n"]`, `dict(snap)`,
/// `snap.to_dict()`); vectors are NumPy arrays, positions in metres in the
/// world frame unless the key says otherwise.
#[pyclass(module = "compliance_display", name = "Snapshot")]
#[derive(Clone)]
pub struct PySnapshot {
    pub(crate) inner: compliance_sim::Snapshot,
}

/// The snapshot's keys, in order.
const SNAPSHOT_KEYS: [&str; 20] = [
    "time_s",
    "hand_pose",
    "world_from_platform",
    "base_joints_world_m",
    "platform_joints_world_m",
    "leg_displacement_m",
    "leg_standard_length_m",
    "stroke_range_m",
    "pressures_pa",
    "valve_v",
    "force_true_n",
    "force_est_n",
    "fingertip_world_m",
    "target_world_m",
    "stiffness_model",
    "stiffness_realized_true",
    "stiffness_realized_est",
    "field",
    "trail_world_m",
    "faults",
];

fn rows<'py, const N: usize>(
    py: Python<'py>,
    v: &[[f32; N]],
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let rows: Vec<Vec<f32>> = v.iter().map(|r| r.to_vec()).collect();
    if rows.is_empty() {
        return Ok(PyArray2::zeros(py, [0, N], false));
    }
    PyArray2::from_vec2(py, &rows)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

impl PySnapshot {
    fn item<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        let s = &self.inner;
        Ok(Some(match key {
            "time_s" => s.time_s.into_pyobject(py)?.into_any(),
            "hand_pose" => PyArray1::from_slice(py, &s.hand_pose).into_any(),
            "world_from_platform" => rows(py, &s.world_from_platform)?.into_any(),
            "base_joints_world_m" => rows(py, &s.base_joints_world_m)?.into_any(),
            "platform_joints_world_m" => rows(py, &s.platform_joints_world_m)?.into_any(),
            "leg_displacement_m" => PyArray1::from_slice(py, &s.leg_displacement_m).into_any(),
            "leg_standard_length_m" => {
                PyArray1::from_slice(py, &s.leg_standard_length_m).into_any()
            }
            "stroke_range_m" => PyArray1::from_slice(py, &s.stroke_range_m).into_any(),
            "pressures_pa" => rows(py, &s.pressures_pa)?.into_any(),
            "valve_v" => PyArray1::from_slice(py, &s.valve_v).into_any(),
            "force_true_n" => PyArray1::from_slice(py, &s.force_true_n).into_any(),
            "force_est_n" => PyArray1::from_slice(py, &s.force_est_n).into_any(),
            "fingertip_world_m" => PyArray1::from_slice(py, &s.fingertip_world_m).into_any(),
            "target_world_m" => match &s.target_world_m {
                Some(t) => PyArray1::from_slice(py, t).into_any(),
                None => py.None().into_bound(py),
            },
            "stiffness_model" => s.stiffness_model.into_pyobject(py)?.into_any(),
            "stiffness_realized_true" => s.stiffness_realized_true.into_pyobject(py)?.into_any(),
            "stiffness_realized_est" => s.stiffness_realized_est.into_pyobject(py)?.into_any(),
            "field" => {
                let f = &s.field;
                let d = PyDict::new(py);
                d.set_item("axis", f.axis.name())?;
                d.set_item("plane", f.plane.name())?;
                d.set_item("u_range_m", PyArray1::from_slice(py, &f.u_range_m))?;
                d.set_item("v_range_m", PyArray1::from_slice(py, &f.v_range_m))?;
                d.set_item("offset_m", f.offset_m)?;
                let values = PyArray1::from_slice(py, &f.values);
                d.set_item("values", values.reshape([f.nv, f.nu])?)?;
                d.set_item("min", f.min)?;
                d.set_item("max", f.max)?;
                d.into_any()
            }
            "trail_world_m" => rows(py, &s.trail_world_m)?.into_any(),
            "faults" => PyList::new(py, s.faults.iter().map(|f| f.to_string()))?.into_any(),
            _ => return Ok(None),
        }))
    }
}

#[pymethods]
impl PySnapshot {
    /// The keys, in order.
    fn keys(&self) -> Vec<&'static str> {
        SNAPSHOT_KEYS.to_vec()
    }

    /// A plain dict of every key.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for k in SNAPSHOT_KEYS {
            d.set_item(k, self.item(py, k)?)?;
        }
        Ok(d)
    }

    /// The values, in key order.
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        SNAPSHOT_KEYS
            .iter()
            .map(|k| {
                self.item(py, k)
                    .map(|v| v.unwrap_or_else(|| py.None().into_bound(py)))
            })
            .collect()
    }

    /// (key, value) pairs, in key order.
    fn items<'py>(&self, py: Python<'py>) -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>> {
        Ok(SNAPSHOT_KEYS
            .iter()
            .copied()
            .zip(self.values(py)?)
            .collect())
    }

    /// The value of `key`, or `default`.
    #[pyo3(signature = (key, default = None))]
    fn get<'py>(
        &self,
        py: Python<'py>,
        key: &str,
        default: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        Ok(self
            .item(py, key)?
            .or(default)
            .unwrap_or_else(|| py.None().into_bound(py)))
    }

    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        self.item(py, key)?
            .ok_or_else(|| pyo3::exceptions::PyKeyError::new_err(key.to_string()))
    }

    fn __contains__(&self, key: &str) -> bool {
        SNAPSHOT_KEYS.contains(&key)
    }

    fn __len__(&self) -> usize {
        SNAPSHOT_KEYS.len()
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        PyList::new(py, SNAPSHOT_KEYS)?
            .into_any()
            .try_iter()
            .map(|i| i.into_any())
    }

    fn __repr__(&self) -> String {
        format!("Snapshot(t = {:.3} s)", self.inner.time_s)
    }
}
