"""Every obstacle shape against oracles that do not share its code.

For each shape type (disc, polygon, ellipse, superellipse, capsule, rounded box, hull,
Minkowski sum, support-function shape) a few instances, rotated, translated and with
extreme aspect ratios, are checked against independent computations:

* the grown boundary ∂(O ⊕ disc(r)) by arc length: its points lie at distance r from O
  (closed forms for discs, polygons, capsules and rounded boxes; for curved shapes a
  projection onto an independent parametrisation of ∂O — the parametric ellipse, the
  superellipse as graphs x(y), y(x), the Minkowski sum V ⊕ E built from a polygon's
  vertices and an ellipse; for Minkowski sums also the sum structure), its curvature
  is ≤ 1/r, its heading is the direction of a central-difference tangent and
  |dq/ds| = 1;
* Steiner's formulas (length and area of the grown boundary from the boundary's own
  construction vs the shape's closed-form or quadrature perimeter and area);
* signed distances vs the exact oracles and vs shapely on dense inscribed polygons
  (with the polygon's own error bound, computed from its chords and normals);
* rigid motions, JSON round trips and the validation errors.

Run with ``-s`` to see the worst measured error of every check.
"""

from __future__ import annotations

import json
import math
import zlib
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.spatial import ConvexHull as ScipyHull

from mwr.errors import InvalidParameterError, InvalidShapeError
from mwr.geometry import (Arc, Capsule, ConvexHull, ConvexShape, Curve, Disc, Ellipse, Flat, GrownBoundary,
                          MinkowskiSum, Polygon, RoundedBox, Superellipse, SupportShape, from_dict)

RADII = (0.2, 0.9, 2.0)
DIST_TOL = 1e-9          # grown-boundary points at distance r
STEINER_TOL = 1e-8       # relative
HEADING_TOL = 1e-6
FD_STEP = 1e-5
N_S = 503                # arc-length samples per boundary
RING_VERTICES = 250_000  # dense polygons for shapely

WORST: dict[str, dict[str, float]] = {}


def record(check: str, case: str, err: float) -> float:
    table = WORST.setdefault(check, {})
    table[case] = max(table.get(case, 0.0), float(err))
    return float(err)


@pytest.fixture(scope="module", autouse=True)
def _print_worst():
    yield
    print("\n\nworst measured errors per check (case: error)")
    for check, table in WORST.items():
        case = max(table, key=table.get)
        print(f"  {check:34s} worst {table[case]:.3e}  ({case}; {len(table)} cases)")


# ======================================================================================
# Independent oracles
# ======================================================================================

