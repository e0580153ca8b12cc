"""A lower bound of the cost of any collision-free path between two positions: the detour around one obstacle.

Every path's cost is at least the length of its centre's trace (cost rate
max(|v|, b|ω|) ≥ |v|), and a free trace never enters the interior of a grown obstacle
P_j. For each P_j this module keeps an inscribed convex polygon Q_j (vertices on ∂P_j,
evenly in arc length, pulled towards its centroid by 1e-9 of its size so that every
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

__all__ = ["DetourBound"]


class DetourBound:
    """max over obstacles j of the shortest a→b curve avoiding int Q_j (module docstring), vectorised over pairs."""

    def __init__(self, scene, spacing: float | None = None):
        b = scene.robot.b
        spacing = 0.25 * b if spacing is None else spacing
        self.polys = []
        for j in range(len(scene.obstacles)):
            g = scene.grown(j)
            k = max(8, int(math.ceil(g.length / spacing)))
            v = np.asarray(g.point(np.arange(k) * (g.length / k)), dtype=float)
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
        for v, cum, c, size in self.polys:
            # broad phase: the segment must come within the polygon's bounding circle
            t = np.clip(np.einsum("ij,ij->i", c - a, d) / np.where(ok, L * L, 1.0), 0.0, 1.0)
            near = ok & (np.hypot(*(a + t[:, None] * d - c).T) < size)
            idx = np.nonzero(near)[0]
            if len(idx):
                out[idx] = np.maximum(out[idx], _detour(v, cum, a[idx], b[idx], L[idx]))
        return out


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
