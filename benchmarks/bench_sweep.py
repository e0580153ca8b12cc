"""Sweep throughput: the same sweep in one process (``workers=0``) and on a local Dask cluster, as a ratio.

The sweep: random scenes with 1–4 obstacles and r/b = 1.2, 2 (``mwr.scenes.generate``), each
with its own query and random ones, planned with the chain search at 1 sample per b and 8
headings (at most 60 expansions), as in ``notebooks/05_experiments.ipynb``. Prints the
queries per second of both runs — the cluster's without and with its start-up (worker
processes spawned and mwr imported in each) — their ratio, and whether the two tables agree
row by row (every column but timings and the worker). Throughput on a shared machine
depends on its load, printed too; so the planner's CPU time per query is printed as well,
and the ratio it implies for workers with a free core each (an estimate, labelled so).

Run: ``python benchmarks/bench_sweep.py [--queries 160] [--rounds 2] [--workers N] [--scheduler ADDRESS]``
(needs ``pip install -e ".[sweep]"``; default workers: one per core).
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np


def spec_for(queries: int) -> dict:
    grid = {"n_obstacles": [1, 2, 3, 4], "r": [0.6, 1.0]}
    per_seed = 8
    seeds = max(1, round(queries / (5 * per_seed)))
    per_scene = math.ceil(queries / (seeds * per_seed))
    return {"name": "bench", "scenes": [{"random": {"seed": list(range(200, 200 + seeds)), **grid}}],
            "queries": ["own", {"random": per_scene - 1, "seed": 3}],
            "options": {"resolution": [1, 8], "max_expansions": 60}}


def same_rows(a, b) -> bool:
    from mwr.sweep import is_volatile

    cols = [c for c in a.columns if not is_volatile(c)]
    if list(a["key"]) != list(b["key"]):
        return False
    for c in cols:
        x, y = a[c], b[c]
        if list(x.isna()) != list(y.isna()):
            return False
        if x.dtype == np.float64:
            u, v = x.to_numpy(float), y.to_numpy(float)
            with np.errstate(invalid="ignore"):
                if not np.all(np.isnan(u) | (u == v) | (np.abs(u - v) <= 1e-12 * np.maximum(1, np.abs(u)))):
                    return False
        elif list(x[x.notna()]) != list(y[y.notna()]):
            return False
    return True


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--queries", type=int, default=160, help="at least this many queries (default 160)")
    ap.add_argument("--workers", type=int, default=None, help="local cluster workers (default: one per core)")
    ap.add_argument("--scheduler", help="a running Dask scheduler instead of a local cluster")
    ap.add_argument("--rounds", type=int, default=2,
                    help="in-process and cluster runs alternate this many times (default 2: load drifts)")
    args = ap.parse_args()
    from dask.distributed import Client

    from mwr.sweep import local_cluster, sweep

    spec = spec_for(args.queries)
    load = lambda: ", ".join(f"{v:.1f}" for v in os.getloadavg())       # noqa: E731
    print(f"machine: {os.cpu_count()} cores, load average {load()}")
    t0 = time.perf_counter()
    if args.scheduler:
        client, cluster = Client(args.scheduler), None
        where = f"scheduler {args.scheduler}"
    else:
        cluster = local_cluster(args.workers)
        client = Client(cluster)
        where = f"LocalCluster of {len(cluster.workers)} worker processes"
    client.run(lambda: __import__("mwr.sweep"))              # the workers' imports, part of the start-up
    t_start = time.perf_counter() - t0
    print(f"{where}: start-up {t_start:.1f} s (spawn, import mwr)")
    t_alone = t_run = cpu_alone = cpu_run = 0.0
    agree = True
    workers = len(client.scheduler_info()["workers"])
    try:
        for k in range(args.rounds):
            t0 = time.perf_counter()
            alone = sweep(spec, workers=0, progress=False)
            dt = time.perf_counter() - t0
            t_alone += dt
            cpu_alone += alone["time_plan_cpu"].sum()
            n = len(alone)
            print(f"round {k + 1} in-process: {n} queries in {dt:6.1f} s  {n / dt:6.2f} queries/s  "
                  f"(planner wall {alone['time_plan'].sum():.1f} s, CPU {alone['time_plan_cpu'].sum():.1f} s)")
            t0 = time.perf_counter()
            spread = sweep(spec, client=client, progress=False)
            dt = time.perf_counter() - t0
            t_run += dt
            cpu_run += spread["time_plan_cpu"].sum()
            print(f"round {k + 1} cluster:    {n} queries in {dt:6.1f} s  {n / dt:6.2f} queries/s  "
                  f"(planner wall {spread['time_plan'].sum():.1f} s, CPU {spread['time_plan_cpu'].sum():.1f} s)"
                  f"; load {load()}")
            agree = agree and same_rows(alone, spread)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    n_all = n * args.rounds
    print(f"in-process {n_all / t_alone:.2f} queries/s, cluster {n_all / t_run:.2f} queries/s "
          f"({n_all / (t_run + t_start):.2f} with its start-up)")
    print(f"throughput ratio cluster / in-process: {t_alone / t_run:.2f} ({t_alone / (t_run + t_start):.2f} with "
          f"start-up)")
    print(f"tables agree row by row (costs to 1e-12): {'yes' if agree else 'NO'}")
    # where the machine is shared, the measured ratio is bounded by the CPU share this session gets (Linux
    # autogroup gives a share per session, however many processes it runs); the planner's CPU time is not
    print(f"planner CPU per query: in-process {1e3 * cpu_alone / n_all:.1f} ms, on a worker {1e3 * cpu_run / n_all:.1f} ms; "
          f"with a free core per worker the ratio would be about {workers * cpu_alone / cpu_run:.2f} "
          f"(an estimate from CPU times, not a measurement)")


if __name__ == "__main__":
    main()
