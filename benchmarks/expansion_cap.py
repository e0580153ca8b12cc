"""The chain search's expansion cap: cost, expansions, exhaustiveness and time of mwr.plan at several caps.

Scenes are adversarial seeds (``mwr.scenes.adversarial.adversarial_scene``) or shipped scene
names. For each scene and cap one line: the plan's cost, the expansions of the last chain
search, whether it was exhaustive below its bound, and the wall time of the first plan.
Run: ``python benchmarks/expansion_cap.py [--caps 200 1000 none] [scene ...]`` (default caps
200 and 1000; default scenes: adversarial 25 and 36, shipped slalom — the cases behind the
default of 1000; slalom is not exhaustive at either cap, so ``none`` runs long there).
"""

from __future__ import annotations

import argparse
import time

import mwr
from mwr.scenes.adversarial import adversarial_scene


def _scene(name: str):
    return adversarial_scene(int(name)) if name.isdigit() else mwr.scenes.load(name)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="*", default=["25", "36", "slalom"])
    ap.add_argument("--caps", nargs="+", default=["200", "1000"])
    args = ap.parse_args()
    caps = [None if c.lower() == "none" else int(c) for c in args.caps]
    print(f"{'scene':>10} {'cap':>6} {'cost':>14} {'expanded':>9} {'exhaustive':>10} {'time':>8}")
    for name in args.scenes:
        sc = _scene(name)
        for cap in caps:
            t = time.perf_counter()
            p = mwr.plan(sc, cache=False, max_expansions=cap)
            dt = time.perf_counter() - t
            c = p.certificate
            print(f"{name:>10} {str(cap):>6} {p.cost:14.9f} {c.expanded:9d} {str(c.exhaustive):>10} {dt:7.1f}s",
                  flush=True)


if __name__ == "__main__":
    main()
