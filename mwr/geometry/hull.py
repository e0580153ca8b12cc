"""Convex hull of a point set, as a :class:`Polygon` subclass that remembers its points.

``ConvexHull(points)`` is the polygon whose vertices are the extreme points of
``points`` (Andrew's monotone chain, exact in floating point for the orientation
tests), counter-clockwise. Repeated points and points on the hull's edges are dropped;
so are hull vertices where the boundary turns by less than 1e-11 rad (they lie within
1e-11 times the adjacent edge lengths of the remaining edge) and vertices closer than
1e-12 (relative) to their neighbour — the tolerances of :class:`Polygon`, which the
result is. Its JSON form is ``{"type": "hull", "points": [...]}`` with the points as
given; ``moved`` returns the hull of the moved points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidShapeError
from .polygon import Polygon

__all__ = ["ConvexHull", "hull_vertices"]

_SINE_TOL = 1e-11
_DUP_TOL = 1e-12


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def hull_vertices(points, name: str = "hull") -> np.ndarray:
    """CCW (n, 2) array of the extreme points of ``points``; raises InvalidShapeError naming ``name``.

    Rules: numeric (x, y) pairs, finite, and not all on one line (at least 3 extreme points).
    """
    try:
        pts = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidShapeError(name, f"points must be numeric (x, y) pairs, got {points!r}") from exc
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InvalidShapeError(name, f"points must have shape (n, 2), got shape {pts.shape}")
    if len(pts) < 3:
        raise InvalidShapeError(name, f"needs at least 3 points, got {len(pts)}")
    if not np.all(np.isfinite(pts)):
        raise InvalidShapeError(name, "points must be finite")
    uniq = np.unique(pts, axis=0)                     # sorted lexicographically by (x, y)
    P = [tuple(p) for p in uniq]
    if len(P) >= 3:
        lower: list[tuple[float, float]] = []
        for p in P:
            while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0:
                lower.pop()
            lower.append(p)
        upper: list[tuple[float, float]] = []
        for p in reversed(P):
            while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0:
                upper.pop()
            upper.append(p)
        chain = lower[:-1] + upper[:-1]
    else:
        chain = P
    v = [np.array(p) for p in chain]
    scale = max(1.0, float(np.abs(pts).max()))
    changed = True
    while changed and len(v) >= 3:                    # drop near-duplicates and near-straight vertices
        changed = False
        for i in range(len(v)):
            prev, cur, nxt = v[i - 1], v[i], v[(i + 1) % len(v)]
            e0, e1 = cur - prev, nxt - cur
            l0, l1 = math.hypot(*e0), math.hypot(*e1)
            if l0 <= _DUP_TOL * scale or l1 <= _DUP_TOL * scale \
                    or (e0[0] * e1[1] - e0[1] * e1[0]) <= _SINE_TOL * l0 * l1:
                del v[i]
                changed = True
                break
    if len(v) < 3:
        raise InvalidShapeError(name, "points are all collinear (or fewer than 3 distinct): the hull has no interior")
    return np.array(v)


@dataclass(frozen=True, repr=False)
class ConvexHull(Polygon):
    """The convex hull of ``points`` (≥ 3, not all collinear); a :class:`Polygon` with ``vertices`` set to the hull.

    Raises
    ------
    InvalidShapeError
        For fewer than 3 points, non-finite or non-numeric points, or points that are all
        collinear; the message names the hull.
    """

    vertices: tuple[tuple[float, float], ...] = field(init=False)
    points: tuple[tuple[float, float], ...]
    kind = "hull"

    def __post_init__(self):
        v = hull_vertices(self.points)
        object.__setattr__(self, "points", tuple((float(x), float(y)) for x, y in np.asarray(self.points, dtype=float)))
        object.__setattr__(self, "vertices", tuple(map(tuple, v)))
        Polygon.__post_init__(self)

    def moved(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "ConvexHull":
        c, s = math.cos(angle), math.sin(angle)
        rot = np.array([[c, -s], [s, c]])
        return ConvexHull(tuple(map(tuple, np.asarray(self.points) @ rot.T + np.asarray(translation, dtype=float))))

    def to_dict(self) -> dict:
        return {"type": "hull", "points": [list(p) for p in self.points]}
