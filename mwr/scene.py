"""Scenes: a robot, convex obstacles, drawing bounds and an optional query; validation and JSON.

A :class:`Scene` holds the physical obstacles O_i; the planner works with the grown
obstacles P_i = O_i ⊕ disc(r) (seed eq. 5), whose boundaries :meth:`Scene.grown`
returns. The method needs the P_i pairwise disjoint, so a scene is validated when it
is built: every rule broken raises an :mod:`mwr.errors` exception naming the
obstacle(s) and the numbers.

Rules
-----
* ``robot`` is a :class:`~mwr.robot.Robot` (which enforces 0 < b < r);
* ``obstacles`` is a sequence (possibly empty: a free scene) of
  :class:`~mwr.geometry.base.ConvexShape`; indices in messages are 0-based, as in
  the JSON list ``obstacles[i]``;
* the grown obstacles are pairwise disjoint: dist(O_i, O_j) > 2r, strictly (touching
  grown obstacles, dist = 2r, are rejected too);
* ``start`` and ``goal``, when given, are finite (x, y, θ) whose centre is free:
  sd((x, y), O_i) ≥ r for every i. A centre at distance exactly r (the robot touching
  an obstacle, the centre on ∂P_i) is allowed: the free space is closed. A rounding
  allowance of ``CONTACT_TOL``·max(r, |x|, |y|) = 1e-12·max(r, |x|, |y|) (relative, so
  the same for a scaled scene) lets points computed on ∂P_i pass; the planner uses the
  same rule;
* every length and coordinate (b, r, the obstacles' bounding boxes, start and goal
  positions) is 0 or of magnitude within [1e-100, 1e100] (``mwr._validate.MAX_MAGNITUDE``),
  so that squares and products stay finite floats; headings may be any finite angle;
* at most ``MAX_OBSTACLES`` = 100 000 obstacles;
* ``bounds`` (xmin, ymin, xmax, ymax) are for drawing and samplers only, never walls;
  by default the union of the grown obstacles' bounding boxes and of the robot discs at
  start and goal, padded by max(r, 5 % of the larger side).

Paths always exist between valid configurations. The free set of the centre is the
complement of the union of the open P_i; with the closed P̄_i pairwise disjoint
compact convex sets, this complement is connected (Alexander duality: the reduced
H̃_0 of ℝ² minus a compact set X equals Ȟ¹(X), which vanishes for a disjoint union of
convex sets), and the robot can follow any free curve made of straight segments and
arcs of ∂P_i (curvature ≤ 1/r < 1/b), rotating in place at the corners. Even touching
grown obstacles would not enclose anything: the contact point is free and the common
tangent there lets the robot pass along ∂P_i then ∂P_j. So a start cannot be enclosed
in a valid scene; see the shipped scene ``enclosed_start`` and :class:`Query`.

JSON schema (see :func:`load_scene`)::

    {"name": "...", "description": "...",
     "robot": {"b": 0.5, "r": 0.6},
     "obstacles": [{"type": "disc", "center": [0, 0], "radius": 1.0},
                   {"type": "polygon", "vertices": [[2, 0], [3, 0], [3, 1]]},
                   {"type": "ellipse", "center": [5, 1], "axes": [1.0, 0.5], "angle": 0.3}],
     "bounds": [-3, -3, 8, 4],
     "start": [-2, 0, 0], "goal": [7, 0, 0],
     "queries": [{"name": "...", "start": [...], "goal": [...], "valid": true, "description": "..."}]}

Only ``robot`` is required; ``obstacles`` defaults to none. Unknown fields are errors
(they are usually typos), in obstacles too (the fields of each type are
``mwr.geometry.registry.SHAPE_FIELDS``). A file must be UTF-8 text, nested at most
``MAX_DEPTH`` = 32 levels, with integers that have a float value and strings without lone
surrogates. Every rule broken is reported: the exception's ``problems`` lists them, one
line each (``mwr validate`` prints them all), and its message is the first with a count of
the others.
"""

from __future__ import annotations

import json
import math
import os
import pathlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _validate
from .errors import InvalidConfigurationError, InvalidInputError, InvalidParameterError, InvalidSceneError, \
    InvalidShapeError, MwrError, combine, prefixed
from .geometry.base import ConvexShape
from .geometry.capsule import Capsule
from .geometry.disc import Disc
from .geometry.polygon import Polygon
from .geometry.boundary import GrownBoundary
from .geometry.distance import shape_distance
from .geometry.registry import SHAPE_TYPES, from_dict
from .geometry.rounded_box import RoundedBox
from .robot import Robot

__all__ = ["Scene", "Query", "load_scene", "CONTACT_TOL"]

CONTACT_TOL = 1e-12
"""Relative rounding allowance for "free": sd ≥ r − CONTACT_TOL·max(r, |x|, |y|).

The one tolerance for a start or goal touching an obstacle: scene validation,
:meth:`Scene.is_free` and :func:`mwr.plan` all use it.
"""

_FIELDS = ("name", "description", "robot", "obstacles", "bounds", "start", "goal", "queries")
_QUERY_FIELDS = ("name", "start", "goal", "valid", "description")


def _fmt(x: float, other: float | None = None) -> str:
    """x with 6 significant digits, more if needed to tell it apart from ``other``."""
    for digits in (6, 10, 14, 17):
        s = f"{x:.{digits}g}"
        if other is None or s != f"{other:.{digits}g}":
            return s
    return repr(float(x))


def _points(value) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InvalidConfigurationError("points", f"must be numeric points (..., 2) or configurations (..., 3), "
                                                  f"got {_show(value)}") from None


def _free_tol(r: float, p) -> float:
    """The rounding allowance of "free" at the point p: CONTACT_TOL·max(r, |x|, |y|) (scale-invariant)."""
    return CONTACT_TOL * max(r, abs(float(p[0])), abs(float(p[1])))


def _collect(errors: list, fn, *args):
    """``fn(*args)``, or None after appending its :class:`MwrError` to ``errors`` (so that every rule is reported)."""
    try:
        return fn(*args)
    except MwrError as exc:
        errors.append(exc)
        return None


def _text(value, label: str) -> str:
    """A string that can be printed and written as UTF-8 (no lone surrogates such as "\\ud800")."""
    if not isinstance(value, str):
        raise InvalidSceneError(f"{label} must be a string, got {type(value).__name__}")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise InvalidSceneError(f"{label} must be valid Unicode text: it holds the lone surrogate "
                                f"{value[exc.start]!r} at position {exc.start}") from None
    return value


