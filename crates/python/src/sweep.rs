//! `sweep`: many scenarios run to their end on a pool of threads.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use compliance_sim::study::experiment;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::analyses::{metric_names, metric_pairs};
use crate::errors::bad_argument;
use crate::scenario::PyScenario;

/// What one scenario's run gave.
struct Row {
    name: String,
    metrics: Vec<(String, Option<f64>)>,
    problems: Vec<String>,
    wall_s: f64,
}

/// Runs each scenario to its end (as `experiment` does, without keeping its
/// samples) on `threads` threads (default: the machine's cores), with the
/// GIL released, and returns one row per scenario, in the given order: a
/// dict with `name`, the requested `metrics` (default: all of
/// `metric_names()`; None where undefined), `valid`, `problems` and `wall_s`.
/// Unknown metric names raise `ValueError` before anything runs.
///
/// For a sweep that outgrows one machine, see `python/examples/sweep_dask.py`.
#[pyfunction]
#[pyo3(signature = (scenarios, metrics = None, threads = None))]
pub fn sweep<'py>(
    py: Python<'py>,
    scenarios: Vec<PyRef<'py, PyScenario>>,
    metrics: Option<Vec<String>>,
    threads: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let known = metric_names();
    let wanted = metrics.unwrap_or_else(|| known.clone());
    for m in &wanted {
        if !known.contains(m) {
            return Err(bad_argument(
                "metrics",
                format!("unknown metric {m:?}; known: {}", known.join(", ")),
            ));
        }
    }
    let threads = match threads {
        Some(0) => return Err(bad_argument("threads", "must be at least 1")),
        Some(n) => n,
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
    };
    let jobs: Vec<compliance_sim::Scenario> =
        scenarios.iter().map(|s| s.scenario.clone()).collect();
    let rows = py.detach(|| run_pool(&jobs, threads));
    rows.into_iter()
        .map(|r| {
            let d = PyDict::new(py);
            d.set_item("name", &r.name)?;
            for m in &wanted {
                let v = r.metrics.iter().find(|(k, _)| k == m).and_then(|(_, v)| *v);
                d.set_item(m, v)?;
            }
            d.set_item("valid", r.problems.is_empty())?;
            d.set_item("problems", &r.problems)?;
            d.set_item("wall_s", r.wall_s)?;
            Ok(d)
        })
        .collect()
}

/// Runs `jobs` on `threads` scoped threads, each taking the next job.
fn run_pool(jobs: &[compliance_sim::Scenario], threads: usize) -> Vec<Row> {
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<Row>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..threads.min(jobs.len()) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(s) = jobs.get(i) else { break };
                    let started = std::time::Instant::now();
                    let run =
                        experiment::run_streaming(s, |_| Ok::<(), std::convert::Infallible>(()));
                    let Ok(run) = run;
                    let row = Row {
                        name: s.name.clone(),
                        metrics: metric_pairs(&run.metrics),
                        problems: run.problems.iter().map(|p| p.to_string()).collect(),
                        wall_s: started.elapsed().as_secs_f64(),
                    };
                    if let Ok(mut slot) = slots[i].lock() {
                        *slot = Some(row);
                    }
                }
            });
        }
    });
    slots
        .into_iter()
        .zip(jobs)
        .map(|(slot, s)| {
            slot.into_inner().ok().flatten().unwrap_or_else(|| Row {
                name: s.name.clone(),
                metrics: Vec::new(),
                problems: vec!["the worker thread running it failed".into()],
                wall_s: f64::NAN,
            })
        })
        .collect()
}
