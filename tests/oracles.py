"""Independent oracles for the tests: signed distances computed from a shape's parameters alone.

Nothing here calls an mwr shape's own geometry (``signed_distance``, ``support``, ``pieces``,
``outline``): discs, capsules and rounded boxes by their closed forms, polygons and convex hulls by shapely,
ellipses and superellipses by minimising the distance to the boundary point at polar angle
φ, r(φ) = (|cos φ / a|^p + |sin φ / c|^p)^(−1/p), over a grid of φ refined by golden section
(the refined distance is exact to rounding where the grid cell holds the minimiser, which a
grid of 2048 angles does for the shapes shipped with mwr).
"""

from __future__ import annotations

import math

import numpy as np

from mwr.geometry import Capsule, ConvexHull, Disc, Ellipse, Polygon, RoundedBox, Superellipse


def _local(xy, center, angle):
    c, s = math.cos(angle), math.sin(angle)
    d = xy - np.asarray(center, float)
    return np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])


def _segment_distance(xy, a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    t = np.clip(((xy - a) @ d) / (d @ d), 0.0, 1.0)
    return np.hypot(*(xy - a - t[:, None] * d).T)


def _box_sd(q, hw, hh):
    """Signed distance to the axis-aligned box |x| ≤ hw, |y| ≤ hh (closed form)."""
    dx, dy = np.abs(q[:, 0]) - hw, np.abs(q[:, 1]) - hh
    return np.hypot(np.maximum(dx, 0), np.maximum(dy, 0)) + np.minimum(np.maximum(dx, dy), 0)


def _polar_sd(q, a, c, p, grid=2048, iterations=60):
    """Signed distance to |x/a|^p + |y/c|^p ≤ 1 (local frame) by a refined search over the polar angle."""
    def boundary(phi):
        co, si = np.cos(phi), np.sin(phi)
        rad = (np.abs(co / a) ** p + np.abs(si / c) ** p) ** (-1.0 / p)
        return rad * co, rad * si

    def dist(phi, x, y):
        bx, by = boundary(phi)
        return np.hypot(bx - x, by - y)

    x, y = q[:, :1], q[:, 1:]
    phis = np.linspace(-math.pi, math.pi, grid, endpoint=False)[None, :]
    k = np.argmin(dist(phis, x, y), axis=1)
    step = 2 * math.pi / grid
    lo, hi = phis[0, k] - step, phis[0, k] + step
    x, y = x[:, 0], y[:, 0]
    g = (math.sqrt(5) - 1) / 2
    for _ in range(iterations):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        left = dist(m1, x, y) <= dist(m2, x, y)
        hi, lo = np.where(left, m2, hi), np.where(left, lo, m1)
    d = np.minimum(dist(lo, x, y), dist(hi, x, y))
    inside = np.abs(x / a) ** p + np.abs(y / c) ** p < 1.0
    return np.where(inside, -d, d)


def _star_sd(xy, shape, far):
    """Ellipse (p = 2) or superellipse: the polar search, only for points within ``far`` of the circumscribed
    circle (radius max(a, c) for p = 2, √(a² + c²) for p > 2); farther points get the distance to that circle,
    a lower bound of sd above ``far``."""
    a, c = shape.axes
    p = 2.0 if isinstance(shape, Ellipse) else float(shape.exponent)
    outer = max(a, c) if p <= 2 else math.hypot(a, c)
    q = _local(xy, shape.center, shape.angle)
    out = np.hypot(q[:, 0], q[:, 1]) - outer
    near = out <= far
    if np.any(near):
        out[near] = _polar_sd(q[near], a, c, p)
    return out


def signed_distance(shape, xy, far: float = math.inf) -> np.ndarray:
    """sd(xy, O) for the shapes shipped in mwr's scenes, from their parameters (module docstring).

    For ellipses and superellipses, points farther than ``far`` from a circle around the shape
    get a lower bound of sd (≥ ``far``) instead of the exact value.
    """
    xy = np.atleast_2d(np.asarray(xy, float))
    if isinstance(shape, Disc):
        return np.hypot(*(xy - np.asarray(shape.center, float)).T) - shape.radius
    if isinstance(shape, Capsule):
        return _segment_distance(xy, shape.a, shape.b) - shape.radius
    if isinstance(shape, RoundedBox):
        w, h = shape.size
        q = _local(xy, shape.center, shape.angle)
        return _box_sd(q, w / 2 - shape.radius, h / 2 - shape.radius) - shape.radius
    if isinstance(shape, Polygon):
        import shapely

        # a hull from its own points (shapely's hull, not mwr's vertices)
        poly = (shapely.MultiPoint(shape.points).convex_hull if isinstance(shape, ConvexHull)
                else shapely.Polygon(shape.vertices))
        pts = shapely.points(xy)
        d = shapely.distance(pts, poly.exterior)
        return np.where(shapely.contains(poly, pts), -d, d)
    if isinstance(shape, (Ellipse, Superellipse)):
        return _star_sd(xy, shape, far)
    raise TypeError(f"no independent signed distance for {type(shape).__name__}")


def clearance(scene, xy) -> np.ndarray:
    """min_i sd(xy, O_i) − r per point, by :func:`signed_distance` (+inf without obstacles); exact where it is
    below 1, a lower bound above 1."""
    xy = np.atleast_2d(np.asarray(xy, float))
    out = np.full(len(xy), np.inf)
    for o in scene.obstacles:
        out = np.minimum(out, signed_distance(o, xy, far=1.0 + scene.robot.r) - scene.robot.r)
    return out
