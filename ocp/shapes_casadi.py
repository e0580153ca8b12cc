"""Support functions of the mwr shapes in CasADi form, and the obstacle constraint m(q) ≥ 0
(docs/theory.md, "The numerical counterpart").

For a convex obstacle O with support function h, the robot centred at p is clear of O
by r exactly when (docs/theory.md, "The numerical counterpart", the separating-direction form)

    ∃ α :  u(α)·p − h(α) ≥ r,          u(α) = (cos α, sin α),

since sd(p, O) = max_α (u(α)·p − h(α)) (mwr/geometry/base.py). Every supported shape is
written as

    h(α) = const + smooth(α) + max_i w_i·u(α)

(``CasadiSupport``): a finite set of points w_i (polygon and hull vertices, capsule end
points, the inner corners of a rounded box, a disc's or an ellipse's centre), an optional
smooth part (ellipse: sqrt(a² cos² t + c² sin² t); superellipse: the dual norm
(|a cos t|^q + |c sin t|^q)^{1/q}, t = α − angle) and a constant (disc radius, capsule
radius, corner radius). The max is not smooth, so the constraint is imposed per point,

    u(α)·(p − w_i) − smooth(α) − const − r ≥ 0   for every i,

which is exact (n·p − max_i n·w_i ≥ r ⟺ the same for every i) and smooth — the
per-vertex form of a polygon's separating hyperplane. A Minkowski sum adds support
functions: its points are all sums of one point per summand (max of a sum of maxima),
its smooth parts and constants add. Discs use the closed form |p − c|² ≥ (R + r)²
without an angle variable.

The superellipse's |·|^q has an unbounded second derivative at the axis normals for
q > 2 (p < 2); the constraint is still C¹ there. Shapes given only by Python callables
(:class:`mwr.geometry.SupportShape`) or of unknown type raise
:class:`ocp.errors.UnsupportedShapeError`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Callable

import casadi as ca
import numpy as np

from mwr.geometry.capsule import Capsule
from mwr.geometry.disc import Disc
from mwr.geometry.ellipse import Ellipse
from mwr.geometry.minkowski import MinkowskiSum
from mwr.geometry.polygon import Polygon
from mwr.geometry.rounded_box import RoundedBox
from mwr.geometry.superellipse import Superellipse

from .errors import UnsupportedShapeError

__all__ = ["CasadiSupport", "casadi_support", "is_disc", "point_constraints", "initial_angles", "scene_supports",
           "MAX_POINTS"]

MAX_POINTS = 256
"""Largest point set a Minkowski sum may expand to (the product of its summands' point counts)."""


@dataclass(frozen=True)
class CasadiSupport:
    """h(α) = const + smooth(cos α, sin α) + max_i points[i]·u(α), in CasADi form (module docstring)."""

    points: np.ndarray                                   # (m, 2)
    const: float
    smooth: tuple[Callable, ...] = ()                    # each: (cos α, sin α) -> CasADi expression

    def smooth_part(self, c, s):
        out = 0
        for f in self.smooth:
            out = out + f(c, s)
        return out

    def h(self, alpha):
        """Symbolic (or numeric) h(α)."""
        c, s = ca.cos(alpha), ca.sin(alpha)
        lin = [float(w[0]) * c + float(w[1]) * s for w in self.points]
        m = lin[0]
        for v in lin[1:]:
            m = ca.fmax(m, v)
        return self.const + self.smooth_part(c, s) + m


def _frame(angle: float):
    ca_, sa = math.cos(angle), math.sin(angle)

    def to_frame(c, s):          # cos and sin of t = α − angle
        return c * ca_ + s * sa, s * ca_ - c * sa
    return to_frame


def _ellipse_part(a: float, b: float, angle: float):
    to_frame = _frame(angle)

    def f(c, s):
        ct, st = to_frame(c, s)
        return ca.sqrt(a * a * ct * ct + b * b * st * st)
    return f


def _superellipse_part(a: float, c0: float, q: float, angle: float):
    to_frame = _frame(angle)

    def f(c, s):
        ct, st = to_frame(c, s)
        return (ca.fabs(a * ct) ** q + ca.fabs(c0 * st) ** q) ** (1.0 / q)
    return f


def is_disc(shape) -> bool:
    return isinstance(shape, Disc)


def casadi_support(shape, name: str = "obstacle") -> CasadiSupport:
    """The :class:`CasadiSupport` of an mwr shape; raises UnsupportedShapeError naming ``name``."""
    if isinstance(shape, Disc):
        return CasadiSupport(np.array([shape.center], dtype=float), float(shape.radius))
    if isinstance(shape, Polygon):                       # includes ConvexHull
        return CasadiSupport(np.array(shape.vertices, dtype=float), 0.0)
    if isinstance(shape, Ellipse):
        a, b = shape.axes
        return CasadiSupport(np.array([shape.center], dtype=float), 0.0, (_ellipse_part(a, b, shape.angle),))
    if isinstance(shape, Superellipse):
        a, c = shape.axes
        return CasadiSupport(np.array([shape.center], dtype=float), 0.0,
                             (_superellipse_part(a, c, shape.q, shape.angle),))
    if isinstance(shape, Capsule):
        return CasadiSupport(np.array([shape.a, shape.b], dtype=float), float(shape.radius))
    if isinstance(shape, RoundedBox):
        ex, ey = shape.half_inner
        cth, sth = math.cos(shape.angle), math.sin(shape.angle)
        corners = []
        for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
            lx, ly = sx * ex, sy * ey
            corners.append((shape.center[0] + cth * lx - sth * ly, shape.center[1] + sth * lx + cth * ly))
        pts = np.unique(np.round(np.array(corners), 15), axis=0)     # ex or ey = 0 gives repeated corners
        return CasadiSupport(pts, float(shape.radius))
    if isinstance(shape, MinkowskiSum):
        parts = [casadi_support(s, f"{name} (summand {i})") for i, s in enumerate(shape.shapes)]
        count = int(np.prod([len(p.points) for p in parts]))
        if count > MAX_POINTS:
            raise UnsupportedShapeError(name, f"Minkowski sum expands to {count} support points (> {MAX_POINTS})")
        pts = np.array([np.sum(combo, axis=0) for combo in itertools.product(*[p.points for p in parts])])
        return CasadiSupport(pts, float(sum(p.const for p in parts)), tuple(f for p in parts for f in p.smooth))
    kind = getattr(shape, "kind", type(shape).__name__)
    raise UnsupportedShapeError(
        name, f"shape type {kind!r} ({type(shape).__name__}) has no CasADi support function; supported: disc, polygon, "
              "hull, ellipse, superellipse, capsule, rounded_box, minkowski (of those)")


def point_constraints(sup: CasadiSupport, disc: bool, x, y, alpha, r: float) -> list:
    """Expressions that must be ≥ 0 for the robot centred at (x, y) to be clear of the obstacle.

    Disc: (x − cx)² + (y − cy)² − (R + r)² (``alpha`` unused). Otherwise one expression per
    support point: u(α)·(p − w_i) − smooth(α) − const − r (module docstring).
    """
    if disc:
        cx, cy = sup.points[0]
        R = sup.const + r
        return [(x - cx) ** 2 + (y - cy) ** 2 - R * R]
    c, s = ca.cos(alpha), ca.sin(alpha)
    sm = sup.smooth_part(c, s)
    return [c * (x - float(w[0])) + s * (y - float(w[1])) - sm - (sup.const + r) for w in sup.points]


def initial_angles(shape, points) -> np.ndarray:
    """Separating directions for a seed: the outward normal of O nearest to each point (mwr's own)."""
    p = np.asarray(points, dtype=float)
    return np.asarray(shape.nearest_normal(p), dtype=float)


def scene_supports(scene) -> list[tuple[CasadiSupport, bool]]:
    """(support, is_disc) for every obstacle of a scene; raises UnsupportedShapeError naming ``obstacles[i]``."""
    return [(casadi_support(o, f"obstacles[{i}]"), is_disc(o)) for i, o in enumerate(scene.obstacles)]