def _check_free(shapes, r: float, q, label: str, index=None) -> None:
    """Raise if the robot centred at q is not free: sd((x, y), O_i) < r − CONTACT_TOL·max(r, |x|, |y|).

    ``shapes`` are (index, shape) pairs; the message names the nearest offending index.
    ``index``, an :class:`_ObstacleIndex` over exactly these shapes, finds the same nearest
    obstacle without evaluating the far ones.
    """
    for k in (0, 1):
        rule = _validate.magnitude_rule(float(q[k]))
        if rule is not None:
            raise InvalidConfigurationError(label, f"entry {k} {rule}")
    if not shapes:
        return
    p = np.array(q[:2], dtype=float)
    if index is not None and np.all(np.isfinite(p)):
        k, dk = index.first_min(p, lambda i: float(shapes[i][1].signed_distance(p)))
        d = {k: dk}
    else:
        d = np.array([float(o.signed_distance(p)) for _, o in shapes])
        k = int(np.argmin(d))
    if d[k] < r - _free_tol(r, p):
        where = "; the centre is inside the obstacle" if d[k] < 0 else ""
        raise InvalidSceneError(f"{label} is in collision with obstacle {shapes[k][0]} "
                                f"(distance {_fmt(d[k], r)} < r = {_fmt(r, d[k])}{where})")


MAX_OBSTACLES = 100_000
"""Most obstacles in one scene (a larger file is rejected at once: the planner's pair families grow as n²)."""


def _box(o: ConvexShape) -> tuple[float, float, float, float]:
    """The bounding box; closed forms for discs and polygons (a large file has many)."""
    if isinstance(o, Disc):
        (x, y), r = o.center, o.radius
        return x - r, y - r, x + r, y + r
    if isinstance(o, Polygon):
        v = np.asarray(o.vertices)
        return float(v[:, 0].min()), float(v[:, 1].min()), float(v[:, 0].max()), float(v[:, 1].max())
    return tuple(float(v) for v in o.bounding_box())


def _magnitude_problems(robot: Robot, shapes, boxes=None) -> list[str]:
    """b, r and the obstacles' bounding boxes within the magnitudes of ``mwr._validate.MAX_MAGNITUDE``."""
    out = []
    for key in ("b", "r"):
        rule = _validate.magnitude_rule(getattr(robot, key))
        if rule is not None:
            out.append(f"robot {key}: {rule}")
    for k, (i, o) in enumerate(shapes):
        if boxes is not None:
            box = boxes[k]
        else:
            try:
                with np.errstate(all="ignore"):
                    box = _box(o)
            except (ArithmeticError, ValueError) as exc:
                out.append(f"obstacle {i}: its bounding box cannot be computed ({exc})")
                continue
        if not all(math.isfinite(v) and abs(v) <= _validate.MAX_MAGNITUDE for v in box):
            out.append(f"obstacle {i}: its bounding box {tuple(box)} is not within ±{_validate.MAX_MAGNITUDE:g}")
        elif max(box[2] - box[0], box[3] - box[1]) < _validate.MIN_MAGNITUDE:
            out.append(f"obstacle {i}: its size {max(box[2] - box[0], box[3] - box[1]):g} is below "
                       f"{_validate.MIN_MAGNITUDE:g}")
    return out


MAX_LISTED_OVERLAPS = 20
"""Overlapping pairs listed one by one; past this many the check stops and says that more overlap."""


def _overlap_line(i: int, j: int, d: float, r: float) -> str:
    inside = f" (the obstacles themselves overlap by {_fmt(-d)})" if d < 0 else ""
    return (f"grown obstacles {i} and {j} overlap: their distance {_fmt(d, 2 * r)}{inside} is not more than "
            f"2r = {_fmt(2 * r, d)}; the method needs disjoint P_i")


def overlap_problems(shapes, r: float, boxes=None) -> list[str]:
    """One line per pair of grown obstacles that are not disjoint: dist(O_i, O_j) ≤ 2r.

    ``shapes`` are (index, shape) pairs. Broad phase: a k-d tree over the bounding circles
    of the bounding boxes (centre c_i, radius ρ_i) yields the pairs with
    |c_i − c_j| ≤ ρ_i + ρ_j + 2r (a superset of the overlapping ones, with a relative
    allowance of 1e-9 for rounding), then the box gap test; each remaining pair gets the
    exact :func:`~mwr.geometry.distance.shape_distance`. Pairs come in index order; after
    :data:`MAX_LISTED_OVERLAPS` of them the check stops with a last line saying that more
    pairs overlap.
    """
    n = len(shapes)
    if n < 2:
        return []
    from scipy.spatial import cKDTree

    boxes = np.array([_box(o) for _, o in shapes] if boxes is None else boxes, dtype=float)
    centres = 0.5 * (boxes[:, :2] + boxes[:, 2:])
    radii = 0.5 * np.hypot(boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1])
    if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(radii))):
        return ["an obstacle's bounding box is not finite; its coordinates are too large for the overlap check"]
    scale = 1.0 + 1e-9
    reach = (radii + radii.max() + 2 * r) * scale + 1e-300
    tree = cKDTree(centres)
    out: list[str] = []
    start = 0
    while start < n:
        # chunks of query points holding at most ~1e6 candidate indices (bounded memory for dense files)
        counts = tree.query_ball_point(centres[start:start + 256], reach[start:start + 256], return_length=True)
        stop = start + max(1, int(np.searchsorted(np.cumsum(counts), 1_000_000, side="right")))
        stop = min(stop, start + len(counts))
        hits = tree.query_ball_point(centres[start:stop], reach[start:stop])
        for i, js in zip(range(start, stop), hits):
            js = np.asarray(js, dtype=int)
            js = np.sort(js[js > i])
            if not len(js):
                continue
            near = np.hypot(*(centres[js] - centres[i]).T) <= (radii[js] + radii[i] + 2 * r) * scale
            a, bj = boxes[i], boxes[js[near]]
            gx = np.maximum(np.maximum(a[0] - bj[:, 2], bj[:, 0] - a[2]), 0.0)
            gy = np.maximum(np.maximum(a[1] - bj[:, 3], bj[:, 1] - a[3]), 0.0)
            for j in js[near][np.hypot(gx, gy) <= 2 * r]:
                d = shape_distance(shapes[i][1], shapes[int(j)][1]).distance
                if not d > 2 * r:
                    if len(out) == MAX_LISTED_OVERLAPS:
                        out.append(f"more than {MAX_LISTED_OVERLAPS} pairs of grown obstacles overlap; the check "
                                   f"stopped after listing {MAX_LISTED_OVERLAPS}")
                        return out
                    out.append(_overlap_line(shapes[i][0], shapes[int(j)][0], d, r))
        start = stop
    return out


