"""Signed distance between two convex shapes, from their support functions (closed forms where known).

For compact convex sets A and B with support functions h_A, h_B the exact identity

    dist(A, B) = max_θ  D(θ),     D(θ) = −h_A(θ) − h_B(θ + π)

holds for disjoint sets (D(θ*) is the Euclidean distance, u(θ*) the direction from A to
B), and for overlapping sets its value is minus the penetration depth: the shortest
translation that separates them has length −D(θ*) and direction u(θ*) for B (or
−u(θ*) for A). It is the signed distance of the origin to the Minkowski difference
A ⊖ B = A + (−B), whose support function is h_A(θ) + h_B(θ + π).

Generic method (any :class:`~mwr.geometry.base.ConvexShape`): D and D' are evaluated
on 256 equally spaced angles, every cell where D' changes sign from + to − (a local
maximum, a kink included) is kept and refined by safeguarded Newton steps on D' (with
D'' from ``support_dd``) inside a shrinking bisection bracket, until the step or the
bracket is below 1e-14 rad; the best refined maximum (or the best grid value, if
larger) wins.

Tolerance. At a smooth maximum D'(θ*) = 0, so an angle error δ costs only
|D''|δ²/2: the distance is correct to a few ulps of the shapes' size. At a kink (a
polygon edge normal, where D' jumps) the bracket still shrinks to 1e-14 rad and the
value error is at most |D'|·1e-14 ≤ (|A| + |B|)·1e-14, |·| the largest distance of a
point of the shape from the origin. The only way to miss the global maximum is for
two local maxima of D to fall in one 1.4° cell with the global one not detected; for
disjoint shapes the maximum is unique (the set of separating directions is an arc),
so this can only affect penetration depths of deeply overlapping shapes with nearly
equal competing directions, and then by less than the variation of D over one cell.
Shapes whose ``support_dd`` is the default central difference (about 1e-7) still
converge: Newton with an inexact slope is safeguarded by the bisection bracket.

Closed-form fast paths (exact up to rounding): disc–disc; disc–polygon (point to
convex polygon distance, inside via the nearest edge line); polygon–polygon (a
separating-axis test over the edge normals of both, which is the exact maximum of D
when they intersect, then the vertex-to-edge segment distances when they do not).
They agree with the generic path to about 1e-12 (tested to 1e-10).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .base import ConvexShape, unit
from .disc import Disc
from .polygon import Polygon

__all__ = ["ShapeDistance", "shape_distance"]

_GRID = np.linspace(-math.pi, math.pi, 257)[:-1]
_CELL = _GRID[1] - _GRID[0]
_ANGLE_TOL = 1e-14


@dataclass(frozen=True)
class ShapeDistance:
    """The result of :func:`shape_distance`.

    Attributes
    ----------
    distance : float
        dist(A, B) when disjoint (> 0), 0 when touching, minus the penetration depth when
        they overlap.
    theta : float
        The maximising angle θ* in (−π, π]: u(θ*) points from A towards B (the separating
        direction; for overlapping shapes, the direction in which B must move by
        −distance to separate).
    point_a, point_b : tuple of float
        Witness points: support points of A with normal θ* and of B with normal θ* + π.
        For disjoint shapes they are a closest pair, ``point_b − point_a = distance·u(θ*)``
        (the generic method moves a support point that is the end of a flat side to the
        closest point; only for two parallel flat sides facing each other does it keep an
        end of one of them); in every case ``(point_b − point_a)·u(θ*) = distance``.
    method : str
        "disc-disc", "disc-polygon", "polygon-disc", "polygon-polygon" or "support".
    """

    distance: float
    theta: float
    point_a: tuple[float, float]
    point_b: tuple[float, float]
    method: str

    @property
    def direction(self) -> tuple[float, float]:
        """u(θ*) = (cos θ*, sin θ*)."""
        return math.cos(self.theta), math.sin(self.theta)

    @property
    def disjoint(self) -> bool:
        """Whether the shapes are at positive distance."""
        return self.distance > 0.0

    def __float__(self) -> float:
        return self.distance


def _wrap(theta: float) -> float:
    t = math.remainder(theta, 2 * math.pi)
    return math.pi if t == -math.pi else t


def shape_distance(a: ConvexShape, b: ConvexShape, *, method: str = "auto") -> ShapeDistance:
    """Signed distance between two convex shapes: max_θ [−h_A(θ) − h_B(θ + π)].

    Parameters
    ----------
    a, b : ConvexShape
        The two shapes.
    method : {"auto", "support"}
        "auto" uses the closed forms for disc/polygon pairs and the support-function
        method otherwise; "support" always uses the generic support-function method.

    Returns
    -------
    ShapeDistance
        distance (negative: minus the penetration depth), θ*, witness points.

    Examples
    --------
    >>> from mwr.geometry import Disc, Polygon
    >>> r = shape_distance(Disc((0, 0), 1), Polygon([(2, 0), (3, 0), (3, 1)]))
    >>> round(r.distance, 12), r.point_b
    (1.0, (2.0, 0.0))
    >>> round(shape_distance(Disc((0, 0), 1), Disc((1, 0), 1), method="support").distance, 12)
    -1.0
    """
    if not isinstance(a, ConvexShape) or not isinstance(b, ConvexShape):
        bad = "a" if not isinstance(a, ConvexShape) else "b"
        from ..errors import InvalidShapeError
        raise InvalidShapeError(bad, f"must be a ConvexShape, got {type(a if bad == 'a' else b).__name__}")
    if method not in ("auto", "support"):
        from ..errors import InvalidParameterError
        raise InvalidParameterError("method", f"must be 'auto' or 'support', got {method!r}")
    if method == "auto":
        if isinstance(a, Disc) and isinstance(b, Disc):
            return _disc_disc(a, b)
        if isinstance(a, Disc) and isinstance(b, Polygon):
            return _disc_polygon(a, b)
        if isinstance(a, Polygon) and isinstance(b, Disc):
            r = _disc_polygon(b, a)
            return ShapeDistance(r.distance, _wrap(r.theta + math.pi), r.point_b, r.point_a, "polygon-disc")
        if isinstance(a, Polygon) and isinstance(b, Polygon):
            return _polygon_polygon(a, b)
    return _support_distance(a, b)


# --- generic: support functions ------------------------------------------------------------
def _support_distance(a: ConvexShape, b: ConvexShape) -> ShapeDistance:
    def value(t):
        return -a.support(t) - b.support(t + math.pi)

    def slope(t):
        return -a.support_d(t) - b.support_d(t + math.pi)

    def curvature(t):
        return -a.support_dd(t) - b.support_dd(t + math.pi)

    g = _GRID
    f = np.asarray(value(g), dtype=float)
    d = np.asarray(slope(g), dtype=float)
    j = int(np.argmax(f))
    best_t, best_v = float(g[j]), float(f[j])
    cells = np.nonzero((d > 0) & (np.roll(d, -1) <= 0))[0]
    if cells.size:
        t = _refine(slope, curvature, g[cells], g[cells] + _CELL)
        v = np.asarray(value(t), dtype=float)
        k = int(np.argmax(v))
        if v[k] >= best_v:
            best_t, best_v = float(t[k]), float(v[k])
    theta = _wrap(best_t)
    pa = a.support_point(np.array([theta]))[0]
    pb = b.support_point(np.array([theta + math.pi]))[0]
    if best_v > 0:
        pa, pb = _closest_pair(a, b, pa, pb, best_v, theta)
    return ShapeDistance(best_v, theta, (float(pa[0]), float(pa[1])), (float(pb[0]), float(pb[1])), "support")


def _closest_pair(a, b, pa, pb, dist, theta):
    """Turn the support points into a closest pair when one of them lies on a flat side.

    For disjoint shapes the closest pair is (p, p + dist·u) for some p; the support point
    of a strictly convex side is that p (or p + dist·u), so one of the two shifted
    candidates lies on the other shape. If neither does (both sides flat and parallel,
    touching along segments), the support points are kept.
    """
    u = np.array([math.cos(theta), math.sin(theta)])
    tol = 1e-9 * (1.0 + dist + float(np.max(np.abs(np.r_[pa, pb]))))
    qb = pa + dist * u
    if abs(float(b.signed_distance(qb))) <= tol:
        return pa, qb
    qa = pb - dist * u
    if abs(float(a.signed_distance(qa))) <= tol:
        return qa, pb
    return pa, pb


def _refine(slope, curvature, lo, hi):
    """Roots of D' in each bracket [lo, hi] (D' > 0 at lo, ≤ 0 at hi): Newton inside bisection."""
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    t = 0.5 * (lo + hi)
    done = np.zeros(t.shape, dtype=bool)
    for _ in range(200):
        g = np.asarray(slope(t), dtype=float)
        pos = g > 0
        lo = np.where(done, lo, np.where(pos, t, lo))
        hi = np.where(done, hi, np.where(pos, hi, t))
        dg = np.asarray(curvature(t), dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = t - g / dg
        inside = np.isfinite(dg) & (dg != 0) & np.isfinite(step) & (step > lo) & (step < hi)
        t_new = np.where(inside, step, 0.5 * (lo + hi))
        newly = (g == 0) | (np.abs(t_new - t) <= _ANGLE_TOL) | (hi - lo <= _ANGLE_TOL)
        t = np.where(done | (g == 0), t, t_new)
        done = done | newly
        if np.all(done):
            break
    return t


# --- closed forms ---------------------------------------------------------------------------
def _disc_disc(a: Disc, b: Disc) -> ShapeDistance:
    ca, cb = np.asarray(a.center), np.asarray(b.center)
    delta = cb - ca
    norm = float(np.hypot(*delta))
    theta = math.atan2(delta[1], delta[0]) if norm > 0 else 0.0
    u = np.array([math.cos(theta), math.sin(theta)])
    pa, pb = ca + a.radius * u, cb - b.radius * u
    return ShapeDistance(norm - a.radius - b.radius, _wrap(theta), tuple(map(float, pa)), tuple(map(float, pb)),
                         "disc-disc")


def _point_polygon(c: np.ndarray, v: np.ndarray):
    """(sd, φ, q) for a point c and a CCW convex polygon v: signed distance, direction from P to c, witness."""
    e = np.roll(v, -1, axis=0) - v
    length = np.hypot(e[:, 0], e[:, 1])
    rel = c[None, :] - v
    side = (e[:, 0] * rel[:, 1] - e[:, 1] * rel[:, 0]) / length          # > 0: inner side of edge i
    if np.all(side >= 0):                                                 # inside (or on ∂P)
        i = int(np.argmin(side))
        n = np.array([e[i, 1], -e[i, 0]]) / length[i]                     # outward normal of edge i
        return -float(side[i]), math.atan2(n[1], n[0]), c + side[i] * n
    t = np.clip(np.einsum("ij,ij->i", rel, e) / (length * length), 0.0, 1.0)
    closest = v + t[:, None] * e
    dist = np.hypot(c[0] - closest[:, 0], c[1] - closest[:, 1])
    i = int(np.argmin(dist))
    q = closest[i]
    return float(dist[i]), math.atan2(c[1] - q[1], c[0] - q[0]), q


def _disc_polygon(a: Disc, b: Polygon) -> ShapeDistance:
    c = np.asarray(a.center, dtype=float)
    sd, phi, q = _point_polygon(c, np.asarray(b.vertices, dtype=float))
    theta = phi + math.pi                                   # from the disc towards the polygon
    pa = c + a.radius * np.array([math.cos(theta), math.sin(theta)])
    return ShapeDistance(sd - a.radius, _wrap(theta), tuple(map(float, pa)), (float(q[0]), float(q[1])),
                         "disc-polygon")


def _segment_points(p: np.ndarray, v: np.ndarray):
    """Distances from each point p (m, 2) to each edge of the closed polyline v (n, 2): (m, n) and closest points."""
    e = np.roll(v, -1, axis=0) - v
    rel = p[:, None, :] - v[None, :, :]
    t = np.clip(np.einsum("mni,ni->mn", rel, e) / np.sum(e * e, axis=1), 0.0, 1.0)
    closest = v[None, :, :] + t[..., None] * e[None, :, :]
    diff = p[:, None, :] - closest
    return np.hypot(diff[..., 0], diff[..., 1]), closest


def _polygon_polygon(a: Polygon, b: Polygon) -> ShapeDistance:
    va, vb = np.asarray(a.vertices, dtype=float), np.asarray(b.vertices, dtype=float)
    ea, eb = np.roll(va, -1, axis=0) - va, np.roll(vb, -1, axis=0) - vb
    # the edge normals of A ⊖ B: those of A and, turned by π, those of B
    normals = np.concatenate([np.arctan2(-ea[:, 0], ea[:, 1]), np.arctan2(eb[:, 0], -eb[:, 1])])
    u = unit(normals)
    sat = -np.max(u @ va.T, axis=1) + np.min(u @ vb.T, axis=1)          # D at each candidate normal
    k = int(np.argmax(sat))
    if sat[k] <= 0.0:                                                   # they intersect (or touch)
        theta = float(normals[k])
        pa = va[int(np.argmax(va @ u[k]))]
        pb = vb[int(np.argmin(vb @ u[k]))]
        return ShapeDistance(float(sat[k]), _wrap(theta), tuple(map(float, pa)), tuple(map(float, pb)),
                             "polygon-polygon")
    dab, cab = _segment_points(va, vb)          # vertices of A to edges of B
    dba, cba = _segment_points(vb, va)          # vertices of B to edges of A
    i, j = np.unravel_index(int(np.argmin(dab)), dab.shape)
    m, n = np.unravel_index(int(np.argmin(dba)), dba.shape)
    if dab[i, j] <= dba[m, n]:
        pa, pb, dist = va[i], cab[i, j], float(dab[i, j])
    else:
        pa, pb, dist = cba[m, n], vb[m], float(dba[m, n])
    theta = math.atan2(pb[1] - pa[1], pb[0] - pa[0])
    return ShapeDistance(dist, _wrap(theta), tuple(map(float, pa)), tuple(map(float, pb)), "polygon-polygon")
