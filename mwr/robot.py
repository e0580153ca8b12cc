"""The differential-drive disc robot: kinematics (seed eq. 1–2), wheel cost (eq. 3), (u1,u2) ↔ (v, ω)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _validate
from .errors import InvalidParameterError

__all__ = ["Robot", "wheel_cost", "wheels_to_unicycle", "unicycle_to_wheels"]


def wheel_cost(u1, u2):
    """Running cost L = (|u1| + |u2|)/2 of seed eq. (3), vectorised."""
    return 0.5 * (np.abs(u1) + np.abs(u2))


def wheels_to_unicycle(u1, u2, b: float):
    """Centre speed and turning rate ``v = (u1+u2)/2``, ``ω = (u2-u1)/(2b)`` (docs/theory.md, "Model and cost")."""
    u1 = np.asarray(u1, dtype=float)
    u2 = np.asarray(u2, dtype=float)
    return 0.5 * (u1 + u2), (u2 - u1) / (2.0 * b)


def unicycle_to_wheels(v, omega, b: float):
    """Inverse of :func:`wheels_to_unicycle`: ``u1 = v - bω``, ``u2 = v + bω``."""
    v = np.asarray(v, dtype=float)
    omega = np.asarray(omega, dtype=float)
    return v - b * omega, v + b * omega


@dataclass(frozen=True)
class Robot:
    """A disc of radius ``r`` whose wheels are ``2b`` apart (seed Fig. 1), with ``0 < b < r``.

    The configuration ``q = (x, y, θ)`` is the axle midpoint and the heading; the left
    wheel sits at ``(x, y) + b(-sin θ, cos θ)``, the right one opposite.
    """

    b: float
    r: float

    def __post_init__(self):
        b = _validate.positive(self.b, "b (half axle length)")
        r = _validate.positive(self.r, "r (robot radius)")
        if not r > b:
            raise InvalidParameterError(
                "r (robot radius)", f"must exceed the half axle length b (r > b), got r = {r} and b = {b}")
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "r", r)

    # --- kinematics, seed eq. (1)-(2) -------------------------------------------------
    def f1(self, q) -> np.ndarray:
        """Vector field of the left wheel: ``f1 = (cos θ/2, sin θ/2, -1/(2b))``; q of shape (..., 3)."""
        return _field(np.asarray(q, dtype=float), -1.0 / (2.0 * self.b))

    def f2(self, q) -> np.ndarray:
        """Vector field of the right wheel: ``f2 = (cos θ/2, sin θ/2, +1/(2b))``."""
        return _field(np.asarray(q, dtype=float), 1.0 / (2.0 * self.b))

    def velocity(self, q, u1, u2) -> np.ndarray:
        """``q̇ = u1 f1(q) + u2 f2(q)`` (seed eq. 1), broadcasting over q and the wheel speeds."""
        u1 = np.asarray(u1, dtype=float)[..., None]
        u2 = np.asarray(u2, dtype=float)[..., None]
        return u1 * self.f1(q) + u2 * self.f2(q)

    def cost_rate(self, u1, u2):
        """``L = (|u1|+|u2|)/2``, which equals ``max(|v|, b|ω|)`` (docs/theory.md, "Model and cost")."""
        return wheel_cost(u1, u2)

    def to_unicycle(self, u1, u2):
        """(u1, u2) → (v, ω)."""
        return wheels_to_unicycle(u1, u2, self.b)

    def to_wheels(self, v, omega):
        """(v, ω) → (u1, u2)."""
        return unicycle_to_wheels(v, omega, self.b)

    def wheel_positions(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Left and right wheel contact points for configurations q (..., 3)."""
        q = np.asarray(q, dtype=float)
        n = np.stack([-np.sin(q[..., 2]), np.cos(q[..., 2])], axis=-1)
        return q[..., :2] + self.b * n, q[..., :2] - self.b * n


def _field(q: np.ndarray, dtheta: float) -> np.ndarray:
    th = q[..., 2]
    return np.stack([0.5 * np.cos(th), 0.5 * np.sin(th), np.full_like(th, dtheta)], axis=-1)
