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
  allowance of 1e-12·max(1, r, |x|, |y|) lets points computed on ∂P_i pass;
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
(they are usually typos).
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
    InvalidShapeError, MwrError
from .geometry.base import ConvexShape
from .geometry.boundary import GrownBoundary
from .geometry.distance import shape_distance
from .geometry.registry import SHAPE_TYPES, from_dict
from .robot import Robot

__all__ = ["Scene", "Query", "load_scene", "CONTACT_TOL"]

CONTACT_TOL = 1e-12
"""Relative rounding allowance for "free": sd ≥ r − CONTACT_TOL·max(1, r, |x|, |y|)."""

_FIELDS = ("name", "description", "robot", "obstacles", "bounds", "start", "goal", "queries")
_QUERY_FIELDS = ("name", "start", "goal", "valid", "description")


def _fmt(x: float, other: float | None = None) -> str:
    """x with 6 significant digits, more if needed to tell it apart from ``other``."""
    for digits in (6, 10, 14, 17):
        s = f"{x:.{digits}g}"
        if other is None or s != f"{other:.{digits}g}":
            return s
    return repr(float(x))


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
        object.__setattr__(self, "start", _validate.configuration(self.start, f"query {self.name!r}: start"))
        object.__setattr__(self, "goal", _validate.configuration(self.goal, f"query {self.name!r}: goal"))
        if not isinstance(self.valid, bool):
            raise InvalidSceneError(f"query {self.name!r}: 'valid' must be true or false, got {self.valid!r}")
        if not isinstance(self.description, str):
            raise InvalidSceneError(f"query {self.name!r}: description must be a string")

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

    def __post_init__(self):
        if not isinstance(self.robot, Robot):
            raise InvalidSceneError(f"robot must be a mwr.Robot, got {type(self.robot).__name__}")
        if isinstance(self.obstacles, (str, bytes, dict)) or not hasattr(self.obstacles, "__iter__"):
            raise InvalidSceneError(
                f"obstacles must be a sequence of convex shapes, got {type(self.obstacles).__name__}")
        obstacles = tuple(self.obstacles)
        for i, o in enumerate(obstacles):
            if not isinstance(o, ConvexShape):
                raise InvalidSceneError(f"obstacle {i} is not a convex shape: got {type(o).__name__}")
        object.__setattr__(self, "obstacles", obstacles)
        for label in ("name", "description"):
            if not isinstance(getattr(self, label), str):
                raise InvalidSceneError(f"{label} must be a string, got {type(getattr(self, label)).__name__}")
        self._check_disjoint()
        for label in ("start", "goal"):
            q = getattr(self, label)
            if q is not None:
                q = _validate.configuration(q, label)
                self._check_free(q, label)
                object.__setattr__(self, label, q)
        queries = []
        for k, q in enumerate(tuple(self.queries)):
            if isinstance(q, dict):
                q = _query_from_dict(q, f"queries[{k}]")
            if not isinstance(q, Query):
                raise InvalidSceneError(f"queries[{k}] is not a Query: got {type(q).__name__}")
            if q.valid:
                self._check_free(q.start, f"query {q.name!r}: start")
                self._check_free(q.goal, f"query {q.name!r}: goal")
            queries.append(q)
        names = [q.name for q in queries]
        if len(set(names)) != len(names):
            dup = next(n for n in names if names.count(n) > 1)
            raise InvalidSceneError(f"queries: the name {dup!r} is used twice")
        object.__setattr__(self, "queries", tuple(queries))
        if self.bounds is None:
            object.__setattr__(self, "bounds", self._default_bounds())
        else:
            object.__setattr__(self, "bounds", _bounds(self.bounds, "bounds"))
            object.__setattr__(self, "_bounds_given", True)

    # --- validation -----------------------------------------------------------------
    def _check_disjoint(self) -> None:
        r = self.robot.r
        boxes = [o.bounding_box() for o in self.obstacles]
        bad = []
        for i in range(len(self.obstacles)):
            for j in range(i + 1, len(self.obstacles)):
                a, b = boxes[i], boxes[j]
                gx = max(a[0] - b[2], b[0] - a[2], 0.0)
                gy = max(a[1] - b[3], b[1] - a[3], 0.0)
                if math.hypot(gx, gy) > 2 * r:            # the boxes are far enough apart
                    continue
                d = shape_distance(self.obstacles[i], self.obstacles[j]).distance
                if not d > 2 * r:
                    bad.append((i, j, d))
        if bad:
            i, j, d = bad[0]
            more = f" ({len(bad) - 1} more overlapping pair{'s' if len(bad) > 2 else ''})" if len(bad) > 1 else ""
            inside = f" (the obstacles themselves overlap by {_fmt(-d)})" if d < 0 else ""
            raise InvalidSceneError(
                f"grown obstacles {i} and {j} overlap: their distance {_fmt(d, 2 * r)}{inside} is not more than "
                f"2r = {_fmt(2 * r, d)}; the method needs disjoint P_i{more}")

    def _check_free(self, q, label: str) -> None:
        if not self.obstacles:
            return
        r = self.robot.r
        p = np.array(q[:2], dtype=float)
        d = np.array([float(o.signed_distance(p)) for o in self.obstacles])
        tol = CONTACT_TOL * max(1.0, r, abs(p[0]), abs(p[1]))
        i = int(np.argmin(d))
        if d[i] < r - tol:
            where = "; the centre is inside the obstacle" if d[i] < 0 else ""
            raise InvalidSceneError(
                f"{label} is in collision with obstacle {i} (distance {_fmt(d[i], r)} < r = {_fmt(r, d[i])}{where})")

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

        ≥ 0 exactly where the robot centred at p is free (touching allowed).
        """
        p = np.asarray(points, dtype=float)
        if p.ndim == 0 or p.shape[-1] not in (2, 3):
            raise InvalidConfigurationError(
                "points", f"must have shape (..., 2) or (..., 3) (configurations), got shape {p.shape}")
        p = p[..., :2]
        if not self.obstacles:
            return np.full(p.shape[:-1], np.inf)
        d = np.min(np.stack([np.asarray(o.signed_distance(p), dtype=float) for o in self.obstacles]), axis=0)
        return d - self.robot.r

    def nearest_boundary(self, point) -> tuple[int, float]:
        """(i, |m_i(p)|) for the grown obstacle whose boundary ∂P_i is nearest to the point (x, y[, θ]).

        m_i is the signed distance to ∂P_i (:meth:`grown`); the planner uses this to find
        which obstacle a junction of a path touches.
        """
        p = np.asarray(point, dtype=float)[:2]
        m = np.abs([float(self.grown(i).signed_distance(p)) for i in range(len(self.obstacles))])
        i = int(np.argmin(m))
        return i, float(m[i])

    def is_free(self, q):
        """Whether the robot centred at q (x, y[, θ]) is free (touching allowed, rounding allowance included).

        Returns a bool for one point, an array of bools for a batch.
        """
        p = np.asarray(q, dtype=float)
        c = self.clearance(p)
        scale = np.maximum(np.maximum(1.0, self.robot.r), np.max(np.abs(p[..., :2]), axis=-1))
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
        return _scene_from_dict(source, name or "scene")
    if isinstance(source, str) and source.lstrip().startswith("{"):
        return _scene_from_dict(_parse(source, name or "scene JSON"), name or "scene JSON")
    if isinstance(source, (str, os.PathLike)):
        label = name or str(source)
        try:
            text = pathlib.Path(source).read_text()
        except OSError as exc:
            raise InvalidSceneError(f"{label}: cannot read the scene file ({exc.strerror or exc})") from None
        return _scene_from_dict(_parse(text, label), label)
    raise InvalidSceneError(
        f"load_scene needs a path, a JSON string or a dict, got {type(source).__name__}")


def _parse(text: str, label: str):
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InvalidSceneError(f"{label}: not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _numbers(value, label: str, n: int, error=InvalidSceneError) -> list:
    if not isinstance(value, list) or len(value) != n or not all(_is_number(v) for v in value):
        what = {2: "[x, y]", 3: "[x, y, theta]", 4: "[xmin, ymin, xmax, ymax]"}.get(n, f"{n} numbers")
        got = json.dumps(value) if _jsonable(value) else repr(value)
        msg = f"must be a list of {n} numbers {what}, got {got}"
        raise error(label, msg) if issubclass(error, InvalidInputError) else error(f"{label}: {msg}")
    return value


def _jsonable(value) -> bool:
    try:
        json.dumps(value)
        return True
    except (TypeError, ValueError):
        return False


def _string(d: dict, key: str, label: str) -> str:
    v = d.get(key, "")
    if not isinstance(v, str):
        raise InvalidSceneError(f"{label}: {key} must be a string, got {type(v).__name__}")
    return v


def _query_from_dict(d, label: str) -> Query:
    if not isinstance(d, dict):
        raise InvalidSceneError(f"{label}: a query must be an object, got {type(d).__name__}")
    unknown = sorted(set(d) - set(_QUERY_FIELDS))
    if unknown:
        raise InvalidSceneError(f"{label}: unknown field {unknown[0]!r}; known: {', '.join(_QUERY_FIELDS)}")
    for key in ("name", "start", "goal"):
        if key not in d:
            raise InvalidSceneError(f"{label}: missing the field {key!r}")
    if not isinstance(d["name"], str) or not d["name"]:
        raise InvalidSceneError(f"{label}: name must be a non-empty string, got {d['name']!r}")
    start = _numbers(d["start"], f"{label}: start", 3, InvalidConfigurationError)
    goal = _numbers(d["goal"], f"{label}: goal", 3, InvalidConfigurationError)
    valid = d.get("valid", True)
    if not isinstance(valid, bool):
        raise InvalidSceneError(f"{label}: valid must be true or false, got {valid!r}")
    return Query(d["name"], start, goal, valid, _string(d, "description", label))


def _scene_from_dict(d, src: str) -> Scene:
    if not isinstance(d, dict):
        raise InvalidSceneError(f"{src}: a scene must be a JSON object, got {type(d).__name__}")
    unknown = sorted(set(d) - set(_FIELDS))
    if unknown:
        raise InvalidSceneError(f"{src}: unknown field {unknown[0]!r}; known: {', '.join(_FIELDS)}")
    if "robot" not in d:
        raise InvalidSceneError(f"{src}: missing the field 'robot' (an object {{\"b\": ..., \"r\": ...}})")
    rd = d["robot"]
    if not isinstance(rd, dict):
        raise InvalidSceneError(f"{src}: robot must be an object {{\"b\": ..., \"r\": ...}}, got {type(rd).__name__}")
    for key in ("b", "r"):
        if key not in rd:
            raise InvalidSceneError(f"{src}: robot: missing the field {key!r}")
        if not _is_number(rd[key]):
            raise InvalidParameterError(f"{src}: robot: {key}", f"must be a number, got {json.dumps(rd[key])}")
    extra = sorted(set(rd) - {"b", "r"})
    if extra:
        raise InvalidSceneError(f"{src}: robot: unknown field {extra[0]!r}; known: b, r")
    try:
        robot = Robot(rd["b"], rd["r"])
    except InvalidInputError as exc:
        raise type(exc)(f"{src}: robot: {exc.argument}", exc.rule) from None
    obs = d.get("obstacles", [])
    if not isinstance(obs, list):
        raise InvalidSceneError(f"{src}: obstacles must be a list, got {type(obs).__name__}")
    obstacles = []
    for i, od in enumerate(obs):
        label = f"{src}: obstacles[{i}]"
        if isinstance(od, dict) and od.get("type") in SHAPE_TYPES:
            _check_shape_json(od, label)
        try:
            obstacles.append(from_dict(od, name=label))
        except MwrError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
            kind = od.get("type") if isinstance(od, dict) else None
            raise InvalidShapeError(label, f"{kind}: {exc!r}") from None
    bounds = d.get("bounds")
    if bounds is not None:
        bounds = _numbers(bounds, f"{src}: bounds", 4)
    confs = {}
    for key in ("start", "goal"):
        if d.get(key) is not None:
            confs[key] = _numbers(d[key], f"{src}: {key}", 3, InvalidConfigurationError)
    qs = d.get("queries", [])
    if not isinstance(qs, list):
        raise InvalidSceneError(f"{src}: queries must be a list, got {type(qs).__name__}")
    try:
        queries = [_query_from_dict(q, f"queries[{k}]") for k, q in enumerate(qs)]
    except InvalidInputError as exc:
        raise type(exc)(f"{src}: {exc.argument}", exc.rule) from None
    except InvalidSceneError as exc:
        raise InvalidSceneError(f"{src}: {exc}") from None
    try:
        return Scene(robot, obstacles, bounds, confs.get("start"), confs.get("goal"),
                     _string(d, "name", src), _string(d, "description", src), tuple(queries))
    except InvalidInputError as exc:
        raise type(exc)(f"{src}: {exc.argument}", exc.rule) from None
    except InvalidSceneError as exc:
        raise InvalidSceneError(f"{src}: {exc}") from None


def _check_shape_json(d: dict, label: str) -> None:
    """Obstacle fields other than ``type`` hold numbers, lists of numbers or nested shapes (not strings, booleans)."""
    def bad(v) -> str | None:
        if _is_number(v):
            return None
        if isinstance(v, list):
            return next((b for b in map(bad, v) if b is not None), None)
        if isinstance(v, dict) and "type" in v:
            _check_shape_json(v, label)
            return None
        return json.dumps(v) if _jsonable(v) else repr(v)

    for key, v in d.items():
        if key == "type":
            continue
        b = bad(v)
        if b is not None:
            raise InvalidShapeError(label, f"{d.get('type')}: the field {key!r} must be numeric, got {b}")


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