def _bounding_circle(o: ConvexShape) -> tuple[float, float, float]:
    """(cx, cy, ρ) with O ⊂ disc(c, ρ), hence sd(p, O) ≥ |p − c| − ρ for every p.

    (Inside O, the disc of radius −sd(p) about p lies in O ⊂ disc(c, ρ), so
    |p − c| − sd(p) ≤ ρ; outside, dist(p, O) ≥ dist(p, disc(c, ρ)).) Closed forms for
    discs, polygons, capsules and rounded boxes; any other shape uses its support
    function h: max over O of |p − c| = max_θ (h(θ) − u(θ)·c), and on 256 equally spaced
    θ the maximum is within the factor cos(π/256) of it.
    """
    if isinstance(o, Disc):
        return float(o.center[0]), float(o.center[1]), float(o.radius)
    if isinstance(o, Polygon):
        v = np.asarray(o.vertices, dtype=float)
        c = v.mean(axis=0)
        return float(c[0]), float(c[1]), float(np.max(np.hypot(*(v - c).T)))
    if isinstance(o, Capsule):
        a, b = np.asarray(o.a, dtype=float), np.asarray(o.b, dtype=float)
        c = 0.5 * (a + b)
        return float(c[0]), float(c[1]), 0.5 * float(np.hypot(*(b - a))) + float(o.radius)
    if isinstance(o, RoundedBox):                  # inside its w × h rectangle
        return float(o.center[0]), float(o.center[1]), 0.5 * math.hypot(*o.size)
    x0, y0, x1, y1 = _box(o)
    c = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])
    theta = np.linspace(-math.pi, math.pi, 257)[:-1]
    h = np.asarray(o.support(theta), dtype=float) - (np.cos(theta) * c[0] + np.sin(theta) * c[1])
    return float(c[0]), float(c[1]), float(h.max()) / math.cos(math.pi / len(theta))


class _ObstacleIndex:
    """A k-d tree over the obstacles' bounding circles (centres c_j, radii ρ_j), for exact minima of sd.

    ``lower(p, j) = |p − c_j| − ρ_j ≤ sd(p, O_j)`` lets an obstacle be skipped at p when
    its lower bound exceeds a value already computed there by more than ``slack(p)``,
    1e-9·(|p|_∞ + S) with S = max_j (|c_j|_∞ + ρ_j): the rounding of ρ_j, of |p − c_j|
    and of the shapes' signed distances (closed forms, or root finding to adjacent
    floats) is far below it. A skipped obstacle's computed sd is then larger than that
    value, so the minimum (and the first index attaining it) is the all-obstacles one,
    bit for bit: the same ``signed_distance`` calls on the same points (in batches of at
    least two when the caller's batch has two or more, see :meth:`_evaluate`).
    """

    def __init__(self, obstacles):
        from scipy.spatial import cKDTree

        self.obstacles = obstacles
        circles = np.array([_bounding_circle(o) for o in obstacles], dtype=float).reshape(-1, 3)
        self.centres = circles[:, :2].copy()
        self.radii = circles[:, 2] * (1.0 + 1e-12)
        self.scale = float(np.max(np.max(np.abs(self.centres), axis=1) + self.radii, initial=0.0))
        self.tree = cKDTree(self.centres)

    def slack(self, p: np.ndarray) -> np.ndarray:
        return 1e-9 * (np.max(np.abs(p), axis=-1) + self.scale) + 1e-300

    def candidates(self, p: np.ndarray, bound: np.ndarray, k: int = 8):
        """(point rows, obstacles) of every pair with |p − c_j| − ρ_j ≤ bound(p), grouped by obstacle.

        The k nearest centres first, k growing ×4 for the points whose k-th centre is
        still within reach (bound + max ρ); points needing more than a quarter of the
        obstacles are scanned obstacle by obstacle (no (points × obstacles) array).
        """
        n = len(self.obstacles)
        reach = bound + self.radii.max()
        rows, cols = [], []
        todo = np.nonzero(reach >= 0)[0]
        while len(todo):
            if 4 * k > n:                                     # a linear scan for the remaining points
                q = p[todo]
                for j in range(n):
                    hit = np.hypot(*(q - self.centres[j]).T) - self.radii[j] <= bound[todo]
                    rows.append(todo[hit])
                    cols.append(np.full(int(hit.sum()), j))
                break
            dist, nn = self.tree.query(p[todo], k=k)
            ok = dist - self.radii[np.minimum(nn, n - 1)] <= bound[todo, None]
            ok &= nn < n
            r_, c_ = np.nonzero(ok)
            rows.append(todo[r_])
            cols.append(nn[r_, c_])
            todo = todo[dist[:, -1] <= reach[todo]]          # the k-th centre within reach: there may be more
            k *= 4
        rows = np.concatenate(rows) if rows else np.zeros(0, dtype=int)
        cols = np.concatenate(cols) if cols else np.zeros(0, dtype=int)
        order = np.argsort(cols, kind="stable")
        return rows[order], cols[order]

    def min_sd(self, p: np.ndarray, single=None, rows: int | None = None) -> np.ndarray:
        """min_j sd(p, O_j) for finite points (P, 2), equal bit for bit to the all-obstacles minimum.

        ``single``, for P = 1, is the point as the caller gave it (shape (2,)): shapes are
        then called with it, as the all-obstacles evaluation would be (a 0-d evaluation
        may round differently from a batch of one). ``rows`` is the size of the caller's
        batch (default P), which decides whether a lone point is evaluated as a batch.
        """
        n = len(self.obstacles)
        best = np.full(len(p), np.inf)
        if not len(p):
            return best
        single = single if len(p) == 1 else None
        batch = (len(p) if rows is None else rows) > 1
        dist, nn = self.tree.query(p, k=min(n, 4))
        dist, nn = dist.reshape(len(p), -1), nn.reshape(len(p), -1)
        first = nn[np.arange(len(p)), np.argmin(dist - self.radii[nn], axis=1)]
        self._evaluate(p, single, batch, best, np.arange(len(p)), first, sort=True)
        pts, cols = self.candidates(p, best + self.slack(p))
        keep = cols != first[pts]
        self._evaluate(p, single, batch, best, pts[keep], cols[keep])
        return best

    def first_min(self, p: np.ndarray, value, shift: float = 0.0, absolute: bool = False) -> tuple[int, float]:
        """(i, v): the first index i minimising value(i), and v, for one finite point p.

        ``value(i)`` is sd(p, O_i) + shift (≥ ℓ_i = |p − c_i| − ρ_i + shift), or with
        ``absolute`` its absolute value (≥ max(ℓ_i, 0)); obstacles are evaluated in
        increasing order of that lower bound until it exceeds the best value by more than
        the slack, so the skipped ones are larger and the answer is that of ``argmin`` over
        all obstacles.
        """
        lower = np.hypot(*(p - self.centres).T) - self.radii + shift
        if absolute:
            lower = np.maximum(lower, 0.0)
        slack = float(self.slack(p))
        best, best_i = math.inf, -1
        for i in np.argsort(lower, kind="stable"):
            if lower[i] > best + slack:
                break
            v = value(int(i))
            if best_i < 0 or v < best or (v == best and i < best_i):
                best, best_i = v, int(i)
        return best_i, best

    def _evaluate(self, p, single, batch: bool, best, rows, cols, sort: bool = False) -> None:
        """best[rows] ← min(best[rows], sd(p[rows], O_cols)), one ``signed_distance`` call per obstacle."""
        if sort:
            order = np.argsort(cols, kind="stable")
            rows, cols = rows[order], cols[order]
        cut = np.flatnonzero(np.diff(cols)) + 1
        for rs, js in zip(np.split(rows, cut), np.split(cols, cut)):
            if not len(rs):
                continue
            o = self.obstacles[int(js[0])]
            if single is not None:
                vals = np.asarray(o.signed_distance(single), dtype=float).reshape(1)
            elif len(rs) == 1 and batch:
                # a batch of one point takes other code paths (numpy's matmul turns a 1-row product into a
                # matrix-vector one, rounded differently): the point twice is a batch like the caller's
                vals = np.asarray(o.signed_distance(p[[rs[0], rs[0]]]), dtype=float)[:1]
            else:
                vals = np.asarray(o.signed_distance(p[rs]), dtype=float)
            best[rs] = np.minimum(best[rs], vals)


