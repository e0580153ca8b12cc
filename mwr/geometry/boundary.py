"""The grown obstacle P = O ⊕ disc(r) (seed eq. 5) and its boundary ∂P by arc length.

∂P is a closed C¹ convex curve; with the outward normal angle θ as parameter its point
is q(θ) = p_O(θ) + r u(θ), its CCW tangent heading θ + π/2, its radius of curvature
R_O(θ) + r ≥ r (so curvature ≤ 1/r: Proposition 1). Arc length grows by
ds = (h + h'' + r) dθ, so over a smooth piece

    s(θ) − s(θ0) = h'(θ) − h'(θ0) + ∫_{θ0}^{θ} h dθ' + r (θ − θ0),

which needs only h and h' (Gauss–Legendre, 20 nodes on panels of at most π/128, split at
the shape's breakpoints and graded geometrically towards them, where h may be only
Hölder-continuous: about 1e-15 relative for analytic h, and 1e-10 or better in the
tests for eccentric ellipses and superellipses). Arcs (discs, polygon
corners) and flats (polygon edges) are exact. The inverse θ(s) on a smooth piece is a
bracketed Newton iteration to 1e-13 (1 + length) in s.

A smooth piece may instead carry a :class:`~mwr.geometry.pieces.Chart`, a regular
parameter ψ of the shape's choosing (the superellipse with p > 2, whose flat axis points
make p_O(θ) only Hölder-continuous in θ, so that no double θ reaches the stretch of ∂O
next to them). Then q(ψ) = p_O(ψ) + r u(θ(ψ)), ds = |p_O'(ψ)| (1 + r κ_O(ψ)) dψ and,
since ∫ κ_O |p_O'| dψ = θ,

    s(ψ) − s(ψ0) = ∫_{ψ0}^{ψ} |p_O'| dψ' + r (θ(ψ) − θ(ψ0)),

by the same Gauss–Legendre panels (in ψ, graded toward every chart breakpoint); ψ(s) is
the same bracketed Newton iteration (ds/dψ > 0 everywhere), θ(s) = θ(ψ(s)), the
curvature κ_O/(1 + r κ_O), the point of normal θ the chart's ψ(θ), and ``nearest``
refines the foot of the normal in ψ (the nearest normal angle alone cannot resolve a
flat stretch).

Positions along ∂P are arc lengths s ∈ [0, length), measured CCW from the start of
the first piece; every function takes s modulo the length.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _validate
from .base import ConvexShape, unit
from .pieces import Arc, Curve, Flat

__all__ = ["GrownBoundary", "grow"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(20)
_PANEL = math.pi / 128
_GRADING = 0.15 ** np.arange(1, 40)      # panel edges approaching a breakpoint: δ·0.15^k


def _gl_integral(f, a, b):
    """∫_a^b f for arrays a, b (same shape), 20-point Gauss–Legendre."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    nodes = mid[..., None] + half[..., None] * _GL_X
    return half * np.sum(f(nodes) * _GL_W, axis=-1)


def _graded_edges(cuts: list, breaks: set) -> np.ndarray:
    """Panel edges on [cuts[0], cuts[-1]]: panels of at most π/128 between cuts, graded toward the breaks."""
    edges = [cuts[0]]
    for a, b in zip(cuts[:-1], cuts[1:]):
        m = max(1, math.ceil((b - a) / _PANEL))
        inner = list(np.linspace(a, b, m + 1)[1:-1])
        width = (b - a) / m
        left = [a + width * g for g in _GRADING if width * g > 1e-13] if a in breaks else []
        right = [b - width * g for g in _GRADING if width * g > 1e-13] if b in breaks else []
        edges.extend(sorted(set(left + inner + right + [b])))
    return np.array(edges)


@dataclass(frozen=True)
class _Piece:
    kind: str            # "arc", "flat", "curve"
    s0: float
    length: float
    n0: float            # normal angle at the start (flat: its normal)
    n1: float
    center: tuple = ()   # arc: centre; flat: start point on ∂P
    radius: float = 0.0  # arc: radius on ∂P (= radius of O's arc + r)
    direction: tuple = ()  # flat: unit tangent
    panels: np.ndarray | None = None   # curve: panel edges in the parameter (θ, or the chart's ψ)
    cum_h: np.ndarray | None = None    # curve: ∫ h (charted: ∫ |p'|) from the start to each panel edge
    edge_s: np.ndarray | None = None   # curve: arc length at each panel edge
    edge_dt: np.ndarray | None = None  # curve: d(parameter)/ds at each panel edge (NaN where unusable)
    chart: Any = None                  # curve: the piece's Chart, or None for the normal angle