def rot(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def sd_polygon(V, Q) -> np.ndarray:
    """Signed distance to the convex CCW polygon V: min distance to the edges, negative inside."""
    V = np.asarray(V, dtype=float)
    Q = np.asarray(Q, dtype=float)
    A, B = V, np.roll(V, -1, axis=0)
    E = B - A
    rel = Q[:, None, :] - A[None]
    t = np.clip(np.sum(rel * E, axis=2) / np.sum(E * E, axis=1), 0, 1)
    d = np.min(np.linalg.norm(rel - t[..., None] * E, axis=2), axis=1)
    inside = np.all(E[None, :, 0] * rel[..., 1] - E[None, :, 1] * rel[..., 0] >= 0, axis=1)
    return np.where(inside, -d, d)


def sd_segment(a, b, Q) -> np.ndarray:
    a, b, Q = np.asarray(a, float), np.asarray(b, float), np.asarray(Q, float)
    e = b - a
    t = np.clip((Q - a) @ e / (e @ e), 0, 1)
    return np.linalg.norm(Q - a - t[:, None] * e, axis=1)


def ccw(V) -> np.ndarray:
    V = np.asarray(V, dtype=float)
    area2 = np.sum(V[:, 0] * np.roll(V[:, 1], -1) - np.roll(V[:, 0], -1) * V[:, 1])
    return V if area2 > 0 else V[::-1].copy()


class ParamOracle:
    """A closed convex curve given by CCW pieces τ ∈ [0, 1] ↦ (point, outward normal angle).

    ``sd`` projects points onto it: dense samples, the three lowest discrete local minima
    of the squared distance refined by golden-section search, the sign from the normal at
    the nearest point. ``ring`` is a dense inscribed polygon with a rigorous bound on its
    distance to the curve: a convex arc between two points with normals ν0 ≤ ν1 lies
    within (chord/2)·tan((ν1 − ν0)/2) of the chord.
    """

    def __init__(self, pieces, samples_per_piece: int = 1024):
        self.pieces = list(pieces)
        self.K = len(self.pieces)
        self.M = samples_per_piece

    def eval(self, sigma):
        sigma = np.mod(np.asarray(sigma, dtype=float), self.K)
        k = np.minimum(np.floor(sigma).astype(int), self.K - 1)
        tau = sigma - k
        xy = np.empty(sigma.shape + (2,))
        nu = np.empty(sigma.shape)
        for j, f in enumerate(self.pieces):
            m = k == j
            if np.any(m):
                xy[m], nu[m] = f(tau[m])
        return xy, nu

    def sd(self, Q) -> np.ndarray:
        Q = np.asarray(Q, dtype=float)
        sig = (np.arange(self.K * self.M) + 0.5) / self.M
        X, _ = self.eval(sig)
        out = np.empty(len(Q))
        for lo in range(0, len(Q), 256):
            q = Q[lo:lo + 256]
            f = np.sum((q[:, None, :] - X[None]) ** 2, axis=2)
            local = (f <= np.roll(f, 1, axis=1)) & (f <= np.roll(f, -1, axis=1))
            fm = np.where(local, f, np.inf)
            cand = np.argsort(fm, axis=1)[:, :3]
            rows = np.repeat(np.arange(len(q)), 3)
            j = cand.ravel()
            ok = np.isfinite(fm[rows, j])
            rows, j = rows[ok], j[ok]
            qq = q[rows]
            a, b = sig[j] - 1.0 / self.M, sig[j] + 1.0 / self.M

            def F(s):
                xy, _ = self.eval(s)
                return np.sum((qq - xy) ** 2, axis=1)

            g = (math.sqrt(5) - 1) / 2
            c, d = b - g * (b - a), a + g * (b - a)
            fc, fd = F(c), F(d)
            for _ in range(90):
                left = fc < fd
                b = np.where(left, d, b)
                a = np.where(left, a, c)
                new = np.where(left, b - g * (b - a), a + g * (b - a))
                fn = F(new)
                c, d, fc, fd = (np.where(left, new, d), np.where(left, c, new),
                                np.where(left, fn, fd), np.where(left, fc, fn))
            s_best = np.where(fc < fd, c, d)
            f_best = np.minimum(fc, fd)
            xy, nu = self.eval(s_best)
            sign = np.sign(np.sum((qq - xy) * np.stack([np.cos(nu), np.sin(nu)], axis=1), axis=1))
            val = sign * np.sqrt(f_best)
            best = np.full(len(q), np.inf)
            res = np.zeros(len(q))
            for r_, fb, v in zip(rows, f_best, val):
                if fb < best[r_]:
                    best[r_], res[r_] = fb, v
            out[lo:lo + 256] = res
        return out

    def ring(self, total: int):
        per_piece = -(-total // self.K)
        tau = np.arange(per_piece) / per_piece
        pts, nus = [], []
        for f in self.pieces:
            xy, nu = f(tau)
            pts.append(xy)
            nus.append(nu)
        P, N = np.concatenate(pts), np.unwrap(np.concatenate(nus))
        chord = np.linalg.norm(np.roll(P, -1, axis=0) - P, axis=1)
        dnu = np.diff(np.r_[N, N[0] + 2 * math.pi])
        assert np.all(dnu >= -1e-12) and np.all(dnu < 0.5)
        sag = float(np.max(0.5 * chord * np.tan(0.5 * np.maximum(dnu, 0.0))))
        return P, sag


def ellipse_piece(center, a, b, phi, nu0=0.0, nu1=2 * math.pi, offset=(0.0, 0.0)):
    """Piece of the parametric ellipse (a cos t, b sin t) with normals ν in [ν0, ν1] (t from ν in closed form)."""
    R = rot(phi)
    c0 = np.asarray(center, float) + np.asarray(offset, float)

    def f(tau):
        nu = nu0 + (nu1 - nu0) * np.asarray(tau)
        w = nu - phi
        t = np.arctan2(b * np.sin(w), a * np.cos(w))
        xy = np.stack([a * np.cos(t), b * np.sin(t)], axis=-1) @ R.T + c0
        return xy, nu

    return f


def segment_piece(p0, p1, nu):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)

    def f(tau):
        tau = np.asarray(tau)
        return p0 + tau[:, None] * (p1 - p0), np.full(tau.shape, nu)

    return f


def arc_piece(center, radius, nu0, nu1):
    c = np.asarray(center, float)

    def f(tau):
        nu = nu0 + (nu1 - nu0) * np.asarray(tau)
        return c + radius * np.stack([np.cos(nu), np.sin(nu)], axis=-1), nu

    return f


def polygon_plus_ellipse(V, center, a, b, phi) -> ParamOracle:
    """∂(V ⊕ E) for a convex CCW vertex list V (1, 2 or more points) and the ellipse E."""
    V = np.asarray(V, float)
    if len(V) == 1:
        return ParamOracle([ellipse_piece(center, a, b, phi, offset=V[0])])
    if len(V) == 2:
        Vc = V
    else:
        Vc = ccw(V)
    m = len(Vc)
    E = np.roll(Vc, -1, axis=0) - Vc
    raw = np.arctan2(E[:, 1], E[:, 0]) - 0.5 * math.pi
    normals = raw[0] + np.r_[0.0, np.cumsum(np.mod(np.diff(raw), 2 * math.pi))]   # increasing (a 2-gon turns by π)
    pieces = []

    def ell_point(nu):
        w = nu - phi
        t = math.atan2(b * math.sin(w), a * math.cos(w))
        return rot(phi) @ np.array([a * math.cos(t), b * math.sin(t)]) + np.asarray(center, float)

    for k in range(m):
        e_prev = normals[k - 1] - (2 * math.pi if k == 0 else 0.0)
        pieces.append(ellipse_piece(center, a, b, phi, e_prev, normals[k], offset=Vc[k]))
        base = ell_point(normals[k])
        pieces.append(segment_piece(base + Vc[k], base + Vc[(k + 1) % m], normals[k]))
    return ParamOracle(pieces)


def superellipse_oracle(center, a, c, p, phi) -> ParamOracle:
    """∂ of |x/a|^p + |y/c|^p ≤ 1 as four graphs x(y), y(x) (rotated), reparametrised to cluster at the axes."""
    R = rot(phi)
    c0 = np.asarray(center, float)
    xs, ys = a * 2 ** (-1 / p), c * 2 ** (-1 / p)
    k = 1.0 / (p - 1.0)

    def normal(x, y):
        gx = np.sign(x) * np.abs(x / a) ** (p - 1) / a
        gy = np.sign(y) * np.abs(y / c) ** (p - 1) / c
        return np.arctan2(gy, gx) + phi

    def graph(kind, sgn):
        def f(tau):
            s = 2 * np.asarray(tau) - 1
            w = np.sign(s) * np.abs(s) ** k
            if kind == "x(y)":          # right (sgn=+1, y up) or left (sgn=−1, y down)
                y = sgn * ys * w
                x = sgn * a * np.maximum(1 - np.abs(y / c) ** p, 0.0) ** (1 / p)
            else:                       # top (sgn=+1, x leftwards) or bottom (sgn=−1, x rightwards)
                x = -sgn * xs * w
                y = sgn * c * np.maximum(1 - np.abs(x / a) ** p, 0.0) ** (1 / p)
            return np.stack([x, y], axis=-1) @ R.T + c0, normal(x, y)
        return f

    return ParamOracle([graph("x(y)", 1), graph("y(x)", 1), graph("x(y)", -1), graph("y(x)", -1)])


def support_curve_oracle(h, dh) -> ParamOracle:
    """The support-point curve p(θ) = h u + h' u' from the test's own h and h'."""
    def f(tau):
        th = 2 * math.pi * np.asarray(tau)
        u = np.stack([np.cos(th), np.sin(th)], axis=-1)
        up = np.stack([-np.sin(th), np.cos(th)], axis=-1)
        return h(th)[:, None] * u + dh(th)[:, None] * up, th
    return ParamOracle([f])


def arcs_and_flats_oracle(parts) -> ParamOracle:
    """A boundary of arcs (center, radius, ν0, ν1) and segments (p0, p1, ν), in CCW order."""
    pieces = []
    for part in parts:
        if len(part) == 4:
            pieces.append(arc_piece(*part))
        else:
            pieces.append(segment_piece(*part))
    return ParamOracle(pieces)


# ======================================================================================
# Cases
# ======================================================================================

@dataclass
class Case:
    id: str
    shape: ConvexShape
    sd: Callable | None            # exact signed distance oracle (None: no exact oracle)
    ring: Callable                 # n -> (dense inscribed polygon, its error bound)
    exact_override: bool = False   # the shape overrides signed_distance with a closed form


def polygon_case(cid, V):
    V = np.asarray(V, float)
    shape = Polygon(V)
    return Case(cid, shape, lambda Q: sd_polygon(ccw(V), Q), lambda n: (ccw(V), 0.0), True)


def disc_case(cid, c, R):
    oracle = arcs_and_flats_oracle([(c, R, 0.0, 2 * math.pi)])
    return Case(cid, Disc(c, R), lambda Q: np.linalg.norm(np.asarray(Q) - c, axis=1) - R, oracle.ring, True)


def ellipse_case(cid, c, a, b, phi):
    oracle = ParamOracle([ellipse_piece(c, a, b, phi)], 4096)
    return Case(cid, Ellipse(c, (a, b), phi), oracle.sd, oracle.ring, exact_override=True)


def superellipse_case(cid, c, a, b, p, phi):
    oracle = superellipse_oracle(c, a, b, p, phi)
    return Case(cid, Superellipse(c, (a, b), p, phi), oracle.sd, oracle.ring)


def capsule_case(cid, a, b, rho):
    a_, b_ = np.asarray(a, float), np.asarray(b, float)
    psi = math.atan2(*(b_ - a_)[::-1])
    n = np.array([math.cos(psi - math.pi / 2), math.sin(psi - math.pi / 2)])
    oracle = arcs_and_flats_oracle([(a_ + rho * n, b_ + rho * n, psi - math.pi / 2), (b_, rho, psi - math.pi / 2, psi + math.pi / 2),
                                    (b_ - rho * n, a_ - rho * n, psi + math.pi / 2), (a_, rho, psi + math.pi / 2, psi + 1.5 * math.pi)])
    return Case(cid, Capsule(a, b, rho), lambda Q: sd_segment(a_, b_, Q) - rho, oracle.ring, True)


def rounded_box_case(cid, c, w, h, rho, phi):
    R = rot(phi)
    ex, ey = w / 2 - rho, h / 2 - rho
    inner = np.array([[ex, -ey], [ex, ey], [-ex, ey], [-ex, -ey]]) @ R.T + np.asarray(c, float)
    parts = []
    for k in range(4):
        nu = phi + k * math.pi / 2
        n = np.array([math.cos(nu), math.sin(nu)])
        parts.append((inner[k] + rho * n, inner[(k + 1) % 4] + rho * n, nu))
        parts.append((inner[(k + 1) % 4], rho, nu, nu + math.pi / 2))
    oracle = arcs_and_flats_oracle(parts)
    return Case(cid, RoundedBox(c, (w, h), rho, phi), lambda Q: sd_polygon(inner, Q) - rho, oracle.ring, True)


def hull_case(cid, pts):
    pts = np.asarray(pts, float)
    V = pts[ScipyHull(pts).vertices]              # qhull: an independent hull algorithm
    return Case(cid, ConvexHull(pts), lambda Q: sd_polygon(ccw(V), Q), lambda n: (ccw(V), 0.0), True)


def support_circle_case(cid, c, R):
    c = np.asarray(c, float)
    shape = SupportShape(lambda t: c[0] * np.cos(t) + c[1] * np.sin(t) + R,
                         lambda t: -c[0] * np.sin(t) + c[1] * np.cos(t),
                         lambda t: -c[0] * np.cos(t) - c[1] * np.sin(t), name="circle")
    oracle = arcs_and_flats_oracle([(c, R, 0.0, 2 * math.pi)])
    return Case(cid, shape, lambda Q: np.linalg.norm(np.asarray(Q) - c, axis=1) - R, oracle.ring)


def support_ellipse_case(cid, c, a, b, phi, with_ddh=True):
    c = np.asarray(c, float)

    def h(t):
        return c[0] * np.cos(t) + c[1] * np.sin(t) + np.sqrt(a * a * np.cos(t - phi) ** 2 + b * b * np.sin(t - phi) ** 2)

    def dh(t):
        q = np.sqrt(a * a * np.cos(t - phi) ** 2 + b * b * np.sin(t - phi) ** 2)
        return -c[0] * np.sin(t) + c[1] * np.cos(t) + 0.5 * (b * b - a * a) * np.sin(2 * (t - phi)) / q

    def ddh(t):
        q = a * a * np.cos(t - phi) ** 2 + b * b * np.sin(t - phi) ** 2
        dq = (b * b - a * a) * np.sin(2 * (t - phi))
        return -c[0] * np.cos(t) - c[1] * np.sin(t) + (b * b - a * a) * np.cos(2 * (t - phi)) / np.sqrt(q) - dq * dq / (4 * q ** 1.5)

    oracle = ParamOracle([ellipse_piece(c, a, b, phi)], 4096)
    return Case(cid, SupportShape(h, dh, ddh if with_ddh else None, name="ellipse"), oracle.sd, oracle.ring)


def _trefoil_h(t):
    return 2.0 + 0.1 * np.cos(3 * t) + 0.3 * np.cos(t) - 0.2 * np.sin(t)


def _trefoil_dh(t):
    return -0.3 * np.sin(3 * t) - 0.3 * np.sin(t) - 0.2 * np.cos(t)


def support_trefoil_case(cid):
    shape = SupportShape(_trefoil_h, _trefoil_dh, lambda t: -0.9 * np.cos(3 * t) - 0.3 * np.cos(t) + 0.2 * np.sin(t),
                         name="trefoil")
    oracle = support_curve_oracle(_trefoil_h, _trefoil_dh)
    return Case(cid, shape, oracle.sd, oracle.ring)


TRI = [(0.0, 0.0), (2.0, 0.3), (0.8, 1.7)]
SQUARE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]


