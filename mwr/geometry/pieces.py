"""Boundary pieces of a convex shape, ordered by outward-normal angle
(docs/theory.md, "Jump points and the paper's lemmas", seed eq. 5).

A convex curve is traversed counter-clockwise as its outward normal angle θ grows. Every
shape describes its boundary ∂O as a sequence of pieces covering normal angles
[θ_start, θ_start + 2π):

* :class:`Arc` — the points at distance ``radius`` ≥ 0 from ``center`` with normals in
  [n0, n1] (a disc, or a polygon vertex with radius 0);
* :class:`Flat` — a straight edge p0 → p1 with the single outward normal ``normal``;
* :class:`Curve` — a smooth strictly convex part, the support points
  p(θ) = h(θ) u(θ) + h'(θ) u'(θ) of ``shape`` for θ in [n0, n1]; optionally with a
  :class:`Chart`, a regular parametrisation of the same part by a parameter ψ of the
  shape's choosing, for curves whose support point is not a smooth function of θ
  (a flat point, R_O = ∞, makes p(θ) only Hölder-continuous there).

Growing by r (P = O ⊕ disc(r)) maps each piece to one piece of ∂P: an arc of radius
``radius + r``, an edge shifted by r along its normal, or the curve p(θ) + r u(θ).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

__all__ = ["Arc", "Flat", "Curve", "Chart"]


@dataclass(frozen=True)
class Arc:
    center: tuple[float, float]
    radius: float
    n0: float
    n1: float


@dataclass(frozen=True)
class Flat:
    p0: tuple[float, float]
    p1: tuple[float, float]
    normal: float


class Chart(ABC):
    """A regular parametrisation ψ ∈ [lo, hi] of one :class:`Curve` piece of ∂O.

    The chart supplies, vectorised over ψ, the point p(ψ) of ∂O, its speed |p'(ψ)| > 0
    (finite and nonzero everywhere: that is what makes the chart regular), the outward
    normal angle θ(ψ) (continuous and non-decreasing, θ(lo) = n0 and θ(hi) = n1 of the
    piece), the curvature κ_O(ψ) = θ'(ψ)/|p'(ψ)| ≥ 0 (finite; 0 at flat points) and the
    inverse ψ(θ), the parameter of the support point with normal θ. ``breakpoints`` lists
    the ψ where these functions are not analytic (quadrature panels are graded toward
    them). Growing by r maps p(ψ) to q(ψ) = p(ψ) + r u(θ(ψ)), whose arc length grows by
    ds = |p'(ψ)| (1 + r κ_O(ψ)) dψ.
    """

    lo: float
    hi: float

    @abstractmethod
    def point(self, psi):
        """p(ψ), shape (..., 2)."""

    @abstractmethod
    def speed(self, psi):
        """|p'(ψ)| > 0."""

    @abstractmethod
    def normal(self, psi):
        """Outward normal angle θ(ψ), continuous over [lo, hi]."""

    @abstractmethod
    def curvature(self, psi):
        """κ_O(ψ) ≥ 0, finite."""

    @abstractmethod
    def param(self, theta):
        """ψ(θ): the parameter of the support point with outward normal θ ∈ [n0, n1]."""

    def rates(self, psi):
        """(θ, |p'|, κ_O) at ψ together; charts whose three share work override it."""
        return self.normal(psi), self.speed(psi), self.curvature(psi)

    def breakpoints(self) -> tuple[float, ...]:
        """Parameters in [lo, hi] where the chart is not analytic (none by default)."""
        return ()


@dataclass(frozen=True)
class Curve:
    """A smooth strictly convex piece: the support points of ``shape`` for θ ∈ [n0, n1].

    ``chart``, when given, is a :class:`Chart` of the same piece that the grown boundary
    uses in place of the normal angle (for curves with flat points, where p(θ) is not
    smooth in θ).
    """

    shape: Any
    n0: float
    n1: float
    chart: Chart | None = None
