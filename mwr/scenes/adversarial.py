"""Adversarial scenes: the layouts on which hand-enumerated edge families miss contact chains.

``adversarial_scene(seed, kind)`` draws one valid scene of a layout ``kind`` (default:
chosen by the seed):

* ``"near_start"`` — 2–4 mixed obstacles; the start (and for odd seeds the goal) placed
  0–0.06 from a grown obstacle with the heading into it;
* ``"thin_wall"`` — one or two boxes 0.05 wide and 3–6 long between start and goal, the
  terminals often near a wall's end;
* ``"cluster"`` — 3–5 mixed obstacles packed with gaps just above 2r (the grown obstacles
  1–10 % of r apart);
* ``"channel"`` — two long boxes whose gap is just above 2r, start at the mouth;
* ``"pocket"`` — three boxes forming a pocket, the start inside facing the back wall.

The robot is drawn per seed: a third of the scenes have r = 1.01–1.05·b, a fifth
r = 3–6·b, the rest r = 1.1–1.6·b (b in [0.4, 0.7]). Obstacle types are mixed: discs,
polygons, ellipses, capsules. Every scene is validated (grown obstacles disjoint, start
and goal free); a draw that fails is redrawn from the next sub-seed, so the same seed
always gives the same scene.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InvalidParameterError, InvalidSceneError
from ..geometry import Capsule, ConvexHull, Disc, Ellipse, Polygon
from ..geometry.distance import shape_distance
from ..robot import Robot
from ..scene import Scene

__all__ = ["ADVERSARIAL_KINDS", "adversarial_scene", "adversarial_scenes"]

ADVERSARIAL_KINDS = ("near_start", "thin_wall", "cluster", "channel", "pocket")


def _robot(rng) -> Robot:
    b = float(rng.uniform(0.4, 0.7))
    u = rng.uniform()
    ratio = rng.uniform(1.01, 1.05) if u < 1 / 3 else rng.uniform(3.0, 6.0) if u < 1 / 3 + 0.2 else rng.uniform(1.1, 1.6)
    return Robot(b, b * float(ratio))


def _box(c, length: float, width: float, ang: float) -> Polygon:
    u = np.array([math.cos(ang), math.sin(ang)])
    v = np.array([-u[1], u[0]])
    c = np.asarray(c, dtype=float)
    pts = [c + sx * 0.5 * length * u + sy * 0.5 * width * v for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
    return Polygon(tuple(tuple(float(x) for x in p) for p in pts))


def _blob(rng, c, scale: float):
    kind = int(rng.integers(4))
    ang = float(rng.uniform(0, math.pi))
    c = tuple(float(v) for v in c)
    if kind == 0:
        return Disc(c, scale * float(rng.uniform(0.4, 1.0)))
    if kind == 1:
        pts = np.asarray(c) + scale * rng.uniform(-1, 1, size=(int(rng.integers(3, 7)), 2))
        return ConvexHull(tuple(tuple(float(v) for v in p) for p in pts))
    if kind == 2:
        return Ellipse(c, (scale * float(rng.uniform(0.5, 1.2)), scale * float(rng.uniform(0.2, 0.6))), ang)
    d = scale * float(rng.uniform(0.3, 0.9)) * np.array([math.cos(ang), math.sin(ang)])
    return Capsule(tuple(np.asarray(c) - d), tuple(np.asarray(c) + d), scale * float(rng.uniform(0.15, 0.4)))


def _place_at_gap(rng, shape_of, placed, direction, gap: float):
    """Slide a new shape along ``direction`` from the cluster's centre until its distance to ``placed`` is ``gap``."""
    lo, hi = 0.0, 50.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        s = shape_of(mid * direction)
        d = min(shape_distance(s, o).distance for o in placed)
        if d < gap:
            lo = mid
        else:
            hi = mid
    return shape_of(hi * direction)


def _terminal_near(rng, scene: Scene, j: int, clearance: float):
    """A configuration ``clearance`` from ∂P_j (outside), heading into P_j (within ±0.3 rad of the inward normal)."""
    g = scene.grown(j)
    s = float(rng.uniform(0, g.length))
    n = float(g.normal_at(s))
    p = np.asarray(g.point(s)) + clearance * np.array([math.cos(n), math.sin(n)])
    return (float(p[0]), float(p[1]), float(n + math.pi + rng.uniform(-0.3, 0.3)))


def _free_far(rng, scene: Scene, lo, hi, margin: float):
    for _ in range(400):
        p = rng.uniform(lo, hi)
        if float(scene.clearance(p)) >= margin:
            return (float(p[0]), float(p[1]), float(rng.uniform(-math.pi, math.pi)))
    raise InvalidSceneError("no free terminal found")