_INDEX_MIN_OBSTACLES = 32
"""From this many obstacles, scene validation checks start, goal and queries through the index."""


def _all_obstacles_min_sd(obstacles, p: np.ndarray) -> np.ndarray:
    """min_j sd(p, O_j) evaluating every obstacle at every point (the reference for the index; O(n·P))."""
    return np.min(np.stack([np.asarray(o.signed_distance(p), dtype=float) for o in obstacles]), axis=0)


@dataclass(frozen=True)
class Query:
    """A named start/goal pair stored with a scene (JSON ``queries``).

    ``valid=False`` marks a query that is invalid on purpose (for example a goal in
    collision, to show the error the planner reports); it is stored without the
    collision check, and :meth:`Scene.query` raises the validation error for it.
    Valid queries are checked when the scene is built.
    """

    name: str
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    valid: bool = True
    description: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise InvalidSceneError(f"a query name must be a non-empty string, got {self.name!r}")
        _text(self.name, "a query name")
        object.__setattr__(self, "start", _validate.configuration(self.start, f"query {self.name!r}: start"))
        object.__setattr__(self, "goal", _validate.configuration(self.goal, f"query {self.name!r}: goal"))
        if not isinstance(self.valid, bool):
            raise InvalidSceneError(f"query {self.name!r}: 'valid' must be true or false, got {self.valid!r}")
        _text(self.description, f"query {self.name!r}: description")

    def to_dict(self) -> dict:
        d = {"name": self.name, "start": list(self.start), "goal": list(self.goal)}
        if not self.valid:
            d["valid"] = False
        if self.description:
            d["description"] = self.description
        return d