def minkowski_cases():
    out = []
    # polygon ⊕ disc = polygon grown by R: sd = sd(polygon + c) − R
    tri_c = np.asarray(TRI) + (1.0, -0.5)
    out.append(Case("minkowski polygon+disc", MinkowskiSum([Polygon(TRI), Disc((1.0, -0.5), 0.4)]),
                    lambda Q: sd_polygon(ccw(tri_c), Q) - 0.4,
                    arcs_and_flats_oracle(_grown_polygon_parts(ccw(tri_c), 0.4)).ring))
    # polygon ⊕ polygon: the hull of the pairwise vertex sums (qhull)
    sq = np.asarray(SQUARE) @ rot(0.0).T * (1.5, 0.5) + (-1.0, 2.0)
    sums = (np.asarray(TRI)[:, None, :] + sq[None]).reshape(-1, 2)
    V = ccw(sums[ScipyHull(sums).vertices])
    out.append(Case("minkowski polygon+polygon", MinkowskiSum([Polygon(TRI), Polygon(sq)]),
                    lambda Q: sd_polygon(V, Q), lambda n: (V, 0.0)))
    # polygon ⊕ ellipse
    o = polygon_plus_ellipse(TRI, (0.5, 0.5), 1.2, 0.4, 0.7)
    out.append(Case("minkowski polygon+ellipse", MinkowskiSum([Polygon(TRI), Ellipse((0.5, 0.5), (1.2, 0.4), 0.7)]),
                    o.sd, o.ring))
    # capsule ⊕ thin ellipse = (segment ⊕ ellipse) ⊕ disc
    o2 = polygon_plus_ellipse([(0.0, 0.0), (2.0, 1.0)], (0.0, 0.0), 1.5, 0.08, -0.4)
    out.append(Case("minkowski capsule+ellipse", MinkowskiSum([Capsule((0, 0), (2, 1), 0.3), Ellipse((0, 0), (1.5, 0.08), -0.4)]),
                    lambda Q: o2.sd(Q) - 0.3, lambda n: _grown_ring(o2.ring(n), 0.3)))
    # nested: (polygon ⊕ disc) ⊕ ellipse
    o3 = polygon_plus_ellipse(np.asarray(SQUARE) + (0.2, 0.1), (1.0, 1.0), 0.8, 0.5, 0.2)
    nested = MinkowskiSum([MinkowskiSum([Polygon(SQUARE), Disc((0.2, 0.1), 0.25)]), Ellipse((1.0, 1.0), (0.8, 0.5), 0.2)])
    out.append(Case("minkowski nested", nested, lambda Q: o3.sd(Q) - 0.25, lambda n: _grown_ring(o3.ring(n), 0.25)))
    # rounded box ⊕ ellipse = (inner rectangle ⊕ ellipse) ⊕ disc
    inner = np.array([[0.9, -0.3], [0.9, 0.3], [-0.9, 0.3], [-0.9, -0.3]]) @ rot(0.3).T + (2.0, -1.0)
    o4 = polygon_plus_ellipse(inner, (0.0, 0.0), 0.5, 0.2, -1.0)
    out.append(Case("minkowski rounded_box+ellipse",
                    MinkowskiSum([RoundedBox((2.0, -1.0), (2.0, 0.8), 0.1, 0.3), Ellipse((0, 0), (0.5, 0.2), -1.0)]),
                    lambda Q: o4.sd(Q) - 0.1, lambda n: _grown_ring(o4.ring(n), 0.1)))
    # superellipse ⊕ capsule: no exact distance oracle (structure and shapely checks only)
    se = Superellipse((0.0, 0.0), (1.0, 0.5), 1.5, 0.2)
    cap = Capsule((0.0, 0.0), (1.0, 1.0), 0.2)
    out.append(Case("minkowski superellipse+capsule", MinkowskiSum([se, cap]), None,
                    lambda n: _sum_ring([se, cap], n)))
    return out


