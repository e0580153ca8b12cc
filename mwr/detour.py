"""A lower bound of the cost of any collision-free path between two positions: the detour around one obstacle.

Every path's cost is at least the length of its centre's trace (cost rate
max(|v|, b|ω|) ≥ |v|), and a free trace never enters the interior of a grown obstacle
P_j. For a grown disc the shortest curve around it is in closed form (tangents and an
arc; its radius taken 1e-9 smaller). For any other P_j this module keeps an inscribed convex
polygon Q_j (vertices on ∂P_j: the ends of its flat pieces, and points at most ``spacing``
apart along its curved ones, pulled towards its centroid by 1e-9 of its size so that every
point of ∂P_j lies strictly outside): Q_j ⊂ P_j, so a curve avoiding int P_j avoids
int Q_j too, and the shortest curve from a to b avoiding int Q_j — the straight segment
where it misses Q_j, else the shorter of the two taut strings over Q_j (tangent from a,
along ∂Q_j, tangent to b) — is a lower bound of every free path's cost from a to b.
:meth:`DetourBound.lengths` returns the largest of these over the obstacles (each is a
metric, and so is their maximum's use as an A* heuristic consistent).
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import Disc

__all__ = ["DetourBound"]


class DetourBound:
    """max over obstacles j of the shortest a→b curve avoiding int Q_j (module docstring), vectorised over pairs."""

    def __init__(self, scene, spacing: float | None = None):
        b = scene.robot.b
        spacing = 0.25 * b if spacing is None else spacing
        self.polys = []
        self.discs = []
        for j in range(len(scene.obstacles)):
            ob = scene.obstacles[j]
            if isinstance(ob, Disc):
                # a grown disc: the detour around it in closed form (tangents and an arc), radius shrunk by 1e-9
                R = (ob.radius + scene.robot.r) * (1.0 - 1e-9)
                self.discs.append((np.asarray(ob.center, dtype=float), R))
                continue
            g = scene.grown(j)
            # vertices at every piece's start, and every `spacing` inside curved pieces (a flat needs none)
            marks = []
            for piece in g._pieces:
                n = 1 if piece.kind == "flat" else max(1, int(math.ceil(piece.length / spacing)))
                marks += [piece.s0 + i * piece.length / n for i in range(n)]
            if len(marks) < 8:
                marks = list(np.arange(8) * (g.length / 8))
            v = np.asarray(g.point(np.array(marks)), dtype=float)
            c = v.mean(axis=0)
            size = float(np.max(np.hypot(*(v - c).T)))
            v = c + (v - c) * (1.0 - 1e-9)
            edges = np.hypot(*(np.roll(v, -1, axis=0) - v).T)
            cum = np.concatenate([[0.0], np.cumsum(edges)])
            self.polys.append((v, cum, c, size))

    def lengths(self, a, b) -> np.ndarray:
        """Lower bounds (N,) of the cost of a free path between positions a and b (broadcast to (N, 2))."""
        a, b = np.broadcast_arrays(np.atleast_2d(np.asarray(a, dtype=float))[..., :2],
                                   np.atleast_2d(np.asarray(b, dtype=float))[..., :2])
        d = b - a
        L = np.hypot(d[:, 0], d[:, 1])
        out = L.copy()
        ok = L > 0
        for c, R in self.discs:
            t = np.clip(np.einsum("ij,ij->i", c - a, d) / np.where(ok, L * L, 1.0), 0.0, 1.0)
            idx = np.nonzero(ok & (np.hypot(*(a + t[:, None] * d - c).T) < R))[0]
            if len(idx):
                out[idx] = np.maximum(out[idx], _around_disc(c, R, a[idx], b[idx]))
        for v, cum, c, size in self.polys:
            # broad phase: the segment must come within the polygon's bounding circle
            t = np.clip(np.einsum("ij,ij->i", c - a, d) / np.where(ok, L * L, 1.0), 0.0, 1.0)
            near = ok & (np.hypot(*(a + t[:, None] * d - c).T) < size)
            idx = np.nonzero(near)[0]
            if len(idx):
                out[idx] = np.maximum(out[idx], _detour(v, cum, a[idx], b[idx], L[idx]))
        return out


def _around_disc(c: np.ndarray, R: float, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Shortest a→b curve avoiding the open disc (c, R), for segments that cross it: two tangents and the arc between."""
    pa, pb = a - c, b - c
    da, db = np.maximum(np.hypot(*pa.T), R), np.maximum(np.hypot(*pb.T), R)
    cos = np.clip(np.einsum("ij,ij->i", pa, pb) / (da * db), -1.0, 1.0)
    arc = np.arccos(cos) - np.arccos(np.clip(R / da, -1, 1)) - np.arccos(np.clip(R / db, -1, 1))
    return np.sqrt(da * da - R * R) + np.sqrt(db * db - R * R) + R * np.maximum(arc, 0.0)


def _detour(v: np.ndarray, cum: np.ndarray, a: np.ndarray, b: np.ndarray, L: np.ndarray) -> np.ndarray:
    """Shortest a→b curve avoiding int Q (Q = CCW vertices v, cumulative perimeter cum); |ab| where ab misses int Q."""
    e = (b - a) / L[:, None]
    n = np.stack([-e[:, 1], e[:, 0]], axis=1)
    rel = v[None, :, :] - a[:, None, :]
    x = np.einsum("mkj,mj->mk", rel, e)            # local frame: a at 0, b at (L, 0)
    y = np.einsum("mkj,mj->mk", rel, n)
    x1, y1 = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
    cross = (y * y1 < 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        xc = np.where(cross, x + (x1 - x) * y / (y - y1), np.nan)
    lo = np.nanmin(np.where(cross, xc, np.inf), axis=1)
    hi = np.nanmax(np.where(cross, xc, -np.inf), axis=1)
    hit = np.any(cross, axis=1) & (hi > 0.0) & (lo < L) & (hi > lo)
    out = L.copy()
    if not np.any(hit):
        return out
    m = np.nonzero(hit)[0]
    x, y, Lm = x[m], y[m], L[m]
    per = cum[-1]
    rows = np.arange(len(m))
    ang_a = np.arctan2(y, x)                       # seen from a, measured from the direction to b
    ang_b = np.arctan2(y, Lm[:, None] - x)         # seen from b, measured from the direction to a
    best = np.full(len(m), np.inf)
    for pick_a, pick_b, sign in ((np.argmax(ang_a, axis=1), np.argmax(ang_b, axis=1), 1),    # over the top (CW)
                                 (np.argmin(ang_a, axis=1), np.argmin(ang_b, axis=1), -1)):  # underneath (CCW)
        ta = np.hypot(x[rows, pick_a], y[rows, pick_a])
        tb = np.hypot(Lm - x[rows, pick_b], y[rows, pick_b])
        arc = np.mod(sign * (cum[pick_a] - cum[pick_b]), per)
        best = np.minimum(best, ta + arc + tb)
    out[m] = np.maximum(Lm, best)
    return out