@dataclass(frozen=True)
class Scene:
    """A robot among convex obstacles, validated for the method (see the module docstring).

    Parameters
    ----------
    robot : Robot
    obstacles : sequence of ConvexShape
        The physical obstacles O_i (stored as a tuple).
    bounds : (xmin, ymin, xmax, ymax), optional
        For drawing and samplers, not walls; computed when omitted.
    start, goal : (x, y, θ), optional
        A query; must be free.
    name, description : str
    queries : sequence of Query (or dicts with its fields)

    Raises
    ------
    InvalidSceneError
        Overlapping grown obstacles, start or goal in collision, a non-shape obstacle.
    InvalidConfigurationError
        A malformed or non-finite start or goal.

    Examples
    --------
    >>> from mwr import Robot
    >>> from mwr.geometry import Disc
    >>> scene = Scene(Robot(0.5, 0.6), [Disc((0, 0), 1.0)], start=(-3, 0, 0), goal=(3, 0, 0))
    >>> float(scene.clearance([2.0, 0.0]))
    0.4
    >>> Scene(Robot(0.5, 0.6), [Disc((0, 0), 1.0), Disc((2.5, 0), 1.0)])
    Traceback (most recent call last):
    ...
    mwr.errors.InvalidSceneError: grown obstacles 0 and 1 overlap: their distance 0.5 is not more than 2r = 1.2; ...
    """

    robot: Robot
    obstacles: tuple[ConvexShape, ...] = ()
    bounds: tuple[float, float, float, float] | None = None
    start: tuple[float, float, float] | None = None
    goal: tuple[float, float, float] | None = None
    name: str = ""
    description: str = ""
    queries: tuple[Query, ...] = ()
    _bounds_given: bool = field(default=False, init=False, repr=False, compare=False)
    _grown: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.robot, Robot):
            raise InvalidSceneError(f"robot must be a mwr.Robot, got {type(self.robot).__name__}")
        if isinstance(self.obstacles, (str, bytes, dict)) or not hasattr(self.obstacles, "__iter__"):
            raise InvalidSceneError(
                f"obstacles must be a sequence of convex shapes, got {type(self.obstacles).__name__}")
        obstacles = tuple(self.obstacles)
        errors: list[MwrError] = []
        for i, o in enumerate(obstacles):
            if not isinstance(o, ConvexShape):
                errors.append(InvalidSceneError(f"obstacle {i} is not a convex shape: got {type(o).__name__}"))
        object.__setattr__(self, "obstacles", obstacles)
        for label in ("name", "description"):
            _collect(errors, _text, getattr(self, label), label)
        if len(obstacles) > MAX_OBSTACLES:
            raise InvalidSceneError(f"obstacles: {len(obstacles)} are more than the {MAX_OBSTACLES} a scene may hold")
        shapes = [(i, o) for i, o in enumerate(obstacles) if isinstance(o, ConvexShape)]
        boxes = None
        try:
            with np.errstate(all="ignore"):
                boxes = [_box(o) for _, o in shapes]
        except (ArithmeticError, ValueError):
            pass                                # _magnitude_problems names the obstacle
        magnitudes = _magnitude_problems(self.robot, shapes, boxes)
        errors += [InvalidSceneError(m) for m in magnitudes]
        if magnitudes:                          # no geometry with numbers out of range
            shapes = boxes = []
        index = None
        if len(shapes) >= _INDEX_MIN_OBSTACLES and len(shapes) == len(obstacles) and (
                self.start is not None or self.goal is not None or self.queries):
            index = self._index()               # the start, goal and query checks look only at near obstacles
        errors += [InvalidSceneError(m) for m in overlap_problems(shapes, self.robot.r, boxes)]
        for label in ("start", "goal"):
            q = getattr(self, label)
            if q is not None:
                q = _collect(errors, _validate.configuration, q, label)
                if q is not None:
                    _collect(errors, _check_free, shapes, self.robot.r, q, label, index)
                    object.__setattr__(self, label, q)
        queries = []
        for k, q in enumerate(tuple(self.queries)):
            if isinstance(q, dict):
                q = _collect(errors, _query_from_dict, q, f"queries[{k}]")
                if q is None:
                    continue
            if not isinstance(q, Query):
                errors.append(InvalidSceneError(f"queries[{k}] is not a Query: got {type(q).__name__}"))
                continue
            if q.valid:
                _collect(errors, _check_free, shapes, self.robot.r, q.start, f"query {q.name!r}: start", index)
                _collect(errors, _check_free, shapes, self.robot.r, q.goal, f"query {q.name!r}: goal", index)
            queries.append(q)
        names = [q.name for q in queries]
        if len(set(names)) != len(names):
            dup = next(n for n in names if names.count(n) > 1)
            errors.append(InvalidSceneError(f"queries: the name {dup!r} is used twice"))
        object.__setattr__(self, "queries", tuple(queries))
        if self.bounds is not None:
            bounds = _collect(errors, _bounds, self.bounds, "bounds")
            object.__setattr__(self, "bounds", bounds)
            object.__setattr__(self, "_bounds_given", True)
        if errors:
            raise combine(errors)
        if self.bounds is None:
            object.__setattr__(self, "bounds", self._default_bounds())

    # --- validation -----------------------------------------------------------------
    def _check_free(self, q, label: str) -> None:
        index = self._index() if len(self.obstacles) >= _INDEX_MIN_OBSTACLES else None
        _check_free(list(enumerate(self.obstacles)), self.robot.r, q, label, index)

    def _default_bounds(self) -> tuple[float, float, float, float]:
        r = self.robot.r
        boxes = [o.bounding_box() for o in self.obstacles]
        for q in (self.start, self.goal, *(p for qq in self.queries for p in (qq.start, qq.goal))):
            if q is not None:
                boxes.append((q[0], q[1], q[0], q[1]))
        if not boxes:
            return (-5.0 * r, -5.0 * r, 5.0 * r, 5.0 * r)
        arr = np.array(boxes)
        lo = arr[:, :2].min(axis=0) - r
        hi = arr[:, 2:].max(axis=0) + r
        pad = max(r, 0.05 * float(np.max(hi - lo)))
        return (float(lo[0] - pad), float(lo[1] - pad), float(hi[0] + pad), float(hi[1] + pad))

    # --- queries on the scene -------------------------------------------------------------
    def grown(self, i: int) -> GrownBoundary:
        """∂P_i, the boundary of obstacle i grown by r (built once, then cached)."""
        if not isinstance(i, (int, np.integer)) or isinstance(i, bool) or not -len(self.obstacles) <= i < len(
                self.obstacles):
            raise InvalidParameterError("i", f"must be an obstacle index in [0, {len(self.obstacles)}), got {i!r}")
        i = int(i) % len(self.obstacles)
        if i not in self._grown:
            self._grown[i] = GrownBoundary(self.obstacles[i], self.robot.r)
        return self._grown[i]

    def clearance(self, points) -> np.ndarray:
        """min_i sd(p, O_i) − r for points (..., 2) or configurations (..., 3); +inf without obstacles.

        ≥ 0 exactly where the robot centred at p is free (touching allowed). Each point
        evaluates only the obstacles whose bounding circles can beat the nearest one
        (:class:`_ObstacleIndex`); the minimum is the all-obstacles one, bit for bit.
        """
        p = _points(points)
        if p.ndim == 0 or p.shape[-1] not in (2, 3):
            raise InvalidConfigurationError(
                "points", f"must have shape (..., 2) or (..., 3) (configurations), got shape {p.shape}")
        p = p[..., :2]
        if not self.obstacles:
            return np.full(p.shape[:-1], np.inf)
        flat = p.reshape(-1, 2)
        d = np.empty(len(flat))
        fin = np.all(np.abs(flat) <= 1e150, axis=1)    # finite, and squares that do not overflow in the k-d tree
        d[fin] = self._index().min_sd(flat[fin], single=p if p.ndim == 1 else None, rows=len(flat))
        if not np.all(fin):                         # NaN, ±inf or huge coordinates: every obstacle, as the definition
            d[~fin] = _all_obstacles_min_sd(self.obstacles, flat[~fin])
        return d.reshape(p.shape[:-1]) - self.robot.r

    def _index(self) -> _ObstacleIndex:
        """The k-d tree over the obstacles' bounding circles (built once, then cached)."""
        if "index" not in self._cache:
            self._cache["index"] = _ObstacleIndex(self.obstacles)
        return self._cache["index"]

    def nearest_boundary(self, point) -> tuple[int, float]:
        """(i, |m_i(p)|) for the grown obstacle whose boundary ∂P_i is nearest to the point (x, y[, θ]).

        m_i is the signed distance to ∂P_i (:meth:`grown`); the planner uses this to find
        which obstacle a junction of a path touches.
        """
        p = np.asarray(point, dtype=float)[:2]
        n = len(self.obstacles)
        if n == 0 or not np.all(np.isfinite(p)):
            m = np.abs([float(self.grown(i).signed_distance(p)) for i in range(n)])
            i = int(np.argmin(m))
            return i, float(m[i])
        # m_i ≥ |p − c_i| − ρ_i − r, so |m_i| ≥ max(0, that): see _ObstacleIndex.first_min
        return self._index().first_min(p, lambda i: abs(float(self.grown(i).signed_distance(p))), -self.robot.r,
                                       absolute=True)

    def is_free(self, q):
        """Whether the robot centred at q (x, y[, θ]) is free (touching allowed, rounding allowance included).

        Returns a bool for one point, an array of bools for a batch.
        """
        p = _points(q)
        c = self.clearance(p)
        scale = np.maximum(self.robot.r, np.max(np.abs(p[..., :2]), axis=-1))
        out = c >= -CONTACT_TOL * scale
        return bool(out) if np.ndim(out) == 0 else out

    def with_start_goal(self, start, goal) -> "Scene":
        """The same scene with a new query (validated; default bounds are recomputed)."""
        return self._rebuild(start=start, goal=goal)

    def query(self, name: str) -> "Scene":
        """The scene with the start and goal of the stored query ``name`` (raises for an invalid one)."""
        for q in self.queries:
            if q.name == name:
                return self.with_start_goal(q.start, q.goal)
        known = ", ".join(repr(q.name) for q in self.queries) or "none"
        raise InvalidParameterError("name", f"no query {name!r} in this scene; known: {known}")

    def moved(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "Scene":
        """Image of the whole scene under p ↦ R(angle) p + translation (headings turn by angle)."""
        angle = _validate.finite(angle, "angle")
        t = _validate.point(translation, "translation")
        c, s = math.cos(angle), math.sin(angle)

        def conf(q):
            if q is None:
                return None
            return (c * q[0] - s * q[1] + t[0], s * q[0] + c * q[1] + t[1], q[2] + angle)

        bounds = None
        if self._bounds_given:
            x0, y0, x1, y1 = self.bounds
            corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]) @ np.array([[c, s], [-s, c]]) + t
            bounds = (*corners.min(axis=0), *corners.max(axis=0))
        return self._rebuild(obstacles=[o.moved(angle, t) for o in self.obstacles], bounds=bounds,
                             start=conf(self.start), goal=conf(self.goal),
                             queries=[Query(q.name, conf(q.start), conf(q.goal), q.valid, q.description)
                                      for q in self.queries])

    def scaled(self, s: float) -> "Scene":
        """The scene scaled by s > 0 about the origin: b, r, obstacles, bounds and positions (headings kept).

        Every cost scales by s. Shapes with a ``scaled(s)`` method use it; disc, polygon
        and ellipse (and the other known JSON types, see ``_LENGTH_FIELDS``) are scaled
        here through their JSON form.
        """
        s = _validate.positive(s, "s (scale factor)")

        def conf(q):
            return None if q is None else (s * q[0], s * q[1], q[2])

        bounds = tuple(s * v for v in self.bounds) if self._bounds_given else None
        obstacles = [_scale_shape(o, s, f"obstacle {i}") for i, o in enumerate(self.obstacles)]
        return self._rebuild(robot=Robot(s * self.robot.b, s * self.robot.r), obstacles=obstacles, bounds=bounds,
                             start=conf(self.start), goal=conf(self.goal),
                             queries=[Query(q.name, conf(q.start), conf(q.goal), q.valid, q.description)
                                      for q in self.queries])

    def _rebuild(self, **changes) -> "Scene":
        kw = dict(robot=self.robot, obstacles=self.obstacles, bounds=self.bounds if self._bounds_given else None,
                  start=self.start, goal=self.goal, name=self.name, description=self.description,
                  queries=self.queries)
        kw.update(changes)
        return Scene(**kw)

    # --- JSON ---------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The JSON form (bounds only when they were given; default bounds are recomputed on load)."""
        d: dict[str, Any] = {}
        if self.name:
            d["name"] = self.name
        if self.description:
            d["description"] = self.description
        d["robot"] = {"b": self.robot.b, "r": self.robot.r}
        d["obstacles"] = [o.to_dict() for o in self.obstacles]
        if self._bounds_given:
            d["bounds"] = list(self.bounds)
        if self.start is not None:
            d["start"] = list(self.start)
        if self.goal is not None:
            d["goal"] = list(self.goal)
        if self.queries:
            d["queries"] = [q.to_dict() for q in self.queries]
        return d

    def to_json(self, path=None, indent: int | None = 2) -> str:
        """The JSON text of :meth:`to_dict`; also written to ``path`` when given."""
        text = json.dumps(self.to_dict(), indent=indent, allow_nan=False) + "\n"
        if path is not None:
            pathlib.Path(path).write_text(text)
        return text

    @classmethod
    def from_dict(cls, data: dict, source: str = "scene") -> "Scene":
        """Build a scene from its JSON form; errors are prefixed by ``source``."""
        return _scene_from_dict(data, source)