def _grown_polygon_parts(V, R):
    E = np.roll(V, -1, axis=0) - V
    nu = np.unwrap(np.arctan2(E[:, 1], E[:, 0]) - math.pi / 2)
    parts = []
    for k in range(len(V)):
        n = np.array([math.cos(nu[k]), math.sin(nu[k])])
        parts.append((V[k] + R * n, V[(k + 1) % len(V)] + R * n, nu[k]))
        nxt = nu[k + 1] if k + 1 < len(V) else nu[0] + 2 * math.pi
        parts.append((V[(k + 1) % len(V)], R, nu[k], nxt))
    return parts


def _grown_ring(ring_and_sag, R, dnu=1e-4):
    """A dense polygon for X ⊕ disc(R) from one for X: the inscribed polygon grown exactly by R (its edges
    shifted by R, its vertices rounded by circle arcs sampled every ``dnu`` rad), whose Hausdorff distance
    to ∂(X ⊕ disc(R)) is at most the ring's bound plus the arcs' sagitta R(1 − cos(dnu/2))."""
    P, sag = ring_and_sag
    E = np.roll(P, -1, axis=0) - P
    Ep = np.roll(E, 1, axis=0)                 # edge into vertex k
    turn = np.arctan2(Ep[:, 0] * E[:, 1] - Ep[:, 1] * E[:, 0], Ep[:, 0] * E[:, 0] + Ep[:, 1] * E[:, 1])
    P = P[turn > 1e-9]                        # drop vertices inside straight runs (rounding noise; turns elsewhere ~1e-5)
    E = np.roll(P, -1, axis=0) - P
    nu = np.unwrap(np.arctan2(-E[:, 0], E[:, 1]))          # outward normal of edge k (CCW ring)
    # vertex k is rounded by the arc from the normal of edge k − 1 to that of edge k, in equal steps ≤ dnu (one
    # vectorised np.linspace per vertex, the same floating-point values: angle j·step + a0, the last one nu[k])
    prev = np.roll(nu, 1)
    prev[0] -= 2 * math.pi
    a0 = np.minimum(prev, nu)
    steps = np.maximum(1, np.ceil((nu - a0) / dnu)).astype(np.int64)
    k = np.repeat(np.arange(len(P)), steps + 1)
    first = np.cumsum(steps + 1) - (steps + 1)
    j = np.arange(len(k)) - first[k]
    ang = j * ((nu - a0) / steps)[k] + a0[k]
    ang[first + steps] = nu
    return P[k] + R * np.stack([np.cos(ang), np.sin(ang)], axis=1), sag + R * (1 - math.cos(dnu / 2))


def _summand_face(shapes, theta):
    """Face of Σ shapes at normal θ from the summands: a segment (two points; equal if no edge)."""
    lo, hi = np.zeros(2), np.zeros(2)
    for s in shapes:
        edge = [pc for pc in s.pieces() if isinstance(pc, Flat)
                and abs(math.remainder(theta - pc.normal, 2 * math.pi)) <= 1e-12]
        if edge:
            lo, hi = lo + edge[0].p0, hi + edge[0].p1
        else:
            p = s.support_point(np.array(theta))
            lo, hi = lo + p, hi + p
    return lo, hi


def _sum_ring(shapes, n):
    """Dense boundary points of a sum from its summands: Σ support points at n uniform normals, and at each
    summand's edge normal the two ends of the face Σ F_i (so that no chord spans an edge)."""
    th = np.linspace(0, 2 * math.pi, n, endpoint=False) + 0.001
    P = sum(s.support_point(th) for s in shapes)
    edges = sorted({float(np.mod(pc.normal - 0.001, 2 * math.pi) + 0.001)
                    for s in shapes for pc in s.pieces() if isinstance(pc, Flat)})
    pos = np.searchsorted(th, edges)
    faces = [_summand_face(shapes, t) for t in edges]
    P = np.insert(P, np.repeat(pos, 2), np.array([q for f in faces for q in f]), axis=0)
    nu = np.insert(th, np.repeat(pos, 2), np.repeat(edges, 2))
    chord = np.linalg.norm(np.roll(P, -1, axis=0) - P, axis=1)
    dnu = np.diff(np.r_[nu, nu[0] + 2 * math.pi])
    assert np.all(dnu >= 0)
    sag = float(np.max(0.5 * chord * np.tan(0.5 * dnu)))
    return P, sag


CASES = [
    disc_case("disc", (0.3, -0.4), 1.1),
    disc_case("disc tiny far", (5.0, 3.0), 0.05),
    polygon_case("polygon triangle", np.asarray(TRI) @ rot(0.9).T + (3.0, -1.0)),
    polygon_case("polygon sliver", [(-3.0, -0.05), (3.0, -0.05), (3.2, 0.05), (-3.0, 0.05)]),
    polygon_case("polygon heptagon", [(1.5 * math.cos(2 * math.pi * k / 7 + 0.2) - 2, 1.5 * math.sin(2 * math.pi * k / 7 + 0.2) + 1)
                                      for k in range(7)]),
    ellipse_case("ellipse", (1.0, -2.0), 2.0, 0.7, 0.4),
    ellipse_case("ellipse 4:0.15", (0.0, 0.0), 4.0, 0.15, -1.1),
    superellipse_case("superellipse p=1.3", (0.5, 0.2), 2.0, 0.8, 1.3, 0.6),
    superellipse_case("superellipse p=3", (-1.0, 1.0), 1.5, 1.0, 3.0, -0.3),
    superellipse_case("superellipse p=1.7 3:0.25", (0.0, 0.0), 3.0, 0.25, 1.7, 1.0),
    capsule_case("capsule", (0.0, 0.0), (2.0, 1.0), 0.5),
    capsule_case("capsule thin", (-3.0, 1.0), (3.0, 1.2), 0.05),
    rounded_box_case("rounded_box", (1.0, 1.0), 3.0, 1.0, 0.3, 0.5),
    rounded_box_case("rounded_box rectangle 6:0.2", (0.0, 0.0), 6.0, 0.2, 0.0, -0.7),
    rounded_box_case("rounded_box near disc", (-2.0, 0.5), 1.0, 1.0, 0.49, 2.0),
    hull_case("hull random", np.r_[np.random.default_rng(7).normal(size=(30, 2)) * (2.0, 0.7),
                                   [[0.0, 0.0], [0.0, 0.0], [5.0, 0.0], [2.5, 0.0]]]),
    hull_case("hull thin lens", np.c_[np.linspace(-3, 3, 41), 0.05 * (1 - (np.linspace(-3, 3, 41) / 3) ** 2)]
              .tolist() + [[0.0, -0.02]]),
    *minkowski_cases(),
    support_circle_case("support circle", (0.7, -0.2), 1.3),
    support_ellipse_case("support ellipse", (-1.0, 0.5), 2.5, 0.3, 0.8),
    support_ellipse_case("support ellipse no ddh", (0.5, 0.5), 1.0, 0.6, -0.2, with_ddh=False),
    support_trefoil_case("support trefoil"),
]
CASE_IDS = [c.id for c in CASES]
BY_ID = {c.id: c for c in CASES}


@lru_cache(maxsize=None)
def grown(case_id: str, r: float) -> GrownBoundary:
    return GrownBoundary(BY_ID[case_id].shape, r)


