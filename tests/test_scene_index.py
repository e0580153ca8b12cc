"""The scene's spatial indexes give the all-obstacles answers exactly (issue 14, scale).

Each indexed computation is compared, bit for bit, with a brute force written here:
``Scene.clearance`` with the minimum of every obstacle's signed distance, ``nearest_boundary``
and the start/goal check with a scan of every obstacle, ``DetourBound.lengths`` with the
per-obstacle loop over every obstacle, and ``random_scene`` with a placement that validates
a whole :class:`Scene` for every draw.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mwr import Robot
from mwr.detour import DetourBound, _around_disc, _detour
from mwr.errors import InvalidSceneError
from mwr.geometry import (Capsule, ConvexHull, Disc, Ellipse, MinkowskiSum, Polygon, RoundedBox, Superellipse,
                          SupportShape)
from mwr.scene import Scene, _check_free
from mwr.scenes.generate import KINDS, _shape, random_scene

ROBOT = Robot(0.5, 0.6)
CELL = 6.0                   # one obstacle per cell, of extent ≤ 2.1 about the cell centre: grown ones disjoint
CLOSED = ("disc", "polygon", "hull", "ellipse", "capsule", "rounded_box")
GENERIC = ("superellipse", "minkowski", "support")


def _ellipse_support(c, a, b, ang):
    def h(t):
        return c[0] * np.cos(t) + c[1] * np.sin(t) + np.sqrt((a * np.cos(t - ang)) ** 2 + (b * np.sin(t - ang)) ** 2)

    def dh(t):
        q = np.sqrt((a * np.cos(t - ang)) ** 2 + (b * np.sin(t - ang)) ** 2)
        return -c[0] * np.sin(t) + c[1] * np.cos(t) + 0.5 * (b * b - a * a) * np.sin(2 * (t - ang)) / q

    return SupportShape(h, dh)


def _make(kind: str, rng, c) -> object:
    """A random shape of ``kind`` with its bounding circle of radius ≤ 2.1 about c."""
    size = rng.uniform(0.3, 1.4)
    ang = rng.uniform(-math.pi, math.pi)
    if kind == "disc":
        return Disc(tuple(c), size)
    if kind == "polygon":
        t = np.sort(rng.uniform(0, 2 * math.pi, int(rng.integers(3, 9))))
        if np.max(np.diff(np.r_[t, t[0] + 2 * math.pi])) >= 0.95 * math.pi:
            t = np.linspace(0, 2 * math.pi, 6, endpoint=False) + rng.uniform(0, 1)
        return Polygon(tuple(map(tuple, c + size * np.column_stack([np.cos(t), np.sin(t)]))))
    if kind == "hull":
        return ConvexHull(tuple(map(tuple, c + rng.uniform(-size, size, size=(10, 2)))))
    if kind == "ellipse":
        return Ellipse(tuple(c), (size, size * rng.uniform(0.2, 1.0)), ang)
    if kind == "capsule":
        d = 0.5 * size * np.array([math.cos(ang), math.sin(ang)])
        return Capsule(tuple(c - d), tuple(c + d), size * rng.uniform(0.2, 0.6))
    if kind == "rounded_box":
        w, h = 1.4 * size, 1.4 * size * rng.uniform(0.3, 1.0)
        return RoundedBox(tuple(c), (w, h), float(rng.uniform(0.0, 0.45) * min(w, h)), ang)
    if kind == "superellipse":
        return Superellipse(tuple(c), (size, size * rng.uniform(0.3, 1.0)), float(rng.choice([1.5, 3.0, 5.0])), ang)
    if kind == "minkowski":
        return MinkowskiSum((Polygon(tuple(map(tuple, c + 0.7 * size * np.array([[1, 0], [-0.5, 0.8], [-0.5, -0.8]])))),
                             Disc((0.0, 0.0), 0.3 * size)))
    if kind == "support":
        return _ellipse_support(c, size, size * rng.uniform(0.3, 1.0), ang)
    raise AssertionError(kind)


def _scene(seed: int, n: int, kinds=CLOSED + GENERIC, offset=(0.0, 0.0)) -> Scene:
    """n obstacles of the given kinds, one per cell of a random subset of a square grid (so a valid scene)."""
    rng = np.random.default_rng(seed)
    side = int(math.ceil(math.sqrt(1.6 * n))) + 1
    cells = rng.permutation(side * side)[:n]
    obstacles = []
    for k, cell in enumerate(cells):
        c = CELL * np.array([cell % side, cell // side], dtype=float) + rng.uniform(-0.3, 0.3, 2) + offset
        obstacles.append(_make(kinds[k % len(kinds)], rng, c))
    return Scene(ROBOT, obstacles)


def _points(scene: Scene, rng, count: int) -> np.ndarray:
    """Points near the boundaries (outline ± 1), inside (towards the centres) and far (up to 20 scene sizes away)."""
    x0, y0, x1, y1 = scene.bounds
    span = max(x1 - x0, y1 - y0)
    obs = [scene.obstacles[int(i)] for i in rng.integers(len(scene.obstacles), size=count // 3)]
    near = np.array([o.outline(16)[int(rng.integers(16))] for o in obs]) + rng.uniform(-1.0, 1.0, (len(obs), 2))
    boxes = np.array([o.bounding_box() for o in obs])
    centres = 0.5 * (boxes[:, :2] + boxes[:, 2:])
    inside = centres + rng.uniform(0, 1, (len(obs), 1)) * (near - centres)
    far = rng.uniform(-20 * span, 20 * span, (count - 2 * len(obs), 2)) + [0.5 * (x0 + x1), 0.5 * (y0 + y1)]
    return np.concatenate([near, inside, far])


def _all_min_clearance(scene: Scene, p: np.ndarray) -> np.ndarray:
    return np.min(np.stack([np.asarray(o.signed_distance(p), dtype=float) for o in scene.obstacles]), axis=0) \
        - scene.robot.r


# ======================================================================================
# clearance, nearest boundary and the start/goal check
# ======================================================================================
@pytest.mark.parametrize("seed, n, kinds, count", [
    (0, 1, CLOSED + GENERIC, 300), (1, 2, GENERIC, 300), (2, 9, CLOSED + GENERIC, 400),
    (3, 40, CLOSED + GENERIC, 400), (4, 120, CLOSED, 1500), (5, 300, CLOSED, 900)])
def test_clearance_equals_the_all_obstacles_minimum(seed, n, kinds, count):
    scene = _scene(seed, n, kinds)
    rng = np.random.default_rng(100 + seed)
    p = _points(scene, rng, count)
    got = scene.clearance(p)
    assert np.array_equal(got, _all_min_clearance(scene, p))
    assert np.any(got < 0) and np.any(got > 0)              # points inside and outside were drawn
    q = p[:60].reshape(3, 20, 2)                            # any leading shape, and configurations
    assert np.array_equal(scene.clearance(q), got[:60].reshape(3, 20))
    conf = np.column_stack([p[:50], rng.uniform(-3, 3, 50)])
    assert np.array_equal(scene.clearance(conf), got[:50])
    assert np.array_equal(scene.is_free(p[:200]), got[:200] >= -1e-12 * np.maximum(0.6, np.max(np.abs(p[:200]), 1)))
    for x in p[::count // 12]:                              # one point (shape (2,)), as one point is evaluated
        assert float(scene.clearance(x)) == min(float(o.signed_distance(x)) for o in scene.obstacles) - scene.robot.r


def test_clearance_far_from_the_origin_and_non_finite_points():
    scene = _scene(6, 50, CLOSED, offset=(3e6, -2e6))
    rng = np.random.default_rng(6)
    p = np.concatenate([_points(scene, rng, 600), [[np.nan, 0.0], [np.inf, 1.0], [0.0, -np.inf], [1e300, 1e300]]])
    with np.errstate(all="ignore"):
        assert np.array_equal(scene.clearance(p), _all_min_clearance(scene, p), equal_nan=True)
    assert float(scene.clearance([3e6, -2e6])) == float(_all_min_clearance(scene, np.array([[3e6, -2e6]]))[0])
    assert scene.clearance(np.zeros((0, 2))).shape == (0,)


@pytest.mark.parametrize("seed, n, kinds", [(7, 1, GENERIC), (8, 12, CLOSED + GENERIC), (9, 70, CLOSED)])
def test_nearest_boundary_is_the_all_obstacles_argmin(seed, n, kinds):
    scene = _scene(seed, n, kinds)
    rng = np.random.default_rng(seed)
    for p in _points(scene, rng, 18):
        m = np.abs([float(scene.grown(i).signed_distance(p)) for i in range(n)])
        assert scene.nearest_boundary(p) == (int(np.argmin(m)), float(m[np.argmin(m)]))
        assert scene.nearest_boundary((*p, 0.3)) == scene.nearest_boundary(p)


def test_start_and_goal_check_names_the_same_obstacle_as_the_scan():
    scene = _scene(10, 80, CLOSED)
    shapes = list(enumerate(scene.obstacles))
    rng = np.random.default_rng(10)
    refused = 0
    for p in _points(scene, rng, 90):
        msgs = []
        for index in (None, scene._index()):
            try:
                _check_free(shapes, scene.robot.r, (p[0], p[1], 0.0), "start", index)
                msgs.append(None)
            except InvalidSceneError as exc:
                msgs.append(str(exc))
        assert msgs[0] == msgs[1]
        refused += msgs[0] is not None
    assert 0 < refused < 90
    q = next(p for p in _points(scene, rng, 60) if float(scene.clearance(p)) < 0)
    with pytest.raises(InvalidSceneError) as exc:
        Scene(ROBOT, scene.obstacles, start=(q[0], q[1], 0.0))
    with pytest.raises(InvalidSceneError) as ref:
        _check_free(shapes, scene.robot.r, (q[0], q[1], 0.0), "start")
    assert str(exc.value) == str(ref.value)


# ======================================================================================
# the detour bound
# ======================================================================================
def _all_obstacles_lengths(db: DetourBound, a, b) -> np.ndarray:
    """The bound with every obstacle tested against every segment (the loop of DetourBound before the index)."""
    a, b = np.broadcast_arrays(np.atleast_2d(np.asarray(a, dtype=float))[..., :2],
                               np.atleast_2d(np.asarray(b, dtype=float))[..., :2])
    d = b - a
    L = np.hypot(d[:, 0], d[:, 1])
    out = L.copy()
    ok = L > 0
    for c, R in db.discs:
        t = np.clip(np.einsum("ij,ij->i", c - a, d) / np.where(ok, L * L, 1.0), 0.0, 1.0)
        idx = np.nonzero(ok & (np.hypot(*(a + t[:, None] * d - c).T) < R))[0]
        if len(idx):
            out[idx] = np.maximum(out[idx], _around_disc(c, R, a[idx], b[idx]))
    for v, cum, c, size in db.polys:
        t = np.clip(np.einsum("ij,ij->i", c - a, d) / np.where(ok, L * L, 1.0), 0.0, 1.0)
        idx = np.nonzero(ok & (np.hypot(*(a + t[:, None] * d - c).T) < size))[0]
        if len(idx):
            out[idx] = np.maximum(out[idx], _detour(v, cum, a[idx], b[idx], L[idx]))
    return out


def _segments(scene: Scene, rng, count: int):
    x0, y0, x1, y1 = scene.bounds
    a = rng.uniform([x0, y0], [x1, y1], (count, 2))
    b = rng.uniform([x0, y0], [x1, y1], (count, 2))
    short = count // 3
    b[:short] = a[:short] + rng.normal(0, 3.0, (short, 2))               # local pieces
    b[short:short + 5] = a[short:short + 5]                               # zero length
    a[-count // 10:] = _points(scene, rng, count // 10 + 3)[:count // 10]  # from near, inside and far points
    return a, b


@pytest.mark.parametrize("seed, n, kinds, count", [
    (11, 3, CLOSED, 2000), (12, 20, CLOSED + GENERIC, 3000), (13, 120, CLOSED, 4000),
    (14, 300, ("disc", "capsule", "polygon"), 1800)])
def test_detour_lengths_equal_the_all_obstacles_loop(seed, n, kinds, count):
    scene = _scene(seed, n, kinds)
    db = DetourBound(scene)
    rng = np.random.default_rng(seed)
    a, b = _segments(scene, rng, count)
    got = db.lengths(a, b)
    assert np.array_equal(got, _all_obstacles_lengths(db, a, b))
    assert np.mean(got > np.hypot(*(b - a).T)) > 0.1                      # many segments do meet obstacles
    # fans (one end shared), both ways round
    assert np.array_equal(db.lengths(a[0], b), _all_obstacles_lengths(db, a[0], b))
    assert np.array_equal(db.lengths(a, b[-1]), _all_obstacles_lengths(db, a, b[-1]))
    if n >= 16:                                                           # the grid path is taken
        grid = db._grid()
        assert grid is not None and 1e-9 * grid.magnitude(a, b) < 0.5 * grid.margin


def test_detour_lengths_far_from_the_origin_and_non_finite():
    scene = _scene(15, 40, ("disc", "ellipse", "rounded_box"), offset=(-4e5, 7e5))
    db = DetourBound(scene)
    rng = np.random.default_rng(15)
    a, b = _segments(scene, rng, 2000)
    a[:3] = [[np.nan, 0.0], [np.inf, 7e5], [1e300, -1e300]]
    with np.errstate(all="ignore"):
        assert np.array_equal(db.lengths(a, b), _all_obstacles_lengths(db, a, b), equal_nan=True)
    assert np.array_equal(db.lengths(a[3:], b[3:]), _all_obstacles_lengths(db, a[3:], b[3:]))
    with np.errstate(all="ignore"):                                       # one NaN end among finite segments
        assert np.array_equal(db.lengths(a[:1], b[:1]), [np.nan], equal_nan=True)
        got = db.lengths(a[[0] + list(range(3, 400))], b[[0] + list(range(3, 400))])
    assert np.isnan(got[0]) and np.array_equal(got[1:], _all_obstacles_lengths(db, a[3:400], b[3:400]))


# ======================================================================================
# the generator
# ======================================================================================
def _brute_random_scene(seed: int, n: int, *, b=0.5, r=0.6, density=0.08, margin=0.05, tries=200) -> Scene:
    """random_scene as first written: every draw validated as a whole new Scene; start and goal by a full scan."""
    rng = np.random.default_rng(seed)
    robot = Robot(b, r)
    side = max(8.0, math.sqrt(n * math.pi / density))
    lo, hi = -0.5 * side, 0.5 * side
    obstacles: list = []
    for i in range(n):
        for _ in range(tries):
            kind = KINDS[int(rng.integers(len(KINDS)))]
            shape = _shape(kind, rng, rng.uniform(lo, hi, size=2), 1.0)
            try:
                Scene(robot, tuple(obstacles) + (shape,))
            except InvalidSceneError:
                continue
            obstacles.append(shape)
            break
        else:
            raise AssertionError("could not place")
    ends = []
    for x0 in (lo - 1.0, hi - 1.0):
        for _ in range(tries):
            p = np.array([x0 + rng.uniform(0, 2), rng.uniform(lo, hi)])
            if not obstacles or min(float(o.signed_distance(p)) for o in obstacles) - r >= margin:
                ends.append((float(p[0]), float(p[1]), float(rng.uniform(-math.pi, math.pi))))
                break
        else:
            raise AssertionError("no free end")
    return Scene(robot, tuple(obstacles), bounds=(lo - 2, lo - 2, hi + 2, hi + 2), start=ends[0], goal=ends[1])


def _assert_same_scene(seed, n):
    got, ref = random_scene(seed, n), _brute_random_scene(seed, n)
    assert got.obstacles == ref.obstacles
    assert (got.start, got.goal, got.bounds) == (ref.start, ref.goal, ref.bounds)
    assert got.name == f"random_{seed}_{n}"


@pytest.mark.parametrize("seed, n", [(0, 0), (1, 1), (2, 4), (3, 9), (4, 16), (5, 25), (6, 30), (7, 30)])
def test_random_scene_equals_the_whole_scene_placement(seed, n):
    _assert_same_scene(seed, n)


@pytest.mark.slow
@pytest.mark.parametrize("seed, n", [(8, 60), (9, 100), (10, 150)])
def test_random_scene_equals_the_whole_scene_placement_larger(seed, n):
    _assert_same_scene(seed, n)


def test_random_scene_caches_an_index_equal_to_a_fresh_one():
    scene = random_scene(3, 40)
    fresh = Scene(scene.robot, scene.obstacles, bounds=scene.bounds)
    p = _points(scene, np.random.default_rng(3), 300)
    assert np.array_equal(scene.clearance(p), fresh.clearance(p))
    assert np.array_equal(scene._index().centres, fresh._index().centres)
