"""Speed of the bindings against the CLI (printed medians, not a test).

- `Simulation.run(100 s)` of fig7 against the CLI's `experiment fig7`
  simulation time (the "simulated 100.0 s in X s wall" it prints, which
  excludes writing the figure): target within 10 %.
- `step()` call overhead: the median time of one `sim.step()` call minus the
  time per tick inside one `sim.step(N)` call: target <= 5 us.

    python python/bench/run_speed.py [--repeats 5]
"""

import argparse
import pathlib
import re
import statistics
import subprocess
import tempfile
import time

import compliance_display as cd

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli_wall_s(binary):
    with tempfile.TemporaryDirectory() as out:
        p = subprocess.run([str(binary), "experiment", "fig7", "--out", out],
                           capture_output=True, text=True, check=True)
    return float(re.search(r"simulated\s+[\d.]+ s in ([\d.]+) s wall", p.stdout).group(1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cli", default=str(ROOT / "target" / "release" / "compliance-display"))
    a = ap.parse_args()
    s = cd.Scenario.load("fig7")
    cli, py = [], []
    for _ in range(a.repeats):
        # Interleaved, so load from other processes hits both alike.
        cli.append(cli_wall_s(a.cli))
        sim = cd.Simulation(s)
        t0 = time.perf_counter()
        sim.run(100.0)
        py.append(time.perf_counter() - t0)
    c, p = statistics.median(cli), statistics.median(py)
    print(f"fig7 100 s: CLI experiment {c:.3f} s, Python run(100) {p:.3f} s "
          f"(median of {a.repeats}), ratio {p / c:.3f} (target <= 1.10)")

    sim = cd.Simulation(cd.Scenario.load("free"))
    n = 2000
    per_tick, per_call = [], []
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        sim.step(n)
        per_tick.append((time.perf_counter() - t0) / n)
        t0 = time.perf_counter()
        for _ in range(n):
            sim.step()
        per_call.append((time.perf_counter() - t0) / n)
    tick, call = statistics.median(per_tick), statistics.median(per_call)
    print(f"step(): {call * 1e6:.2f} us per call, {tick * 1e6:.2f} us per tick inside step({n}): "
          f"overhead {(call - tick) * 1e6:.2f} us (median of {a.repeats}, target <= 5 us)")


if __name__ == "__main__":
    main()