def samples(gb: GrownBoundary) -> np.ndarray:
    return (np.arange(N_S) + 0.377) * gb.length / N_S


def scale_of(shape) -> float:
    x0, y0, x1, y1 = shape.bounding_box()
    return max(1.0, abs(x0), abs(y0), abs(x1), abs(y1))


# ======================================================================================
# The grown boundary
# ======================================================================================

@pytest.mark.parametrize("r", RADII)
@pytest.mark.parametrize("cid", [c.id for c in CASES if c.sd is not None])
def test_grown_points_at_distance_r(cid, r):
    case = BY_ID[cid]
    gb = grown(cid, r)
    q = gb.point(samples(gb))
    err = np.max(np.abs(case.sd(q) - r))
    record("grown points: distance r (oracle)", cid, err)
    assert err <= DIST_TOL


@pytest.mark.parametrize("r", RADII)
@pytest.mark.parametrize("cid", [c.id for c in CASES if isinstance(c.shape, MinkowskiSum)])
def test_minkowski_grown_points_follow_the_sum_structure(cid, r):
    """q − r u(θ) lies on the face Σ F_i(θ) of the summands (a point, or an edge where a summand has one)."""
    shape = BY_ID[cid].shape
    gb = grown(cid, r)
    s = samples(gb)
    q, th = gb.point(s), gb.normal_at(s)
    x = q - r * np.stack([np.cos(th), np.sin(th)], axis=1)
    worst = 0.0
    for xi, ti in zip(x, th):
        a, b = _summand_face(shape.shapes, float(ti))
        e = b - a
        t = 0.0 if e @ e == 0 else min(1.0, max(0.0, float((xi - a) @ e / (e @ e))))
        worst = max(worst, float(np.linalg.norm(xi - a - t * e)))
    record("grown points: Minkowski structure", cid, worst)
    assert worst <= DIST_TOL


@pytest.mark.parametrize("r", RADII)
@pytest.mark.parametrize("cid", CASE_IDS)
def test_grown_curvature_bounded(cid, r):
    gb = grown(cid, r)
    k = gb.curvature(samples(gb))
    excess = float(np.max(k - 1 / r))
    record("curvature - 1/r", cid, max(excess, 0.0))
    assert np.all(np.isfinite(k)) and np.all(k >= 0)
    assert excess <= 1e-9


def _joints(gb: GrownBoundary) -> np.ndarray:
    """Arc lengths of the piece joints and of the shape's breakpoints (where h is not analytic)."""
    bp = np.asarray(gb.shape.breakpoints(), dtype=float)
    extra = gb.s_at_normal(bp) if bp.size else np.array([])
    return np.r_[gb._starts, gb.length, extra[np.isfinite(extra)]]


@pytest.mark.parametrize("r", RADII)
@pytest.mark.parametrize("cid", CASE_IDS)
def test_grown_heading_is_the_tangent_and_speed_is_one(cid, r):
    gb = grown(cid, r)
    s = samples(gb)
    j = _joints(gb)
    d = np.abs(s[:, None] - j[None, :])
    s = s[np.min(np.minimum(d, gb.length - d), axis=1) > 3 * FD_STEP]
    assert len(s) >= 400
    tangent = (gb.point(s + FD_STEP) - gb.point(s - FD_STEP)) / (2 * FD_STEP)
    speed = np.linalg.norm(tangent, axis=1)
    h = gb.heading(s)
    cross = np.cos(h) * tangent[:, 1] - np.sin(h) * tangent[:, 0]
    dot = np.cos(h) * tangent[:, 0] + np.sin(h) * tangent[:, 1]
    angle_err = float(np.max(np.abs(np.arctan2(cross, dot))))
    speed_err = float(np.max(np.abs(speed - 1)))
    record("heading vs central difference", cid, angle_err)
    record("|dq/ds| - 1", cid, speed_err)
    assert angle_err <= HEADING_TOL
    assert speed_err <= HEADING_TOL


@pytest.mark.parametrize("r", RADII)
@pytest.mark.parametrize("cid", CASE_IDS)
def test_steiner_length(cid, r):
    shape = BY_ID[cid].shape
    L = shape.perimeter + 2 * math.pi * r
    err = abs(grown(cid, r).length - L) / L
    record("Steiner length (relative)", cid, err)
    assert err <= STEINER_TOL


CORE_LIMITED: set = set()      # graded panels in boundary.py cover every case here
CORE_AREA_LIMIT = pytest.mark.xfail(
    strict=True, reason="core limitation (boundary.py): GrownBoundary.area integrates h_P² − h'² with fixed 20-point "
                        "Gauss-Legendre panels of π/16, split at breakpoints but not graded toward them; for a superellipse "
                        "with p > 2 off the origin, h'² has a |δ|^(1/(p-1)) term at the axis normals (1e-8 missed)")


@pytest.mark.parametrize("r", RADII)
@pytest.mark.parametrize("cid", [pytest.param(c, marks=CORE_AREA_LIMIT) if c in CORE_LIMITED else c for c in CASE_IDS])
def test_steiner_area(cid, r):
    shape = BY_ID[cid].shape
    A = shape.area + r * shape.perimeter + math.pi * r * r
    err = abs(grown(cid, r).area - A) / A
    record("Steiner area (relative)" if cid not in CORE_LIMITED else "known core limit: Steiner area", cid, err)
    assert err <= STEINER_TOL


@pytest.mark.parametrize("shape", [
    Superellipse((0.1, 0.2), (2.0, 0.5), 1.05, 0.3),     # h' has a near-jump (rounded rhombus)
    Superellipse((0.1, 0.2), (2.0, 0.5), 2.5, 0.3),      # charted (p > 2): κ_O ~ |ψ|^(1/2) at the axis points
    Superellipse((0.1, 0.2), (2.0, 0.5), 8.0, 0.3),      # flat axis points: charted by the polar angle
    Ellipse((0.0, 0.0), (4.0, 0.15), 0.3),               # h analytic only in a strip of width ~ b/a
    Ellipse((0.0, 0.0), (10.0, 0.2), 0.3),
], ids=["superellipse p=1.05", "superellipse p=2.5", "superellipse p=8", "ellipse 4:0.15 at 0.3", "ellipse 10:0.2"])
def test_steiner_area_hard_quadrature(shape):
    gb = GrownBoundary(shape, 0.2)
    A = shape.area + 0.2 * shape.perimeter + math.pi * 0.04
    err = abs(gb.area - A) / A
    record("Steiner area, hard quadrature", repr(shape), err)
    assert err <= STEINER_TOL


# ======================================================================================
# Signed distance
# ======================================================================================

