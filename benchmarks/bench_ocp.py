"""Solve times of the OCPs (issue 5): uniform grid at N = 200, 400, 800 and the phase NLP, on 1, 5 and 10 obstacles.

Targets (printed, never asserted): uniform N = 400 with 5 obstacles under 10 s, phase under 2 s.
Scenes: ``single_disc`` (1 obstacle) and two generated rows of obstacles (5 discs; 10
alternating discs and squares) between a start and a goal, each planned by mwr.plan.
Times: IPOPT solve (``solve``) and NLP construction (``build``, CasADi graph + nlpsol),
wall clock, on whatever the machine is doing at the time.

Run: ``python benchmarks/bench_ocp.py`` (add ``--quick`` for N = 200, 400 only).
"""

from __future__ import annotations

import sys
import time

import mwr
import ocp
from mwr.geometry import Disc, Polygon


def row_scene(n: int) -> mwr.Scene:
    obstacles = []
    for i in range(n):
        cx, cy = 2.6 * i, 0.8 if i % 2 == 0 else -0.8
        if n >= 10 and i % 2 == 1:
            obstacles.append(Polygon([(cx - 0.6, cy - 0.6), (cx + 0.6, cy - 0.6), (cx + 0.6, cy + 0.6), (cx - 0.6, cy + 0.6)]))
        else:
            obstacles.append(Disc((cx, cy), 0.7))
    return mwr.Scene(mwr.Robot(0.5, 0.6), obstacles, start=(-3.0, 0.0, 0.0), goal=(2.6 * (n - 1) + 3.0, 0.0, 0.0),
                     name=f"row of {n}")


def main() -> None:
    Ns = (200, 400) if "--quick" in sys.argv else (200, 400, 800)
    cases = [("single_disc (1)", mwr.scenes.load("single_disc")), ("row of 5", row_scene(5)),
             ("row of 10", row_scene(10))]
    print(f"{'scene':<18} {'method':<12} {'cost':>16} {'rel gap':>10} {'status':<28} {'solve':>8} {'build':>8}")
    for label, scene in cases:
        t0 = time.perf_counter()
        plan = mwr.plan(scene)
        tp = time.perf_counter() - t0
        print(f"{label:<18} {'graph':<12} {plan.cost:16.10g} {'':>10} {plan.status:<28} {tp:7.3f}s")
        for N in Ns:
            res = ocp.solve_uniform(scene, plan.path, N=N)
            print(f"{'':<18} {'uniform ' + str(N):<12} {res.cost:16.10g} {(res.cost - plan.cost) / plan.cost:10.2e} "
                  f"{res.status[:28]:<28} {res.solve_time:7.2f}s {res.build_time:7.2f}s", flush=True)
        ph = ocp.solve_phase(scene, plan.path)
        print(f"{'':<18} {'phase':<12} {ph.cost:16.10g} {(ph.cost - plan.cost) / plan.cost:10.2e} "
              f"{ph.status[:28]:<28} {ph.solve_time:7.3f}s {ph.build_time:7.2f}s", flush=True)
    print("targets: uniform N=400 with 5 obstacles < 10 s; phase < 2 s (solve + build shown separately)")


if __name__ == "__main__":
    main()
