"""`render` gives the pixels of the CLI's `render`."""

import numpy as np
import pytest
from PIL import Image

import compliance_display as cd

from conftest import gpu_or_skip, run_cli


def frame(source, **kw):
    try:
        return cd.render(source, **kw)
    except RuntimeError as e:
        gpu_or_skip(e)


@pytest.mark.parametrize("scenario,time_s,view,extra", [
    ("fig7", 2.0, "iso", []),
    ("fig8", 1.5, "top", ["--no-map"]),
])
def test_render_equals_the_cli_render(cli, tmp_path, scenario, time_s, view, extra):
    png = tmp_path / "cli.png"
    run_cli(cli, "render", "--scenario", scenario, "--time", str(time_s), "--size", "320x180",
            "--view", view, "--out", str(png), *extra)
    expected = np.asarray(Image.open(png).convert("RGBA"))
    sim = cd.Simulation(cd.Scenario.load(scenario))
    sim.step(round(time_s / sim.sample_period_s))
    got = frame(sim, size=(320, 180), view=view, map=not extra)
    assert got.shape == (180, 320, 4) and got.dtype == np.uint8
    assert np.array_equal(got, expected), f"{np.count_nonzero((got != expected).any(axis=2))} pixels differ"
    # A snapshot renders the same frame as its simulation.
    again = frame(sim.snapshot(), size=(320, 180), view=view, map=not extra)
    assert np.array_equal(again, got)
    assert len(np.unique(got.reshape(-1, 4), axis=0)) > 50, "a blank frame"


def test_render_bad_arguments():
    sim = cd.Simulation(cd.Scenario.load("fig7"))
    with pytest.raises(ValueError, match="view"):
        cd.render(sim, view="sideways")
    with pytest.raises(ValueError, match="size"):
        cd.render(sim, size=(0, 10))
    with pytest.raises(TypeError):
        cd.render("fig7")
