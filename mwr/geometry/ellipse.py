"""Ellipse obstacle: h(θ) = c·u(θ) + sqrt(a² cos²(θ−φ) + b² sin²(θ−φ)), all derivatives closed form."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import ellipe

from .. import _validate
from .base import ConvexShape, unit, unit_perp
from .pieces import Curve

__all__ = ["Ellipse"]


@dataclass(frozen=True, repr=False)
class Ellipse(ConvexShape):
    center: tuple[float, float]
    axes: tuple[float, float]          # semi-axes along the rotated x and y directions
    angle: float = 0.0
    kind = "ellipse"

    def __post_init__(self):
        object.__setattr__(self, "center", _validate.point(self.center, "ellipse center"))
        a, b = _validate.point(self.axes, "ellipse axes")
        object.__setattr__(self, "axes", (_validate.positive(a, "ellipse semi-axis a"),
                                          _validate.positive(b, "ellipse semi-axis b")))
        object.__setattr__(self, "angle", _validate.finite(self.angle, "ellipse angle"))

    def _q(self, theta):
        a, b = self.axes
        t = np.asarray(theta, dtype=float) - self.angle
        return t, a * a * np.cos(t) ** 2 + b * b * np.sin(t) ** 2

    def support(self, theta):
        _, q = self._q(theta)
        return unit(theta) @ np.asarray(self.center) + np.sqrt(q)

    def support_d(self, theta):
        a, b = self.axes
        t, q = self._q(theta)
        return unit_perp(theta) @ np.asarray(self.center) + 0.5 * (b * b - a * a) * np.sin(2 * t) / np.sqrt(q)

    def support_dd(self, theta):
        a, b = self.axes
        t, q = self._q(theta)
        hq = np.sqrt(q)
        dq = (b * b - a * a) * np.sin(2 * t)
        ddq = 2 * (b * b - a * a) * np.cos(2 * t)
        return -(unit(theta) @ np.asarray(self.center)) + ddq / (2 * hq) - dq * dq / (4 * hq ** 3)

    def support_derivatives(self, theta):
        """(h', h'') in one pass (the hot path of the collision evaluator's Newton iteration)."""
        a, b = self.axes
        th = np.asarray(theta, dtype=float)
        t = th - self.angle
        c2, s2 = np.cos(2 * t), np.sin(2 * t)
        q = 0.5 * (a * a + b * b) + 0.5 * (a * a - b * b) * c2          # a² cos² t + b² sin² t
        hq = np.sqrt(q)
        k = b * b - a * a
        cx, cy = self.center
        ct, st = np.cos(th), np.sin(th)
        d1 = -st * cx + ct * cy + 0.5 * k * s2 / hq
        d2 = -(ct * cx + st * cy) + k * c2 / hq - (k * s2) ** 2 / (4 * hq ** 3)
        return d1, d2

    def pieces(self):
        return (Curve(self, -math.pi, math.pi),)

    @property
    def area(self) -> float:
        return math.pi * self.axes[0] * self.axes[1]

    @property
    def perimeter(self) -> float:
        big, small = max(self.axes), min(self.axes)
        return 4.0 * big * float(ellipe(1.0 - (small / big) ** 2))

    def moved(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "Ellipse":
        c, s = math.cos(angle), math.sin(angle)
        x, y = self.center
        return Ellipse((c * x - s * y + translation[0], s * x + c * y + translation[1]), self.axes,
                       self.angle + angle)

    def to_dict(self) -> dict:
        return {"type": "ellipse", "center": list(self.center), "axes": list(self.axes), "angle": self.angle}
