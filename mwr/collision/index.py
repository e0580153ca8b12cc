"""Obstacle bounds and the broad phase: which obstacles each trace must be checked against exactly.

Every obstacle gets a bounding circle (c, outer, inner) with

    |p − c| − outer ≤ sd(p, O) ≤ |p − c| − inner        for every p        (:func:`_bounding`),

and every trace a circle (m, R) that holds all its centre positions
(:func:`~mwr.collision.traces.bounding_circles`). For every point p of the trace
|p − c| ∈ [|m − c| − R, |m − c| + R], so the trace's distance to c, dist, obeys

    |m − c| − R ≤ dist ≤ |m − c| + R,

and the minimum of sd along the trace lies in [dist − outer, dist − inner]: an obstacle
with |m − c| − R − outer > T cannot bring the trace below T. :class:`_ObstacleIndex`
holds the obstacles' bounding circles, built once per tuple of obstacles and cached
(:func:`obstacle_index`); :meth:`_ObstacleIndex.pairs` returns, for a threshold T_t per
trace, every (trace, obstacle) pair with |m_t − c_i| − R_t − outer_i ≤ T_t + margin,
found with :class:`scipy.spatial.cKDTree` (a straight is first cut into pieces, see
there, so that the pairs grow with its length, not its length squared). The thresholds
(see :mod:`~mwr.collision.solve`): the decision distance r − tol when only ``free`` is
wanted; for the exact minimum a distance T that the obstacles found within it show to be
above the minimum (iterative deepening); for first contacts r. The margin, 1e-9 × (the
coordinates' scale), covers the rounding of every bound by orders of magnitude, so a
pair left out is left out by far.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.spatial import cKDTree

from ..geometry.base import ConvexShape
from .closed_form import _core, _Seg
from .support_distance import _Smooth
from .traces import _norm


def _bounding(shape: ConvexShape, core=None):
    """(center, outer, inner): |p − c| − outer ≤ sd(p) ≤ |p − c| − inner for every p."""
    kind, pg, rho = core if core is not None else _core(shape)
    if kind == "disc":
        return np.asarray(pg.center, dtype=float), pg.radius, pg.radius
    if kind == "poly":
        v = pg.v
        c = v.mean(axis=0)
        inner = 0.0 if isinstance(pg, _Seg) else float(max(0.0, np.min(pg.off - pg.nrm @ c)))
        return c, float(np.max(np.hypot(*(v - c).T))) + rho, inner + rho
    grid = np.linspace(-math.pi, math.pi, 257)[:-1]
    sp = np.asarray(shape.support_point(grid), dtype=float)
    c = sp.mean(axis=0)                                    # in O: a mean of points of O
    u = np.column_stack([np.cos(grid), np.sin(grid)])
    hc = np.asarray(shape.support(grid), dtype=float) - u @ c
    outer = float(hc.max() / math.cos(math.pi / len(grid)) * (1 + 1e-12) + 1e-12)
    e = np.roll(sp, -1, axis=0) - sp                       # the inscribed polygon of the support points
    ln = np.hypot(e[:, 0], e[:, 1])
    ok = ln > 0
    if np.any(ok):
        nrm = np.column_stack([e[ok, 1], -e[ok, 0]]) / ln[ok, None]
        inner = float(max(0.0, np.min(np.einsum("ij,ij->i", nrm, sp[ok] - c))))
    else:
        inner = 0.0
    return c, outer, inner * (1 - 1e-9)


_PREPARED: dict = {}
_PREPARED_MAX = 1 << 16
_INDEXES: dict = {}
_INDEXES_MAX = 64
_KIND_ORDER = {"disc": 0, "poly": 1, "smooth": 2}


def _remember(cache: dict, limit: int, key, value) -> None:
    """Insert into a dict used as a cache; when full, drop its oldest quarter (dicts keep insertion order)."""
    if len(cache) >= limit:
        for k in list(itertools.islice(cache, max(1, limit // 4))):
            del cache[k]
    cache[key] = value


def _prepared(shape: ConvexShape):
    """(core, bounding circle, evaluator) of an obstacle, kept between calls.

    They depend on the shape only (shapes are immutable). The cache holds the shape
    itself, so its id cannot be reused by another object while the entry lives; up to
    65 536 shapes are kept, the oldest quarter dropped when full.
    """
    hit = _PREPARED.get(id(shape))
    if hit is not None and hit[0] is shape:
        return hit[1]
    core = _core(shape)
    bound = _bounding(shape, core)
    out = (core, bound, _Smooth(shape, bound[0]) if core[0] == "smooth" else None)
    _remember(_PREPARED, _PREPARED_MAX, id(shape), (shape, out))
    return out


class _ObstacleIndex:
    """The prepared obstacles of one obstacle sequence, their bounding circles and a k-d tree of the centres.

    Attributes: ``prepared`` (per obstacle, :func:`_prepared`), ``cores``, ``centers``
    (n, 2), ``outer``, ``inner`` (n,), ``order`` (the processing order: discs, polygons,
    then the other shapes, each by index), ``max_outer``, ``scale`` (1 + the largest
    centre coordinate + ``max_outer``) and ``tree`` (over the centres, for
    :meth:`nearest`; None for no obstacles).
    """

    def __init__(self, obstacles):
        self.obstacles = tuple(obstacles)
        self.prepared = [_prepared(ob) for ob in self.obstacles]
        self.cores = [p[0] for p in self.prepared]
        n = len(self.obstacles)
        self.centers = np.array([p[1][0] for p in self.prepared], dtype=float).reshape(n, 2)
        self.outer = np.array([p[1][1] for p in self.prepared], dtype=float)
        self.inner = np.array([p[1][2] for p in self.prepared], dtype=float)
        self.order = sorted(range(n), key=lambda i: _KIND_ORDER[self.cores[i][0]])
        self.max_outer = float(self.outer.max(initial=0.0))
        self.scale = 1.0 + float(np.abs(self.centers).max(initial=0.0)) + self.max_outer
        self.tree = cKDTree(self.centers) if n else None

    def margin(self, m: np.ndarray, R: np.ndarray) -> np.ndarray:
        """Slack added to every threshold: 1e-9 × the scale of the coordinates involved."""
        return 1e-9 * (self.scale + np.abs(m).max(axis=1, initial=0.0) + R)

    def nearest(self, m: np.ndarray) -> np.ndarray:
        """The obstacle whose centre is nearest to each point."""
        return np.asarray(self.tree.query(m, k=1)[1], dtype=int).reshape(len(m))

    def pairs(self, m: np.ndarray, R: np.ndarray, threshold: np.ndarray, rows=None, lines=None):
        """(trace row, obstacle) pairs that can come below ``threshold``, as two index arrays (in no set order).

        Every pair with |m_t − c_i| − R_t − outer_i ≤ threshold_t + margin_t is returned
        (and for straights only those within that distance of the segment itself): the
        others keep every point of trace t farther than threshold_t + margin_t from O_i.
        ``rows`` (default all) names the traces of ``m``, ``R``, ``threshold`` in the
        result; ``lines`` = (mask, p0, d) marks the straights among them.

        A straight is cut into k pieces of length ≤ 4·(threshold + max outer), each with
        the circle on it as a diameter, and an obstacle is paired only with the piece
        that holds the clipped projection f = clip((c − p0)·d/|d|², 0, 1) of its centre,
        the segment's point nearest to c: each pair comes once, and the piece's distance
        to c is the segment's. (A ball around a long straight would hold obstacles in
        proportion to its length squared, the capsule around it in proportion to its
        length.) The traces and pieces are grouped by their reach threshold + R + margin
        rounded up to a power of 2^¼; each group's centres go in a k-d tree of their own,
        queried from every obstacle centre within that reach + the obstacle's outer
        radius (one call per group); then each pair is filtered by its own reach.
        """
        n_t = len(m)
        if rows is None:
            rows = np.arange(n_t)
        if n_t == 0 or self.tree is None:
            return np.empty(0, dtype=int), np.empty(0, dtype=int)
        slack = self.margin(m, R)
        owner = np.arange(n_t)
        piece = np.zeros(n_t, dtype=int)
        count = np.ones(n_t, dtype=int)
        if lines is not None and np.any(lines[0]):
            is_line, p0, d = lines
            width = 4.0 * np.maximum(threshold + self.max_outer, 1e-3 * self.scale)
            k = np.where(is_line, np.clip(np.ceil(2.0 * R / width), 1, 1 << 12), 1).astype(int)
            owner = np.repeat(np.arange(n_t), k)
            piece = np.arange(len(owner)) - np.repeat(np.cumsum(k) - k, k)
            count = k[owner]
            split = count > 1
            mid = m[owner]
            half = R[owner]
            o = owner[split]
            fm = (piece[split] + 0.5) / count[split]
            mid[split] = p0[o] + fm[:, None] * d[o]
            half[split] = R[o] / count[split]
            m_p, R_p = mid, half
        else:
            m_p, R_p = m, R
        reach = threshold[owner] + R_p + slack[owner]
        with np.errstate(divide="ignore"):           # levels 2^(j/4) apart: a query radius ≤ 1.19 × the reach
            level = np.clip(np.ceil(4.0 * np.log2(np.maximum(reach, 0.0))), -80, 4000) / 4.0
        out_t, out_o = [], []
        n_o = len(self.obstacles)
        for lv in np.unique(level):
            sub = np.nonzero(level == lv)[0]
            # a tree over this group's centres, queried from every obstacle centre (n calls in one)
            tree = cKDTree(m_p[sub], balanced_tree=False, compact_nodes=False)
            found = tree.query_ball_point(self.centers, float(2.0 ** lv) + self.outer * (1 + 1e-9) + 1e-9 * self.scale,
                                          return_sorted=False)
            sizes = np.fromiter(map(len, found), dtype=int, count=n_o)
            t = sub[np.fromiter(itertools.chain.from_iterable(found), dtype=int, count=int(sizes.sum()))]
            o = np.repeat(np.arange(n_o), sizes)
            keep = _norm(m_p[t] - self.centers[o]) - self.outer[o] <= reach[t]
            t, o = t[keep], o[keep]
            many = count[t] > 1
            if np.any(many):                     # the one piece of a straight that holds the centre's projection
                tl, ol = owner[t[many]], o[many]
                is_line, p0, d = lines
                w = self.centers[ol] - p0[tl]
                f = (w[:, 0] * d[tl, 0] + w[:, 1] * d[tl, 1]) / (d[tl, 0] ** 2 + d[tl, 1] ** 2)
                mine = np.clip(np.floor(f * count[t[many]]), 0, count[t[many]] - 1) == piece[t[many]]
                keep = np.ones(len(t), dtype=bool)
                keep[np.nonzero(many)[0][~mine]] = False
                t, o = t[keep], o[keep]
            out_t.append(owner[t])
            out_o.append(o)
        return rows[np.concatenate(out_t)], np.concatenate(out_o)


def obstacle_index(obstacles) -> _ObstacleIndex:
    """The cached :class:`_ObstacleIndex` of a sequence of shapes (built on the first call for that sequence).

    The key is the tuple of the shapes' ids; the entry holds the shapes, so no id in it
    can be reused while it lives. Up to 64 sequences are kept, least recently used
    dropped first.
    """
    key = tuple(map(id, obstacles))
    hit = _INDEXES.pop(key, None)              # popped and put back: the newest entry
    if hit is None:
        hit = _ObstacleIndex(obstacles)
    _remember(_INDEXES, _INDEXES_MAX, key, hit)
    return hit
