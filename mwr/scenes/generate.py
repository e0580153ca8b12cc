"""Random valid scenes for tests and benchmarks: ``random_scene(seed, n_obstacles)``.

Obstacles of mixed types are placed one at a time, uniformly in a square whose side
grows like sqrt(n) (constant density), each rejected and redrawn while its grown
obstacle would meet one already placed (the method needs the grown obstacles
pairwise disjoint, docs/theory.md, "Model and cost"); start and goal are drawn near the left and the right
side of the square (so that the obstacles are in the way) with clearance ≥ ``margin``
from every grown obstacle and uniform headings. The result is a validated :class:`mwr.Scene`; the same seed
gives the same scene.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InvalidParameterError, InvalidSceneError
from ..geometry import Capsule, ConvexHull, Disc, Ellipse, RoundedBox
from ..robot import Robot
from ..scene import Scene

__all__ = ["KINDS", "random_scene"]

#: The obstacle types drawn by default.
KINDS = ("disc", "polygon", "ellipse", "capsule", "rounded_box")


def _shape(kind: str, rng: np.random.Generator, c: np.ndarray, scale: float):
    ang = float(rng.uniform(0, math.pi))
    if kind == "disc":
        return Disc(tuple(c), scale * float(rng.uniform(0.4, 1.0)))
    if kind == "polygon":
        pts = c + scale * rng.uniform(-1, 1, size=(int(rng.integers(3, 8)), 2))
        return ConvexHull(tuple(tuple(float(v) for v in p) for p in pts))
    if kind == "ellipse":
        return Ellipse(tuple(c), (scale * float(rng.uniform(0.5, 1.2)), scale * float(rng.uniform(0.2, 0.6))), ang)
    if kind == "capsule":
        d = scale * float(rng.uniform(0.3, 0.9)) * np.array([math.cos(ang), math.sin(ang)])
        return Capsule(tuple(c - d), tuple(c + d), scale * float(rng.uniform(0.15, 0.4)))
    if kind == "rounded_box":
        size = (scale * float(rng.uniform(0.6, 1.6)), scale * float(rng.uniform(0.4, 1.2)))
        return RoundedBox(tuple(c), size, scale * float(rng.uniform(0.05, 0.2)), ang)
    raise InvalidParameterError("kinds", f"unknown obstacle kind {kind!r}; known: {', '.join(KINDS)}")


def random_scene(seed: int, n_obstacles: int, *, b: float = 0.5, r: float = 0.6, kinds=KINDS,
                 density: float = 0.08, margin: float = 0.05, tries: int = 200) -> Scene:
    """A random valid scene with ``n_obstacles`` mixed convex obstacles and a free start and goal.

    ``density`` is the expected fraction of the square covered by physical obstacles.
    Raises InvalidParameterError for bad arguments, InvalidSceneError if the obstacles
    cannot be placed in ``tries`` draws each.
    """
    if not isinstance(n_obstacles, (int, np.integer)) or n_obstacles < 0:
        raise InvalidParameterError("n_obstacles", f"must be an integer ≥ 0, got {n_obstacles!r}")
    rng = np.random.default_rng(seed)
    robot = Robot(b, r)
    scale = 1.0
    side = max(8.0, math.sqrt(n_obstacles * math.pi * scale ** 2 / density))
    lo, hi = -0.5 * side, 0.5 * side
    obstacles: list = []
    for i in range(n_obstacles):
        for _ in range(tries):
            kind = kinds[int(rng.integers(len(kinds)))]
            shape = _shape(kind, rng, rng.uniform(lo, hi, size=2), scale)
            try:
                Scene(robot, tuple(obstacles) + (shape,))
            except InvalidSceneError:
                continue
            obstacles.append(shape)
            break
        else:
            raise InvalidSceneError(f"n_obstacles: could not place obstacle {i} of {n_obstacles} in {tries} draws "
                                    f"(side {side:.3g})")
    scene = Scene(robot, tuple(obstacles), bounds=(lo - 2, lo - 2, hi + 2, hi + 2))
    ends = []
    for x0 in (lo - 1.0, hi - 1.0):                 # start on the left, goal on the right
        for _ in range(tries):
            p = np.array([x0 + rng.uniform(0, 2), rng.uniform(lo, hi)])
            if not obstacles or float(scene.clearance(p)) >= margin:
                ends.append((float(p[0]), float(p[1]), float(rng.uniform(-math.pi, math.pi))))
                break
        else:
            raise InvalidSceneError("start/goal: no free position found")
    return Scene(robot, tuple(obstacles), bounds=scene.bounds, start=ends[0], goal=ends[1],
                 name=f"random_{seed}_{n_obstacles}", description=f"random_scene({seed}, {n_obstacles})")
