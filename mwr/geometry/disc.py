"""Disc obstacle: h(θ) = c·u(θ) + R; everything in closed form."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate
from .base import ConvexShape, unit, unit_perp
from .pieces import Arc

__all__ = ["Disc"]


@dataclass(frozen=True, repr=False)
class Disc(ConvexShape):
    center: tuple[float, float]
    radius: float
    kind = "disc"

    def __post_init__(self):
        object.__setattr__(self, "center", _validate.point(self.center, "disc center"))
        object.__setattr__(self, "radius", _validate.positive(self.radius, "disc radius"))

    def support(self, theta):
        u = unit(theta)
        return u @ np.asarray(self.center) + self.radius

    def support_d(self, theta):
        return unit_perp(theta) @ np.asarray(self.center)

    def support_dd(self, theta):
        return -(unit(theta) @ np.asarray(self.center))

    def pieces(self):
        return (Arc(self.center, self.radius, -math.pi, math.pi),)

    @property
    def area(self) -> float:
        return math.pi * self.radius ** 2

    @property
    def perimeter(self) -> float:
        return 2 * math.pi * self.radius

    def moved(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "Disc":
        c, s = math.cos(angle), math.sin(angle)
        x, y = self.center
        return Disc((c * x - s * y + translation[0], s * x + c * y + translation[1]), self.radius)

    def to_dict(self) -> dict:
        return {"type": "disc", "center": list(self.center), "radius": self.radius}

    def signed_distance(self, points) -> np.ndarray:
        p = np.asarray(points, dtype=float)
        return np.hypot(p[..., 0] - self.center[0], p[..., 1] - self.center[1]) - self.radius

    def nearest_normal(self, points) -> np.ndarray:
        p = np.asarray(points, dtype=float)
        return np.arctan2(p[..., 1] - self.center[1], p[..., 0] - self.center[0])
