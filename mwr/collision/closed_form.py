"""Closed forms for discs, polygons, and the cores of capsules and rounded boxes.

For a (trace, obstacle) pair: the minimum of sd(c(f), O) along the trace and where it is
attained, and the first contact: the smallest f with sd(c(f), O) ≤ r (0 when the trace
starts in contact, ``inf`` when it never happens). Exact up to rounding (about 1e-15
relative to the coordinates).

*Discs* — the nearest point of a segment to the disc centre is the clipped projection;
the nearest point of an arc is the radial projection when its angle lies in the arc,
else an end point (:func:`~mwr.collision.traces._trace_to_point`). First contact
(:func:`_disc_contact`): the smaller root of the line/circle or circle/circle
intersection with the grown disc of radius R + r.

*Polygons* (:class:`_Poly`) — outside, the minimum of sd along the trace is attained at
an end point, at the trace point nearest to a vertex (segment: clipped projection; arc:
radial projection), or (arcs) at the arc point whose outward direction is the inward
normal of an edge when its foot lies on that edge; the minimum over these candidate
point-pair distances is the exact distance. When the trace meets the polygon (found by
Cyrus–Beck clipping for segments and circle–edge intersections for arcs), sd equals
max_i (n_i·p − c_i) there, and its minimum over the trace is found exactly: for a
segment as a one-variable linear programme (its optimum is the crossing of a pair of
edge lines with slopes of opposite signs, so it is the best of those pairs); for an arc
among the arc's ends, the minima of the individual sinusoids b·cos(α − ν_i) + k_i and
their pairwise crossings. Those candidates are quadratic (straights) and cubic (arcs) in
the edge count, so polygons of more than 16 edges use a bisection on the convex
piecewise-linear function along a straight (exact up to rounding) and a certified branch
and bound along an arc (to 1e-13, like the smooth shapes), linear in the edge count per
step (:func:`_min_inside_line`, :func:`_min_inside_arc_bb`). A negative minimum clearance is therefore exactly −(largest
penetration of the robot disc), where the penetration at a point is r − sd(c, O): r
minus the distance when the centre is outside O, r plus the depth when it is inside.
First contact: the first intersection of the trace with the grown polygon's boundary,
i.e. with the edges offset by r (line/line, circle/line) and the radius-r circles about
the vertices (line/circle, circle/circle).

*Capsules and rounded boxes* (:func:`_core`) — as a core ⊕ disc(ρ): sd(p, K ⊕ disc(ρ)) =
sd(p, K) − ρ for every convex K, so a rounded box is its inner rectangle (a polygon, as
above) and a capsule its core segment (:class:`_Seg`), whose distance along a trace is 0
where the trace crosses it (orientation tests beyond their rounding error for
straights, the arc–line intersections within the segment for arcs) and otherwise the
least of the same end-point, vertex-projection and parallel-tangent candidates; first
contacts are those of the polygon with the robot radius r + ρ. A straight crossing a
capsule's core at an angle so small that the orientation tests cannot decide it reports
the end-point distance, below 1e-15/angle.
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry.base import ConvexShape
from ..geometry.capsule import Capsule
from ..geometry.disc import Disc
from ..geometry.polygon import Polygon
from ..geometry.rounded_box import RoundedBox
from .traces import _ARC, _LINE, Traces, _arc_frac, _norm


# --------------------------------------------------------------------------------------
# discs
# --------------------------------------------------------------------------------------
def _disc_contact(tr: Traces, center, radius: float) -> np.ndarray:
    """First fraction where the trace enters the disc (center, radius); 0 if it starts in it, inf if never."""
    m = len(tr.kind)
    out = np.full(m, np.inf)
    c = np.asarray(center, dtype=float)
    w0 = tr.p0 - c
    start_in = w0[:, 0] ** 2 + w0[:, 1] ** 2 <= radius * radius
    out[start_in] = 0.0
    line = (tr.kind == _LINE) & ~start_in
    if np.any(line):
        w, d = w0[line], tr.d[line]
        A = d[:, 0] ** 2 + d[:, 1] ** 2
        B = w[:, 0] * d[:, 0] + w[:, 1] * d[:, 1]
        Cq = w[:, 0] ** 2 + w[:, 1] ** 2 - radius * radius
        disc = B * B - A * Cq
        ok = (B < 0) & (disc >= 0)
        with np.errstate(invalid="ignore", divide="ignore"):
            f = Cq / (-B + np.sqrt(np.maximum(disc, 0.0)))
        out[line] = np.where(ok & (f <= 1.0), f, np.inf)
    arc = (tr.kind == _ARC) & ~start_in
    if np.any(arc):
        b = tr.rad[arc]
        w = c - tr.center[arc]
        rho = _norm(w)
        beta = np.arctan2(w[:, 1], w[:, 0])
        with np.errstate(invalid="ignore", divide="ignore"):
            x = (b * b + rho * rho - radius * radius) / (2.0 * b * rho)
        ok = np.abs(x) <= 1.0
        ac = np.arccos(np.clip(x, -1.0, 1.0))
        a0, da = tr.a0[arc], tr.da[arc]
        f = np.minimum(_arc_frac(beta - ac, a0, da, True), _arc_frac(beta + ac, a0, da, True))
        out[arc] = np.where(ok & (f <= 1.0), f, np.inf)
    return out


# --------------------------------------------------------------------------------------
# polygons, and the cores of capsules and rounded boxes
# --------------------------------------------------------------------------------------
class _Poly:
    def __init__(self, poly):
        v = np.array(poly.vertices if isinstance(poly, Polygon) else poly, dtype=float)
        e = np.roll(v, -1, axis=0) - v
        ln = np.hypot(e[:, 0], e[:, 1])
        self.v, self.len = v, ln
        self.t = e / ln[:, None]
        self.nrm = np.column_stack([self.t[:, 1], -self.t[:, 0]])       # outward for CCW vertices
        self.off = np.einsum("ij,ij->i", self.nrm, v)
        self.nu = np.arctan2(self.nrm[:, 1], self.nrm[:, 0])
        self.n = len(v)
        i, j = np.triu_indices(self.n, 1)
        self.pi, self.pj = i, j

    def point_sd(self, p: np.ndarray) -> np.ndarray:
        """Exact signed distance of points (M, 2)."""
        d = p[:, None, :] - self.v[None]
        t = np.clip(d[..., 0] * self.t[:, 0] + d[..., 1] * self.t[:, 1], 0.0, self.len)
        qx = d[..., 0] - t * self.t[:, 0]
        qy = d[..., 1] - t * self.t[:, 1]
        dist = np.sqrt(np.min(qx * qx + qy * qy, axis=1))
        side = p @ self.nrm.T - self.off
        mx = side.max(axis=1)
        return np.where(mx <= 0.0, mx, dist)

    # --- minimum of sd along a trace ------------------------------------------------
    def _line_outside(self, p0, d):
        """(value, fraction): the least of the ends' distances and the vertices' distances to the segment
        (clipped projections); exact where the segment does not meet the polygon."""
        sd0, sd1 = self.point_sd(p0), self.point_sd(p0 + d)
        dd = d[:, 0] ** 2 + d[:, 1] ** 2
        wx = self.v[None, :, 0] - p0[:, None, 0]
        wy = self.v[None, :, 1] - p0[:, None, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            fv = np.clip((wx * d[:, None, 0] + wy * d[:, None, 1]) / dd[:, None], 0.0, 1.0)
        fv = np.where(np.isfinite(fv), fv, 0.0)
        dv = np.hypot(wx - fv * d[:, None, 0], wy - fv * d[:, None, 1])
        cand = np.concatenate([sd0[:, None], sd1[:, None], dv], axis=1)
        fc = np.concatenate([np.zeros((len(p0), 1)), np.ones((len(p0), 1)), fv], axis=1)
        j = np.argmin(cand, axis=1)
        rows = np.arange(len(p0))
        return cand[rows, j], fc[rows, j]

    def min_line(self, p0, d):
        val, frac = self._line_outside(p0, d)
        # does the segment meet the polygon? (Cyrus–Beck clipping)
        a = d @ self.nrm.T
        k = p0 @ self.nrm.T - self.off
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = -k / a
        lo = np.maximum(0.0, np.max(np.where(a < 0, ratio, -np.inf), axis=1))
        hi = np.minimum(1.0, np.min(np.where(a > 0, ratio, np.inf), axis=1))
        out = np.any((a == 0) & (k > 0), axis=1)
        inter = (lo <= hi) & ~out
        if np.any(inter) and self.n > _PAIRWISE_MAX:
            val[inter], frac[inter] = _min_inside_line(a[inter], k[inter], lo[inter], hi[inter])
        elif np.any(inter):
            ai, ki = a[inter], k[inter]
            A_i, A_j = ai[:, :, None], ai[:, None, :]
            K_i, K_j = ki[:, :, None], ki[:, None, :]
            valid = (A_i >= 0) & (A_j < 0)
            with np.errstate(divide="ignore", invalid="ignore"):
                den = A_i - A_j
                v = np.where(valid, (A_i * K_j - A_j * K_i) / den, -np.inf)
                fij = np.where(valid, (K_j - K_i) / den, 0.0)
            m = len(ai)
            best = np.argmax(v.reshape(m, -1), axis=1)
            fs = np.clip(fij.reshape(m, -1)[np.arange(m), best], 0.0, 1.0)
            e = np.max(ai * fs[:, None] + ki, axis=1)
            val[inter] = e
            frac[inter] = fs
        return val, frac

    def _arc_outside(self, c, b, a0, da, p0, p1):
        """(value, fraction, k, sd0, sd1): the least distance candidate along each arc, k_i = n_i·c − off_i, and
        the ends' signed distances.

        Candidates: the ends, the radial projections of the vertices, and the arc point
        with outward direction −n_i where its foot lies on edge i; exact where the arc
        does not meet the polygon.
        """
        m = len(c)
        sd0, sd1 = self.point_sd(p0), self.point_sd(p1)
        wx = self.v[None, :, 0] - c[:, None, 0]
        wy = self.v[None, :, 1] - c[:, None, 1]
        fb = _arc_frac(np.arctan2(wy, wx), a0[:, None], da[:, None])
        cv = np.where(fb <= 1.0, np.abs(np.hypot(wx, wy) - b[:, None]), np.inf)
        k = c @ self.nrm.T - self.off                                   # (m, n)
        fe = _arc_frac(self.nu[None, :] + math.pi, a0[:, None], da[:, None])
        qx = c[:, None, 0] - b[:, None] * self.nrm[None, :, 0]
        qy = c[:, None, 1] - b[:, None] * self.nrm[None, :, 1]
        s = (qx - self.v[None, :, 0]) * self.t[None, :, 0] + (qy - self.v[None, :, 1]) * self.t[None, :, 1]
        ce = np.where((fe <= 1.0) & (s >= 0.0) & (s <= self.len[None, :]), np.abs(k - b[:, None]), np.inf)
        cand = np.concatenate([sd0[:, None], sd1[:, None], cv, ce], axis=1)
        fc = np.concatenate([np.zeros((m, 1)), np.ones((m, 1)), np.minimum(fb, 1.0), np.minimum(fe, 1.0)], axis=1)
        j = np.argmin(cand, axis=1)
        rows = np.arange(m)
        return cand[rows, j], fc[rows, j], k, sd0, sd1

    def min_arc(self, c, b, a0, da, p0, p1):
        val, frac, k, sd0, sd1 = self._arc_outside(c, b, a0, da, p0, p1)
        # does the arc meet the polygon? an end inside, or a crossing of an edge
        with np.errstate(invalid="ignore", divide="ignore"):
            x = -k / b[:, None]
        okx = np.abs(x) <= 1.0
        ac = np.arccos(np.clip(x, -1.0, 1.0))
        inter = (sd0 <= 0.0) | (sd1 <= 0.0)
        for sgn in (-1.0, 1.0):
            al = self.nu[None, :] + sgn * ac
            px = c[:, None, 0] + b[:, None] * np.cos(al)
            py = c[:, None, 1] + b[:, None] * np.sin(al)
            s = (px - self.v[None, :, 0]) * self.t[None, :, 0] + (py - self.v[None, :, 1]) * self.t[None, :, 1]
            hit = okx & (s >= 0.0) & (s <= self.len[None, :]) & (_arc_frac(al, a0[:, None], da[:, None]) <= 1.0)
            inter |= np.any(hit, axis=1)
        if np.any(inter):
            e, fe_ = self._min_inside_arc(c[inter], b[inter], a0[inter], da[inter], k[inter])
            val[inter] = e
            frac[inter] = fe_
        return val, frac

    def _min_inside_arc(self, c, b, a0, da, k):
        """min over the arc of max_i (k_i + b cos(α − ν_i)): candidates ends, single minima, pairwise crossings.

        O(n³) per arc for n edges: polygons of more than ``_PAIRWISE_MAX`` edges use the
        branch and bound :func:`_min_inside_arc_bb` instead.
        """
        if self.n > _PAIRWISE_MAX:
            return _min_inside_arc_bb(self.nu, c, b, a0, da, k)
        m = len(c)
        nu = self.nu
        i, j = self.pi, self.pj
        mid = 0.5 * (nu[i] + nu[j])
        den = 2.0 * b[:, None] * np.sin(0.5 * (nu[j] - nu[i]))[None, :]
        with np.errstate(invalid="ignore", divide="ignore"):
            sv = (k[:, i] - k[:, j]) / den
        oks = np.abs(sv) <= 1.0
        asn = np.arcsin(np.clip(sv, -1.0, 1.0))
        cross1 = mid[None, :] + asn
        cross2 = mid[None, :] + math.pi - asn
        alpha = np.concatenate([a0[:, None], (a0 + da)[:, None], np.broadcast_to(nu + math.pi, (m, self.n)),
                                cross1, cross2], axis=1)
        valid = np.concatenate([np.ones((m, 2), bool), np.ones((m, self.n), bool), oks, oks], axis=1)
        f = _arc_frac(alpha, a0[:, None], da[:, None])
        f[:, 0], f[:, 1] = 0.0, 1.0
        valid &= f <= 1.0
        f = np.where(valid, f, 0.0)
        alpha = np.where(valid, alpha, a0[:, None])
        vals = np.max(k[:, None, :] + b[:, None, None] * np.cos(alpha[:, :, None] - nu[None, None, :]), axis=2)
        jb = np.argmin(vals, axis=1)
        rows = np.arange(m)
        return vals[rows, jb], f[rows, jb]

    # --- first contact ----------------------------------------------------------------
    def contact_line(self, p0, d, r):
        a = d @ self.nrm.T
        k = p0 @ self.nrm.T - self.off
        with np.errstate(divide="ignore", invalid="ignore"):
            fe = (r - k) / a
            px = p0[:, None, 0] + fe * d[:, None, 0]
            py = p0[:, None, 1] + fe * d[:, None, 1]
            s = (px - self.v[None, :, 0]) * self.t[None, :, 0] + (py - self.v[None, :, 1]) * self.t[None, :, 1]
        ok = (a < 0) & (fe >= 0.0) & (fe <= 1.0) & (s >= 0.0) & (s <= self.len[None, :])
        best = np.min(np.where(ok, fe, np.inf), axis=1)
        wx = p0[:, None, 0] - self.v[None, :, 0]
        wy = p0[:, None, 1] - self.v[None, :, 1]
        A = (d[:, 0] ** 2 + d[:, 1] ** 2)[:, None]
        B = wx * d[:, None, 0] + wy * d[:, None, 1]
        Cq = wx * wx + wy * wy - r * r
        disc = B * B - A * Cq
        with np.errstate(invalid="ignore", divide="ignore"):
            fv = Cq / (-B + np.sqrt(np.maximum(disc, 0.0)))
        okv = (B < 0) & (disc >= 0) & (fv <= 1.0)
        best = np.minimum(best, np.min(np.where(okv, np.maximum(fv, 0.0), np.inf), axis=1))
        return best

    def contact_arc(self, c, b, a0, da, r):
        k = c @ self.nrm.T - self.off
        A0, DA, B = a0[:, None], da[:, None], b[:, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            x = (r - k) / B
        okx = np.abs(x) <= 1.0
        ac = np.arccos(np.clip(x, -1.0, 1.0))
        best = np.full(len(c), np.inf)
        for sgn in (-1.0, 1.0):
            al = self.nu[None, :] + sgn * ac
            px = c[:, None, 0] + B * np.cos(al)
            py = c[:, None, 1] + B * np.sin(al)
            s = (px - self.v[None, :, 0]) * self.t[None, :, 0] + (py - self.v[None, :, 1]) * self.t[None, :, 1]
            f = _arc_frac(al, A0, DA, True)
            ok = okx & (s >= 0.0) & (s <= self.len[None, :]) & (f <= 1.0)
            best = np.minimum(best, np.min(np.where(ok, f, np.inf), axis=1))
        wx = self.v[None, :, 0] - c[:, None, 0]
        wy = self.v[None, :, 1] - c[:, None, 1]
        rho = np.hypot(wx, wy)
        beta = np.arctan2(wy, wx)
        with np.errstate(invalid="ignore", divide="ignore"):
            xv = (B * B + rho * rho - r * r) / (2.0 * B * rho)
        okv = np.abs(xv) <= 1.0
        av = np.arccos(np.clip(xv, -1.0, 1.0))
        for sgn in (-1.0, 1.0):
            f = _arc_frac(beta + sgn * av, A0, DA, True)
            best = np.minimum(best, np.min(np.where(okv & (f <= 1.0), f, np.inf), axis=1))
        return best


class _Seg(_Poly):
    """A segment [a, b] (a capsule's core) as a two-edge degenerate polygon.

    The first-contact searches of :class:`_Poly` hold as they are (the offset lines of
    the two edges within their extent and the circles about the two ends are the
    boundary of the stadium of radius r). The distance has no inside, so point
    distances and the minima along a trace are written here: the minimum of the
    distance to [a, b] along a trace is 0 where the trace crosses the segment, and
    otherwise the least of the end-point distances, the ends' distances to the trace
    (segment: clipped projection; arc: radial projection) and, for an arc, the arc points
    whose tangent is parallel to the segment when their foot lies on it.
    """

    def __init__(self, a, b):
        super().__init__(np.array([a, b], dtype=float))
        self.a, self.e = self.v[0], self.v[1] - self.v[0]

    def point_sd(self, p: np.ndarray) -> np.ndarray:
        d = p - self.a
        t = np.clip(d @ self.t[0], 0.0, self.len[0])
        return np.hypot(d[:, 0] - t * self.t[0, 0], d[:, 1] - t * self.t[0, 1])

    def min_line(self, p0, d):
        val, frac = self._line_outside(p0, d)
        # A proper crossing: each segment's ends strictly on both sides of the other's line, every orientation
        # beyond its rounding error. Otherwise an end lies on the other line to rounding, and then either it is
        # on the other segment (a candidate above is ~0) or the segments do not cross.
        ex, ey = self.e
        ax, ay = self.a
        bx, by = ax + ex, ay + ey
        x0, y0 = p0[:, 0], p0[:, 1]
        x1, y1 = x0 + d[:, 0], y0 + d[:, 1]
        o0 = ex * (y0 - ay) - ey * (x0 - ax)
        o1 = ex * (y1 - ay) - ey * (x1 - ax)
        o2 = d[:, 0] * (ay - y0) - d[:, 1] * (ax - x0)
        o3 = d[:, 0] * (by - y0) - d[:, 1] * (bx - x0)
        scale = (np.abs(x0) + np.abs(y0) + np.abs(d).sum(axis=1) + abs(ax) + abs(ay) + abs(ex) + abs(ey)) ** 2
        tol = 16 * np.finfo(float).eps * scale
        sure = (np.abs(o0) > tol) & (np.abs(o1) > tol) & (np.abs(o2) > tol) & (np.abs(o3) > tol)
        cross = sure & (o0 * o1 < 0) & (o2 * o3 < 0)
        val[cross], frac[cross] = 0.0, o0[cross] / (o0[cross] - o1[cross])
        return val, frac

    def min_arc(self, c, b, a0, da, p0, p1):
        m = len(c)
        val, frac, k, _, _ = self._arc_outside(c, b, a0, da, p0, p1)    # k[:, 0]: signed distance of c to the line
        # crossings of the arc with the segment: c + b u(α) on the line, foot within [0, |e|]
        with np.errstate(invalid="ignore", divide="ignore"):
            x = -k[:, 0] / b
        ok = np.abs(x) <= 1.0
        ac = np.arccos(np.clip(x, -1.0, 1.0))
        first = np.full(m, np.inf)
        for sgn in (-1.0, 1.0):
            al = self.nu[0] + sgn * ac
            px, py = c[:, 0] + b * np.cos(al), c[:, 1] + b * np.sin(al)
            sp = (px - self.a[0]) * self.t[0, 0] + (py - self.a[1]) * self.t[0, 1]
            f = _arc_frac(al, a0, da)
            hit = ok & (sp >= 0.0) & (sp <= self.len[0]) & (f <= 1.0)
            first = np.where(hit, np.minimum(first, f), first)
        cross = np.isfinite(first)
        val[cross], frac[cross] = 0.0, first[cross]
        return val, frac


def _core(shape: ConvexShape):
    """(kind, core, ρ) with sd(p, shape) = sd(p, core) − ρ exactly, for the shapes checked in closed form.

    Discs and polygons are their own cores (ρ = 0); a rounded box is its inner rectangle
    ⊕ disc(ρ) and a capsule its core segment ⊕ disc(ρ), since sd(p, K ⊕ disc(ρ)) =
    sd(p, K) − ρ for every convex K and every p. Other shapes: (``"smooth"``, None, 0).
    """
    if isinstance(shape, Disc):
        return "disc", shape, 0.0
    if isinstance(shape, Polygon):
        return "poly", _Poly(shape), 0.0
    if isinstance(shape, Capsule):
        if shape.a == shape.b:
            return "disc", Disc(shape.a, shape.radius), 0.0
        return "poly", _Seg(shape.a, shape.b), float(shape.radius)
    if isinstance(shape, RoundedBox):
        ex, ey = shape.half_inner
        corners = shape._from_frame(np.array([(ex, -ey), (ex, ey), (-ex, ey), (-ex, -ey)]))    # CCW
        return "poly", _Poly(corners), float(shape.radius)
    return "smooth", None, 0.0


# --- many-edge polygons: the same minima without the pairwise candidates ---------------------------
_PAIRWISE_MAX = 16
"""Polygons with more edges than this find the minimum inside them by :func:`_min_inside_line` and
:func:`_min_inside_arc_bb` (linear in the edge count per step) instead of pairwise candidates (quadratic and
cubic in it)."""
_ROWS = 32                    # traces per block of the many-edge searches (bounds their memory)


def _min_inside_line(a: np.ndarray, k: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """(value, fraction): min over f ∈ [lo, hi] of F(f) = max_i (a_i f + k_i), per row.

    F is convex and piecewise linear, so bisection on the sign of the slope of the line
    active at the midpoint brackets its minimiser; after 64 halvings the bracket is below
    the spacing of doubles, and the answer is the least of F at the bracket's ends and at
    the crossing of the lines active there (the kink, when the bracket holds one). The
    value is F at the returned fraction (attained), exact up to rounding.
    """
    val = np.empty(len(a))
    frac = np.empty(len(a))
    for r0 in range(0, len(a), _ROWS):
        sl = slice(r0, r0 + _ROWS)
        A, K = a[sl], k[sl]
        L, H = lo[sl].copy(), hi[sl].copy()
        rows = np.arange(len(A))
        for _ in range(64):
            mid = 0.5 * (L + H)
            act = np.argmax(A * mid[:, None] + K, axis=1)
            slope = A[rows, act]
            H = np.where(slope > 0.0, mid, H)
            L = np.where(slope < 0.0, mid, L)
            flat = slope == 0.0
            L, H = np.where(flat, mid, L), np.where(flat, mid, H)
        ia = np.argmax(A * L[:, None] + K, axis=1)
        ib = np.argmax(A * H[:, None] + K, axis=1)
        den = A[rows, ia] - A[rows, ib]
        with np.errstate(divide="ignore", invalid="ignore"):
            fx = (K[rows, ib] - K[rows, ia]) / den
        fx = np.where(np.isfinite(fx) & (fx >= L) & (fx <= H), fx, L)
        cand = np.column_stack([L, H, fx])
        F = np.max(A[:, None, :] * cand[:, :, None] + K[:, None, :], axis=2)
        j = np.argmin(F, axis=1)
        val[sl], frac[sl] = F[rows, j], cand[rows, j]
    return val, np.clip(frac, 0.0, 1.0)


def _sinusoid_range(nu: np.ndarray, b: np.ndarray, k: np.ndarray, aa: np.ndarray, ab: np.ndarray):
    """(min, max) over α in [min(aa, ab), max(aa, ab)] of k_i + b·cos(α − ν_i): rows (L,), edges (n,) → (L, n).

    The ends' values, and b or −b where the maximum (α ≡ ν_i) or minimum (α ≡ ν_i + π)
    falls inside the interval (its width is below 2π).
    """
    lo_a = np.minimum(aa, ab)[:, None]
    w = np.abs(ab - aa)[:, None]
    ea = np.cos(aa[:, None] - nu[None, :])
    eb = np.cos(ab[:, None] - nu[None, :])
    top = np.maximum(ea, eb)
    bot = np.minimum(ea, eb)
    top = np.where(np.mod(nu[None, :] - lo_a, _TWO_PI_) <= w, 1.0, top)
    bot = np.where(np.mod(nu[None, :] + math.pi - lo_a, _TWO_PI_) <= w, -1.0, bot)
    bb = b[:, None]
    return k + bb * bot, k + bb * top


_TWO_PI_ = 2.0 * math.pi


def _min_inside_arc_bb(nu: np.ndarray, c, b, a0, da, k, tol: float = 1e-13):
    """(value, fraction): min over the arc α = a0 + f·da, f ∈ [0, 1], of F(α) = max_i (k_i + b cos(α − ν_i)).

    A certified branch and bound (the value to ``tol`` = 1e-13, absolute, like
    ``MIN_TOL`` for smooth shapes): the arc is cut into 32 pieces; on a piece,
    F ≥ max_i min_piece(k_i + b cos(α − ν_i)) (closed form, :func:`_sinusoid_range`), and
    the best value of F met so far (at the pieces' ends and midpoints) bounds the minimum
    above; pieces whose lower bound is within ``tol`` of it are done, the others halved
    (at most 64 live per arc, lowest bounds kept; beyond that, as for the smooth shapes'
    ``_MAX_LIVE``, the certificate is lost for that arc), until none is left. The returned
    value is F at the returned fraction (attained); the true minimum is at most ``tol``
    below. Each step is linear in the edge count.
    """
    m = len(c)
    val = np.empty(m)
    frac = np.empty(m)
    for r0 in range(0, m, _ROWS):
        sl = slice(r0, r0 + _ROWS)
        val[sl], frac[sl] = _arc_bb_block(nu, b[sl], a0[sl], da[sl], k[sl], tol)
    return val, frac


def _arc_bb_block(nu, b, a0, da, k, tol):
    m = len(b)
    pieces = 32
    row = np.repeat(np.arange(m), pieces)
    fa = np.tile(np.arange(pieces) / pieces, m)
    fb = fa + 1.0 / pieces

    def F(r, f):
        return np.max(k[r] + b[r, None] * np.cos((a0[r] + f * da[r])[:, None] - nu[None, :]), axis=1)

    rows = np.arange(m)
    v0, v1 = F(rows, np.zeros(m)), F(rows, np.ones(m))
    best = np.minimum(v0, v1)
    bestf = np.where(v0 <= v1, 0.0, 1.0)
    for _ in range(200):
        if not len(row):
            break
        mid = 0.5 * (fa + fb)
        vm = F(row, mid)
        better = vm < best[row]
        if np.any(better):
            order = np.argsort(vm[better])[::-1]           # the lowest last: it wins the fancy assignment
            rr, vv, ff = row[better][order], vm[better][order], mid[better][order]
            best[rr] = vv
            bestf[rr] = ff
        lo_v, _ = _sinusoid_range(nu, b[row], k[row], a0[row] + fa * da[row], a0[row] + fb * da[row])
        lower = lo_v.max(axis=1)
        live = lower < best[row] - tol
        row, fa, fb, mid, lower = row[live], fa[live], fb[live], mid[live], lower[live]
        if not len(row):
            break
        # halve the live pieces; keep at most 64 per arc (the lowest bounds)
        row = np.concatenate([row, row])
        fa, fb = np.concatenate([fa, mid]), np.concatenate([mid, fb])
        lower = np.concatenate([lower, lower])
        order = np.lexsort((lower, row))
        row, fa, fb, lower = row[order], fa[order], fb[order], lower[order]
        rank = np.arange(len(row)) - np.searchsorted(row, row, side="left")
        keep = rank < 64
        row, fa, fb = row[keep], fa[keep], fb[keep]
    return best, bestf