# --- loading ------------------------------------------------------------------------------
def load_scene(source, *, name: str | None = None) -> Scene:
    """Load a scene from a file path, a JSON string or a dict.

    Parameters
    ----------
    source : str, os.PathLike or dict
        A string whose first non-blank character is ``{`` is JSON text; any other
        string or path-like is a file name.
    name : str, optional
        The label that prefixes error messages (default: the path as given,
        ``"scene JSON"`` for text, ``"scene"`` for a dict).

    Raises
    ------
    InvalidSceneError
        An unreadable file, malformed JSON, a missing ``robot`` or a field of the wrong
        type, and every validation rule of :class:`Scene`.
    InvalidShapeError, InvalidParameterError, InvalidConfigurationError
        A bad obstacle, robot parameter or configuration; the message starts with the
        source and the field, e.g. ``scene.json: obstacles[2]: unknown type 'blob'``.

    Examples
    --------
    >>> scene = load_scene('{"robot": {"b": 0.5, "r": 0.6}, '
    ...                    '"obstacles": [{"type": "disc", "center": [0, 0], "radius": 1}]}')
    >>> len(scene.obstacles), scene.robot
    (1, Robot(b=0.5, r=0.6))
    >>> load_scene('{"robot": {"b": 0.5, "r": 0.6}, "obstacles": [{"type": "blob"}]}', name="scene.json")
    Traceback (most recent call last):
    ...
    mwr.errors.InvalidShapeError: scene.json: obstacles[0]: unknown type 'blob'; known: ...
    """
    if isinstance(source, dict):
        label = name or "scene"
        _check_depth(source, label)
        return _scene_from_dict(source, label)
    if isinstance(source, (bytes, bytearray)):
        label = name or "scene JSON"
        return _scene_from_dict(_parse(_decode(bytes(source), label), label), label)
    if isinstance(source, str) and source.lstrip().startswith("{"):
        return _scene_from_dict(_parse(source, name or "scene JSON"), name or "scene JSON")
    if isinstance(source, (str, os.PathLike)):
        label = name or str(source)
        try:
            data = pathlib.Path(source).read_bytes()
        except OSError as exc:
            raise InvalidSceneError(f"{label}: cannot read the scene file ({exc.strerror or exc})") from None
        except ValueError as exc:                       # e.g. a path with a NUL character
            raise InvalidSceneError(f"{label}: cannot read the scene file ({exc})") from None
        return _scene_from_dict(_parse(_decode(data, label), label), label)
    raise InvalidSceneError(
        f"load_scene needs a path, a JSON string or a dict, got {type(source).__name__}")


MAX_DEPTH = 32
"""Deepest nesting of JSON arrays and objects accepted in a scene (a shipped scene needs 4)."""


def _decode(data: bytes, label: str) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InvalidSceneError(f"{label}: the scene file is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                                f"{exc.start} cannot be decoded)") from None


def _text_depth(text: str) -> int:
    """The deepest nesting of [ and { in JSON text, string contents skipped (vectorised: a 50 MB file in ~0.3 s).

    Escaped characters are dropped first (only when the text has a backslash); the rest
    is inside a string where the count of preceding quotes is odd.
    """
    if "\\" in text:
        import re
        text = re.sub(r"\\.", "", text, flags=re.S)
    codes = np.frombuffer(text.encode("utf-8", "surrogatepass"), dtype=np.uint8)
    inside = np.bitwise_xor.accumulate(codes == ord('"'))          # odd number of quotes so far
    step = _BRACKET_STEP[codes]
    step[inside] = 0
    return int(np.max(np.cumsum(step, dtype=np.int32), initial=0))


_BRACKET_STEP = np.zeros(256, dtype=np.int8)
_BRACKET_STEP[[ord("["), ord("{")]] = 1
_BRACKET_STEP[[ord("]"), ord("}")]] = -1


