"""Motion along the boundary of a grown obstacle, as a path segment (seed §IV-D;
docs/theory.md, "Jump points and the paper's lemmas").

On ∂P the heading stays tangent (Lemma 3): θ = τ(s) (the CCW tangent) or τ(s) + π.
With s the arc length, dθ/ds = κ(s) ∈ [0, 1/r] and a centre speed ds/dt, the wheels are

    u1 = (ds/dt)(c − bκ),   u2 = (ds/dt)(c + bκ),   c = ±1 the heading class,

so at full wheel speed |ds/dt| = 1/(1 + bκ). Since bκ ≤ b/r < 1 the cost rate
max(|v|, b|ω|) is |ds/dt|: the cost is the arc length |Δs| and the duration is
|Δs| + b·|Δτ| (Δτ the tangent's turning).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInputError, MwrError
from .geometry.boundary import GrownBoundary
from .path import SegmentBase

__all__ = ["BoundarySegment"]


@dataclass(frozen=True)
class BoundarySegment(SegmentBase):
    """Follow ∂P from arc length ``s0`` by the signed arc length ``ds`` (> 0: counter-clockwise).

    ``heading_class`` +1 keeps the heading on the CCW tangent, −1 on its opposite; the gear
    is sign(ds)·heading_class. ``obstacle`` is an optional index for reports.
    """

    boundary: GrownBoundary
    s0: float
    ds: float
    heading_class: int
    obstacle: int | None = None
    kind = "B"

    def __post_init__(self):
        if not isinstance(self.boundary, GrownBoundary):
            raise InvalidInputError("boundary", f"must be a GrownBoundary, got {type(self.boundary).__name__}")
        if self.heading_class not in (1, -1):
            raise InvalidInputError("heading_class", f"must be +1 or -1, got {self.heading_class!r}")
        if not (math.isfinite(self.s0) and math.isfinite(self.ds)) or abs(self.ds) >= self.boundary.length:
            raise InvalidInputError("ds", f"must be finite and shorter than the boundary "
                                          f"({self.boundary.length:.6g}), got s0={self.s0}, ds={self.ds}")

    @property
    def amount(self) -> float:
        return self.ds

    @property
    def sign(self) -> float:
        return 1.0 if self.ds * self.heading_class >= 0 else -1.0

    @property
    def s1(self) -> float:
        return self.s0 + self.ds

    def turning(self, s=None) -> np.ndarray | float:
        """|Δτ| of the tangent from s0 to s (default: the end), ∫ κ ds over the travelled part."""
        s = self.s1 if s is None else s
        n0 = self.boundary.normal_at(self.s0)
        n = self.boundary.normal_at(s)
        d = np.where(self.ds >= 0, np.mod(n - n0, 2 * math.pi), np.mod(n0 - n, 2 * math.pi))
        # a full-lap remainder of 2π − ε for a zero move is rounding: fold it back
        d = np.where(d > 2 * math.pi - 1e-12, 0.0, d)
        return float(d) if np.ndim(d) == 0 else d

    @property
    def delta_theta(self) -> float:
        return math.copysign(self.turning(), self.ds)

    def cost(self, b: float) -> float:
        return abs(self.ds)

    def duration(self, b: float) -> float:
        return abs(self.ds) + b * self.turning()

    def _heading(self, q, s) -> np.ndarray:
        return q[2] + np.copysign(self.turning(s), self.ds)

    def end(self, q, b: float) -> tuple[float, float, float]:
        p = self.boundary.point(self.s1)
        return float(p[0]), float(p[1]), float(self._heading(q, self.s1))

    def _s_at_time(self, b: float, t) -> np.ndarray:
        """Arc length reached after time t: solves t(σ) = σ + b·turning(s0 ± σ) for the travelled σ.

        t(σ) is increasing with slope 1 + bκ ∈ [1, 1 + b/r]: Newton steps, safeguarded by
        bisection (κ jumps where a polygon's edge meets a corner arc), to 1e-13.
        """
        t = np.asarray(t, dtype=float)
        sign = 1.0 if self.ds >= 0 else -1.0
        lo, hi = np.zeros_like(t), np.full_like(t, abs(self.ds))
        x = np.clip(t / (1.0 + 0.5 * b / self.boundary.r), lo, hi)
        for _ in range(100):
            s = self.s0 + sign * x
            f = x + b * np.asarray(self.turning(s)) - t
            lo, hi = np.where(f < 0, x, lo), np.where(f < 0, hi, x)
            step = x - f / (1.0 + b * self.boundary.curvature(s))
            x_new = np.where((step > lo) & (step < hi), step, 0.5 * (lo + hi))
            converged = np.all((np.abs(f) <= 1e-13) | (hi - lo <= 1e-13))
            x = np.where(np.abs(f) <= 1e-13, x, x_new)
            if converged:
                break
        return self.s0 + sign * x

    def states(self, q, b: float, frac) -> np.ndarray:
        s = self._s_at_time(b, np.asarray(frac) * self.duration(b))
        p = self.boundary.point(s)
        return np.concatenate([p, np.asarray(self._heading(q, s))[..., None]], axis=-1)

    def wheels_at(self, q, b: float, frac):
        s = self._s_at_time(b, np.asarray(frac) * self.duration(b))
        kappa = self.boundary.curvature(s)
        rate = math.copysign(1.0, self.ds) / (1.0 + b * kappa)
        c = float(self.heading_class)
        return rate * (c - b * kappa), rate * (c + b * kappa)

    def reversed(self) -> "BoundarySegment":
        return BoundarySegment(self.boundary, self.s1, -self.ds, self.heading_class, self.obstacle)

    def transformed(self, angle: float, translation) -> "BoundarySegment":
        shape = self.boundary.shape.moved(angle, translation)
        moved = GrownBoundary(shape, self.boundary.r)
        p = self.boundary.point(self.s0)
        c, s = math.cos(angle), math.sin(angle)
        q = np.array([c * p[0] - s * p[1] + translation[0], s * p[0] + c * p[1] + translation[1]])
        s0, _ = moved.nearest(q)
        return BoundarySegment(moved, float(s0), self.ds, self.heading_class, self.obstacle)

    def merged(self, other) -> "BoundarySegment | None":
        """Two pieces of one boundary run in the same class and sense, end to start, as one."""
        if (isinstance(other, BoundarySegment) and other.boundary is self.boundary
                and other.heading_class == self.heading_class and (other.ds >= 0) == (self.ds >= 0)
                and abs(math.remainder(other.s0 - self.s1, self.boundary.length)) <= 1e-9
                and abs(self.ds + other.ds) < self.boundary.length):
            return BoundarySegment(self.boundary, self.s0, self.ds + other.ds, self.heading_class, self.obstacle)
        return None

    def mirrored(self):
        raise MwrError("mirroring a path that follows an obstacle boundary is not supported")

    def scaled(self, s: float):
        raise MwrError("scaling a path that follows an obstacle boundary is not supported; scale the scene")

    def __str__(self) -> str:
        tag = "" if self.obstacle is None else f"@{self.obstacle}"
        return f"B{'+' if self.sign > 0 else '-'}{abs(self.ds):.2f}{tag}"
