"""`sweep` on 2 threads against 1 thread (printed medians, not a test).

Eight variants of fig7 (200 s each by default, long enough that the
thread pool's start-up is noise; T_q from 10 to 80 ms); target: 2 threads at
least 1.7x faster than 1 on a 2-core machine. Also two Python threads each
running `Simulation.run` (the GIL is released) against one after the other.

    python python/bench/sweep_threads.py [--repeats 5] [--duration-s 200]
"""

import argparse
import os
import statistics
import threading
import time

import compliance_display as cd


def timed(f):
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def cpu_per_wall(f):
    """CPU seconds this process used per wall second while running f: about
    2 when two threads really ran side by side, about 1 when the machine (its
    load, or a CPU quota) gave this process one core's worth."""
    c0, t0 = time.process_time(), time.perf_counter()
    f()
    return (time.process_time() - c0) / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--duration-s", type=float, default=200.0)
    a = ap.parse_args()
    base = cd.Scenario.load("fig7").replace(duration_s=a.duration_s)
    scenarios = [base.replace(control_observer_time_constant_ms=tq) for tq in range(10, 90, 10)]
    one, two = [], []
    for _ in range(a.repeats):
        one.append(timed(lambda: cd.sweep(scenarios, threads=1)))
        two.append(timed(lambda: cd.sweep(scenarios, threads=2)))
    m1, m2 = statistics.median(one), statistics.median(two)
    print(f"sweep of {len(scenarios)} x {a.duration_s:g} s: 1 thread {m1:.3f} s, 2 threads {m2:.3f} s, "
          f"speed-up {m1 / m2:.2f}x (median of {a.repeats}; target >= 1.7x)")
    print(f"  CPU s per wall s: 1 thread {cpu_per_wall(lambda: cd.sweep(scenarios, threads=1)):.2f}, "
          f"2 threads {cpu_per_wall(lambda: cd.sweep(scenarios, threads=2)):.2f}; "
          f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())} on {os.cpu_count()} cores")

    def pair_threads():
        ts = [threading.Thread(target=lambda: cd.Simulation(base).run(a.duration_s)) for _ in range(2)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    seq = statistics.median(timed(lambda: [cd.Simulation(base).run(a.duration_s) for _ in range(2)])
                            for _ in range(a.repeats))
    par = statistics.median(timed(pair_threads) for _ in range(a.repeats))
    print(f"two Simulation.run({a.duration_s:g} s): one after the other {seq:.3f} s, two Python threads {par:.3f} s, "
          f"speed-up {seq / par:.2f}x")


if __name__ == "__main__":
    main()
