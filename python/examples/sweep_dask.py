"""A T_q x K sweep on a Dask cluster: the path when a sweep outgrows one machine.

Each point is fig7 (or --scenario) with the observer time constant T_q and the
base stiffness K_z of the field set, run to its end on a Dask worker; the
table printed has one row per point. Without --scheduler a LocalCluster is
started on this machine; with --scheduler tcp://HOST:8786 the points go to
that cluster (each worker needs `pip install ./crates/python`).

    python python/examples/sweep_dask.py --tq-ms 10 20 50 --k-n-per-mm 0.3 0.5 1.0
"""

import argparse
import itertools

import compliance_display as cd

METRICS = ["stiffness_rms_rel_error", "stiffness_est_rms_rel_error", "force_rms_error_n"]


def run_point(scenario):
    """One point on a worker: the sweep row of one scenario (one thread: the
    worker's own threads are the pool)."""
    return cd.sweep([scenario], METRICS, threads=1)[0]


def points(base, tq_ms, k_n_per_mm, duration_s=None):
    """The grid's scenarios, T_q outer, K inner."""
    out = []
    for tq, k in itertools.product(tq_ms, k_n_per_mm):
        changes = dict(control_observer_time_constant_ms=tq, stiffness_z_n_per_mm=k,
                       name=f"{base.name}-tq{tq:g}-k{k:g}")
        if duration_s is not None:
            changes["duration_s"] = duration_s
        out.append(((tq, k), base.replace(**changes)))
    return out


def run(client, base, tq_ms, k_n_per_mm, duration_s=None, timeout_s=None):
    """Runs the grid on `client`'s cluster; returns [((tq, k), row), ...].
    Raises TimeoutError when it has not finished after `timeout_s`."""
    from dask.distributed import wait

    grid = points(base, tq_ms, k_n_per_mm, duration_s)
    futures = client.map(run_point, [s for _, s in grid], pure=False)
    wait(futures, timeout=timeout_s)
    rows = client.gather(futures)
    return [(key, row) for (key, _), row in zip(grid, rows)]


def fmt(v, scale=1.0, d=2):
    return "-" if v is None else f"{v * scale:.{d}f}"


def main(argv=None):
    from dask.distributed import Client, LocalCluster

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", default="fig7")
    p.add_argument("--tq-ms", type=float, nargs="+", default=[10.0, 20.0, 50.0])
    p.add_argument("--k-n-per-mm", type=float, nargs="+", default=[0.3, 0.5, 1.0])
    p.add_argument("--duration-s", type=float, default=None, help="shorter runs (default: the scenario's)")
    p.add_argument("--scheduler", default=None, help="address of a running Dask scheduler")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster workers (one thread each)")
    p.add_argument("--timeout-s", type=float, default=None, help="give up after this long")
    a = p.parse_args(argv)
    base = cd.Scenario.load(a.scenario)
    if a.scheduler:
        client = Client(a.scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        table = run(client, base, a.tq_ms, a.k_n_per_mm, a.duration_s, a.timeout_s)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print(f"{'T_q [ms]':>9} {'K_z [N/mm]':>11} {'K err true':>11} {'K err est':>10} {'|f| RMS [N]':>12}  valid")
    for (tq, k), row in table:
        print(f"{tq:>9g} {k:>11g} {fmt(row['stiffness_rms_rel_error'], 100):>10}% "
              f"{fmt(row['stiffness_est_rms_rel_error'], 100):>9}% "
              f"{fmt(row['force_rms_error_n'], 1, 4):>12}  {row['valid']}")
    return table


if __name__ == "__main__":
    main()
