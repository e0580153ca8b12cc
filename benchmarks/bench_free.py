"""Free-space optimum: our Reeds–Shepp at radius b against OMPL's ReedsSheppStateSpace, same process.

Prints single-query latency (one pair per call, plain tuples) and batch throughput over
10^5 pairs (our vectorised numpy form against a Python loop over OMPL's ``distance``),
and the ratios. Run: ``python benchmarks/bench_free.py [--pairs N] [--repeat R]``
(needs ``pip install -e ".[bench]"``). Timings are medians of R repeats.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

import numpy as np

import mwr


def timed(fn, repeat: int) -> float:
    runs = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - t)
    return statistics.median(runs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=100_000)
    ap.add_argument("--single", type=int, default=5_000, help="pairs for the single-query latency")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--b", type=float, default=0.5)
    args = ap.parse_args()
    from ompl import base as ob

    rng = np.random.default_rng(0)
    n, b = args.pairs, args.b
    q0 = np.column_stack([rng.uniform(-10 * b, 10 * b, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    q1 = np.column_stack([rng.uniform(-10 * b, 10 * b, (n, 2)), rng.uniform(-math.pi, math.pi, n)])

    space = ob.ReedsSheppStateSpace(b)
    s0, s1 = space.allocState(), space.allocState()

    def ompl_loop(a0, a1):
        out = np.empty(len(a0))
        for i in range(len(a0)):
            s0.setX(a0[i, 0]); s0.setY(a0[i, 1]); s0.setYaw(a0[i, 2])       # noqa: E702
            s1.setX(a1[i, 0]); s1.setY(a1[i, 1]); s1.setYaw(a1[i, 2])       # noqa: E702
            out[i] = space.distance(s0, s1)
        return out

    ours = mwr.free_distance(q0, q1, b)
    theirs = ompl_loop(q0, q1)
    agree = float(np.max(np.abs(ours - theirs) / (1 + theirs)))

    t_ours = timed(lambda: mwr.free_distance(q0, q1, b), args.repeat)
    t_ompl = timed(lambda: ompl_loop(q0, q1), args.repeat)

    m = args.single
    pairs = [(tuple(map(float, a)), tuple(map(float, c))) for a, c in zip(q0[:m], q1[:m])]
    t_single = timed(lambda: [mwr.free_distance(a, c, b) for a, c in pairs], args.repeat) / m
    t_single_ompl = timed(lambda: ompl_loop(q0[:m], q1[:m]), args.repeat) / m

    print(f"free-space distance, b = {b}, {n} random pairs within 20b, median of {args.repeat}")
    print(f"  agreement with OMPL: max |ours - OMPL|/(1 + d) = {agree:.2e}")
    print(f"  batch   ours (numpy, vectorised)  {n / t_ours:12,.0f} pairs/s   ({t_ours * 1e3:8.1f} ms)")
    print(f"  batch   OMPL (Python loop)        {n / t_ompl:12,.0f} pairs/s   ({t_ompl * 1e3:8.1f} ms)")
    print(f"  batch throughput ratio ours/OMPL  {t_ompl / t_ours:6.2f}   (target >= 1)")
    print(f"  single  ours                      {t_single * 1e6:8.2f} us/query   (target < 50 us)")
    print(f"  single  OMPL (Python call)        {t_single_ompl * 1e6:8.2f} us/query")
    print(f"  single latency ratio ours/OMPL    {t_single / t_single_ompl:6.2f}")
    os._exit(0)        # the OMPL bindings print a leak report at interpreter exit (ORACLES.md)


if __name__ == "__main__":
    main()
