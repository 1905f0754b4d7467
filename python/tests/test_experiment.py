"""`experiment` and `Simulation.run` from Python against the CLI's CSV."""

import csv
import math

import numpy as np
import pytest

import compliance_display as cd

from conftest import run_cli


def cell(v, d):
    """A value as the CSV writes it (NaN for a non-finite one)."""
    return f"{v:.{d}f}" if math.isfinite(v) else "NaN"


def test_fig7_columns_equal_the_cli_csv(cli, tmp_path):
    out = run_cli(cli, "experiment", "fig7", "--out", str(tmp_path))
    with open(tmp_path / "fig7.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert header == list(cd.COLUMNS)
    result = cd.experiment(cd.Scenario.load("fig7"))
    cols = result["columns"]
    assert list(cols) == list(cd.COLUMNS)
    assert len(body) == 10001 and all(len(cols[n]) == len(body) for n in cd.COLUMNS)
    numeric = [c for c in cd.COLUMNS if c != "fault_detected"]
    assert len(numeric) == len(cd.COLUMN_DECIMALS) == len(cd.COLUMNS) - 1
    for name, d in zip(numeric, cd.COLUMN_DECIMALS):
        j = cd.COLUMNS.index(name)
        text = [r[j] for r in body]
        mine = [cell(v, d) for v in cols[name]]
        bad = [i for i, (a, b) in enumerate(zip(text, mine)) if a != b]
        assert not bad, f"{name}: row {bad[0]}: CSV {text[bad[0]]} Python {mine[bad[0]]} ({len(bad)} rows differ)"
    # One column is text: the detected fault's code, empty when healthy; the
    # per-leg pressures and valve commands follow it.
    f = cd.COLUMNS.index("fault_detected")
    assert f == 22 and cd.COLUMNS[f + 1] == "p1_abs_kpa_1" and cd.COLUMNS[-1] == "u_v_6"
    assert [r[f] for r in body] == list(cols["fault_detected"])
    # At rest in the standard posture the chambers read about p_0 = 200 kPa.
    assert abs(cols["p1_abs_kpa_1"][0] - 200.0) < 1.0
    # The same run stepped through Simulation.run gives the same f64 bits.
    sim = cd.Simulation(cd.Scenario.load("fig7"))
    first = sim.run(40.0)
    rest = sim.run(60.0)
    for name in cd.COLUMNS:
        joined = np.concatenate([first[name], rest[name]])
        assert np.array_equal(joined, cols[name], equal_nan=name != "fault_detected"), name
    # The metrics are the ones the CLI prints.
    m = result["metrics"]
    assert f"{100 * m['stiffness_rms_rel_error']:.2f} % (true force)" in out
    assert f"{100 * m['stiffness_est_rms_rel_error']:.2f} % (estimated force)" in out
    assert f"{m['force_rms_error_n']:.4f} N (|f_est - f_true|)" in out
    assert f"perceivable levels  {result['perceivable_levels']} " in out
    assert result["valid"] and result["problems"] == []


def test_invalid_run_raises_with_its_problems():
    # 60 N against 0.1 N/mm along y: far beyond the stroke, the platform sits
    # on its end stops and the run monitor says so.
    s = cd.Scenario.load("fig7").replace(duration_s=10.0, operator_press_force_n=[0.0, 60.0, -2.0])
    try:
        cd.experiment(s)
    except cd.InvalidRunError as e:
        assert e.problems and "not valid" in str(e)
        assert e.result["valid"] is False
        assert all(v is None or math.isfinite(v) for v in e.result["metrics"].values())
    else:
        raise AssertionError("an unstable run was reported valid")


def test_step_run_and_steering():
    s = cd.Scenario.load("free")
    sim = cd.Simulation(s)
    sim.step(10)
    assert sim.ticks == 10 and abs(sim.time_s - 10 * sim.sample_period_s) < 1e-12
    log = sim.run(0.5)
    assert len(log["t_s"]) == 51 and log["t_s"][0] == sim.sample_period_s * 10
    again = sim.run(0.1)
    assert len(again["t_s"]) == 10, "the boundary row is not returned twice"
    sim.set_press_n(0.0, 0.0, -3.0)
    sim.set_target_mm(0.0, 0.0, 0.0)
    log = sim.run(3.0)
    # The fingertip's force on the platform, as it presses: -3 N along z.
    assert abs(log["fz_true_n"][-1] + 3.0) < 0.5, log["fz_true_n"][-1]
    snap = sim.snapshot()
    assert snap["time_s"] == sim.time_s and snap["force_true_n"].shape == (3,)
    assert dict(snap).keys() == snap.to_dict().keys()
    assert snap["field"]["values"].ndim == 2


def test_stiffness_at_is_the_field():
    sim = cd.Simulation(cd.Scenario.load("fig7"))
    pts = np.array([[0.0, 0.0, 0.0], [0.0, 30.0, 0.0], [5.0, 0.0, 0.0]])
    k = sim.stiffness_at(pts)
    assert k.shape == (3,)
    # fig7 is Eq. (6): a bump over a base; the peak at the centre, the base far out.
    assert k[0] > k[2] > k[1] > 0
    assert sim.stiffness_at([0.0, 0.0, 0.0])[0] == k[0], "one point as a list"
    assert sim.stiffness_at(pts, axis="x")[0] == pytest.approx(0.1), "fig7's K_x is 0.1 N/mm"
    with pytest.raises(ValueError, match="points_mm"):
        sim.stiffness_at(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="axis"):
        sim.stiffness_at(pts, axis="w")
    log = sim.run(1.0)
    here = np.array([[log["x_mm"][-1], log["y_mm"][-1], log["z_mm"][-1]]])
    assert abs(sim.stiffness_at(here)[0] - log["k_model_n_per_mm"][-1]) < 1e-9


def test_identify_and_stability_match_the_cli(cli):
    s = cd.Scenario.load("fig7-mismatch")
    fit = cd.identify(s)
    out = run_cli(cli, "identify", "--scenario", "fig7-mismatch")
    assert f"mass m [kg]" in out and f"{fit['fitted']['mass_kg']:>12.4f}" in out
    assert f"force-fit residual RMS: {fit['force_fit_rms_n']:.4f} N" in out
    assert fit["non_physical"] is None
    st = cd.stability(cd.Scenario.load("fig7"), periods_s=[0.01], observer_s=[0.02, 0.05], steps=20)
    assert st["map"]["k_min_n_per_mm"].shape == (2,)
    assert st["agrees"] and len(st["checks"]) == 2


def test_reference_feedforward_is_a_scenario_key_and_cuts_the_lag():
    # control.reference_velocity_filter_ms: 0 (the paper's Eq. 5) by default;
    # 100 ms took fig7's realised-stiffness error from 1.77 to 0.56 % over
    # the whole run (CLI and Rust tests); over these 45 s it must at least halve.
    paper = cd.Scenario.load("fig7").replace(duration_s=45.0)
    assert paper.control_reference_velocity_filter_ms == 0.0
    ff = paper.replace(control_reference_velocity_filter_ms=100.0)
    a = cd.experiment(paper)["metrics"]["stiffness_rms_rel_error"]
    b = cd.experiment(ff)["metrics"]["stiffness_rms_rel_error"]
    assert b < 0.5 * a and b < 0.008, (a, b)
    with pytest.raises(ValueError, match="reference_velocity_filter_ms"):
        paper.replace(control_reference_velocity_filter_ms=-1.0)
