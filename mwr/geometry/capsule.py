"""Capsule (stadium) obstacle: the segment a→b grown by a disc; everything in closed form.

O = [a, b] ⊕ disc(radius), so h(θ) = max(a·u, b·u) + radius, its boundary is two
straight edges parallel to b − a and two half circles about a and b, and the signed
distance is the distance to the segment minus the radius.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..errors import InvalidShapeError
from .base import ConvexShape, unit, unit_perp
from .pieces import Arc, Flat

__all__ = ["Capsule"]


@dataclass(frozen=True, repr=False)
class Capsule(ConvexShape):
    """The points within ``radius`` of the segment from ``a`` to ``b``.

    Parameters
    ----------
    a, b : (x, y)
        End points of the core segment; they must differ (a capsule with a = b is a
        :class:`~mwr.geometry.Disc`).
    radius : float
        Finite and > 0.

    Raises
    ------
    InvalidParameterError
        For a non-finite end point or a radius that is not finite and positive.
    InvalidShapeError
        When a and b coincide (to 1e-12 relative).
    """

    a: tuple[float, float]
    b: tuple[float, float]
    radius: float
    kind = "capsule"

    def __post_init__(self):
        a = _validate.point(self.a, "capsule a")
        b = _validate.point(self.b, "capsule b")
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "radius", _validate.positive(self.radius, "capsule radius"))
        scale = max(1.0, abs(a[0]), abs(a[1]), abs(b[0]), abs(b[1]))
        if math.hypot(b[0] - a[0], b[1] - a[1]) <= 1e-12 * scale:
            raise InvalidShapeError("capsule", f"end points a and b coincide ({a}); use Disc for a round obstacle")

    # --- geometry of the core segment -------------------------------------------------------
    @property
    def length(self) -> float:
        """|b − a|, the length of the core segment (and of each straight edge)."""
        return math.hypot(self.b[0] - self.a[0], self.b[1] - self.a[1])

    @property
    def direction(self) -> float:
        """Heading ψ of b − a."""
        return math.atan2(self.b[1] - self.a[1], self.b[0] - self.a[0])

    def _ends(self) -> np.ndarray:
        return np.array([self.a, self.b])

    def _support_end(self, theta) -> np.ndarray:
        return self._ends()[np.argmax(unit(theta) @ self._ends().T, axis=-1)]

    # --- the support function ------------------------------------------------------------------
    def support(self, theta):
        return np.max(unit(theta) @ self._ends().T, axis=-1) + self.radius

    def support_d(self, theta):
        return np.einsum("...i,...i->...", unit_perp(theta), self._support_end(theta))

    def support_dd(self, theta):
        return -np.einsum("...i,...i->...", unit(theta), self._support_end(theta))

    # --- boundary and measures ---------------------------------------------------------------
    def pieces(self):
        """Edge on the right of a→b, half circle about b, edge back on the left, half circle about a."""
        psi, rho = self.direction, self.radius
        a, b = np.asarray(self.a), np.asarray(self.b)
        right, left = psi - 0.5 * math.pi, psi + 0.5 * math.pi
        ur, ul = rho * unit(right), rho * unit(left)
        return (Flat(tuple(a + ur), tuple(b + ur), right),
                Arc(self.b, rho, right, left),
                Flat(tuple(b + ul), tuple(a + ul), left),
                Arc(self.a, rho, left, right + 2 * math.pi))

    @property
    def area(self) -> float:
        """2·radius·|b − a| + π radius²."""
        return 2 * self.radius * self.length + math.pi * self.radius ** 2

    @property
    def perimeter(self) -> float:
        """2|b − a| + 2π radius."""
        return 2 * self.length + 2 * math.pi * self.radius

    def moved(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "Capsule":
        c, s = math.cos(angle), math.sin(angle)
        tx, ty = translation

        def f(p):
            return (c * p[0] - s * p[1] + tx, s * p[0] + c * p[1] + ty)

        return Capsule(f(self.a), f(self.b), self.radius)

    def to_dict(self) -> dict:
        return {"type": "capsule", "a": list(self.a), "b": list(self.b), "radius": self.radius}

    # --- distances (exact) -----------------------------------------------------------------------
    def _segment_offset(self, points):
        """p − (closest point of the segment a→b), shape (..., 2)."""
        p = np.asarray(points, dtype=float)
        a = np.asarray(self.a)
        e = np.asarray(self.b) - a
        d = p - a
        t = np.clip((d @ e) / (e @ e), 0.0, 1.0)
        return d - t[..., None] * e

    def signed_distance(self, points) -> np.ndarray:
        """Exact: distance to the segment a→b minus the radius."""
        off = self._segment_offset(points)
        return np.hypot(off[..., 0], off[..., 1]) - self.radius

    def nearest_normal(self, points) -> np.ndarray:
        """Exact: the direction from the nearest segment point; on the segment, the normal of the nearer edge
        (the right one, ψ − π/2, for points on the segment itself)."""
        p = np.asarray(points, dtype=float)
        off = self._segment_offset(p)
        e = np.asarray(self.b) - np.asarray(self.a)
        d = p - np.asarray(self.a)
        side = e[0] * d[..., 1] - e[1] * d[..., 0]                   # > 0: left of a→b
        psi = self.direction
        on_segment = (off[..., 0] == 0.0) & (off[..., 1] == 0.0)
        edge = np.where(side > 0, psi + 0.5 * math.pi, psi - 0.5 * math.pi)
        return np.where(on_segment, edge, np.arctan2(off[..., 1], off[..., 0]))
