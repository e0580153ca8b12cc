"""Boundary pieces of a convex shape, ordered by outward-normal angle (MATH.md §5, seed eq. 5).

A convex curve is traversed counter-clockwise as its outward normal angle θ grows. Every
shape describes its boundary ∂O as a sequence of pieces covering normal angles
[θ_start, θ_start + 2π):

* :class:`Arc` — the points at distance ``radius`` ≥ 0 from ``center`` with normals in
  [n0, n1] (a disc, or a polygon vertex with radius 0);
* :class:`Flat` — a straight edge p0 → p1 with the single outward normal ``normal``;
* :class:`Curve` — a smooth strictly convex part, the support points
  p(θ) = h(θ) u(θ) + h'(θ) u'(θ) of ``shape`` for θ in [n0, n1].

Growing by r (P = O ⊕ disc(r)) maps each piece to one piece of ∂P: an arc of radius
``radius + r``, an edge shifted by r along its normal, or the curve p(θ) + r u(θ).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["Arc", "Flat", "Curve"]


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


@dataclass(frozen=True)
class Curve:
    shape: Any
    n0: float
    n1: float
