"""The shape interface every convex obstacle implements (support function, pieces, measures).

Notation: u(θ) = (cos θ, sin θ), u'(θ) = (−sin θ, cos θ); h(θ) = max_{p ∈ O} p·u(θ) is
the support function of the convex set O. Its support point with outward normal θ is
p(θ) = h u + h' u' and the radius of curvature there is h + h''. The signed distance
of a point p to O is the exact identity

    sd(p, O) = max_θ ( p·u(θ) − h(θ) )

(positive outside, minus the depth inside), and the seed's obstacle function is
m(p) = sd(p, O) − r for the robot radius r (MATH.md §7).

A new shape needs ``support``, ``support_d``, ``pieces``, ``area``, ``perimeter``,
``moved`` and ``to_dict``; everything else (the grown boundary, distances, collision,
the planner) works from those. ``support_dd`` defaults to a central difference of
``support_d`` (approximate, about 1e-7); shapes with a closed form override it.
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
        (every local maximum's sign change of the derivative is caught unless two
        extrema share one 1.4° cell) and refined by safeguarded Newton to 1e-14 rad.
        Discs and polygons override this with closed forms.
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


_GRID = np.linspace(-math.pi, math.pi, 257)[:-1]


def _argmax_normal(shape: ConvexShape, p: np.ndarray) -> np.ndarray:
    """Vectorised global maximiser of f(θ) = p·u(θ) − h(θ) (see ``signed_distance``)."""
    n = len(p)
    grid = _GRID
    u, up = unit(grid), unit_perp(grid)
    h, hd = shape.support(grid), shape.support_d(grid)
    f = p @ u.T - h                                # (n, G)
    g = p @ up.T - hd                              # f'(θ)
    g_next = np.roll(g, -1, axis=1)
    brackets = (g > 0) & (g_next <= 0)             # a local maximum in (θ_j, θ_{j+1}]
    best_theta = grid[np.argmax(f, axis=1)]
    best_val = np.max(f, axis=1)
    rows, cols = np.nonzero(brackets)
    if rows.size:
        lo = grid[cols]
        hi = lo + (grid[1] - grid[0])
        theta = _refine(shape, p[rows], lo, hi)
        val = np.einsum("ij,ij->i", p[rows], unit(theta)) - shape.support(theta)
        order = np.lexsort((val, rows))            # per row, the largest refined maximum comes last
        last = np.r_[rows[order][1:] != rows[order][:-1], True]
        sel = order[last]
        take = val[sel] >= best_val[rows[sel]]
        best_theta[rows[sel][take]] = theta[sel][take]
    return best_theta


def _refine(shape: ConvexShape, p: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Root of f'(θ) = p·u'(θ) − h'(θ) in [lo, hi] (f' > 0 at lo, ≤ 0 at hi): Newton with bisection."""
    lo, hi = lo.copy(), hi.copy()
    t = 0.5 * (lo + hi)
    for _ in range(80):
        g = np.einsum("ij,ij->i", p, unit_perp(t)) - shape.support_d(t)
        dg = -np.einsum("ij,ij->i", p, unit(t)) - shape.support_dd(t)
        pos = g > 0
        lo = np.where(pos, t, lo)
        hi = np.where(pos, hi, t)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = t - g / dg
        inside = np.isfinite(step) & (step > lo) & (step < hi)
        t_new = np.where(inside, step, 0.5 * (lo + hi))
        if np.all(np.abs(t_new - t) <= 1e-14) or np.all(hi - lo <= 1e-14):
            t = t_new
            break
        t = t_new
    return t
