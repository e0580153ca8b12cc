"""A lower bound of the cost of any collision-free path between two positions: the detour around one obstacle.

Every path's cost is at least the length of its centre's trace (cost rate
max(|v|, b|ω|) ≥ |v|), and a free trace never enters the interior of a grown obstacle
P_j. For a grown disc the shortest curve around it is in closed form (tangents and an
arc; its radius taken 1e-9 smaller). For any other P_j this module keeps an inscribed convex
polygon Q_j (vertices on ∂P_j: the ends of its flat pieces, and points at most ``spacing``
apart along its curved ones — farther where :data:`MAX_VERTICES` binds —, pulled towards
its centroid by 1e-9 of its size so that every point of ∂P_j lies strictly outside): Q_j ⊂ P_j, so a curve avoiding int P_j avoids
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

__all__ = ["MAX_VERTICES", "DetourBound"]

MAX_VERTICES = 512
"""Cap on the vertices of one inscribed polygon Q_j (every piece's start is one of them).

Curved pieces longer in all than (MAX_VERTICES − pieces) ``spacing`` steps get vertices
every (curved length)/(MAX_VERTICES − pieces) instead: Q_j is still inscribed, so the bound
stays a bound, only less tight. A boundary of more than MAX_VERTICES/2 pieces keeps one
vertex per piece. Each chain-search expansion prices the bound for every target against
every vertex, so this cap bounds that work per obstacle.
"""

_CHUNK_CELLS = 1 << 21
"""Segment-vertex pairs per :func:`_detour` call (its arrays are (segments, vertices)): about 16 MB each."""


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
            # vertices at every piece's start, and every `spacing` inside curved pieces (a flat needs none),
            # at most MAX_VERTICES in all (a coarser spacing on huge curved boundaries: a bound still)
            curved = sum(piece.length for piece in g._pieces if piece.kind != "flat")
            room = max(MAX_VERTICES - len(g._pieces), len(g._pieces))
            step = spacing if curved / spacing <= room else curved / room
            marks = []
            for piece in g._pieces:
                n = 1 if piece.kind == "flat" else max(1, int(math.ceil(piece.length / step)))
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
        """Lower bounds (N,) of the cost of a free path between positions a and b (broadcast to (N, 2)).

        The same numbers, bit for bit, as :meth:`_lengths_all` (every obstacle against every
        segment), with two exact shortcuts. (1) A :class:`_CircleGrid` lists for each
        segment the obstacles whose bounding circles it can meet; no other obstacle passes
        the per-obstacle test. (2) Each polygon's detour has an upper bound, the detour around
        a disc D_j ⊃ Q_j (:meth:`_outer_bounds`); each segment first gets its polygon
        of largest bound and every disc computed, then a polygon is computed only when its
        bound is above the maximum so far (a polygon skipped this way cannot raise it).
        """
        a, b, d, L, out, ok = self._prepare(a, b)
        grid = self._grid()
        idx = np.flatnonzero(ok)                    # finite L > 0 (NaN is not > 0)
        with np.errstate(invalid="ignore", over="ignore"):
            scale = None if grid is None else grid.magnitude(a[idx], b[idx])
        if grid is None or not 1e-9 * scale < 0.5 * grid.margin:
            return self._lengths_all(a, b)          # few obstacles, or rounding could pass the grid's margin (or inf)
        rows, cols = grid.pairs(a, d, L, idx)
        tol = 1e-9 * scale
        c, rho = grid.centres[cols], grid.radii[cols] * (1.0 + 1e-9) + tol
        aa, bb, dd, LL = a[rows], b[rows], d[rows], L[rows]
        t = np.clip(np.sum((c - aa) * dd, axis=1) / (LL * LL), 0.0, 1.0)
        near = np.hypot(*(aa + t[:, None] * dd - c).T) < rho          # a superset of _apply's test
        rows, cols = rows[near], cols[near]
        bound = self._outer_bounds(a, b, L, rows, cols, tol)
        order = np.lexsort((-bound, rows))
        first = np.zeros(len(rows), dtype=bool)
        first[order[np.r_[True, rows[order][1:] != rows[order][:-1]]]] = True
        now = first | ~np.isfinite(bound)
        self._apply_pairs(a, b, d, L, rows[now], cols[now], out)
        later = ~now & ~(bound <= out[rows])
        self._apply_pairs(a, b, d, L, rows[later], cols[later], out)
        return out

    def _outer_bounds(self, a, b, L, rows, cols, tol: float) -> np.ndarray:
        """Upper bounds of the detour of each (segment, obstacle) pair: inf for discs, else around D_j ⊃ Q_j.

        Q_j lies in the disc D_j = disc(c_j, ρ_j) (ρ_j its vertices' largest distance from
        c_j, padded here by 1e-9 relatively and by tol); where both ends lie outside D_j a
        curve avoiding int D_j avoids int Q_j, so the detour around Q_j is at most the
        closed-form one around D_j (tangents and an arc, or |ab| when the segment misses
        D_j), returned padded by 1e-9 relatively and by tol; inf where an end is inside D_j.
        """
        grid = self._grid()
        c, rho = grid.centres[cols], grid.radii[cols] * (1.0 + 1e-9) + tol
        aa, bb, LL = a[rows], b[rows], L[rows]
        bound = np.full(len(rows), np.inf)
        poly = (cols >= len(self.discs)) & (np.hypot(*(aa - c).T) > rho) & (np.hypot(*(bb - c).T) > rho)
        bound[poly] = np.maximum(LL[poly], _around_disc(c[poly], rho[poly], aa[poly], bb[poly])) * (1.0 + 1e-9) + tol
        return bound

    def _apply_pairs(self, a, b, d, L, rows, cols, out) -> None:
        """:meth:`_apply` for (segment, obstacle) pairs, one call per obstacle (rows unique per obstacle)."""
        order = np.argsort(cols, kind="stable")
        rows, cols = rows[order], cols[order]
        cut = np.flatnonzero(np.diff(cols)) + 1
        for idx, js in zip(np.split(rows, cut), np.split(cols, cut)):
            if len(idx):
                self._apply(int(js[0]), a, b, d, L, idx, out)

    def _lengths_all(self, a, b) -> np.ndarray:
        """:meth:`lengths` testing every obstacle against every segment (the reference; O(n·N))."""
        a, b, d, L, out, ok = self._prepare(a, b)
        idx = np.flatnonzero(ok)
        for j in range(len(self.discs) + len(self.polys)):
            self._apply(j, a, b, d, L, idx, out)
        return out

    @staticmethod
    def _prepare(a, b):
        a, b = np.broadcast_arrays(np.atleast_2d(np.asarray(a, dtype=float))[..., :2],
                                   np.atleast_2d(np.asarray(b, dtype=float))[..., :2])
        d = b - a
        L = np.hypot(d[:, 0], d[:, 1])
        return a, b, d, L, L.copy(), L > 0

    def _apply(self, j: int, a, b, d, L, idx, out) -> None:
        """out[idx] ← max(out[idx], the detour around obstacle j) for the segments idx (L > 0) that meet its circle.

        j < len(discs) is a grown disc, the rest index the polygons. Each segment's test is
        elementwise, so it gives the same numbers for any subset of segments.
        """
        disc = j < len(self.discs)
        if disc:
            c, R = self.discs[j]
        else:
            v, cum, c, R = self.polys[j - len(self.discs)]
        aa, dd, LL = a[idx], d[idx], L[idx]
        # broad phase: the segment must come within the disc, or within the polygon's bounding circle
        t = np.clip(np.einsum("ij,ij->i", c - aa, dd) / (LL * LL), 0.0, 1.0)
        near = np.hypot(*(aa + t[:, None] * dd - c).T) < R
        k = idx[near]
        if len(k):
            if disc:
                out[k] = np.maximum(out[k], _around_disc(c, R, a[k], b[k]))
            else:
                step = max(1, _CHUNK_CELLS // len(v))      # segments per call: memory bounded by the cap, not the calls
                for lo in range(0, len(k), step):
                    kk = k[lo:lo + step]
                    out[kk] = np.maximum(out[kk], _detour(v, cum, a[kk], b[kk], L[kk]))

    def _grid(self):
        if not hasattr(self, "_grid_cache"):
            n = len(self.discs) + len(self.polys)
            self._grid_cache = None
            if n >= _GRID_MIN_OBSTACLES:
                centres = np.array([c for c, _ in self.discs] + [p[2] for p in self.polys], dtype=float)
                radii = np.array([R for _, R in self.discs] + [p[3] for p in self.polys], dtype=float)
                self._grid_cache = _CircleGrid(centres, radii)
        return self._grid_cache


_GRID_MIN_OBSTACLES = 16
"""Below this many obstacles :meth:`DetourBound.lengths` tests every obstacle (the grid would not pay)."""


class _CircleGrid:
    """A uniform grid over discs (c_j, ρ_j) that lists, for segments, a superset of the discs each one meets.

    Each segment is clipped to the circles' extent (padded by a cell) and sampled at spacing
    ≤ s = 2·median ρ (at least 1/1024 of the extent, so that a segment has at most ~1500
    samples); cells are s/2 wide (coarser when huge circles would fill too many);
    every point of the clipped segment is within s/2 of a sample, so a disc that the
    segment meets holds a sample within ρ_j + s/2 of its centre. Disc j is listed in
    every cell that meets the square of half-side ρ_j + s/2 + μ about c_j (μ = 1e-3 of
    a cell, for rounding: :meth:`DetourBound.lengths` does not use the grid for a batch
    whose 1e-9·max |coordinate| is not below μ/2), and a segment's candidates are the
    discs listed in its samples' cells.
    """

    def __init__(self, centres: np.ndarray, radii: np.ndarray):
        self.centres, self.radii = centres, radii
        self.n = len(radii)
        lo = np.min(centres - radii[:, None], axis=0)
        hi = np.max(centres + radii[:, None], axis=0)
        self.step = max(2.0 * float(np.median(radii)), float(np.max(hi - lo)) / 1024)   # sample spacing s
        g = 0.5 * self.step
        while True:
            margin = 1e-3 * g
            pad = 0.5 * self.step + g               # the box: the circles' extent, padded past every square
            self.lo, self.g, self.margin = lo - pad, g, margin
            self.shape = tuple(int(v) for v in np.floor((hi + pad - self.lo) / g) + 1)
            half = radii + 0.5 * self.step + margin
            c0 = np.floor((centres - half[:, None] - self.lo) / g).astype(np.int64)
            c1 = np.floor((centres + half[:, None] - self.lo) / g).astype(np.int64)
            sizes = np.prod(c1 - c0 + 1, axis=1)
            if sizes.sum() <= 4_000_000 + 64 * self.n:
                break
            g *= 2.0                               # huge circles: coarser cells
        self.hi = self.lo + g * np.array(self.shape)
        self.clip_lo, self.clip_hi = lo - g, hi + g     # segments are sampled inside the circles' extent, padded
        # the (cell, disc) registrations, sorted by cell: CSR start and disc arrays
        reps = np.repeat(np.arange(self.n), sizes)
        k = np.arange(len(reps)) - np.repeat(np.cumsum(sizes) - sizes, sizes)
        w = np.repeat(c1[:, 1] - c0[:, 1] + 1, sizes)
        ix = np.repeat(c0[:, 0], sizes) + k // w
        iy = np.repeat(c0[:, 1], sizes) + k % w
        cell = ix * self.shape[1] + iy
        order = np.argsort(cell, kind="stable")
        self.discs = reps[order]
        counts = np.bincount(cell, minlength=self.shape[0] * self.shape[1])
        self.start = np.concatenate([[0], np.cumsum(counts)])

    def magnitude(self, a: np.ndarray, b: np.ndarray) -> float:
        """The largest |coordinate| of the segments' ends and of the grid's box (the scale of the rounding)."""
        return max(float(np.max(np.abs(a), initial=0.0)), float(np.max(np.abs(b), initial=0.0)),
                   float(np.max(np.abs(self.lo))), float(np.max(np.abs(self.hi))))

    def pairs(self, a: np.ndarray, d: np.ndarray, L: np.ndarray, idx: np.ndarray):
        """(segments, discs) of the candidate pairs among the segments idx (L > 0), sorted by disc.

        The caller makes sure that 1e-9·:meth:`magnitude` of these segments is below μ/2.
        """
        # clip each segment a + t d, t ∈ [0, 1], to the circles' extent (padded by a cell)
        t0 = np.zeros(len(idx))
        t1 = np.ones(len(idx))
        aa, dd = a[idx], d[idx]
        with np.errstate(divide="ignore", invalid="ignore"):
            for k in (0, 1):
                u = (self.clip_lo[k] - aa[:, k]) / dd[:, k]
                v = (self.clip_hi[k] - aa[:, k]) / dd[:, k]
                flat = dd[:, k] == 0
                inside = (aa[:, k] >= self.clip_lo[k]) & (aa[:, k] <= self.clip_hi[k])
                t0 = np.maximum(t0, np.where(flat, np.where(inside, 0.0, np.inf), np.minimum(u, v)))
                t1 = np.minimum(t1, np.where(flat, np.where(inside, 1.0, -np.inf), np.maximum(u, v)))
        hit = t0 <= t1
        idx, t0, t1 = idx[hit], t0[hit], t1[hit]
        m = (np.floor((t1 - t0) * L[idx] / self.step) + 2).astype(np.int64)      # samples per segment
        rows, cols = [], []
        lo = 0
        cum = np.cumsum(m)
        while lo < len(idx):
            hi = min(int(np.searchsorted(cum, (cum[lo - 1] if lo else 0) + 500_000)) + 1, len(idx))
            r, c = self._chunk(a, d, idx[lo:hi], t0[lo:hi], t1[lo:hi], m[lo:hi])
            rows.append(r)
            cols.append(c)
            lo = hi
        if not rows:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        rows, cols = np.concatenate(rows), np.concatenate(cols)
        order = np.argsort(cols, kind="stable")
        return rows[order], cols[order]

    def _chunk(self, a, d, idx, t0, t1, m):
        """Candidate (segments, discs) of the segments idx, clipped to [t0, t1] and sampled at m points each."""
        seg = np.repeat(np.arange(len(idx), dtype=np.int64), m)
        i = np.arange(len(seg)) - np.repeat(np.cumsum(m) - m, m)
        cell = np.zeros(len(seg), dtype=np.int64)
        for k, mult in ((0, self.shape[1]), (1, 1)):
            first = a[idx, k] + t0 * d[idx, k]
            step = (t1 - t0) * d[idx, k] / (m - 1)
            x = (first[seg] + i * step[seg] - self.lo[k]) * (1.0 / self.g)
            cell += np.clip(x, 0, self.shape[k] - 1).astype(np.int64) * mult
        first, count = self.start[cell], self.start[cell + 1] - self.start[cell]
        seg = np.repeat(seg, count)
        pos = np.repeat(first - (np.cumsum(count) - count), count) + np.arange(int(count.sum()))
        key = np.sort(self.discs[pos] * len(idx) + seg)             # by disc, then segment
        key = key[np.r_[True, key[1:] != key[:-1]]]
        return idx[key % len(idx)], key // len(idx)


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
