"""`sweep`, threads and the Dask example."""

import pathlib
import sys
import threading

import numpy as np
import pytest

import compliance_display as cd
from conftest import require

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def short(name, **kw):
    return cd.Scenario.load(name).replace(duration_s=8.0, **kw)


def test_sweep_rows_equal_experiment_metrics():
    scenarios = [short("fig7"), short("fig8"), short("fig7", control_observer_time_constant_ms=50.0)]
    rows = cd.sweep(scenarios, ["stiffness_rms_rel_error", "force_rms_error_n"], threads=2)
    assert [r["name"] for r in rows] == ["fig7", "fig8", "fig7"]
    for s, r in zip(scenarios, rows):
        m = cd.experiment(s)["metrics"]
        assert r["stiffness_rms_rel_error"] == m["stiffness_rms_rel_error"]
        assert r["force_rms_error_n"] == m["force_rms_error_n"]
        assert r["valid"] is True
    assert rows[0]["stiffness_rms_rel_error"] != rows[2]["stiffness_rms_rel_error"]
    one = cd.sweep(scenarios, threads=1)
    assert [r["stiffness_rms_rel_error"] for r in one] == [r["stiffness_rms_rel_error"] for r in rows]
    assert set(cd.metric_names()) <= set(one[0])
    with pytest.raises(ValueError, match="unknown metric"):
        cd.sweep(scenarios, ["no_such_metric"])


def test_python_threads_run_simulations_side_by_side():
    # `run` releases the GIL: two threads give the results one thread gives.
    results = {}

    def work(i):
        results[i] = cd.Simulation(short("fig7")).run(3.0)["z_mm"]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    alone = cd.Simulation(short("fig7")).run(3.0)["z_mm"]
    assert np.array_equal(results[0], alone) and np.array_equal(results[1], alone)


def test_dask_example_on_a_local_cluster():
    import importlib.util

    require(importlib.util.find_spec("dask") is not None
            and importlib.util.find_spec("dask.distributed") is not None, "dask.distributed")
    # The workers import the example module by name (its functions travel by
    # reference): they inherit this sys.path.
    sys.path.insert(0, str(EXAMPLES))
    try:
        import sweep_dask

        table = sweep_dask.main(["--tq-ms", "10", "50", "--k-n-per-mm", "0.5", "1.0",
                                 "--duration-s", "8", "--workers", "2", "--timeout-s", "120"])
    finally:
        sys.path.remove(str(EXAMPLES))
    assert [key for key, _ in table] == [(10.0, 0.5), (10.0, 1.0), (50.0, 0.5), (50.0, 1.0)]
    local = cd.sweep([s for _, s in sweep_dask.points(cd.Scenario.load("fig7"), [10, 50], [0.5, 1.0], 8.0)],
                     sweep_dask.METRICS)
    for (_, row), mine in zip(table, local):
        assert row["stiffness_rms_rel_error"] == mine["stiffness_rms_rel_error"]


def test_fig7_example_writes_its_figure(tmp_path):
    sys.path.insert(0, str(EXAMPLES))
    try:
        import fig7
    finally:
        sys.path.remove(str(EXAMPLES))
    out = tmp_path / "fig7.png"
    result = fig7.main(["--out", str(out)])
    assert out.stat().st_size > 20_000 and result["valid"]
