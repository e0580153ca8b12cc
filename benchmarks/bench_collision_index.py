"""Broad phase of the collision check: the indexed check against the all-obstacles loop, same process.

N segments of the planner's kinds — straights from near one obstacle to near another (to a
neighbour or across the scene, like the bitangents), swings up to a half turn and
rotations in place next to obstacles — against ``random_scene(0, n)`` for each n. For the
deciding check (``exact_min=False, contact=False``, the planner's) and the exact minimum
with first contacts, prints the time and the peak of traced memory (``tracemalloc``, numpy's
allocations included) of both, and their ratios; the results must agree (``free`` always,
and every field in the exact mode). The all-obstacles loop is the same driver with the
broad phase off (``mwr.collision.solve.INDEX_MIN_OBSTACLES``).

Then ``mwr.planner.build_graph(random_scene(0, 100))`` in a fresh process per variant: its
``timings["collision"]``, the build time and the peak RSS.

Run: ``python benchmarks/bench_collision_index.py [--segments N] [--sizes 10,100,300,1000]
[--no-build]``. Timings are medians of ``--repeat`` runs; on a shared machine compare the
ratios, not the seconds.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import statistics
import subprocess
import sys
import time
import tracemalloc

import numpy as np

from mwr.collision import batch_clearance, solve
from mwr.scenes.generate import random_scene

ALL = 1 << 60


def planner_like_segments(scene, n: int, seed: int = 0):
    """(starts, kinds, amounts): 45 % straights between the grown boundaries of two obstacles (one of the 8 nearest
    or any), 45 % swings of up to π and 10 % rotations, all starting on a grown obstacle's bounding circle."""
    rng = np.random.default_rng(seed)
    obs = scene.obstacles
    box = np.array([o.bounding_box() for o in obs])
    c = 0.5 * (box[:, :2] + box[:, 2:])
    rad = 0.5 * np.hypot(box[:, 2] - box[:, 0], box[:, 3] - box[:, 1]) + scene.robot.r
    a = rng.integers(len(obs), size=n)
    near = np.argsort(np.hypot(*(c[:, None] - c[None]).transpose(2, 0, 1)), axis=1)[:, 1:9] if len(obs) > 1 else \
        np.zeros((len(obs), 1), dtype=int)
    other = np.where(rng.uniform(size=n) < 0.5, near[a, rng.integers(near.shape[1], size=n)],
                     rng.integers(len(obs), size=n))
    phi = rng.uniform(-math.pi, math.pi, n)
    p = c[a] + rad[a, None] * np.column_stack([np.cos(phi), np.sin(phi)])
    psi = rng.uniform(-math.pi, math.pi, n)
    target = c[other] + rad[other, None] * np.column_stack([np.cos(psi), np.sin(psi)])
    kinds = rng.choice(np.array(list("SLRP")), n, p=[0.45, 0.225, 0.225, 0.10])
    d = target - p
    heading = np.where(kinds == "S", np.arctan2(d[:, 1], d[:, 0]), rng.uniform(-math.pi, math.pi, n))
    amount = np.where(kinds == "S", np.hypot(d[:, 0], d[:, 1]), rng.uniform(-math.pi, math.pi, n))
    return np.column_stack([p, heading]), kinds, amount


def measure(fn, repeat: int):
    """(median seconds, peak traced bytes of one run, result)."""
    runs = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        runs.append(time.perf_counter() - t)
    tracemalloc.start()
    tracemalloc.reset_peak()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return statistics.median(runs), peak, out


def compare(scene, starts, kinds, amounts, mode: dict, repeat: int):
    b, r, obs = scene.robot.b, scene.robot.r, scene.obstacles

    def run(flag):
        def go():
            solve.INDEX_MIN_OBSTACLES = flag
            return batch_clearance(starts, kinds, amounts, b, obs, r, **mode)
        return go

    run(2)()                                                # builds the index and prepares the shapes
    t_all, m_all, r_all = measure(run(ALL), repeat)
    t_ix, m_ix, r_ix = measure(run(2), repeat)
    solve.INDEX_MIN_OBSTACLES = 2
    fields = ("free",) if mode.get("exact_min", True) is False else \
        ("min_clearance", "fraction", "obstacle", "first_contact", "contact_obstacle", "free")
    same = all(np.array_equal(getattr(r_all, f), getattr(r_ix, f), equal_nan=True) for f in fields)
    return t_all, t_ix, m_all, m_ix, same, int(np.sum(~r_ix.free))


def child_build(flag: int) -> None:
    import mwr.planner as pl

    solve.INDEX_MIN_OBSTACLES = flag
    scene = random_scene(0, 100)
    t = time.perf_counter()
    g = pl.build_graph(scene)
    out = {"build": time.perf_counter() - t, "collision": g.timings.get("collision"),
           "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
    print(json.dumps(out))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--segments", type=int, default=20_000)
    ap.add_argument("--sizes", default="10,100,300,1000")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-build", action="store_true", help="skip build_graph(random_scene(0, 100))")
    ap.add_argument("--child-build", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child_build is not None:
        child_build(args.child_build)
        return
    modes = {"decide": dict(contact=False, exact_min=False), "exact+contact": dict()}
    print(f"{args.segments} planner-like segments; all = every obstacle against every trace, index = broad phase")
    print(f"{'n':>5} {'mode':>14} {'t all':>8} {'t index':>8} {'ratio':>6} {'MB all':>8} {'MB index':>8} "
          f"{'ratio':>6} {'same':>5} {'colliding':>9}")
    for n in (int(s) for s in args.sizes.split(",")):
        t = time.perf_counter()
        scene = random_scene(0, n)
        t_scene = time.perf_counter() - t
        starts, kinds, amounts = planner_like_segments(scene, args.segments)
        for name, mode in modes.items():
            t_all, t_ix, m_all, m_ix, same, bad = compare(scene, starts, kinds, amounts, mode, args.repeat)
            print(f"{n:>5} {name:>14} {t_all:>8.3f} {t_ix:>8.3f} {t_ix / t_all:>6.3f} {m_all / 2**20:>8.1f} "
                  f"{m_ix / 2**20:>8.1f} {m_ix / m_all:>6.3f} {str(same):>5} {bad:>9}", flush=True)
        print(f"      (random_scene(0, {n}) took {t_scene:.2f} s)")
    if not args.no_build:
        print("build_graph(random_scene(0, 100)), a fresh process each:")
        res = {}
        for label, flag in (("all", ALL), ("index", 2)):
            out = subprocess.run([sys.executable, __file__, "--child-build", str(flag)], capture_output=True,
                                 text=True, check=True).stdout.strip().splitlines()[-1]
            res[label] = json.loads(out)
            print(f"  {label:>5}: collision {res[label]['collision']:.2f} s, build {res[label]['build']:.2f} s, "
                  f"peak RSS {res[label]['rss_mb']:.0f} MB", flush=True)
        print(f"  ratios index/all: collision {res['index']['collision'] / res['all']['collision']:.3f}, build "
              f"{res['index']['build'] / res['all']['build']:.3f}, peak RSS "
              f"{res['index']['rss_mb'] / res['all']['rss_mb']:.3f}")


if __name__ == "__main__":
    main()