def _draw(kind: str, rng) -> Scene:
    robot = _robot(rng)
    r = robot.r
    obstacles: list = []
    start = goal = None
    if kind == "near_start":
        for _ in range(int(rng.integers(2, 5))):
            obstacles.append(_blob(rng, rng.uniform(-3, 3, size=2), float(rng.uniform(0.6, 1.4))))
    elif kind == "thin_wall":
        n = int(rng.integers(1, 3))
        for i in range(n):
            length = float(rng.uniform(3, 6))
            obstacles.append(_box((float(rng.uniform(-1, 1)) + 3.0 * i * (2 * r + 0.1), float(rng.uniform(-1, 1))),
                                  length, 0.05, float(rng.uniform(0.5, 2.6))))
        if rng.uniform() < 0.5:
            obstacles.append(_blob(rng, rng.uniform(-4, 4, size=2), 0.6))
    elif kind == "cluster":
        k = int(rng.integers(3, 6))
        first = _blob(rng, (0.0, 0.0), float(rng.uniform(0.5, 1.0)))
        obstacles.append(first)
        for _ in range(k - 1):
            ang = float(rng.uniform(0, 2 * math.pi))
            proto = _blob(rng, (0.0, 0.0), float(rng.uniform(0.4, 0.9)))
            gap = 2 * r * (1.0 + float(rng.uniform(0.005, 0.05)))
            obstacles.append(_place_at_gap(rng, lambda t, p=proto: p.moved(0.0, tuple(t)), obstacles,
                                           np.array([math.cos(ang), math.sin(ang)]), gap))
    elif kind == "channel":
        length = float(rng.uniform(3, 6))
        ang = float(rng.uniform(0, math.pi))
        gap = 2 * r * (1.0 + float(rng.uniform(0.005, 0.05)))
        w = float(rng.uniform(0.05, 0.6))
        u = np.array([math.cos(ang), math.sin(ang)])
        v = np.array([-u[1], u[0]])
        for side in (1, -1):
            obstacles.append(_box(side * (0.5 * gap + 0.5 * w) * v, length, w, ang))
        mouth = -0.5 * length * u + float(rng.uniform(-0.3, 0.8)) * u
        start = (float(mouth[0]), float(mouth[1]), float(ang + rng.uniform(-0.4, 0.4) + (math.pi if rng.uniform() < 0.3 else 0)))
    elif kind == "pocket":
        depth = float(rng.uniform(2.0, 3.5)) * max(1.0, r)
        width = 2 * r + float(rng.uniform(0.3, 1.5)) * r
        wall = float(rng.uniform(0.05, 0.4))
        gap = 2 * r * (1.0 + float(rng.uniform(0.01, 0.1)))
        ang = float(rng.uniform(0, 2 * math.pi))
        u = np.array([math.cos(ang), math.sin(ang)])
        v = np.array([-u[1], u[0]])
        for side in (1, -1):
            obstacles.append(_box(side * (0.5 * width + 0.5 * wall) * v, depth, wall, ang))
        back_len = width + 2 * wall
        obstacles.append(_box((0.5 * depth + gap + 0.5 * wall) * u, wall, back_len, ang))
        inside = (0.5 * depth - r - float(rng.uniform(0.0, 0.06))) * u
        start = (float(inside[0]), float(inside[1]), float(ang + rng.uniform(-0.5, 0.5)))
    else:
        raise InvalidParameterError("kind", f"unknown adversarial kind {kind!r}; known: {', '.join(ADVERSARIAL_KINDS)}")
    scene = Scene(robot, tuple(obstacles))
    x0, y0, x1, y1 = scene.bounds
    lo, hi = np.array([x0 - 1.0, y0 - 1.0]), np.array([x1 + 1.0, y1 + 1.0])
    near = kind in ("near_start", "thin_wall", "cluster") or rng.uniform() < 0.3
    if start is None:
        start = (_terminal_near(rng, scene, int(rng.integers(len(obstacles))), float(rng.uniform(0, 0.06)))
                 if near else _free_far(rng, scene, lo, hi, 0.05))
    if goal is None:
        goal = (_terminal_near(rng, scene, int(rng.integers(len(obstacles))), float(rng.uniform(0, 0.06)))
                if near and rng.uniform() < 0.5 else _free_far(rng, scene, lo, hi, 0.05))
    return Scene(robot, tuple(obstacles), bounds=(float(lo[0]) - 2, float(lo[1]) - 2, float(hi[0]) + 2, float(hi[1]) + 2),
                 start=start, goal=goal)


def adversarial_scene(seed: int, kind: str | None = None, *, tries: int = 50) -> Scene:
    """One validated adversarial scene (module docstring); ``kind`` None picks one by the seed."""
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidParameterError("seed", f"must be an integer ≥ 0, got {seed!r}")
    kind = ADVERSARIAL_KINDS[int(seed) % len(ADVERSARIAL_KINDS)] if kind is None else kind
    if kind not in ADVERSARIAL_KINDS:
        raise InvalidParameterError("kind", f"unknown adversarial kind {kind!r}; known: {', '.join(ADVERSARIAL_KINDS)}")
    for sub in range(tries):
        rng = np.random.default_rng([int(seed), sub])
        try:
            sc = _draw(kind, rng)
        except InvalidSceneError:
            continue
        return Scene(sc.robot, sc.obstacles, bounds=sc.bounds, start=sc.start, goal=sc.goal,
                     name=f"adversarial_{kind}_{seed}", description=f"adversarial_scene({seed}, {kind!r})")
    raise InvalidSceneError(f"seed: no valid {kind} scene in {tries} draws for seed {seed}")


def adversarial_scenes(n: int, first: int = 0) -> list[Scene]:
    """``n`` adversarial scenes, the layouts in turn (seeds ``first`` … ``first + n − 1``)."""
    return [adversarial_scene(s) for s in range(first, first + n)]
