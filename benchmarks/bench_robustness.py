"""Issue 13 in figures: validation of large scene files, and many-vertex polygons in the planner.

Prints, one line each: the time and peak memory of ``load_scene`` on a valid 1000-obstacle
file (discs and boxes on a grid), on 1000 identical discs (reported as overlapping), on a
~50 MB file of overlapping discs (``mwr validate``), and — with ``--polygons`` — of
``mwr.plan`` around one n-gon (n = 50, 200, 1000 by default) and a hull of 5000 points
(skipped past ``--timeout`` seconds each), with the target of issue 13 (< 10 s and
< 500 MB) beside each. Run:
``python benchmarks/bench_robustness.py [--polygons] [--sizes 50 200 1000] [--timeout 120]``.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _grid_scene(n: int) -> dict:
    side = math.ceil(math.sqrt(n))
    obstacles = []
    for k in range(n):
        x, y = 4.0 * (k % side), 4.0 * (k // side)
        if k % 2:
            obstacles.append({"type": "disc", "center": [x, y], "radius": 1.0})
        else:
            obstacles.append({"type": "polygon", "vertices": [[x, y], [x + 1.5, y], [x + 1.5, y + 1.2], [x, y + 1.2]]})
    return {"robot": {"b": 0.5, "r": 0.6}, "obstacles": obstacles}


def _load(data) -> tuple[float, str]:
    from mwr.errors import MwrError
    from mwr.scene import load_scene

    t = time.perf_counter()
    try:
        load_scene(data)
        outcome = "valid"
    except MwrError as exc:
        outcome = f"{len(exc.problems)} problem line(s)"
    return time.perf_counter() - t, outcome


def _plan_polygon(kind: str, n: int, queue) -> None:
    import mwr
    from mwr.geometry import ConvexHull, Polygon

    if kind == "gon":
        t = np.linspace(0, 2 * np.pi, n, endpoint=False)
        shape = Polygon(np.c_[2 * np.cos(t), 1.3 * np.sin(t)])
    else:
        rng = np.random.default_rng(0)
        shape = ConvexHull(rng.normal(size=(n, 2)))
    scene = mwr.Scene(mwr.Robot(0.5, 0.6), [shape], start=(-6, 0.3, 0), goal=(6, -0.2, 0.5))
    t0 = time.perf_counter()
    result = mwr.plan(scene, cache=False)
    queue.put((time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
               result.status, result.cost))


def _timed_plan(kind: str, n: int, timeout: float) -> str:
    queue = mp.Queue()
    proc = mp.Process(target=_plan_polygon, args=(kind, n, queue))
    proc.start()
    proc.join(timeout)
    if proc.is_alive():
        proc.terminate()
        proc.join()
        return f"no answer within {timeout:g} s"
    if queue.empty():
        return f"failed (exit code {proc.exitcode})"
    dt, mb, status, cost = queue.get()
    verdict = "met" if dt < 10.0 and mb < 500.0 else "NOT met"
    return f"{dt:7.2f} s, peak {mb:6.0f} MB, {status}, cost {cost:.10g}  (target < 10 s and < 500 MB: {verdict})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--polygons", action="store_true", help="also plan around many-vertex polygons")
    ap.add_argument("--sizes", type=int, nargs="+", default=[50, 200, 1000])
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--mb", type=float, default=50.0, help="size of the overlapping-discs file (MB)")
    args = ap.parse_args()

    dt, outcome = _load(_grid_scene(1000))
    print(f"load_scene, 1000 obstacles on a grid (valid):     {dt:7.3f} s  {outcome}")
    same = {"robot": {"b": 0.5, "r": 0.6}, "obstacles": [{"type": "disc", "center": [0, 0], "radius": 1}] * 1000}
    dt, outcome = _load(same)
    print(f"load_scene, 1000 identical discs (overlapping):   {dt:7.3f} s  {outcome}")

    disc = '{"type": "disc", "center": [0.5, 0.25], "radius": 1.0}, '
    count = int(args.mb * 1e6 / len(disc))
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "big.json"
        f.write_text('{"robot": {"b": 0.5, "r": 0.6}, "obstacles": [' + disc * (count - 1) + disc[:-2] + "]}")
        t = time.perf_counter()
        run = subprocess.run([sys.executable, "-m", "mwr", "validate", str(f)], capture_output=True, text=True)
        dt = time.perf_counter() - t
        lines = run.stderr.strip().splitlines()
        print(f"mwr validate, {f.stat().st_size / 1e6:.0f} MB of overlapping discs ({count} discs): {dt:7.2f} s, exit "
              f"{run.returncode}, {len(lines)} line(s)")

    if args.polygons:
        for n in args.sizes:
            print(f"plan around a {n}-gon:{'':<14} {_timed_plan('gon', n, args.timeout)}")
        print(f"plan around a hull of 5000 points: {_timed_plan('hull', 5000, args.timeout)}")


if __name__ == "__main__":
    main()