@dataclass(frozen=True)
class GrownBoundary:
    """∂P for P = shape ⊕ disc(r), parametrised by arc length."""

    shape: ConvexShape
    r: float
    _pieces: tuple = field(init=False, repr=False, compare=False)
    _starts: np.ndarray = field(init=False, repr=False, compare=False)
    length: float = field(init=False)
    _memo: dict = field(init=False, repr=False, compare=False, default_factory=dict)
    _starts_py: list = field(init=False, repr=False, compare=False, default_factory=list)
    _table: dict = field(init=False, repr=False, compare=False, default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "r", _validate.positive(self.r, "r (robot radius)"))
        pieces, s = [], 0.0
        for piece in self.shape.pieces():
            gp = self._grow(piece, s)
            pieces.append(gp)
            s += gp.length
        object.__setattr__(self, "_pieces", tuple(pieces))
        object.__setattr__(self, "_starts", np.array([p.s0 for p in pieces]))
        object.__setattr__(self, "_starts_py", [p.s0 for p in pieces])
        object.__setattr__(self, "_table", _piece_table(pieces))
        object.__setattr__(self, "length", float(s))

    def _grow(self, piece, s0: float) -> _Piece:
        r = self.r
        if isinstance(piece, Arc):
            rad = piece.radius + r
            return _Piece("arc", s0, rad * (piece.n1 - piece.n0), piece.n0, piece.n1, piece.center, rad)
        if isinstance(piece, Flat):
            p0 = np.asarray(piece.p0) + r * unit(piece.normal)
            d = np.asarray(piece.p1) - np.asarray(piece.p0)
            length = float(np.hypot(*d))
            return _Piece("flat", s0, length, piece.normal, piece.normal, tuple(p0), 0.0, tuple(d / length))
        assert isinstance(piece, Curve)
        if piece.chart is not None:
            return self._grow_chart(piece, s0)
        cuts = [piece.n0, piece.n1]
        for t in self.shape.breakpoints():
            k = math.ceil((piece.n0 - t) / (2 * math.pi))
            t = t + 2 * math.pi * k
            while t < piece.n1:
                if t > piece.n0:
                    cuts.append(t)
                t += 2 * math.pi
        cuts = sorted(set(cuts))
        edges = _graded_edges(cuts, set(cuts[1:-1]))
        h = piece.shape.support
        cum = np.r_[0.0, np.cumsum(_gl_integral(h, edges[:-1], edges[1:]))]
        hd = piece.shape.support_d
        edge_s = s0 + hd(edges) - hd(piece.n0) + cum + r * (edges - piece.n0)
        length = float(edge_s[-1] - s0)
        with np.errstate(all="ignore"):
            rate = piece.shape.support(edges) + piece.shape.support_dd(edges) + r
            dt = np.where(np.isfinite(rate) & (rate > 0), 1.0 / rate, np.nan)
        return _Piece("curve", s0, length, piece.n0, piece.n1, panels=edges, cum_h=cum, edge_s=edge_s, edge_dt=dt)

    def _grow_chart(self, piece: Curve, s0: float) -> _Piece:
        """A charted smooth piece: s(ψ) = ∫_lo^ψ |p'| + r (θ(ψ) − n0), panels graded toward every chart breakpoint."""
        ch = piece.chart
        bps = {float(t) for t in ch.breakpoints() if ch.lo <= t <= ch.hi}
        cuts = sorted(bps | {float(ch.lo), float(ch.hi)})
        edges = _graded_edges(cuts, bps)
        cum = np.r_[0.0, np.cumsum(_gl_integral(ch.speed, edges[:-1], edges[1:]))]
        theta, speed, kappa = ch.rates(edges)
        edge_s = s0 + cum + self.r * (theta - piece.n0)
        dt = 1.0 / (speed * (1.0 + self.r * kappa))
        return _Piece("curve", s0, float(edge_s[-1] - s0), piece.n0, piece.n1, panels=edges, cum_h=cum,
                      edge_s=edge_s, edge_dt=dt, chart=ch)

    # --- smooth pieces: s(x) and x(s) for the parameter x (θ, or the chart's ψ) ---------
    def _curve_s(self, p: _Piece, x: np.ndarray) -> np.ndarray:
        """Arc length at parameter x of a smooth piece (θ; ψ on a charted piece)."""
        j = np.clip(np.searchsorted(p.panels, x, side="right") - 1, 0, len(p.panels) - 2)
        if p.chart is not None:
            return self._chart_s_rate(p, x)[0]
        h = self.shape.support
        part = _gl_integral(h, p.panels[j], x)
        hd = self.shape.support_d
        return p.s0 + hd(x) - hd(p.n0) + p.cum_h[j] + part + self.r * (x - p.n0)

    def _chart_s_rate(self, p: _Piece, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(s(ψ), ds/dψ) on a charted piece: s0 + ∫_lo^ψ |p'| + r (θ(ψ) − n0) and |p'| (1 + r κ_O)."""
        j = np.clip(np.searchsorted(p.panels, x, side="right") - 1, 0, len(p.panels) - 2)
        theta, speed, kappa = p.chart.rates(x)
        s = p.s0 + p.cum_h[j] + _gl_integral(p.chart.speed, p.panels[j], x) + self.r * (theta - p.n0)
        return s, speed * (1.0 + self.r * kappa)

    def _curve_theta(self, p: _Piece, s: np.ndarray) -> np.ndarray:
        """The parameter x(s) of a smooth piece (θ; ψ on a charted piece): bracketed Newton to 1e-13 in s."""
        edge_s = p.edge_s
        j = np.clip(np.searchsorted(edge_s, s, side="right") - 1, 0, len(p.panels) - 2)
        lo, hi = p.panels[j].copy(), p.panels[j + 1].copy()
        s_lo, s_hi = edge_s[j], edge_s[j + 1]
        ds = np.where(s_hi > s_lo, s_hi - s_lo, 1.0)
        u = np.clip((s - s_lo) / ds, 0, 1)
        t = lo + (hi - lo) * u
        # a better start (only a start: Newton below decides): the cubic Hermite interpolant of x(s) on the panel
        u2, u3 = u * u, u * u * u
        herm = ((2 * u3 - 3 * u2 + 1) * lo + (u3 - 2 * u2 + u) * ds * p.edge_dt[j]
                + (-2 * u3 + 3 * u2) * hi + (u3 - u2) * ds * p.edge_dt[j + 1])
        t = np.where(np.isfinite(herm) & (herm >= lo) & (herm <= hi), herm, t)
        tol = 1e-13 * (1 + self.length)
        shape = np.shape(t)
        todo = np.arange(t.size)                 # iterate only on the points not yet converged
        t, lo, hi, s = (np.array(v, dtype=float).ravel() for v in (t, lo, hi, np.broadcast_to(s, shape)))
        for _ in range(100):
            tt = t[todo]
            if p.chart is not None:                  # s and its rate share the chart's evaluation
                f, rate = self._chart_s_rate(p, tt)
                f = f - s[todo]
            else:
                f = self._curve_s(p, tt) - s[todo]
            done = np.abs(f) <= tol
            if np.all(done):
                break
            tt, f, idx = tt[~done], f[~done], todo[~done]
            lo[idx] = np.where(f < 0, tt, lo[idx])
            hi[idx] = np.where(f < 0, hi[idx], tt)
            if p.chart is not None:
                rate = rate[~done]
            else:
                rate = self.shape.support(tt) + self.shape.support_dd(tt) + self.r
            step = tt - f / rate
            t[idx] = np.where((step > lo[idx]) & (step < hi[idx]), step, 0.5 * (lo[idx] + hi[idx]))
            todo = idx
        return t.reshape(shape)

    def _curve_eval(self, p: _Piece, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(θ, point of ∂P) at arc lengths s on a smooth piece."""
        x = self._curve_theta(p, s)
        if p.chart is not None:
            th = p.chart.normal(x)
            return th, p.chart.point(x) + self.r * unit(th)
        return x, self.shape.support_point(x) + self.r * unit(x)

    # --- evaluation by arc length ---------------------------------------------------------
    def _locate(self, s):
        s = np.mod(np.asarray(s, dtype=float), self.length)
        idx = np.clip(np.searchsorted(self._starts, s, side="right") - 1, 0, len(self._pieces) - 1)
        return s, idx

    def _scalar(self, s: float) -> tuple[float, float, float, int]:
        """(θ, x, y, piece index) at one arc length, memoised: the graph asks for the same vertices many times.

        The memo is keyed by the exact float s modulo the length, so it returns what the
        array path would compute; it is cleared when it holds 2¹⁷ entries.
        """
        s = float(s) % self.length
        hit = self._memo.get(s)
        if hit is not None:
            return hit
        k = min(max(bisect.bisect_right(self._starts_py, s) - 1, 0), len(self._pieces) - 1)
        p = self._pieces[k]
        ds = s - p.s0
        if p.kind == "arc":
            th = p.n0 + ds / p.radius
            x, y = p.center[0] + p.radius * math.cos(th), p.center[1] + p.radius * math.sin(th)
        elif p.kind == "flat":
            th = p.n0
            x, y = p.center[0] + ds * p.direction[0], p.center[1] + ds * p.direction[1]
        else:
            t, xy = self._curve_eval(p, np.array([s]))
            th, x, y = float(t[0]), float(xy[0, 0]), float(xy[0, 1])
        out = (float(th), float(x), float(y), k)
        if len(self._memo) >= 1 << 17:
            self._memo.clear()
        self._memo[s] = out
        return out

    def _normals_points(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(θ, x, y) at an array of arc lengths: arcs and flats in one vectorised pass, smooth pieces by θ(s)."""
        s, idx = self._locate(s)
        T = self._table
        ds = s - T["s0"][idx]
        rad = T["radius"][idx]
        arc = T["arc"][idx]
        th = T["n0"][idx] + np.where(arc, ds / np.where(arc, rad, 1.0), 0.0)
        c, sn = np.cos(th), np.sin(th)
        x = np.where(arc, T["cx"][idx] + rad * c, T["cx"][idx] + ds * T["dx"][idx])
        y = np.where(arc, T["cy"][idx] + rad * sn, T["cy"][idx] + ds * T["dy"][idx])
        for k in T["curves"]:
            m = idx == k
            if np.any(m):
                t, xy = self._curve_eval(self._pieces[k], s[m])
                th[m], x[m], y[m] = t, xy[..., 0], xy[..., 1]
        return th, x, y

    def _per_piece(self, s, trailing: tuple, evaluate) -> np.ndarray:
        """Evaluate ``evaluate(piece, ds, s)`` on the arc lengths falling in each piece."""
        s, idx = self._locate(s)
        out = np.empty(s.shape + trailing)
        for k, p in enumerate(self._pieces):
            m = idx == k
            if np.any(m):
                out[m] = evaluate(p, s[m] - p.s0, s[m])
        return out

    def normal_at(self, s) -> np.ndarray:
        """Outward normal angle θ(s) (continuous within a lap, in [n_start, n_start + 2π))."""
        if np.ndim(s) == 0:
            return np.float64(self._scalar(s)[0])
        return self._normals_points(s)[0]

    def point(self, s) -> np.ndarray:
        """Point of ∂P at arc length s, shape (..., 2)."""
        if np.ndim(s) == 0:
            _, x, y, _ = self._scalar(s)
            return np.array([x, y])
        _, x, y = self._normals_points(s)
        return np.stack([x, y], axis=-1)

    def pose(self, s) -> np.ndarray:
        """(..., 3): point and CCW tangent heading at s together (one inversion θ(s) on smooth pieces)."""
        if np.ndim(s) == 0:
            th, x, y, _ = self._scalar(s)
            return np.array([x, y, th + 0.5 * math.pi])
        th, x, y = self._normals_points(s)
        return np.stack([x, y, th + 0.5 * math.pi], axis=-1)

    def heading(self, s) -> np.ndarray:
        """CCW tangent heading θ(s) + π/2 at arc length s."""
        return self.normal_at(s) + 0.5 * math.pi

    def curvature(self, s) -> np.ndarray:
        """Curvature of ∂P at s: 1/(R_O + r) ≤ 1/r; 0 on flats."""
        def curvature(p, ds, s):
            if p.kind == "arc":
                return 1.0 / p.radius
            if p.kind == "flat":
                return 0.0
            x = self._curve_theta(p, s)
            if p.chart is not None:
                kappa = p.chart.curvature(x)
                return kappa / (1.0 + self.r * kappa)
            return 1.0 / (self.shape.support(x) + self.shape.support_dd(x) + self.r)
        return self._per_piece(s, (), curvature)

    # --- inverse maps -------------------------------------------------------------------
    def s_at_normal(self, theta) -> np.ndarray:
        """Arc length of the point of ∂P with outward normal θ (on a flat: its start)."""
        theta = np.asarray(theta, dtype=float)
        first = self._pieces[0].n0
        t = first + np.mod(theta - first, 2 * math.pi)
        out = np.full(t.shape, np.nan)
        for p in self._pieces:
            if p.kind == "flat":
                continue
            m = (t >= p.n0) & (t <= p.n1) & np.isnan(out)
            if not np.any(m):
                continue
            if p.kind == "arc":
                out[m] = p.s0 + p.radius * (t[m] - p.n0)
            elif p.chart is not None:
                out[m] = self._curve_s(p, p.chart.param(t[m]))
            else:
                out[m] = self._curve_s(p, t[m])
        flats = [p for p in self._pieces if p.kind == "flat"]
        for p in flats:                                   # exact normal of an edge: its start
            m = np.abs(np.mod(t - p.n0 + math.pi, 2 * math.pi) - math.pi) <= 1e-15
            out[m] = p.s0
        return np.mod(out, self.length)

    def s_at_heading(self, heading) -> np.ndarray:
        """Arc length where the CCW tangent heading is ``heading`` (modulo 2π)."""
        return self.s_at_normal(np.asarray(heading, dtype=float) - 0.5 * math.pi)

    def signed_distance(self, points) -> np.ndarray:
        """m(p) = sd(p, O) − r: the clearance of the robot centred at p (negative in collision)."""
        return self.shape.signed_distance(points) - self.r

    def nearest(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(s, m): arc length of the nearest point of ∂P to each point and the signed distance m(p).

        Exact for points outside O (for points inside O the nearest ∂P point is along the
        normal of the nearest point of ∂O, the one used here).
        """
        p = np.asarray(points, dtype=float)
        flat = p.reshape(-1, 2)
        theta = self.shape.nearest_normal(flat)
        s = self.s_at_normal(theta)
        for q in self._pieces:                            # on an edge, slide along it
            if q.chart is not None:
                self._refine_nearest(q, flat, theta, s)
            if q.kind != "flat":
                continue
            m = np.abs(np.mod(theta - q.n0 + math.pi, 2 * math.pi) - math.pi) <= 1e-12
            if np.any(m):
                along = (flat[m] - np.asarray(q.center)) @ np.asarray(q.direction)
                s[m] = q.s0 + np.clip(along, 0.0, q.length)
        return s.reshape(p.shape[:-1]), self.signed_distance(p)

    def _chart_area_rate(self, chart, x):
        """(x dy − y dx)/dψ on a charted piece of ∂P: (q · u(θ)) |q'| = (p·u(θ) + r) |p'| (1 + r κ_O)."""
        theta, speed, kappa = chart.rates(x)
        pt = chart.point(x)
        return (pt[..., 0] * np.cos(theta) + pt[..., 1] * np.sin(theta) + self.r) * speed * (1.0 + self.r * kappa)

    def _refine_nearest(self, q: _Piece, points: np.ndarray, theta: np.ndarray, s: np.ndarray) -> None:
        """On a charted piece, move s (in place) to the foot of the normal through each point, found in ψ.

        The shape's nearest normal θ* is a double-precision angle, and near a flat point
        (R_O = ∞) the support point of θ* may be far from the foot. The foot is the root of
        g(ψ) = (x − p(ψ)) · T(ψ), T = u(θ(ψ) + π/2), where d|x − p|²/dψ = −2 |p'| g and
        g' = −|p'| (1 + d κ_O) for the signed distance d along the normal (< 0 outside O):
        the root with g going from + to − is the local minimum of the distance. It is
        bracketed around ψ(θ*) by widths 1e-10·8^k (k ≤ 11; a piece closing the curve is
        followed across its seam; where no bracket is found the support point of θ* is
        kept) and found by Newton's method kept inside the bracket (bisection otherwise)
        to adjacent floats.
        """
        ch = q.chart
        t = q.n0 + np.mod(theta - q.n0, 2 * math.pi)
        m = np.nonzero((t >= q.n0) & (t <= q.n1))[0]
        if m.size == 0:
            return
        closed = q.n1 - q.n0 >= 2 * math.pi - 1e-12
        span = ch.hi - ch.lo

        def into(psi):                         # parameters on the piece (across the seam of a closed one)
            return ch.lo + np.mod(psi - ch.lo, span) if closed else np.clip(psi, ch.lo, ch.hi)

        def g(psi, x):
            th, speed, kappa = ch.rates(into(psi))
            d = x - ch.point(into(psi))
            c, sn = np.cos(th), np.sin(th)
            return d[:, 1] * c - d[:, 0] * sn, d[:, 0] * c + d[:, 1] * sn, speed, kappa

        x, psi0 = points[m], ch.param(t[m])
        lo, hi = psi0.copy(), psi0.copy()
        found = np.zeros(m.size, dtype=bool)
        for k in range(12):
            w = 1e-10 * 8.0 ** k
            todo = np.nonzero(~found)[0]
            if todo.size == 0:
                break
            a, b = psi0[todo] - w, psi0[todo] + w
            if not closed:
                a, b = np.maximum(a, ch.lo), np.minimum(b, ch.hi)
            ok = (g(a, x[todo])[0] >= 0) & (g(b, x[todo])[0] <= 0)
            lo[todo[ok]], hi[todo[ok]], found[todo[ok]] = a[ok], b[ok], True
        idx = np.nonzero(found)[0]
        if idx.size == 0:
            return
        lo, hi, x = lo[idx], hi[idx], x[idx]
        psi = np.where((psi0[idx] > lo) & (psi0[idx] < hi), psi0[idx], 0.5 * (lo + hi))
        for _ in range(100):
            f, dist, speed, kappa = g(psi, x)
            lo = np.where(f > 0, psi, lo)
            hi = np.where(f > 0, hi, psi)
            slope = -speed * (1.0 + dist * kappa)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = psi - f / slope
            new = np.where((slope < 0) & (step > lo) & (step < hi), step, 0.5 * (lo + hi))
            if np.all((new == psi) | (f == 0) | (np.nextafter(lo, hi) >= hi)):
                break
            psi = new
        s[m[idx]] = np.mod(self._curve_s(q, into(psi)), self.length)

    # --- measures ---------------------------------------------------------------------
    @property
    def perimeter(self) -> float:
        return self.length

    @property
    def area(self) -> float:
        """Area of P by ½∮(x dy − y dx), piece by piece (an independent check of Steiner's formula).

        On a smooth piece x dy − y dx = h_P (h_P + h_P'') dθ, integrated by parts to
        [h_P h_P'] + ∫ (h_P² − h_P'²) dθ so that h'' is not needed.
        """
        total = 0.0
        for p in self._pieces:
            if p.kind == "arc":
                (cx, cy), rho = p.center, p.radius
                total += rho * (cx * (math.sin(p.n1) - math.sin(p.n0)) - cy * (math.cos(p.n1) - math.cos(p.n0)))
                total += rho * rho * (p.n1 - p.n0)
            elif p.kind == "flat":
                a = np.asarray(p.center)
                b = a + p.length * np.asarray(p.direction)
                total += a[0] * b[1] - a[1] * b[0]
            elif p.chart is not None:
                total += float(np.sum(_gl_integral(lambda x: self._chart_area_rate(p.chart, x),
                                                   p.panels[:-1], p.panels[1:])))
            else:
                hp = lambda t: self.shape.support(t) + self.r          # noqa: E731
                hd = self.shape.support_d
                edges = p.panels
                integrand = lambda t: hp(t) ** 2 - hd(t) ** 2         # noqa: E731
                total += float(np.sum(_gl_integral(integrand, edges[:-1], edges[1:])))
                total += float(hp(p.n1) * hd(p.n1) - hp(p.n0) * hd(p.n0))
        return 0.5 * total


def _piece_table(pieces) -> dict:
    """Per-piece arrays for vectorised evaluation: arcs (centre, radius) and flats (start, direction)."""
    arc = np.array([p.kind == "arc" for p in pieces])
    flat = [p.kind == "flat" for p in pieces]
    return {"s0": np.array([p.s0 for p in pieces]), "n0": np.array([p.n0 for p in pieces]), "arc": arc,
            "radius": np.array([p.radius if p.kind == "arc" else 0.0 for p in pieces]),
            "cx": np.array([p.center[0] if p.kind != "curve" else 0.0 for p in pieces]),
            "cy": np.array([p.center[1] if p.kind != "curve" else 0.0 for p in pieces]),
            "dx": np.array([p.direction[0] if f else 0.0 for p, f in zip(pieces, flat)]),
            "dy": np.array([p.direction[1] if f else 0.0 for p, f in zip(pieces, flat)]),
            "curves": [k for k, p in enumerate(pieces) if p.kind == "curve"]}


def grow(shape: ConvexShape, r: float) -> GrownBoundary:
    """The boundary of shape ⊕ disc(r)."""
    return GrownBoundary(shape, r)
