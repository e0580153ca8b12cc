"""Rounded rectangle obstacle: a w×h box with corners rounded by ρ; everything in closed form.

O = inner ⊕ disc(ρ) with ``inner`` the (w − 2ρ)×(h − 2ρ) rectangle, so in the box's
frame (t = θ − angle, half sizes e_x = w/2 − ρ, e_y = h/2 − ρ)

    h(θ) = center·u(θ) + e_x |cos t| + e_y |sin t| + ρ,

the boundary is four straight edges and four quarter circles of radius ρ (radius 0,
i.e. plain corners, when ρ = 0), and the signed distance is the rectangle's exact
signed distance minus ρ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..errors import InvalidParameterError
from .base import ConvexShape, unit
from .pieces import Arc, Flat

__all__ = ["RoundedBox"]


@dataclass(frozen=True, repr=False)
class RoundedBox(ConvexShape):
    """A ``size`` = (w, h) rectangle centred at ``center``, rotated by ``angle``, corners rounded by ``radius``.

    Parameters
    ----------
    center : (x, y)
    size : (w, h)
        Full width and height, finite and > 0.
    radius : float
        Corner radius ρ with 0 ≤ ρ < min(w, h)/2 (ρ = 0: a plain rectangle; ρ = min(w, h)/2
        would be a stadium, which is a :class:`~mwr.geometry.Capsule`).
    angle : float
        Rotation (radians).

    Raises
    ------
    InvalidParameterError
        For a non-finite centre or angle, a non-positive size, or a radius outside
        [0, min(w, h)/2); the message names the field.
    """

    center: tuple[float, float]
    size: tuple[float, float]
    radius: float
    angle: float = 0.0
    kind = "rounded_box"

    def __post_init__(self):
        object.__setattr__(self, "center", _validate.point(self.center, "rounded_box center"))
        w, h = _validate.point(self.size, "rounded_box size")
        w = _validate.positive(w, "rounded_box width (size[0])")
        h = _validate.positive(h, "rounded_box height (size[1])")
        object.__setattr__(self, "size", (w, h))
        rho = _validate.finite(self.radius, "rounded_box radius")
        if rho < 0 or rho >= 0.5 * min(w, h):
            raise InvalidParameterError(
                "rounded_box radius",
                f"must satisfy 0 <= radius < min(w, h)/2 = {0.5 * min(w, h)}, got {rho}"
                + (" (radius = min(w, h)/2 is a stadium: use Capsule)" if rho == 0.5 * min(w, h) else ""))
        object.__setattr__(self, "radius", rho)
        object.__setattr__(self, "angle", _validate.finite(self.angle, "rounded_box angle"))

    # --- frame -----------------------------------------------------------------------------
    @property
    def half_inner(self) -> tuple[float, float]:
        """(e_x, e_y): half sizes of the inner rectangle."""
        return 0.5 * self.size[0] - self.radius, 0.5 * self.size[1] - self.radius

    def _to_frame(self, points) -> np.ndarray:
        c, s = math.cos(self.angle), math.sin(self.angle)
        d = np.asarray(points, dtype=float) - np.asarray(self.center)
        return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)

    def _from_frame(self, local) -> np.ndarray:
        c, s = math.cos(self.angle), math.sin(self.angle)
        local = np.asarray(local, dtype=float)
        return np.stack([self.center[0] + c * local[..., 0] - s * local[..., 1],
                         self.center[1] + s * local[..., 0] + c * local[..., 1]], axis=-1)

    def _corner(self, theta) -> np.ndarray:
        """The inner-rectangle corner (world coordinates) that supports normal θ."""
        ex, ey = self.half_inner
        t = np.asarray(theta, dtype=float) - self.angle
        local = np.stack([np.where(np.cos(t) >= 0, ex, -ex), np.where(np.sin(t) >= 0, ey, -ey)], axis=-1)
        return self._from_frame(local)

    # --- the support function ----------------------------------------------------------------
    def support(self, theta):
        ex, ey = self.half_inner
        t = np.asarray(theta, dtype=float) - self.angle
        return unit(theta) @ np.asarray(self.center) + ex * np.abs(np.cos(t)) + ey * np.abs(np.sin(t)) + self.radius

    def support_d(self, theta):
        t = np.asarray(theta, dtype=float)
        c = self._corner(t)
        return -np.sin(t) * c[..., 0] + np.cos(t) * c[..., 1]

    def support_dd(self, theta):
        t = np.asarray(theta, dtype=float)
        c = self._corner(t)
        return -(np.cos(t) * c[..., 0] + np.sin(t) * c[..., 1])

    # --- boundary and measures ---------------------------------------------------------------
    def pieces(self):
        """Right edge (normal = angle), corner, top edge, corner, left edge, corner, bottom edge, corner."""
        ex, ey = self.half_inner
        rho, phi = self.radius, self.angle
        corners = [(ex, ey), (-ex, ey), (-ex, -ey), (ex, -ey)]          # CCW, corner k follows edge k
        out = []
        for k in range(4):
            n = phi + k * 0.5 * math.pi
            prev = corners[k - 1]
            cur = corners[k]
            off = rho * np.array(((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[k])
            p0 = self._from_frame(np.asarray(prev) + off)
            p1 = self._from_frame(np.asarray(cur) + off)
            out.append(Flat(tuple(map(float, p0)), tuple(map(float, p1)), n))
            out.append(Arc(tuple(map(float, self._from_frame(cur))), rho, n, n + 0.5 * math.pi))
        return tuple(out)

    @property
    def area(self) -> float:
        """w·h − (4 − π)ρ²."""
        w, h = self.size
        return w * h - (4 - math.pi) * self.radius ** 2

    @property
    def perimeter(self) -> float:
        """2(w + h) − 8ρ + 2πρ."""
        w, h = self.size
        return 2 * (w + h) - (8 - 2 * math.pi) * self.radius

    def moved(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "RoundedBox":
        c, s = math.cos(angle), math.sin(angle)
        x, y = self.center
        return RoundedBox((c * x - s * y + translation[0], s * x + c * y + translation[1]), self.size,
                          self.radius, self.angle + angle)

    def to_dict(self) -> dict:
        return {"type": "rounded_box", "center": list(self.center), "size": list(self.size),
                "radius": self.radius, "angle": self.angle}

    # --- distances (exact) -----------------------------------------------------------------------
    def signed_distance(self, points) -> np.ndarray:
        """Exact: signed distance to the inner rectangle minus ρ."""
        ex, ey = self.half_inner
        local = np.abs(self._to_frame(points))
        dx, dy = local[..., 0] - ex, local[..., 1] - ey
        outside = np.hypot(np.maximum(dx, 0.0), np.maximum(dy, 0.0))
        inside = np.minimum(np.maximum(dx, dy), 0.0)
        return outside + inside - self.radius

    def nearest_normal(self, points) -> np.ndarray:
        """Exact: the direction from the nearest inner-rectangle point; inside it, the normal of the nearest edge."""
        ex, ey = self.half_inner
        local = self._to_frame(points)
        sx, sy = np.where(local[..., 0] >= 0, 1.0, -1.0), np.where(local[..., 1] >= 0, 1.0, -1.0)
        dx, dy = np.abs(local[..., 0]) - ex, np.abs(local[..., 1]) - ey
        outside = (dx > 0) | (dy > 0)
        out_angle = np.arctan2(sy * np.maximum(dy, 0.0), sx * np.maximum(dx, 0.0))
        in_angle = np.where(dx >= dy, np.where(sx > 0, 0.0, math.pi), np.where(sy > 0, 0.5, -0.5) * math.pi)
        return np.where(outside, out_angle, in_angle) + self.angle