def random_points(shape, n, seed):
    x0, y0, x1, y1 = shape.bounding_box()
    cx, cy, w, h = 0.5 * (x0 + x1), 0.5 * (y0 + y1), x1 - x0, y1 - y0
    rng = np.random.default_rng(seed)
    near = rng.uniform(-0.6, 0.6, (n // 2, 2)) * (w, h) + (cx, cy)        # many inside
    far = rng.uniform(-1.5, 1.5, (n - n // 2, 2)) * max(w, h) + (cx, cy)
    return np.r_[near, far]


@pytest.mark.parametrize("cid", [c.id for c in CASES if c.sd is not None])
def test_signed_distance_vs_exact_oracle(cid):
    case = BY_ID[cid]
    P = random_points(case.shape, 400, seed=zlib.crc32(cid.encode()))
    err = float(np.max(np.abs(case.shape.signed_distance(P) - case.sd(P))))
    record("signed distance vs exact oracle", cid, err)
    assert err <= DIST_TOL


@pytest.mark.parametrize("cid", CASE_IDS)
def test_signed_distance_and_support_vs_shapely(cid):
    """Against shapely on a dense inscribed polygon, within that polygon's rigorous error bound."""
    case = BY_ID[cid]
    ring, sag = case.ring(RING_VERTICES)
    assert len(ring) >= 3
    if sag > 0:
        assert len(ring) >= 200_000
    poly = shapely.Polygon(ring)
    assert poly.is_valid
    P = random_points(case.shape, 300, seed=1 + zlib.crc32(cid.encode()))
    pts = shapely.points(P)
    # distance to the boundary: nearest of the ring's chunks (an STRtree of 64-edge line strings)
    starts = np.arange(0, len(ring), 64)
    chunks = shapely.linestrings(ring[(starts[:, None] + np.arange(65)[None]) % len(ring)])
    _, d_ring = shapely.STRtree(chunks).query_nearest(pts, return_distance=True, all_matches=False)
    shapely.prepare(poly)
    oracle = np.where(shapely.contains(poly, pts), -d_ring, d_ring)
    tol = sag + 1e-12 * scale_of(case.shape)
    err = float(np.max(np.abs(case.shape.signed_distance(P) - oracle)))
    record("shapely: dense polygon error bound", cid, sag)
    record("signed distance vs shapely", cid, err)
    assert err <= tol
    # support function: max over the inscribed polygon ≤ h ≤ that + bound
    th = np.linspace(-math.pi, math.pi, 256, endpoint=False) + 0.01
    hp = np.max(ring @ np.stack([np.cos(th), np.sin(th)]), axis=0)
    h = case.shape.support(th)
    gap = h - hp
    record("support vs dense polygon", cid, float(np.max(np.abs(gap))))
    assert np.all(gap >= -1e-12 * scale_of(case.shape)) and np.all(gap <= tol)


@pytest.mark.parametrize("cid", [c.id for c in CASES if c.exact_override])
def test_generic_signed_distance_agrees_with_exact_override(cid):
    shape = BY_ID[cid].shape
    P = random_points(shape, 500, seed=3)
    generic = ConvexShape.signed_distance(shape, P)
    err = float(np.max(np.abs(generic - shape.signed_distance(P))))
    record("generic vs override signed distance", cid, err)
    assert err <= 1e-12 * scale_of(shape)


@pytest.mark.parametrize("cid", ["capsule", "capsule thin", "rounded_box", "rounded_box rectangle 6:0.2", "disc",
                                 "ellipse", "ellipse 4:0.15"])
def test_nearest_normal_overrides_maximise(cid):
    """The closed-form nearest normals attain max_θ p·u − h, like the generic search."""
    shape = BY_ID[cid].shape
    P = random_points(shape, 500, seed=5)

    def f(theta):
        return np.sum(P * np.stack([np.cos(theta), np.sin(theta)], axis=-1), axis=1) - shape.support(theta)

    err = float(np.max(np.abs(f(shape.nearest_normal(P)) - f(ConvexShape.nearest_normal(shape, P)))))
    record("nearest normal override vs generic", cid, err)
    assert err <= 1e-12 * scale_of(shape)


@pytest.mark.parametrize("axes", [(2.0, 0.7), (0.7, 2.0), (1.0, 1.0), (3.0, 0.05), (1.0, 1.0 - 1e-9)])
def test_ellipse_nearest_normal_on_its_axes_and_centre(axes):
    """The points where the nearest-point root degenerates (the axes, the centre, a circle): the exact nearest
    normal attains the generic maximum, and the depth at the centre is the smaller semi-axis."""
    E = Ellipse((0.4, -0.3), axes, 0.9)
    u, v = np.array([math.cos(0.9), math.sin(0.9)]), np.array([-math.sin(0.9), math.cos(0.9)])
    t = np.linspace(-1.5, 1.5, 301) * max(axes)
    P = np.r_[E.center + t[:, None] * u, E.center + t[:, None] * v, [E.center]]
    P = np.r_[P, P + 1e-12 * v, P - 1e-300 * u]

    def f(theta):
        return P[:, 0] * np.cos(theta) + P[:, 1] * np.sin(theta) - E.support(theta)

    err = float(np.max(np.abs(f(E.nearest_normal(P)) - f(ConvexShape.nearest_normal(E, P)))))
    assert err <= 1e-12 * max(axes)
    assert abs(float(E.signed_distance(np.array(E.center))) + min(axes)) <= 1e-12


# ======================================================================================
# Rigid motions and JSON
# ======================================================================================

THETA = np.linspace(-math.pi, math.pi, 181) + 0.0123


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(CASE_IDS), st.floats(-math.pi, math.pi), st.floats(-5, 5), st.floats(-5, 5))
def test_moved_moves_the_support_function(cid, angle, tx, ty):
    shape = BY_ID[cid].shape
    m = shape.moved(angle, (tx, ty))
    assert type(m) is type(shape)
    t = np.array([tx, ty])
    u = np.stack([np.cos(THETA + angle), np.sin(THETA + angle)], axis=1)
    up = np.stack([-np.sin(THETA + angle), np.cos(THETA + angle)], axis=1)
    sc = scale_of(shape) + abs(tx) + abs(ty)
    e_h = float(np.max(np.abs(m.support(THETA + angle) - (shape.support(THETA) + u @ t))))
    e_d = float(np.max(np.abs(m.support_d(THETA + angle) - (shape.support_d(THETA) + up @ t))))
    record("moved: support function", cid, e_h / sc)
    record("moved: support derivative", cid, e_d / sc)
    assert e_h <= 1e-12 * sc and e_d <= 1e-12 * sc
    e_a = abs(m.area - shape.area) / shape.area
    e_p = abs(m.perimeter - shape.perimeter) / shape.perimeter
    record("moved: area, perimeter (relative)", cid, max(e_a, e_p))
    assert e_a <= 1e-12 and e_p <= 1e-12


@pytest.mark.parametrize("cid", [c.id for c in CASES if not isinstance(c.shape, SupportShape)])
def test_json_round_trip(cid):
    shape = BY_ID[cid].shape
    d = json.loads(json.dumps(shape.to_dict()))
    back = from_dict(d)
    assert type(back) is type(shape)
    assert back.to_dict() == shape.to_dict()
    assert np.array_equal(back.support(THETA), shape.support(THETA))
    assert np.array_equal(back.support_d(THETA), shape.support_d(THETA))


def test_support_shape_is_not_serialisable():
    shape = BY_ID["support trefoil"].shape
    with pytest.raises(InvalidShapeError, match="trefoil.*JSON"):
        shape.to_dict()
    assert "trefoil" in repr(shape)


# ======================================================================================
# Shape-specific closed forms
# ======================================================================================

def test_superellipse_p2_is_the_ellipse():
    s = Superellipse((0.3, -0.2), (2.0, 0.7), 2.0, 0.4)
    e = Ellipse((0.3, -0.2), (2.0, 0.7), 0.4)
    th = np.linspace(-7, 7, 2001)
    errs = [np.max(np.abs(s.support(th) - e.support(th))), np.max(np.abs(s.support_d(th) - e.support_d(th))),
            np.max(np.abs(s.support_dd(th) - e.support_dd(th))) / 10, abs(s.perimeter - e.perimeter), abs(s.area - e.area)]
    record("superellipse p=2 vs ellipse", "p=2", max(errs))
    assert max(errs) <= 1e-13


@pytest.mark.parametrize("p", [1.1, 1.3, 1.7, 2.5, 3.0, 6.0])
def test_superellipse_derivatives_and_axis_limits(p):
    s = Superellipse((0.4, -0.3), (1.8, 0.6), p, 0.7)
    bp = np.array(s.breakpoints())
    th = np.linspace(-math.pi, math.pi, 997)
    far = np.min(np.abs(np.remainder(th[:, None] - bp[None] + math.pi, 2 * math.pi) - math.pi), axis=1) > 1e-2
    th = th[far]
    eps = 1e-6
    fd1 = (s.support(th + eps) - s.support(th - eps)) / (2 * eps)
    fd2 = (s.support_d(th + eps) - s.support_d(th - eps)) / (2 * eps)
    e1 = float(np.max(np.abs(fd1 - s.support_d(th))))
    e2 = float(np.max(np.abs(fd2 - s.support_dd(th)) / (1 + np.abs(s.support_dd(th)))))
    record("superellipse h' vs finite difference", f"p={p}", e1)
    record("superellipse h'' vs finite difference", f"p={p}", e2)
    assert e1 <= 1e-8 and e2 <= 1e-5
    # at the axis normals: never NaN; R_O = 0 (h'' = −h) for p < 2, R_O = +inf for p > 2
    dd = s.support_dd(bp)
    assert not np.any(np.isnan(dd))
    if p < 2:
        assert np.allclose(dd, -s.support(bp), rtol=0, atol=1e-12)
    else:
        assert np.all(np.isposinf(dd))
    near = np.concatenate([bp + 1e-9, bp - 1e-9, bp + 1e-4])
    assert np.all(np.isfinite(s.support_dd(near))) and np.all(s.radius_of_curvature(near) > 0)


def test_base_generic_signed_distance_near_flat_axis():
    """Where h'' is huge (superellipse p = 3 near an axis normal) the generic bisection stays exact."""
    case = BY_ID["superellipse p=3"]
    P = np.array([[-0.66417475, 2.08082845]])
    err = float(np.max(np.abs(ConvexShape.signed_distance(case.shape, P) - case.sd(P))))
    record("base signed distance near a flat axis", case.id, err)
    assert err <= DIST_TOL


def test_superellipse_large_p_arc_length_has_no_gap():
    """p = 4 (as in the shipped ``mixed_shapes``): chords across every flat axis point equal the arc-length step.

    Parametrised by the normal angle this boundary jumped by about 3e-5 there (no double
    angle reaches the stretch of ∂O next to a flat point); the polar chart of
    :class:`~mwr.geometry.superellipse.PolarChart` removes the jump. Chord = 2 sin(κh/2)/κ
    on a curve of curvature κ ≤ 1/r, so with h = 1e-7 chord and h agree to 1e-13 up to
    the 1e-13 (1 + L) Newton tolerance of the inversion s ↦ ψ.
    """
    shape = Superellipse((-1.0, 1.0), (1.5, 1.0), 4.0, -0.3)
    gb = GrownBoundary(shape, 0.2)
    worst = 0.0
    for s0 in gb.s_at_normal(np.array(shape.breakpoints())):
        s = s0 + np.linspace(-1e-4, 1e-4, 2001)
        worst = max(worst, float(np.max(np.abs(np.linalg.norm(np.diff(gb.point(s), axis=0), axis=1) - np.diff(s)))))
    record("arc-length chords across flat axis points (p=4)", "p=4", worst)
    assert worst <= 1e-11


def test_superellipse_area_and_perimeter_independent():
    """Closed-form area vs quadrature of the graph y(x); quadrature perimeter vs dense inscribed polylines."""
    for p in (1.3, 3.0, 6.0):
        s = Superellipse((0.0, 0.0), (2.0, 0.5), p, 0.0)
        # first quadrant = ∫_0^{x*} y(x) dx + ∫_0^{y*} x(y) dy − x* y* (both integrands smooth there)
        xs, ys = 2.0 * 2 ** (-1 / p), 0.5 * 2 ** (-1 / p)
        area = 4 * (quad(lambda x: 0.5 * (1 - (x / 2.0) ** p) ** (1 / p), 0, xs, epsabs=1e-14, epsrel=1e-14)[0]
                    + quad(lambda y: 2.0 * (1 - (y / 0.5) ** p) ** (1 / p), 0, ys, epsabs=1e-14, epsrel=1e-14)[0] - xs * ys)
        e_a = abs(s.area - area) / s.area
        record("superellipse area vs quadrature of y(x)", f"p={p}", e_a)
        assert e_a <= 1e-12
        # inscribed polylines (nested vertex sets): L1 ≤ L2 ≤ perimeter; the deficit shrinks like chord²
        o = superellipse_oracle((0.0, 0.0), 2.0, 0.5, p, 0.0)
        L1, L2 = shapely.Polygon(o.ring(100_000)[0]).length, shapely.Polygon(o.ring(200_000)[0]).length
        record("superellipse perimeter vs polyline (Richardson)", f"p={p}", abs(s.perimeter - (L2 + (L2 - L1) / 3)) / s.perimeter)
        assert L1 <= L2 <= s.perimeter + 1e-12 and s.perimeter - L2 <= 2 * (L2 - L1) + 1e-12


def test_capsule_and_rounded_box_pieces():
    cap = BY_ID["capsule"].shape
    kinds = [type(p) for p in cap.pieces()]
    assert kinds == [Flat, Arc, Flat, Arc]
    assert math.isclose(sum(math.dist(p.p0, p.p1) for p in cap.pieces() if isinstance(p, Flat)), 2 * cap.length, rel_tol=1e-15)
    box = BY_ID["rounded_box"].shape
    assert [type(p) for p in box.pieces()] == [Flat, Arc] * 4
    assert all(math.isclose(p.radius, 0.3) for p in box.pieces() if isinstance(p, Arc))
    assert math.isclose(box.area, 3.0 * 1.0 - (4 - math.pi) * 0.09, rel_tol=1e-15)
    plain = BY_ID["rounded_box rectangle 6:0.2"].shape
    assert math.isclose(plain.area, 1.2, rel_tol=1e-15) and math.isclose(plain.perimeter, 12.4, rel_tol=1e-15)


def test_hull_drops_interior_duplicate_and_collinear_points():
    pts = [(0, 0), (1, 0), (2, 0), (2, 0), (2, 1), (1, 0.5), (0, 1), (0, 0.5), (1, 1), (0.3, 0.2)]
    h = ConvexHull(pts)
    assert isinstance(h, Polygon)
    assert sorted(h.vertices) == [(0.0, 0.0), (0.0, 1.0), (2.0, 0.0), (2.0, 1.0)]
    assert h.area == 2.0 and h.perimeter == 6.0
    assert h.to_dict()["type"] == "hull" and len(h.to_dict()["points"]) == len(pts)


def test_minkowski_pieces_merge():
    # two squares: parallel edges add their lengths; corners stay points
    a = Polygon(SQUARE)
    b = Polygon([(2 * x + 5, 2 * y - 1) for x, y in SQUARE])
    m = MinkowskiSum([a, b])
    flats = [p for p in m.pieces() if isinstance(p, Flat)]
    assert len(flats) == 4 and all(math.isclose(math.dist(p.p0, p.p1), 3.0, rel_tol=1e-15) for p in flats)
    assert all(p.radius == 0 for p in m.pieces() if isinstance(p, Arc))
    assert math.isclose(m.area, 9.0, rel_tol=1e-15) and math.isclose(m.perimeter, 12.0, rel_tol=1e-15)
    # disc ⊕ disc is a disc
    dd = MinkowskiSum([Disc((1, 2), 0.5), Disc((-3, 1), 0.25)])
    assert dd.pieces() == (Arc((-2.0, 3.0), 0.75, -math.pi, math.pi),)
    # polygon ⊕ disc: arcs and edges only, area exact (Steiner on O itself)
    pd = BY_ID["minkowski polygon+disc"].shape
    tri = Polygon(TRI)
    assert all(not isinstance(p, Curve) for p in pd.pieces())
    assert math.isclose(pd.area, tri.area + 0.4 * tri.perimeter + math.pi * 0.16, rel_tol=1e-14)
    # with an ellipse: curved pieces between the polygon's edges
    pe = BY_ID["minkowski polygon+ellipse"].shape
    assert [type(p) for p in pe.pieces()] == [Flat, Curve] * 3


def test_support_shape_measures_closed_form():
    s = BY_ID["support trefoil"].shape
    # ∫h = 4π; ½∫(h² − h'²) = ½(8π + π(0.01 + 0.09 + 0.04) − π(0.09 + 0.09 + 0.04))
    area = 0.5 * (8 * math.pi + math.pi * (0.01 + 0.09 + 0.04) - math.pi * (0.09 + 0.09 + 0.04))
    e = max(abs(s.perimeter - 4 * math.pi), abs(s.area - area))
    record("support shape area/perimeter closed form", "trefoil", e)
    assert e <= 1e-12
    moved = s.moved(0.8, (2.0, -1.0))
    p = np.array([[3.0, 0.5], [-0.5, 2.0], [10.0, -3.0]])
    q = (p - (2.0, -1.0)) @ rot(0.8)                                 # p = R q + t
    assert np.allclose(moved.signed_distance(p), s.signed_distance(q), rtol=0, atol=1e-12)


# ======================================================================================
# Validation errors
# ======================================================================================

@pytest.mark.parametrize("p", [1.0, 0.5, -2.0, math.inf, math.nan])
def test_superellipse_rejects_exponent(p):
    with pytest.raises(InvalidParameterError, match="superellipse exponent") as exc:
        Superellipse((0, 0), (1, 1), p)
    if p == 1.0:
        assert "Polygon" in str(exc.value)
    with pytest.raises(InvalidShapeError, match="exponent"):
        from_dict({"type": "superellipse", "center": [0, 0], "axes": [1, 1], "exponent": p})


def test_superellipse_rejects_axes():
    with pytest.raises(InvalidParameterError, match="semi-axis c"):
        Superellipse((0, 0), (1, 0), 3)


def test_capsule_rejects_coincident_ends():
    with pytest.raises(InvalidShapeError, match="capsule.*a and b coincide"):
        Capsule((1.0, 2.0), (1.0, 2.0), 0.5)
    with pytest.raises(InvalidParameterError, match="capsule radius"):
        Capsule((0, 0), (1, 0), 0.0)
    with pytest.raises(InvalidShapeError, match="capsule needs the field 'radius'"):
        from_dict({"type": "capsule", "a": [0, 0], "b": [1, 0]})


@pytest.mark.parametrize("radius", [0.5, 0.7, -0.1, math.nan])
def test_rounded_box_rejects_radius(radius):
    with pytest.raises(InvalidParameterError, match="rounded_box radius"):
        RoundedBox((0, 0), (2.0, 1.0), radius)


def test_rounded_box_radius_zero_is_a_rectangle():
    b = RoundedBox((0, 0), (2.0, 1.0), 0.0)
    assert np.allclose(b.support(THETA), Polygon([(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)]).support(THETA), atol=1e-15)


@pytest.mark.parametrize("pts", [[(0, 0), (1, 1), (2, 2), (3, 3)], [(0, 0), (0, 0), (1, 0)], [(0, 0), (1, 0)],
                                 [(1, 1)] * 5])
def test_hull_rejects_degenerate_points(pts):
    with pytest.raises(InvalidShapeError, match="hull"):
        ConvexHull(pts)
    with pytest.raises(InvalidShapeError, match="hull"):
        from_dict({"type": "hull", "points": pts})


def test_hull_collinear_message():
    with pytest.raises(InvalidShapeError, match="collinear"):
        ConvexHull([(0, 0), (1, 1), (2, 2), (3, 3)])


def test_minkowski_rejects_bad_summands():
    with pytest.raises(InvalidShapeError, match="at least 2 shapes"):
        MinkowskiSum([Disc((0, 0), 1)])
    with pytest.raises(InvalidShapeError, match="shape 1.*ConvexShape"):
        MinkowskiSum([Disc((0, 0), 1), "disc"])
    with pytest.raises(InvalidShapeError, match=r"shapes\[1\].*radius"):
        from_dict({"type": "minkowski", "shapes": [{"type": "disc", "center": [0, 0], "radius": 1},
                                                   {"type": "disc", "center": [0, 0]}]})


def test_support_shape_rejects_non_convex():
    with pytest.raises(InvalidShapeError, match="'wobbly'.*not convex"):
        SupportShape(lambda t: 1 + 0.2 * np.cos(3 * t), lambda t: -0.6 * np.sin(3 * t), name="wobbly")
    with pytest.raises(InvalidShapeError, match="'wobbly'.*not convex"):
        SupportShape(lambda t: 1 + 0.2 * np.cos(3 * t), lambda t: -0.6 * np.sin(3 * t),
                     lambda t: -1.8 * np.cos(3 * t), name="wobbly")


def test_support_shape_rejects_other_rule_breaks():
    one = lambda t: np.ones_like(t)              # noqa: E731
    zero = lambda t: np.zeros_like(t)            # noqa: E731
    with pytest.raises(InvalidShapeError, match="'drift'.*not 2π-periodic"):
        SupportShape(lambda t: 2 + 0.01 * t, lambda t: 0.01 * one(t), name="drift")
    with pytest.raises(InvalidShapeError, match="'sign'.*dh is not the derivative of h"):
        SupportShape(lambda t: 2 + 0.1 * np.cos(t), lambda t: 0.1 * np.sin(t), name="sign")
    with pytest.raises(InvalidShapeError, match="'point'.*degenerate"):
        SupportShape(lambda t: np.cos(t) + 2 * np.sin(t), lambda t: -np.sin(t) + 2 * np.cos(t), name="point")
    with pytest.raises(InvalidShapeError, match="'scalar'.*vectorised"):
        SupportShape(lambda t: 1.0, zero, name="scalar")
    with pytest.raises(InvalidShapeError, match="'nan'.*non-finite"):
        SupportShape(lambda t: np.where(np.cos(t) > 0, 1.0, np.nan), zero, name="nan")


@pytest.mark.parametrize("cid", CASE_IDS)
def test_support_derivatives_agree_with_the_separate_calls(cid):
    """ConvexShape.support_derivatives (fused where a shape overrides it) = (support_d, support_dd)."""
    shape = BY_ID[cid].shape
    th = np.linspace(-7.0, 7.0, 601) + 1e-3         # off the axis normals, where h'' may be unbounded
    d1, d2 = shape.support_derivatives(th)
    assert np.allclose(d1, shape.support_d(th), rtol=0, atol=1e-12)
    ref = shape.support_dd(th)
    fin = np.isfinite(ref)
    assert np.allclose(d2[fin], ref[fin], rtol=1e-12, atol=1e-10)
