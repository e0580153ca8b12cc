"""Minkowski sum of convex shapes: h = Σ h_i, boundary pieces merged by normal angle.

For O = O_1 ⊕ … ⊕ O_n the support function, its derivatives and the support point add:
h = Σ h_i, h' = Σ h_i', h'' = Σ h_i'', p(θ) = Σ p_i(θ). The boundary is built from the
summands' pieces (:mod:`mwr.geometry.pieces`) by cutting the circle of normal angles at
every piece end and every edge normal of any summand:

* between two cuts, if every summand is on an :class:`Arc` the sum is an Arc whose
  centre is the sum of the centres and whose radius is the sum of the radii (exact);
  if any summand is on a :class:`Curve` the sum is a Curve of the sum there;
* at the normal θ of an edge of some summand the sum has an edge with that normal: the
  face of O at θ is the sum of the summands' faces, so edges sharing a normal add their
  lengths, and each other summand translates the edge by its (unique) support point
  p_i(θ).

Normal angles closer than 1e-12 rad are treated as one (so that parallel edges of two
summands merge).

At an edge normal θf, h' is two-valued (the edge's two ends). So that code evaluating
h' or the support point at the ends of a curved piece (as :class:`GrownBoundary` does)
gets the one-sided values, a curved piece that follows an edge starts one float above
the edge's normal (``numpy.nextafter(θf, inf)``: no float lies between, so nothing of
∂O is skipped), and at the exact end angles of its curved pieces the sum's
``support_d`` and ``support_point`` return the end points of that piece (at θf
itself: the edge's entering end; one float above: its leaving end). At other angles
they are the sums of the summands' values.

The perimeter is the sum of the summands' perimeters (Cauchy's formula; exact as they
are). The area is computed exactly, as ½∮(x dy − y dx) piece by piece, when every
piece is an arc or an edge; a curved piece contributes ½[h h'] + ½∫(h² − h'²) dθ over
its normal interval (h' one-sided at the ends), the integral by adaptive quadrature
(``scipy.integrate.quad``, epsabs 1e-13, split at the summands' breakpoints) — that
part is approximate to the quadrature tolerance. The signed distance is found by
bracketing and bisection (the generic method of :class:`ConvexShape`), robust to the jumps of h' at
edges and to huge h'' (e.g. a superellipse summand with p > 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import InvalidShapeError
from ._quad import integrate
from .base import ConvexShape, unit, unit_perp
from .pieces import Arc, Curve, Flat

__all__ = ["MinkowskiSum"]

_TWO_PI = 2 * math.pi
_ANGLE_TOL = 1e-12


def _wrap(x: float, lo: float) -> float:
    """x modulo 2π into [lo, lo + 2π); values within the angle tolerance below lo + 2π become lo."""
    y = lo + math.fmod(x - lo, _TWO_PI)
    if y < lo:
        y += _TWO_PI
    if y >= lo + _TWO_PI - _ANGLE_TOL:
        y = lo
    return y


def _layout(shape: ConvexShape, lo: float):
    """A summand's pieces on [lo, lo + 2π]: spans (a, b, Arc|Curve) and edges (normal, Flat)."""
    spans, flats = [], []
    end = lo + _TWO_PI
    for pc in shape.pieces():
        if isinstance(pc, Flat):
            flats.append((_wrap(pc.normal, lo), pc))
            continue
        a = _wrap(pc.n0, lo)
        b = a + (pc.n1 - pc.n0)
        if b > end + _ANGLE_TOL:
            spans.append((a, end, pc))
            spans.append((lo, b - _TWO_PI, pc))
        else:
            spans.append((a, min(b, end), pc))
    return spans, flats


def _span_at(spans, theta: float):
    """The span containing θ (the one whose interior is nearest when θ is a joint)."""
    best, depth = None, -math.inf
    for a, b, pc in spans:
        d = min(theta - a, b - theta)
        if d > depth:
            best, depth = pc, d
    if depth < -_ANGLE_TOL:
        raise InvalidShapeError("minkowski sum", f"a summand's pieces do not cover the normal angle {theta}")
    return best


def _piece_point(pc, theta: float) -> np.ndarray:
    """Support point of a summand at θ from its Arc or Curve piece."""
    if isinstance(pc, Arc):
        return np.asarray(pc.center, dtype=float) + pc.radius * unit(theta)
    return np.asarray(pc.shape.support_point(np.array(theta)), dtype=float)


