"""Common tangent lines of two convex sets grown by radii (the bitangents of MATH.md §6, E1).

A line with unit normal u(φ) and offset c is {x : x·u(φ) = c}. It supports A ⊕ disc(ρA)
with the set on its negative side when c = h_A(φ) + ρA. Hence, for disjoint convex sets,

* outer tangents (both sets on one side):     h_A(φ) + ρA − h_B(φ) − ρB = 0,
* inner tangents (the sets on opposite sides): h_A(φ) + ρA + h_B(φ + π) + ρB = 0,

each a scalar equation in φ with exactly two roots when the grown sets are disjoint.
The roots are bracketed on a grid of 720 normal angles and refined by Brent's method
to 1e-15 rad; the touch points are the support points of the grown sets. Where a set
touches the line along an edge (a polygon flat), the touch point is the end of that
edge nearest the other set.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..geometry.base import ConvexShape, unit
from ..geometry.pieces import Flat

__all__ = ["Tangent", "common_tangents"]

_GRID = np.linspace(0.0, 2.0 * math.pi, 721)


@dataclass(frozen=True)
class Tangent:
    """One common tangent: ``p_a`` on ∂(A ⊕ ρA), ``p_b`` on ∂(B ⊕ ρB), normal angle ``phi`` of the line.

    ``heading`` is the direction from p_a to p_b; ``length`` their distance.
    """

    kind: str                   # "outer" or "inner"
    phi: float                  # the line's normal angle (A lies on the side x·u(φ) ≤ c)
    p_a: tuple[float, float]
    p_b: tuple[float, float]

    @property
    def heading(self) -> float:
        return math.atan2(self.p_b[1] - self.p_a[1], self.p_b[0] - self.p_a[0])

    @property
    def length(self) -> float:
        return math.hypot(self.p_b[0] - self.p_a[0], self.p_b[1] - self.p_a[1])


def _roots(f, grid: np.ndarray) -> list[float]:
    """Roots of f on the grid: a node where f = 0, or a sign change refined by Brent (xtol, rtol 1e-15)."""
    vals = f(grid)
    lo, hi = vals[:-1], vals[1:]
    out = []
    for i in np.flatnonzero((lo == 0.0) | (lo * hi < 0.0)):
        if lo[i] == 0.0:
            out.append(float(grid[i]))
        else:
            out.append(brentq(lambda t: float(f(np.array(t))), grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15))
    return out


_FLATS: dict = {}


def _flats(shape: ConvexShape) -> tuple:
    """(normal, (2, 2) end points) of the shape's flat pieces, kept per shape object (shapes are immutable)."""
    hit = _FLATS.get(id(shape))
    if hit is None or hit[0] is not shape:
        if len(_FLATS) >= 1024:
            _FLATS.clear()
        flats = tuple((piece.normal, np.array([piece.p0, piece.p1], dtype=float))
                      for piece in shape.pieces() if isinstance(piece, Flat))
        hit = _FLATS[id(shape)] = (shape, flats)
    return hit[1]


def _touch(shape: ConvexShape, rho: float, phi: float, toward: np.ndarray) -> np.ndarray:
    """Support point of shape ⊕ disc(ρ) with normal φ; on an edge with that normal, the end nearest ``toward``."""
    for normal, ends in _flats(shape):
        if abs(math.remainder(normal - phi, 2 * math.pi)) <= 1e-12:
            ends = ends + rho * unit(np.array(phi))
            return ends[np.argmin(np.hypot(*(ends - toward).T))]
    return shape.support_point(np.array(phi)) + rho * unit(np.array(phi))


def common_tangents(a: ConvexShape, rho_a: float, b: ConvexShape, rho_b: float) -> list[Tangent]:
    """All common tangent lines of A ⊕ disc(ρA) and B ⊕ disc(ρB) (up to 4 for disjoint sets).

    Each is returned once, oriented from A to B; the reverse orientation is the same line.
    """
    outer = lambda t: a.support(t) + rho_a - b.support(t) - rho_b            # noqa: E731
    inner = lambda t: a.support(t) + rho_a + b.support(t + math.pi) + rho_b  # noqa: E731
    out = []
    for kind, f, flip in (("outer", outer, 0.0), ("inner", inner, math.pi)):
        for phi in _roots(f, _GRID):
            phi = math.remainder(phi, 2 * math.pi)
            centre_b = np.asarray(b.support_point(np.array(phi + flip)))
            pa = _touch(a, rho_a, phi, centre_b)
            pb = _touch(b, rho_b, phi + flip, pa)
            pa = _touch(a, rho_a, phi, pb)
            out.append(Tangent(kind, phi, (float(pa[0]), float(pa[1])), (float(pb[0]), float(pb[1]))))
    unique: list[Tangent] = []
    for t in out:            # a root on a grid node can be found twice
        if not any(u.kind == t.kind and abs(math.remainder(u.phi - t.phi, 2 * math.pi)) < 1e-12 for u in unique):
            unique.append(t)
    return unique
