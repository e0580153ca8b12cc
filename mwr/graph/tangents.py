"""Common tangent lines of two convex sets grown by radii (the E1 bitangents of the paper's graph).

A line with unit normal u(φ) and offset c is {x : x·u(φ) = c}. It supports A ⊕ disc(ρA)
with the set on its negative side when c = h_A(φ) + ρA. Hence, for disjoint convex sets,

* outer tangents (both sets on one side):     h_A(φ) + ρA − h_B(φ) − ρB = 0,
* inner tangents (the sets on opposite sides): h_A(φ) + ρA + h_B(φ + π) + ρB = 0,

each a scalar equation in φ with exactly two roots when the grown sets are disjoint.
The roots are bracketed on a grid of 720 normal angles and refined (the brackets of many
pairs together) by Illinois false position, each step kept at least half the tolerance
inside the bracket, until the bracket is narrower than 1e-15·(1 + |φ|) rad (Brent's
stopping rule, as scipy's brentq with xtol = rtol = 1e-15) or f = 0 exactly; the touch points are the support points of the grown sets. Where a set
touches the line along an edge (a polygon flat), the touch point is the end of that
edge nearest the other set.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.base import ConvexShape, unit
from ..geometry.pieces import Flat

__all__ = ["Tangent", "common_tangents", "common_tangents_many"]

_GRID = np.linspace(0.0, 2.0 * math.pi, 721)


@dataclass(frozen=True)
class Tangent:
    """One common tangent: ``p_a`` on ∂(A ⊕ ρA), ``p_b`` on ∂(B ⊕ ρB), normal angle ``phi`` of the line.

    ``heading`` is the direction from p_a to p_b; ``length`` their distance.
    """

    kind: str                   # "outer" or "inner"
    phi: float                  # the line's normal angle (A lies on the side x·u(φ) ≤ c)
    p_a: tuple[float, float]
    p_b: tuple[float, float]

    @property
    def heading(self) -> float:
        return math.atan2(self.p_b[1] - self.p_a[1], self.p_b[0] - self.p_a[0])

    @property
    def length(self) -> float:
        return math.hypot(self.p_b[0] - self.p_a[0], self.p_b[1] - self.p_a[1])


def _grid_support(shape: ConvexShape) -> tuple[np.ndarray, np.ndarray]:
    """h(φ) and h(φ + π) on the bracketing grid, kept per shape object (shapes are immutable)."""
    hit = _GRIDS.get(id(shape))
    if hit is None or hit[0] is not shape:
        if len(_GRIDS) >= 1024:
            _GRIDS.clear()
        hit = _GRIDS[id(shape)] = (shape, shape.support(_GRID), shape.support(_GRID + math.pi))
    return hit[1], hit[2]


_GRIDS: dict = {}
_FLATS: dict = {}


def _flats(shape: ConvexShape) -> tuple:
    """(normal, (2, 2) end points) of the shape's flat pieces, kept per shape object."""
    hit = _FLATS.get(id(shape))
    if hit is None or hit[0] is not shape:
        if len(_FLATS) >= 1024:
            _FLATS.clear()
        flats = tuple((piece.normal, np.array([piece.p0, piece.p1], dtype=float))
                      for piece in shape.pieces() if isinstance(piece, Flat))
        hit = _FLATS[id(shape)] = (shape, flats)
    return hit[1]