def _check_depth(data, label: str) -> None:
    """Reject a dict nested deeper than MAX_DEPTH (iteratively, so that no recursion limit is reached)."""
    stack = [(data, 1)]
    while stack:
        v, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise InvalidSceneError(f"{label}: nested more than {MAX_DEPTH} levels deep (lists and objects); "
                                    f"a scene needs only a few")
        if isinstance(v, dict):
            stack.extend((x, depth + 1) for x in v.values())
        elif isinstance(v, (list, tuple)):
            stack.extend((x, depth + 1) for x in v)


class _BadNumber(str):
    """A JSON integer too large for a float (|n| ≥ 2^1024), kept as its text (floats such as 1e400 read as inf)."""

    def describe(self) -> str:
        t = str(self)
        digits = sum(c.isdigit() for c in t)
        shown = t if len(t) <= 24 else f"{t[:10]}…{t[-6:]}"
        return f"{shown} (a {digits}-digit integer, too large for a float)"


def _parse_int(text: str):
    if len(text) > 308 + (text[0] == "-"):            # |n| ≥ 1e308: no finite float (or too long for int())
        return _BadNumber(text)
    n = int(text)
    try:
        float(n)
    except OverflowError:
        return _BadNumber(text)
    return n


def _parse(text: str, label: str):
    depth = _text_depth(text)
    if depth > MAX_DEPTH:
        raise InvalidSceneError(f"{label}: nested {depth} levels deep (lists and objects); at most {MAX_DEPTH} "
                                f"are accepted")
    try:
        return json.loads(text, parse_int=_parse_int)
    except json.JSONDecodeError as exc:
        raise InvalidSceneError(f"{label}: not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None
    except RecursionError:
        raise InvalidSceneError(f"{label}: nested too deeply for the JSON parser") from None


def _is_number(x) -> bool:
    """A JSON number with a float value (bool excluded; an int too large for a float excluded).

    NaN and ±inf count as numbers here; the rules of each field then reject them as not finite.
    """
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return False
    try:
        float(x)
    except OverflowError:
        return False
    return True


def _show(value) -> str:
    """A short text of a JSON value for a message."""
    if isinstance(value, _BadNumber):
        return value.describe()
    if isinstance(value, int) and not isinstance(value, bool) and not _is_number(value):
        return f"an integer of {abs(value).bit_length()} bits (too large for a float)"
    if isinstance(value, float) and not math.isfinite(value):
        return f"{value} (not finite)"
    try:
        text = json.dumps(value, allow_nan=False)
    except (TypeError, ValueError, RecursionError):
        text = repr(value)
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    return text if len(text) <= 80 else text[:77] + "..."


def _numbers(value, label: str, n: int, error=InvalidSceneError) -> list:
    if not isinstance(value, list) or len(value) != n or not all(_is_number(v) for v in value):
        what = {2: "[x, y]", 3: "[x, y, theta]", 4: "[xmin, ymin, xmax, ymax]"}.get(n, f"{n} numbers")
        msg = f"must be a list of {n} numbers {what}, got {_show(value)}"
        bad = [v for v in value if not _is_number(v)] if isinstance(value, list) and len(value) == n else []
        if bad and isinstance(bad[0], (int, float, _BadNumber)) and not isinstance(bad[0], bool):
            msg += f": {_show(bad[0])}"
        raise error(label, msg) if issubclass(error, InvalidInputError) else error(f"{label}: {msg}")
    for k, v in enumerate(value[:2] if n == 3 else value):         # a heading may be any finite angle
        rule = _validate.magnitude_rule(float(v))
        if rule is not None:
            msg = f"entry {k} {rule}"
            raise error(label, msg) if issubclass(error, InvalidInputError) else error(f"{label}: {msg}")
    return value


def _string(d: dict, key: str, label: str) -> str:
    v = d.get(key, "")
    if not isinstance(v, str):
        raise InvalidSceneError(f"{label}: {key} must be a string, got {type(v).__name__}")
    return _text(v, f"{label}: {key}")


def _unknown(d: dict, known, label: str) -> None:
    unknown = [k for k in d if k not in known]
    if unknown:
        raise InvalidSceneError(f"{label}: unknown field {unknown[0]!r}; known: {', '.join(known)}")


def _query_from_dict(d, label: str) -> Query:
    if not isinstance(d, dict):
        raise InvalidSceneError(f"{label}: a query must be an object, got {type(d).__name__}")
    _unknown(d, _QUERY_FIELDS, label)
    for key in ("name", "start", "goal"):
        if key not in d:
            raise InvalidSceneError(f"{label}: missing the field {key!r}")
    if not isinstance(d["name"], str) or not d["name"]:
        raise InvalidSceneError(f"{label}: name must be a non-empty string, got {_show(d['name'])}")
    name = _text(d["name"], f"{label}: name")
    start = _numbers(d["start"], f"{label}: start", 3, InvalidConfigurationError)
    goal = _numbers(d["goal"], f"{label}: goal", 3, InvalidConfigurationError)
    valid = d.get("valid", True)
    if not isinstance(valid, bool):
        raise InvalidSceneError(f"{label}: valid must be true or false, got {_show(valid)}")
    return Query(name, start, goal, valid, _string(d, "description", label))


def _robot(d: dict, src: str) -> Robot:
    if "robot" not in d:
        raise InvalidSceneError(f"{src}: missing the field 'robot' (an object {{\"b\": ..., \"r\": ...}})")
    rd = d["robot"]
    if not isinstance(rd, dict):
        raise InvalidSceneError(f"{src}: robot must be an object {{\"b\": ..., \"r\": ...}}, got {type(rd).__name__}")
    for key in ("b", "r"):
        if key not in rd:
            raise InvalidSceneError(f"{src}: robot: missing the field {key!r}")
        if not _is_number(rd[key]):
            raise InvalidParameterError(f"{src}: robot: {key}", f"must be a number, got {_show(rd[key])}")
    _unknown(rd, ("b", "r"), f"{src}: robot")
    for key in ("b", "r"):
        rule = _validate.magnitude_rule(float(rd[key]))
        if rule is not None:
            raise InvalidParameterError(f"{src}: robot: {key}", rule)
    try:
        return Robot(rd["b"], rd["r"])
    except InvalidInputError as exc:
        raise type(exc)(f"{src}: robot: {exc.argument}", exc.rule) from None


def _obstacle(od, label: str) -> ConvexShape:
    if isinstance(od, dict) and isinstance(od.get("type"), str) and od["type"] in SHAPE_TYPES:
        _check_shape_json(od, label)
    try:
        return from_dict(od, name=label)
    except MwrError:
        raise
    except (KeyError, TypeError, ValueError, AttributeError, IndexError, OverflowError) as exc:
        kind = od.get("type") if isinstance(od, dict) else None
        raise InvalidShapeError(label, f"{_show(kind)}: {exc!r}") from None


def _scene_from_dict(d, src: str) -> Scene:
    """Parse every field, collecting each rule broken; then validate what parsed (every rule again)."""
    if not isinstance(d, dict):
        raise InvalidSceneError(f"{src}: a scene must be a JSON object, got {type(d).__name__}")
    errors: list[MwrError] = []
    _collect(errors, _unknown, d, _FIELDS, src)
    robot = _collect(errors, _robot, d, src)
    obs = d.get("obstacles", [])
    shapes: list[tuple[int, ConvexShape]] = []
    if not isinstance(obs, list):
        errors.append(InvalidSceneError(f"{src}: obstacles must be a list, got {type(obs).__name__}"))
        obs = []
    if len(obs) > MAX_OBSTACLES:
        raise InvalidSceneError(f"{src}: obstacles: {len(obs)} are more than the {MAX_OBSTACLES} a scene may hold")
    for i, od in enumerate(obs):
        o = _collect(errors, _obstacle, od, f"{src}: obstacles[{i}]")
        if o is not None:
            shapes.append((i, o))
    bounds = d.get("bounds")
    if bounds is not None:
        bounds = _collect(errors, _numbers, bounds, f"{src}: bounds", 4)
    confs = {}
    for key in ("start", "goal"):
        if d.get(key) is not None:
            confs[key] = _collect(errors, _numbers, d[key], f"{src}: {key}", 3, InvalidConfigurationError)
    qs = d.get("queries", [])
    queries = []
    if not isinstance(qs, list):
        errors.append(InvalidSceneError(f"{src}: queries must be a list, got {type(qs).__name__}"))
        qs = []
    for k, q in enumerate(qs):
        try:
            queries.append(_query_from_dict(q, f"queries[{k}]"))
        except MwrError as exc:
            errors.append(prefixed(exc, src))
    texts = [_collect(errors, _string, d, key, src) for key in ("name", "description")]
    if not errors:
        try:
            return Scene(robot, [o for _, o in shapes], bounds, confs.get("start"), confs.get("goal"),
                         texts[0], texts[1], tuple(queries))
        except MwrError as exc:
            raise prefixed(exc, src) from None
    magnitudes = [] if robot is None else _magnitude_problems(robot, shapes)
    errors += [InvalidSceneError(f"{src}: {m}") for m in magnitudes]
    if robot is not None and not magnitudes:      # what parsed is still validated, with the file's indices
        r = robot.r
        errors += [InvalidSceneError(f"{src}: {m}") for m in overlap_problems(shapes, r)]
        for key, q in confs.items():
            if q is not None:
                q = _collect(errors, _validate.configuration, q, f"{src}: {key}")
                if q is not None:
                    _collect(errors, _check_free, shapes, r, q, f"{src}: {key}")
        for q in queries:
            if q.valid:
                _collect(errors, _check_free, shapes, r, q.start, f"{src}: query {q.name!r}: start")
                _collect(errors, _check_free, shapes, r, q.goal, f"{src}: query {q.name!r}: goal")
    raise combine(errors)


def _check_shape_json(d: dict, label: str, depth: int = 0) -> None:
    """Obstacle fields other than ``type`` hold finite numbers, lists of them or nested shapes (no strings, booleans)."""
    def bad(v) -> str | None:
        if _is_number(v):
            rule = _validate.magnitude_rule(float(v))
            return None if rule is None else f"{_show(v)}: numbers {rule.replace(', got', ';')}"
        if isinstance(v, list):
            return next((b for b in map(bad, v) if b is not None), None)
        if isinstance(v, dict) and "type" in v:
            _check_shape_json(v, label, depth + 1)
            return None
        return _show(v)

    if depth > MAX_DEPTH:
        raise InvalidShapeError(label, f"shapes nested more than {MAX_DEPTH} deep")
    for key, v in d.items():
        if key == "type":
            continue
        b = bad(v)
        if b is not None:
            kind = d.get("type")
            raise InvalidShapeError(label, f"{kind if isinstance(kind, str) else _show(kind)}: the field {key!r} "
                                           f"must be numeric, got {b}")


def _bounds(value, label: str) -> tuple[float, float, float, float]:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidSceneError(f"{label} must be four numbers (xmin, ymin, xmax, ymax), got {value!r}") from None
    if arr.shape != (4,):
        raise InvalidSceneError(f"{label} must be four numbers (xmin, ymin, xmax, ymax), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidSceneError(f"{label} must be finite, got {tuple(float(v) for v in arr)}")
    if not (arr[0] < arr[2] and arr[1] < arr[3]):
        raise InvalidSceneError(f"{label} must have xmin < xmax and ymin < ymax, got {tuple(float(v) for v in arr)}")
    return tuple(float(v) for v in arr)


# --- scaling shapes -------------------------------------------------------------------------
_LENGTH_FIELDS: dict[str, tuple[str, ...]] = {
    "disc": ("center", "radius"),
    "polygon": ("vertices",),
    "ellipse": ("center", "axes"),
    "superellipse": ("center", "axes"),
    "capsule": ("a", "b", "radius"),
    "rounded_box": ("center", "size", "radius"),
    "hull": ("points",),
    "minkowski": (),
}
"""For shapes without a ``scaled`` method: the JSON fields that are lengths (scaled by s).

Other fields (angles, exponents) are kept; a field holding a shape (or a list of them)
is scaled recursively.
"""


def _scale_numbers(v, s: float):
    if isinstance(v, list):
        return [_scale_numbers(x, s) for x in v]
    if _is_number(v):
        return s * v
    return v


def _scale_json(d: dict, s: float, label: str) -> dict:
    kind = d.get("type")
    if kind not in _LENGTH_FIELDS:
        raise InvalidSceneError(
            f"{label} (type {kind!r}) cannot be scaled: the shape has no scaled(s) method and scene.py does not "
            f"know which of its fields are lengths (known: {', '.join(sorted(_LENGTH_FIELDS))})")
    out = {}
    for key, v in d.items():
        if key in _LENGTH_FIELDS[kind]:
            out[key] = _scale_numbers(v, s)
        elif isinstance(v, dict) and "type" in v:
            out[key] = _scale_json(v, s, f"{label}.{key}")
        elif isinstance(v, list) and v and all(isinstance(x, dict) and "type" in x for x in v):
            out[key] = [_scale_json(x, s, f"{label}.{key}[{k}]") for k, x in enumerate(v)]
        else:
            out[key] = v
    return out


def _scale_shape(shape: ConvexShape, s: float, label: str) -> ConvexShape:
    scaled = getattr(shape, "scaled", None)
    if callable(scaled):
        return scaled(s)
    try:
        d = shape.to_dict()
    except MwrError as exc:
        raise InvalidSceneError(f"{label} ({type(shape).__name__}) cannot be scaled: it has no scaled(s) method and "
                                f"no JSON form ({exc})") from None
    return from_dict(_scale_json(d, s, label), name=label)
