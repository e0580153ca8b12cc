"""Plan costs on a fixed set of scenes, to compare two versions of the planner (and the time they take).

The set: every shipped scene, ``random_scene(seed, 1 + seed % 8)`` for seed 0..39 and
``random_scene(100 + k, 10)`` for k = 0, 1, 2 — 55 queries. Writes ``{name: cost}`` as JSON
and prints the total wall time; with ``--compare OLD.json`` also prints the largest cost
difference and every scene that differs by more than 1e-9.

Run on two checkouts (e.g. ``git worktree add /tmp/old <commit>``). A script imports the
``mwr`` next to it, so copy it to the old checkout's top level and run it there::

    cp benchmarks/plan_costs.py /tmp/old/ && python /tmp/old/plan_costs.py --out /tmp/old.json
    python benchmarks/plan_costs.py --out new.json --compare /tmp/old.json
"""

from __future__ import annotations

import argparse
import json
import time

import mwr
from mwr.scenes.generate import random_scene


def scenes():
    for name in mwr.scenes.names():
        yield name, mwr.scenes.load(name)
    for seed in range(40):
        n = 1 + seed % 8
        yield f"random_{seed}_{n}", random_scene(seed, n)
    for k in range(3):
        yield f"random_{100 + k}_10", random_scene(100 + k, 10)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="plan_costs.json", help="where to write {scene: cost}")
    ap.add_argument("--compare", default=None, help="a JSON file written by an earlier run")
    args = ap.parse_args()
    out = {}
    t = time.perf_counter()
    for name, sc in scenes():
        out[name] = mwr.plan(sc).cost
    wall = time.perf_counter() - t
    with open(args.out, "w") as f:
        json.dump(out, f, indent=0)
    print(f"{len(out)} plans in {wall:.1f} s (graph builds included); costs written to {args.out}")
    if args.compare:
        with open(args.compare) as f:
            old = json.load(f)
        common = sorted(set(old) & set(out))
        diffs = {k: out[k] - old[k] for k in common}
        worst = max((abs(d) for d in diffs.values()), default=0.0)
        print(f"against {args.compare}: {len(common)} scenes in common, largest |cost difference| {worst:.3g}")
        for k, d in diffs.items():
            if abs(d) > 1e-9:
                print(f"  {k}: {old[k]:.9f} -> {out[k]:.9f} ({d:+.3g})")


if __name__ == "__main__":
    main()
