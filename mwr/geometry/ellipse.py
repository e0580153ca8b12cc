"""Ellipse obstacle: h(θ) = c·u(θ) + sqrt(a² cos²(θ−φ) + b² sin²(θ−φ)), all derivatives closed form.

The nearest normal (and so the signed distance, inside as well as outside) is the
root of one monotone equation. In the ellipse's frame, with semi-axes e0 ≥ e1 and the
point reflected to y = (y0, y1) ≥ 0, the nearest boundary point is
X_i = e_i² y_i / (t + e_i²) for the unique root t > −e1² of

    F(t) = (e0 y0 / (t + e0²))² + (e1 y1 / (t + e1²))² − 1,

and the outward normal there is ∝ (y0 / (t + e0²), y1 / (t + e1²)). F is decreasing and
convex on (−e1², ∞), so Newton's method from t0 = max_i(e_i y_i − e_i²) (where F ≥ 0)
increases monotonically to the root. It is run in s = t + e1² (no cancellation near the
pole) until the step is below 1e-15·s. On the major axis (y1 = 0) inside the evolute
(y0 < (e0² − e1²)/e0) the root is the pole itself and the nearest point is
X0 = e0² y0 / (e0² − e1²), X1 = e1·sqrt(1 − (X0/e0)²) (either sign: both are nearest).
(The standard reduction for the point-to-ellipse distance, e.g. D. Eberly, "Distance
from a point to an ellipse", Geometric Tools.)
"""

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
        angle = _validate.finite(self.angle, "ellipse angle")
        object.__setattr__(self, "angle", math.remainder(angle, 2 * math.pi))    # unchanged on [−π, π]

    def _q(self, theta):
        """(t, √q) with t = θ − φ and √q = √(a² cos² t + b² sin² t) = hypot(a cos t, b sin t) ≥ min(a, b) > 0.

        The hypot form has no cancellation (q computed as ½(a²+b²) + ½(a²−b²) cos 2t can
        round to 0 for a very flat ellipse) and no underflow of a² for tiny axes.
        """
        a, b = self.axes
        t = np.asarray(theta, dtype=float) - self.angle
        return t, np.hypot(a * np.cos(t), b * np.sin(t))

    def support(self, theta):
        _, hq = self._q(theta)
        return unit(theta) @ np.asarray(self.center) + hq

    def support_d(self, theta):
        a, b = self.axes
        t, hq = self._q(theta)
        return unit_perp(theta) @ np.asarray(self.center) + 0.5 * ((b - a) * (b + a)) * np.sin(2 * t) / hq

    def support_dd(self, theta):
        a, b = self.axes
        t, hq = self._q(theta)
        k = (b - a) * (b + a)
        half = 0.5 * k * np.sin(2 * t) / hq                 # q'/(2√q), so q'²/(4 q^{3/2}) = half²/√q
        return -(unit(theta) @ np.asarray(self.center)) + k * np.cos(2 * t) / hq - half * half / hq

    def support_derivatives(self, theta):
        """(h', h'') in one pass (the hot path of the collision evaluator's Newton iteration)."""
        a, b = self.axes
        th = np.asarray(theta, dtype=float)
        t = th - self.angle
        c2, s2 = np.cos(2 * t), np.sin(2 * t)
        hq = np.hypot(a * np.cos(t), b * np.sin(t))                     # √(a² cos² t + b² sin² t), see _q
        k = (b - a) * (b + a)
        cx, cy = self.center
        ct, st = np.cos(th), np.sin(th)
        half = 0.5 * k * s2 / hq
        d1 = -st * cx + ct * cy + half
        d2 = -(ct * cx + st * cy) + k * c2 / hq - half * half / hq
        return d1, d2

    def nearest_normal(self, points) -> np.ndarray:
        """Exact θ* maximising p·u(θ) − h(θ), inside O as well (the monotone Newton root of the module docstring)."""
        p = np.asarray(points, dtype=float)
        flat = p.reshape(-1, 2)
        a, b = self.axes
        phi = self.angle
        c, s = math.cos(phi), math.sin(phi)
        dx, dy = flat[:, 0] - self.center[0], flat[:, 1] - self.center[1]
        x, y = c * dx + s * dy, -s * dx + c * dy            # the ellipse's frame
        swap = a < b
        e0, e1 = (b, a) if swap else (a, b)
        z0, z1 = (np.abs(y), np.abs(x)) if swap else (np.abs(x), np.abs(y))
        n0, n1 = _ellipse_normal(z0, z1, e0, e1)
        if swap:
            n0, n1 = n1, n0
        local = np.arctan2(np.copysign(n1, y), np.copysign(n0, x))
        return (local + phi).reshape(p.shape[:-1])

    def signed_distance(self, points) -> np.ndarray:
        """Exact: p·u(θ*) − h(θ*) at the nearest normal θ*."""
        p = np.asarray(points, dtype=float)
        th = self.nearest_normal(p)
        return p[..., 0] * np.cos(th) + p[..., 1] * np.sin(th) - self.support(th)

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


def _ellipse_normal(y0, y1, e0, e1):
    """Unnormalised outward normal (n0, n1) ≥ 0 at the boundary point nearest to (y0, y1) ≥ 0, e0 ≥ e1 > 0."""
    d = e0 * e0 - e1 * e1
    A0, A1 = (e0 * y0) ** 2, (e1 * y1) ** 2
    sv = np.maximum(e1 * y1, e0 * y0 - d)               # s = t + e1², F(s0) ≥ 0
    pole = sv <= 0.0                                    # y1 = 0 inside the evolute (or the centre)
    act = np.nonzero(~pole)[0]
    for _ in range(100):
        if act.size == 0:
            break
        si = sv[act]
        u0, u1 = 1.0 / (si + d), 1.0 / si
        F = A0[act] * u0 * u0 + A1[act] * u1 * u1 - 1.0
        dF = -2.0 * (A0[act] * u0 ** 3 + A1[act] * u1 ** 3)
        step = -F / dF
        step = np.where(step > 0.0, step, 0.0)          # monotone from the left: rounding can only stall it
        sv[act] = si + step
        act = act[step > 1e-15 * si]
    safe = np.where(pole, 1.0, sv)
    n0 = np.where(pole, 0.0, y0 / (safe + d))
    n1 = np.where(pole, 0.0, y1 / safe)
    if np.any(pole):
        x0 = np.minimum(e0 * e0 * y0[pole] / d if d > 0 else 0.0 * y0[pole], e0)
        x1 = e1 * np.sqrt(np.maximum(0.0, 1.0 - (x0 / e0) ** 2))
        n0[pole], n1[pole] = x0 / (e0 * e0), x1 / (e1 * e1)
    return n0, n1
