"""Issue 14 in figures: scene-level work at n = 10, 100, 300, 1000 obstacles, indexed against all-obstacles.

For each n (``random_scene(seed, n)``, the generator's density) one line with, new and old
side by side and their ratio old/new, all measured in this one process:

* ``gen``: ``random_scene`` against the first generator (every draw validated as a whole
  new :class:`~mwr.Scene`; timed only up to ``--old-gen-max`` obstacles, 300 by default,
  since it grows like n² validations);
* ``scene``: building and validating the Scene with start and goal (old: the start/goal
  check scanning every obstacle);
* ``clear``: ``Scene.clearance`` of ``--points`` points uniform in the scene's bounds, on a
  fresh Scene so that building the index is included (old: every obstacle's signed
  distance at every point);
* ``detour``: ``DetourBound`` construction (new only, timed once: it builds the grown
  boundaries, which the scene then caches), then ``lengths`` of ``--points``
  pairs, as a fan from the start to uniform points (the chain search's tube) and as
  local pieces a → a + N(0, 3²) (old: every obstacle against every segment).

Steps under 0.5 s are timed as the best of 3. Each new result is checked equal, bit for
bit, to the old one. The machine may be shared:
absolute times are inflated by the load, the ratios (same process, back to back) less so.
Run: ``python benchmarks/bench_scene_scale.py [--sizes 10 100 300 1000] [--points 100000]
[--old-gen-max 300] [--seed 1]``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np


def _old_random_scene(seed: int, n: int, *, b=0.5, r=0.6, density=0.08, margin=0.05, tries=200):
    """The first ``random_scene``: a whole Scene validated per draw, start and goal by a full scan."""
    from mwr import Robot
    from mwr.errors import InvalidSceneError
    from mwr.scene import Scene, _all_obstacles_min_sd
    from mwr.scenes.generate import KINDS, _shape

    rng = np.random.default_rng(seed)
    robot = Robot(b, r)
    side = max(8.0, math.sqrt(n * math.pi / density))
    lo, hi = -0.5 * side, 0.5 * side
    obstacles: list = []
    for i in range(n):
        for _ in range(tries):
            shape = _shape(KINDS[int(rng.integers(len(KINDS)))], rng, rng.uniform(lo, hi, size=2), 1.0)
            try:
                Scene(robot, tuple(obstacles) + (shape,))
            except InvalidSceneError:
                continue
            obstacles.append(shape)
            break
        else:
            raise InvalidSceneError(f"could not place obstacle {i}")
    ends = []
    for x0 in (lo - 1.0, hi - 1.0):
        for _ in range(tries):
            p = np.array([x0 + rng.uniform(0, 2), rng.uniform(lo, hi)])
            if not obstacles or float(_all_obstacles_min_sd(obstacles, p[None])[0]) - r >= margin:
                ends.append((float(p[0]), float(p[1]), float(rng.uniform(-math.pi, math.pi))))
                break
    return Scene(robot, tuple(obstacles), bounds=(lo - 2, lo - 2, hi + 2, hi + 2), start=ends[0], goal=ends[1],
                 name=f"random_{seed}_{n}", description=f"random_scene({seed}, {n})")


def _timed(fn, *args, repeat: bool = True):
    """(result, seconds); steps faster than 0.5 s are repeated and the best of 3 kept (warm caches, less noise)."""
    t = time.perf_counter()
    out = fn(*args)
    best = time.perf_counter() - t
    for _ in range(2 if repeat and best < 0.5 else 0):
        t = time.perf_counter()
        fn(*args)
        best = min(best, time.perf_counter() - t)
    return out, best


def _old_scene(scene):
    """Scene construction with the start/goal check scanning every obstacle (the index threshold out of reach)."""
    import mwr.scene as ms

    keep = ms._INDEX_MIN_OBSTACLES
    ms._INDEX_MIN_OBSTACLES = 1 << 62
    try:
        return ms.Scene(scene.robot, scene.obstacles, bounds=scene.bounds, start=scene.start, goal=scene.goal)
    finally:
        ms._INDEX_MIN_OBSTACLES = keep


def _row(n: int, seed: int, points: int, old_gen_max: int) -> dict:
    from mwr.detour import DetourBound
    from mwr.scene import Scene, _all_obstacles_min_sd
    from mwr.scenes.generate import random_scene

    out = {"n": n}
    scene, out["gen_new"] = _timed(random_scene, seed, n)
    if n <= old_gen_max:
        ref, out["gen_old"] = _timed(_old_random_scene, seed, n)
        assert ref.obstacles == scene.obstacles and (ref.start, ref.goal) == (scene.start, scene.goal)
    _, out["scene_new"] = _timed(lambda: Scene(scene.robot, scene.obstacles, bounds=scene.bounds, start=scene.start,
                                               goal=scene.goal))
    _, out["scene_old"] = _timed(_old_scene, scene)

    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = scene.bounds
    p = rng.uniform([x0, y0], [x1, y1], (points, 2))
    got, out["clear_new"] = _timed(lambda: Scene(scene.robot, scene.obstacles, bounds=scene.bounds).clearance(p))
    ref, out["clear_old"] = _timed(lambda: _all_obstacles_min_sd(scene.obstacles, p) - scene.robot.r)
    assert np.array_equal(got, ref)

    db, out["detour_build"] = _timed(DetourBound, scene, repeat=False)      # once: the grown boundaries get cached
    a = np.broadcast_to(np.asarray(scene.start[:2]), (points, 2))
    b = rng.uniform([x0, y0], [x1, y1], (points, 2))
    local = rng.uniform([x0, y0], [x1, y1], (points, 2))
    for name, (u, v) in (("fan", (a, b)), ("local", (local, local + rng.normal(0, 3.0, (points, 2))))):
        got, out[f"{name}_new"] = _timed(db.lengths, u, v)
        ref, out[f"{name}_old"] = _timed(db._lengths_all, u, v)
        assert np.array_equal(got, ref)
    return out


def _fmt(row: dict, key: str) -> str:
    new, old = row.get(f"{key}_new"), row.get(f"{key}_old")
    if old is None:
        return f"{new:8.3f} {'—':>8} {'':>7}"
    return f"{new:8.3f} {old:8.3f} {old / new:6.1f}×"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 300, 1000])
    ap.add_argument("--points", type=int, default=100_000, help="points for clearance, pairs for the detour bound")
    ap.add_argument("--old-gen-max", type=int, default=300, help="time the first generator only up to this n")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    keys = ("gen", "scene", "clear", "fan", "local")
    head = "".join(f" | {k + ' new':>8} {k + ' old':>8} {'old/new':>7}" for k in keys)
    print(f"seconds; {args.points} points / pairs; seed {args.seed}; old/new = speed-up (same process)")
    print(f"{'n':>5}{head} | detour build")
    for n in args.sizes:
        row = _row(n, args.seed, args.points, args.old_gen_max)
        print(f"{n:5d}" + "".join(f" | {_fmt(row, k)}" for k in keys) + f" | {row['detour_build']:8.3f}", flush=True)


if __name__ == "__main__":
    main()
