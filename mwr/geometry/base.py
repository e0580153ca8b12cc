"""The shape interface every convex obstacle implements (support function, pieces, measures).

Notation: u(θ) = (cos θ, sin θ), u'(θ) = (−sin θ, cos θ); h(θ) = max_{p ∈ O} p·u(θ) is
the support function of the convex set O. Its support point with outward normal θ is
p(θ) = h u + h' u' and the radius of curvature there is h + h''. The signed distance
of a point p to O is the exact identity

    sd(p, O) = max_θ ( p·u(θ) − h(θ) )

(positive outside, minus the depth inside), and the seed's obstacle function is
m(p) = sd(p, O) − r for the robot radius r (docs/theory.md, "The numerical counterpart").

A new shape needs ``support``, ``support_d``, ``pieces``, ``area``, ``perimeter``,
``moved`` and ``to_dict``; everything else (the grown boundary, distances, collision,
the planner) works from those. ``support_dd`` (used for curvature and for Newton steps in
the boundary's arc-length inversion) defaults to a central difference of ``support_d``
(approximate, about 1e-7); shapes with a closed form override it.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np

from .pieces import Arc, Curve, Flat

__all__ = ["ConvexShape", "unit", "unit_perp"]


def unit(theta):
    t = np.asarray(theta, dtype=float)
    return np.stack([np.cos(t), np.sin(t)], axis=-1)


def unit_perp(theta):
    t = np.asarray(theta, dtype=float)
    return np.stack([-np.sin(t), np.cos(t)], axis=-1)


class ConvexShape(ABC):
    """A compact convex set O in the plane with non-empty interior."""

    kind: str = "shape"          # the JSON ``type``

    # --- the support function ---------------------------------------------------------
    @abstractmethod
    def support(self, theta):
        """h(θ), vectorised over θ."""

    @abstractmethod
    def support_d(self, theta):
        """h'(θ), vectorised over θ."""

    def support_dd(self, theta):
        """h''(θ); default: central difference of ``support_d`` with step 1e-6 (approximate)."""
        t = np.asarray(theta, dtype=float)
        eps = 1e-6
        return (self.support_d(t + eps) - self.support_d(t - eps)) / (2 * eps)

    def support_derivatives(self, theta) -> tuple[np.ndarray, np.ndarray]:
        """(h'(θ), h''(θ)) together; shapes whose two share work override it (default: the two calls)."""
        return self.support_d(theta), self.support_dd(theta)

    def support_point(self, theta) -> np.ndarray:
        """p(θ) = h u + h' u': the boundary point with outward normal θ (shape (..., 2))."""
        t = np.asarray(theta, dtype=float)
        return self.support(t)[..., None] * unit(t) + self.support_d(t)[..., None] * unit_perp(t)

    def breakpoints(self) -> tuple[float, ...]:
        """Normal angles where h is not analytic (split points for quadrature); none by default."""
        return ()

    # --- boundary and measures --------------------------------------------------------
    @abstractmethod
    def pieces(self) -> tuple[Arc | Flat | Curve, ...]:
        """∂O as pieces in increasing normal angle over one full turn (see :mod:`mwr.geometry.pieces`)."""

    @property
    @abstractmethod
    def area(self) -> float:
        """Area of O."""

    @property
    @abstractmethod
    def perimeter(self) -> float:
        """Perimeter of O."""

    @abstractmethod
    def moved(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "ConvexShape":
        """Image under p ↦ R(angle) p + translation."""

    @abstractmethod
    def to_dict(self) -> dict:
        """JSON-ready description with a ``type`` key (the scene schema)."""

    # --- derived ----------------------------------------------------------------------
    def signed_distance(self, points) -> np.ndarray:
        """sd(p, O) for points of shape (..., 2): distance outside, minus the depth inside.

        Generic form: the maximum over θ of p·u(θ) − h(θ), bracketed on 256 normal angles
        plus the shape's breakpoints (every local maximum's sign change of the derivative
        f'(θ) = p·u'(θ) − h'(θ) is caught unless two extrema share one 1.4° cell) and
        refined by bisection on the sign of f' down to adjacent floating-point angles. It
        needs only h and h' (robust where h'' is huge or h' jumps, as at a Minkowski sum's
        edges). Shapes with a closed form (disc, polygon, capsule, rounded box) override it.
        """
        p = np.asarray(points, dtype=float)
        theta = _argmax_normal(self, p.reshape(-1, 2))
        val = np.einsum("ij,ij->i", p.reshape(-1, 2), unit(theta)) - self.support(theta)
        return val.reshape(p.shape[:-1])

    def nearest_normal(self, points) -> np.ndarray:
        """The outward normal angle θ* maximising p·u − h(θ) (direction from O to p when outside)."""
        p = np.asarray(points, dtype=float)
        return _argmax_normal(self, p.reshape(-1, 2)).reshape(p.shape[:-1])

    def contains(self, points) -> np.ndarray:
        """Whether points lie in the closed set O."""
        return self.signed_distance(points) <= 0.0

    def bounding_box(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) from the support function (exact)."""
        h = self.support(np.array([0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi]))
        return -float(h[2]), -float(h[3]), float(h[0]), float(h[1])

    def outline(self, n: int = 256) -> np.ndarray:
        """(≈n, 2) points on ∂O in CCW order, for drawing (corners and edges kept exactly)."""
        pts = []
        for piece in self.pieces():
            if isinstance(piece, Flat):
                pts.append(np.array([piece.p0]))
            elif isinstance(piece, Arc):
                k = max(2, int(n * (piece.n1 - piece.n0) / (2 * math.pi)))
                t = np.linspace(piece.n0, piece.n1, k)
                pts.append(np.asarray(piece.center) + piece.radius * unit(t))
            else:
                k = max(2, int(n * (piece.n1 - piece.n0) / (2 * math.pi)))
                pts.append(piece.shape.support_point(np.linspace(piece.n0, piece.n1, k)))
        return np.concatenate(pts)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.to_dict()})"


_N = 256


def _grid(shape) -> np.ndarray:
    g = np.linspace(-math.pi, math.pi, _N + 1)[:-1]
    bp = np.asarray(shape.breakpoints(), dtype=float)
    if bp.size:
        bp = np.mod(bp + math.pi, 2 * math.pi) - math.pi
        g = np.unique(np.r_[g, bp])
    return g


def _argmax_normal(shape, p: np.ndarray) -> np.ndarray:
    """Global maximiser θ* of p·u(θ) − h(θ) for points p of shape (n, 2) (see ``signed_distance``)."""
    grid = _grid(shape)
    nxt = np.r_[grid[1:], grid[0] + 2 * math.pi]
    u, up = unit(grid), unit_perp(grid)
    f = p @ u.T - shape.support(grid)
    g = p @ up.T - shape.support_d(grid)
    g_next = p @ unit_perp(nxt).T - shape.support_d(nxt)
    best_theta = grid[np.argmax(f, axis=1)]
    best_val = np.max(f, axis=1)
    rows, cols = np.nonzero((g > 0) & (g_next <= 0))
    if rows.size:
        q = p[rows]
        lo, hi = grid[cols].copy(), nxt[cols].copy()
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            active = (mid > lo) & (mid < hi)
            if not np.any(active):
                break
            gm = np.einsum("ij,ij->i", q, unit_perp(mid)) - shape.support_d(mid)
            up_ = active & (gm > 0)
            down = active & ~(gm > 0)
            lo = np.where(up_, mid, lo)
            hi = np.where(down, mid, hi)
        cand = np.stack([lo, hi], axis=1)                       # the root lies between adjacent floats
        vals = np.stack([np.einsum("ij,ij->i", q, unit(c)) - shape.support(c) for c in cand.T], axis=1)
        k = np.argmax(vals, axis=1)
        theta = cand[np.arange(len(k)), k]
        val = vals[np.arange(len(k)), k]
        order = np.lexsort((val, rows))
        last = np.r_[rows[order][1:] != rows[order][:-1], True]
        sel = order[last]
        take = val[sel] >= best_val[rows[sel]]
        best_theta[rows[sel][take]] = theta[sel][take]
        best_val[rows[sel][take]] = val[sel][take]
    return best_theta