@dataclass(frozen=True, repr=False)
class MinkowskiSum(ConvexShape):
    """O_1 ⊕ O_2 ⊕ … of at least two convex shapes.

    Raises
    ------
    InvalidShapeError
        For fewer than two shapes or a summand that is not a :class:`ConvexShape`.
    """

    shapes: tuple
    kind = "minkowski"
    _merged: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        try:
            shapes = tuple(self.shapes)
        except TypeError:
            raise InvalidShapeError("minkowski sum", f"shapes must be a sequence of shapes, got {self.shapes!r}") from None
        if len(shapes) < 2:
            raise InvalidShapeError("minkowski sum", f"needs at least 2 shapes, got {len(shapes)}")
        for i, s in enumerate(shapes):
            if not isinstance(s, ConvexShape):
                raise InvalidShapeError(f"minkowski sum shape {i}", f"must be a ConvexShape, got {type(s).__name__}")
        object.__setattr__(self, "shapes", shapes)
        object.__setattr__(self, "_merged", self._merge())

    # --- the support function -----------------------------------------------------------------
    def support(self, theta):
        return sum(s.support(theta) for s in self.shapes)

    def support_d(self, theta):
        theta = np.asarray(theta, dtype=float)
        out = np.asarray(sum(s.support_d(theta) for s in self.shapes), dtype=float)
        keys, points = self._merged[2]
        if keys.size:
            hit = np.isin(theta, keys)
            if np.any(hit):
                out = out.copy()
                P = points[np.searchsorted(keys, theta[hit])]
                out[hit] = np.einsum("...i,...i->...", P, unit_perp(theta[hit]))
        return out

    def support_dd(self, theta):
        return sum(s.support_dd(theta) for s in self.shapes)

    def support_point(self, theta) -> np.ndarray:
        theta = np.asarray(theta, dtype=float)
        out = np.asarray(sum(s.support_point(theta) for s in self.shapes), dtype=float)
        keys, points = self._merged[2]
        if keys.size:
            hit = np.isin(theta, keys)
            if np.any(hit):
                out = out.copy()
                out[hit] = points[np.searchsorted(keys, theta[hit])]
        return out

    def breakpoints(self) -> tuple[float, ...]:
        """The summands' breakpoints and every normal where a summand's piece changes."""
        pts = {float(t) for s in self.shapes for t in s.breakpoints()}
        for pc in self.pieces():
            pts.update((pc.normal,) if isinstance(pc, Flat) else (pc.n0, pc.n1))
        return tuple(sorted(pts))

    # --- boundary ---------------------------------------------------------------------------
    def _merge(self):
        """(pieces, ends, (keys, points)): the pieces of ∂O, for each Curve piece its one-sided end
        points, and the exact end angles of the Curve pieces with their points (sorted by angle)."""
        first = self.shapes[0].pieces()[0]
        lo = float(first.normal if isinstance(first, Flat) else first.n0)
        end = lo + _TWO_PI
        layouts = [_layout(s, lo) for s in self.shapes]
        raw = [lo]
        for spans, flats in layouts:
            for a, b, _ in spans:
                raw += [a, b]
            raw += [t for t, _ in flats]
        cuts = []
        for t in sorted(raw):
            if t >= end - _ANGLE_TOL:
                continue
            if not cuts or t - cuts[-1] > _ANGLE_TOL:
                cuts.append(t)
        # the face at every cut: entering and leaving points, and the edge if there is one
        enter, leave, edges = [], [], []
        for c in cuts:
            base = np.zeros(2)
            vec = np.zeros(2)
            flat = False
            for spans, flats in layouts:
                hit = [pc for t, pc in flats if abs(t - c) <= _ANGLE_TOL]
                if hit:
                    flat = True
                    base = base + np.asarray(hit[0].p0, dtype=float)
                    vec = vec + np.asarray(hit[0].p1, dtype=float) - np.asarray(hit[0].p0, dtype=float)
                else:
                    base = base + _piece_point(_span_at(spans, c), c)
            enter.append(base)
            leave.append(base + vec)
            edges.append(Flat(tuple(map(float, base)), tuple(map(float, base + vec)), float(c)) if flat else None)
        bounds = cuts + [end]
        pieces, ends = [], []
        for j, c in enumerate(cuts):
            if edges[j] is not None:
                pieces.append(edges[j])
                ends.append(None)
            a, b = c, bounds[j + 1]
            mid = 0.5 * (a + b)
            parts = [_span_at(spans, mid) for spans, _ in layouts]
            p_end = enter[(j + 1) % len(cuts)]
            if all(isinstance(pc, Arc) for pc in parts):
                center = sum(np.asarray(pc.center, dtype=float) for pc in parts)
                pieces.append(Arc(tuple(map(float, center)), float(sum(pc.radius for pc in parts)), a, b))
                ends.append(None)
            elif pieces and isinstance(pieces[-1], Curve):          # extend the previous curve
                pieces[-1] = Curve(self, pieces[-1].n0, b)
                ends[-1] = (ends[-1][0], p_end)
            else:
                if edges[j] is not None:            # start one float above the edge's normal
                    a = float(np.nextafter(a, math.inf))
                pieces.append(Curve(self, a, b))
                ends.append((leave[j], p_end))
        table = {}
        for pc, e in zip(pieces, ends):
            if isinstance(pc, Curve):
                table[pc.n0] = e[0]
                table[pc.n1] = e[1]
        keys = np.array(sorted(table), dtype=float)
        points = np.array([table[k] for k in keys], dtype=float).reshape(-1, 2)
        return tuple(pieces), tuple(ends), (keys, points)

    def pieces(self):
        return self._merged[0]

    # --- measures -------------------------------------------------------------------------------
    @cached_property
    def area(self) -> float:
        """½∮(x dy − y dx) piece by piece: exact for arcs and edges, quadrature on curved pieces."""
        total = 0.0
        cuts = sorted({float(t) for s in self.shapes for t in s.breakpoints()})
        for pc, ends in zip(self._merged[0], self._merged[1]):
            if isinstance(pc, Arc):
                (cx, cy), rho = pc.center, pc.radius
                total += rho * (cx * (math.sin(pc.n1) - math.sin(pc.n0)) - cy * (math.cos(pc.n1) - math.cos(pc.n0)))
                total += rho * rho * (pc.n1 - pc.n0)
            elif isinstance(pc, Flat):
                total += pc.p0[0] * pc.p1[1] - pc.p0[1] * pc.p1[0]
            else:
                p0, p1 = ends
                u0, v0, u1, v1 = unit(pc.n0), unit_perp(pc.n0), unit(pc.n1), unit_perp(pc.n1)
                total += (p1 @ u1) * (p1 @ v1) - (p0 @ u0) * (p0 @ v0)      # [h h'] with one-sided h'
                edges = [pc.n0]
                for t in cuts:
                    k = math.ceil((pc.n0 - t) / _TWO_PI)
                    t = t + _TWO_PI * k
                    while t < pc.n1:
                        if t > pc.n0 + _ANGLE_TOL and t < pc.n1 - _ANGLE_TOL:
                            edges.append(t)
                        t += _TWO_PI
                edges = sorted(edges) + [pc.n1]

                def f(t):
                    tt = np.array(t)
                    return float(self.support(tt) ** 2 - self.support_d(tt) ** 2)

                for a, b in zip(edges[:-1], edges[1:]):
                    total += integrate(f, a, b, "Minkowski sum area")
        return 0.5 * total

    @property
    def perimeter(self) -> float:
        """Σ perimeters (Cauchy's formula)."""
        return float(sum(s.perimeter for s in self.shapes))

    # --- distances ----------------------------------------------------------------------------

    # --- placement and JSON ----------------------------------------------------------------------
    def moved(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "MinkowskiSum":
        """R(O_1 ⊕ O_2 ⊕ …) + t = (R O_1 + t) ⊕ R O_2 ⊕ …"""
        first, *rest = self.shapes
        return MinkowskiSum((first.moved(angle, translation),) + tuple(s.moved(angle) for s in rest))

    def to_dict(self) -> dict:
        return {"type": "minkowski", "shapes": [s.to_dict() for s in self.shapes]}

    def __repr__(self) -> str:
        return f"MinkowskiSum([{', '.join(repr(s) for s in self.shapes)}])"
