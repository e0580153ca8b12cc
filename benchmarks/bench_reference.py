"""Exact planner against the brute-force reference planner as the resolution doubles.

Prints, per scene, the exact graph cost and the reference cost at each resolution with its
time. The reference is an upper bound of the optimum (all its edges are feasible paths), so
it must approach the exact cost from above when the exact planner is right; a reference
value below the exact one shows a missing edge family. Run:
``python benchmarks/bench_reference.py [--resolutions 1 2 4] [--scenes ...]``.
"""

from __future__ import annotations

import argparse
import time

import mwr


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolutions", type=int, nargs="+", default=[1, 2, 4])
    ap.add_argument("--scenes", nargs="+",
                    default=["single_disc", "two_discs", "fig3_bitangents", "narrow_passage", "fig4_equal_angle",
                             "polygons"])
    args = ap.parse_args()
    for name in args.scenes:
        scene = mwr.scenes.load(name)
        t = time.perf_counter()
        exact = mwr.plan(scene)
        row = [f"{name:18s} exact {exact.cost:.6f} ({time.perf_counter() - t:.2f}s)"]
        for res in args.resolutions:
            t = time.perf_counter()
            ref = mwr.plan_reference(scene, resolution=res)
            flag = "  <-- below exact" if ref.cost < exact.cost - 1e-9 else ""
            row.append(f"ref{res} {ref.cost:.6f} ({time.perf_counter() - t:.1f}s){flag}")
        print("  ".join(row), flush=True)


if __name__ == "__main__":
    main()
