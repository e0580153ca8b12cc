"""Random valid scenes for tests and benchmarks: ``random_scene(seed, n_obstacles)``.

Obstacles of mixed types are placed one at a time, uniformly in a square whose side
grows like sqrt(n) (constant density), each rejected and redrawn while its grown
obstacle would meet one already placed (the method needs the grown obstacles
pairwise disjoint, docs/theory.md, "Model and cost"); start and goal are drawn near the left and the right
side of the square (so that the obstacles are in the way) with clearance ≥ ``margin``
from every grown obstacle and uniform headings. The result is a validated :class:`mwr.Scene`; the same seed
gives the same scene.

A draw is checked only against the obstacles near it (:class:`_Placed`), with the steps of
scene validation, so each draw is accepted exactly when ``Scene(robot, placed + (draw,))``
would validate; the scenes are those of the first version, which built that Scene for
every draw (O(n²) work; tests/test_scene_index.py compares the two).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InvalidParameterError, InvalidSceneError
from ..geometry import Capsule, ConvexHull, Disc, Ellipse, Polygon, RoundedBox
from ..geometry import distance as _distance
from ..geometry.distance import shape_distance
from ..robot import Robot
from ..scene import Scene, _box, _magnitude_problems, _ObstacleIndex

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
    placed = _Placed(robot, n_obstacles)
    for i in range(n_obstacles):
        for _ in range(tries):
            kind = kinds[int(rng.integers(len(kinds)))]
            shape = _shape(kind, rng, rng.uniform(lo, hi, size=2), scale)
            if placed.add(shape):
                break
        else:
            raise InvalidSceneError(f"n_obstacles: could not place obstacle {i} of {n_obstacles} in {tries} draws "
                                    f"(side {side:.3g})")
    obstacles = placed.shapes
    bounds = (float(lo - 2), float(lo - 2), float(hi + 2), float(hi + 2))
    index = _ObstacleIndex(tuple(obstacles)) if obstacles else None
    ends = []
    for x0 in (lo - 1.0, hi - 1.0):                 # start on the left, goal on the right
        for _ in range(tries):
            p = np.array([x0 + rng.uniform(0, 2), rng.uniform(lo, hi)])
            if not obstacles or float(index.min_sd(p[None])[0] - r) >= margin:     # Scene.clearance(p) ≥ margin
                ends.append((float(p[0]), float(p[1]), float(rng.uniform(-math.pi, math.pi))))
                break
        else:
            raise InvalidSceneError("start/goal: no free position found")
    scene = Scene(robot, tuple(obstacles), bounds=bounds, start=ends[0], goal=ends[1],
                  name=f"random_{seed}_{n_obstacles}", description=f"random_scene({seed}, {n_obstacles})")
    if index is not None:
        scene._cache["index"] = index               # a function of the obstacles alone
    return scene


class _Placed:
    """The obstacles placed so far, with the broad phase of :func:`mwr.scene.overlap_problems` kept in arrays.

    :meth:`add` accepts a shape exactly when ``Scene(robot, placed + (shape,))`` would
    validate: the shapes already placed are pairwise valid, so only the pairs (placed k,
    new) can fail, and each is decided by the same steps as in ``overlap_problems`` — the
    magnitude rules on the new shape, the bounding circles of the bounding boxes within
    (ρ_k + ρ + 2r)(1 + 1e-9), the box gap ≤ 2r, then ``shape_distance(O_k, O).distance ≤ 2r``
    (or NaN) rejects. The circle and gap tests run vectorised over every placed shape
    (O(n) array work per draw); only the survivors get the exact distance.
    """

    def __init__(self, robot: Robot, capacity: int):
        self.robot = robot
        self.shapes: list = []
        self.boxes = np.empty((max(capacity, 1), 4))

    def add(self, shape) -> bool:
        try:
            with np.errstate(all="ignore"):
                box = _box(shape)
        except (ArithmeticError, ValueError):
            return False
        if _magnitude_problems(self.robot, [(0, shape)], [box]):
            return False
        m = len(self.shapes)
        box = np.array(box, dtype=float)
        two_r = 2 * self.robot.r
        if m:
            boxes = self.boxes[:m]
            centres = 0.5 * (boxes[:, :2] + boxes[:, 2:])
            radii = 0.5 * np.hypot(boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1])
            centre = 0.5 * (box[:2] + box[2:])
            radius = 0.5 * np.hypot(box[2] - box[0], box[3] - box[1])
            if not (np.all(np.isfinite(centre)) and np.isfinite(radius)):
                return False
            near = np.hypot(*(centre - centres).T) <= (radius + radii + two_r) * (1.0 + 1e-9)
            a = boxes[near]
            gx = np.maximum(np.maximum(a[:, 0] - box[2], box[0] - a[:, 2]), 0.0)
            gy = np.maximum(np.maximum(a[:, 1] - box[3], box[1] - a[:, 3]), 0.0)
            for k in np.flatnonzero(near)[np.hypot(gx, gy) <= two_r]:
                if not _farther_than(self.shapes[int(k)], shape, two_r):
                    return False
        self.shapes.append(shape)
        self.boxes[m] = box
        return True


def _farther_than(a, b, two_r: float) -> bool:
    """``shape_distance(a, b).distance > two_r``, skipping the refinement when the answer is already clear.

    Closed-form pairs (discs, polygons) get :func:`~mwr.geometry.distance.shape_distance`
    at once. Otherwise its generic path returns at least the largest of
    D(θ) = −h_a(θ) − h_b(θ + π) on its 256-angle grid (a refined maximum replaces it only
    when larger), so a grid value computed the same way above 2r answers yes, exactly.
    And any points p ∈ a, q ∈ b bound the distance above, |p − q| ≥ dist(a, b), while the
    returned value is a D(θ) at some θ, at most dist(a, b) plus the rounding of two support
    values (ulps of the coordinates); so p, q within 2r − 1e-7·(1 + max |coordinate|) of
    each other answer no. The points tried: the shapes' centres and their support points
    along the best grid direction.
    """
    if isinstance(a, (Disc, Polygon)) and isinstance(b, (Disc, Polygon)):
        return shape_distance(a, b).distance > two_r
    grid = _distance._GRID
    f = np.asarray(-a.support(grid) - b.support(grid + math.pi), dtype=float)
    j = int(np.argmax(f))
    if f[j] > two_r:
        return True
    pa = np.vstack([_centre(a), a.support_point(grid[j:j + 1])])
    pb = np.vstack([_centre(b), b.support_point(grid[j:j + 1] + math.pi)])
    gap = np.hypot(*(pa[:, None, :] - pb[None, :, :]).reshape(-1, 2).T)
    scale = 1.0 + float(np.max(np.abs(np.vstack([pa, pb]))))
    if np.all(np.isfinite(gap)) and float(gap.min()) <= two_r - 1e-7 * scale:
        return False
    return shape_distance(a, b).distance > two_r


def _centre(o) -> np.ndarray:
    """A point of the shape: its centre (a capsule's mid-axis point, a polygon's vertex mean)."""
    if isinstance(o, Capsule):
        return 0.5 * (np.asarray(o.a, dtype=float) + np.asarray(o.b, dtype=float))
    if isinstance(o, Polygon):
        return np.asarray(o.vertices, dtype=float).mean(axis=0)
    return np.asarray(o.center, dtype=float)