def _brackets(vals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Grid intervals [i, i + 1] holding a root of the sampled function: (nodes where f = 0, sign changes)."""
    lo, hi = vals[:-1], vals[1:]
    return np.flatnonzero(lo == 0.0), np.flatnonzero(lo * hi < 0.0)


def _solve(f, a: np.ndarray, b: np.ndarray, fa: np.ndarray, fb: np.ndarray, xtol: float = 1e-15,
           rtol: float = 1e-15, iterations: int = 200) -> np.ndarray:
    """Roots of f in the brackets [a, b] (fa·fb < 0), all at once, by Illinois false position.

    Each step is kept at least δ = (xtol + rtol·|x|)/2 inside the bracket (so a root within
    δ of an end closes the bracket in one more step); the iteration stops when the bracket
    is narrower than 2δ (Brent's rule) or f = 0, and returns the end with the smaller |f|.
    ``f(x, index)`` evaluates the brackets ``index`` at x.
    """
    a, b, fa, fb = (np.array(v, dtype=float) for v in (a, b, fa, fb))
    idx = np.arange(len(a))
    out = np.empty(len(a))
    for _ in range(iterations):
        best = np.where(np.abs(fb) <= np.abs(fa), b, a)
        delta = 0.5 * (xtol + rtol * np.abs(best))
        done = (fa == 0.0) | (fb == 0.0) | (np.abs(b - a) < 2.0 * delta)
        if np.any(done):
            out[idx[done]] = np.where(fa[done] == 0.0, a[done], best[done])
            live = ~done
            idx, a, b, fa, fb, delta = idx[live], a[live], b[live], fa[live], fb[live], delta[live]
        if not len(idx):
            return out
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        with np.errstate(divide="ignore", invalid="ignore"):
            c = b - fb * (b - a) / (fb - fa)
        c = np.where(np.isfinite(c), np.clip(c, lo + delta, hi - delta), 0.5 * (a + b))
        fc = f(c, idx)
        flip = fc * fb < 0.0                 # the root is between b and c: a takes b's place
        a, fa = np.where(flip, b, a), np.where(flip, fb, 0.5 * fa)
        b, fb = c, fc
    out[idx] = np.where(np.abs(fb) <= np.abs(fa), b, a)
    return out


def common_tangents(a: ConvexShape, rho_a: float, b: ConvexShape, rho_b: float) -> list[Tangent]:
    """All common tangent lines of A ⊕ disc(ρA) and B ⊕ disc(ρB) (up to 4 for disjoint sets).

    Each is returned once, oriented from A to B; the reverse orientation is the same line.
    """
    return common_tangents_many([(a, rho_a, b, rho_b)])[0]


def common_tangents_many(items) -> list[list[Tangent]]:
    """:func:`common_tangents` for a list of (A, ρA, B, ρB): the roots of all pairs refined together
    (one support evaluation per shape and step), the touch points with one call per shape."""
    items = list(items)
    shapes: dict = {}
    for a, _, b, _ in items:
        shapes.setdefault(id(a), a)
        shapes.setdefault(id(b), b)
    rows = []        # (item, kind, grid index, on node?)
    for n, (a, rho_a, b, rho_b) in enumerate(items):
        ha, _ = _grid_support(a)
        hb, hb_flip = _grid_support(b)
        for kind, vals in (("outer", ha + rho_a - hb - rho_b), ("inner", ha + rho_a + hb_flip + rho_b)):
            nodes, changes = _brackets(vals)
            rows += [(n, kind, int(i), vals[i], vals[i + 1]) for i in sorted(set(nodes) | set(changes))]
    if not rows:
        return [[] for _ in items]
    item = np.array([r[0] for r in rows])
    inner = np.array([r[1] == "inner" for r in rows])
    gi = np.array([r[2] for r in rows])
    f_lo, f_hi = np.array([r[3] for r in rows]), np.array([r[4] for r in rows])
    a_of = np.array([id(items[n][0]) for n in item])
    b_of = np.array([id(items[n][2]) for n in item])
    offset = np.array([items[n][1] + (items[n][3] if inner[i] else -items[n][3]) for i, n in enumerate(item)])

    def f(x, index):
        """h_A(x) + ρA ∓ (h_B(x [+ π]) + ρB) for the rows ``index``."""
        out = np.empty(len(index))
        xb = x + np.where(inner[index], math.pi, 0.0)
        sign = np.where(inner[index], 1.0, -1.0)
        ha = np.empty(len(index))
        hb = np.empty(len(index))
        for key, shape in shapes.items():
            m = a_of[index] == key
            if np.any(m):
                ha[m] = shape.support(x[m])
            m = b_of[index] == key
            if np.any(m):
                hb[m] = shape.support(xb[m])
        out[:] = ha + offset[index] + sign * hb
        return out

    phi = _GRID[gi].copy()
    change = f_lo != 0.0
    if np.any(change):
        c = np.flatnonzero(change)
        phi[c] = _solve(lambda x, index: f(x, c[index]), _GRID[gi[c]], _GRID[gi[c] + 1], f_lo[c], f_hi[c])
    phi = np.where(phi > math.pi, phi - 2 * math.pi, phi)      # math.remainder(φ, 2π) for φ ∈ [0, 2π]
    flip = np.where(inner, math.pi, 0.0)
    pa, pb, centre_b = (np.empty((len(rows), 2)) for _ in range(3))
    for key, shape in shapes.items():                   # support point of B: where to look from A
        m = b_of == key
        if np.any(m):
            centre_b[m] = shape.support_point(phi[m] + flip[m])
    for which, target, normal, toward, rho in ((a_of, pa, phi, centre_b, 1), (b_of, pb, phi + flip, pa, 3),
                                              (a_of, pa, phi, pb, 1)):
        for key, shape in shapes.items():
            m = which == key
            if np.any(m):
                rhos = np.array([items[n][rho] for n in item[m]])
                target[m] = _touch_many(shape, rhos, normal[m], toward[m])
    out: list[list[Tangent]] = [[] for _ in items]
    for i, n in enumerate(item.tolist()):
        t = Tangent("inner" if inner[i] else "outer", float(phi[i]), (float(pa[i, 0]), float(pa[i, 1])),
                    (float(pb[i, 0]), float(pb[i, 1])))
        # a root on a grid node can be found twice
        if not any(u.kind == t.kind and abs(math.remainder(u.phi - t.phi, 2 * math.pi)) < 1e-12 for u in out[n]):
            out[n].append(t)
    return out


def _touch_many(shape: ConvexShape, rho: np.ndarray, phi: np.ndarray, toward: np.ndarray) -> np.ndarray:
    """(m, 2) support points of shape ⊕ disc(ρ_i) with normals φ_i; on an edge with that normal, the end
    nearest ``toward``."""
    u = unit(phi)
    p = shape.support_point(phi) + rho[:, None] * u
    for normal, ends in _flats(shape):
        on = np.abs(np.remainder(normal - phi + math.pi, 2 * math.pi) - math.pi) <= 1e-12
        for i in np.flatnonzero(on):
            e = ends + rho[i] * u[i]
            p[i] = e[np.argmin(np.hypot(*(e - toward[i]).T))]
    return p
