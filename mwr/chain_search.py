"""A resolution-complete search over contact chains (docs/theory.md, "The chain search").

The search graph has the start ``I``, the goal ``G`` and sampled contact
configurations: on every ∂P_j the arc lengths ``s_i`` (``Resolution.samples_per_b`` per
length b, evenly, plus any ``extra`` samples; with a finite bound, only on the boundaries
with a sample p inside the ellipse |p − p_I| + |p − p_G| < bound, since a configuration
outside it cannot be on a chain cheaper than the bound), each with the two tangent headings and
``Resolution.headings`` evenly spaced grid headings (plus any extra headings of that
sample). Its edges are

* **rotations** between any two headings of one sample, cost b·|Δθ| the shorter way
  round (a disc rotating in place never collides);
* **arcs** between tangent configurations of the same heading class at neighbouring
  samples, cost = the arc length (free by construction: ∂P_j is at distance r from O_j
  and, the grown obstacles being disjoint, farther from all others);
* **free pieces** between any two configurations whose RS(b)-optimal word (or one of
  equal cost) is free by the exact collision check, cost = the RS distance; with
  ``words`` > 1 the next-cheapest words are tried too (brute-force mode).

A* on ``g + d_RS(·, G)`` (consistent: every edge costs at least the RS distance between
its ends, and d_RS obeys the triangle inequality), lazily: an expanded node's free-piece
edges are priced by one vectorised RS call over the configurations that can still beat
``bound`` (``d_RS(I, v) + d_RS(v, G) < bound``, and ``g + d_RS(u, v) + d_RS(v, G) <
bound``) and collision-checked only when they reach the top of the queue, in batches.
The search stops when ``G`` is reached or the queue's minimum reaches ``bound``; then
(unless ``max_expansions`` cut it short, ``exhaustive`` False) no chain of sampled
configurations cheaper than ``bound`` exists.

What this proves: the answer is the optimum over the sampled graph. Nested resolutions
(samples and headings doubled, :meth:`Resolution.finer`) give nested graphs, so the sampled optimum decreases
as the resolution grows; it is an upper bound of the true optimum at every resolution,
and converges to it where the optimal chain's events can be approximated by samples. It
is not a proof of optimality at any finite resolution. This module shares no code with
the edge families (:mod:`mwr.graph`) or the planner's assembly: it uses only the RS
words, the collision module, the boundaries and :class:`~mwr.path.Path`.
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .boundary_motion import BoundarySegment
from .chain import Chain, ContactEvent, free_piece_candidates, segments_free
from .collision import batch_clearance
from .detour import DetourBound
from .errors import InvalidParameterError
from .path import Path, Segment
from .reeds_shepp import (CANDIDATES, candidate_amounts, candidate_costs, free_distance, free_paths,
                          shortest_free_path, to_local)

__all__ = ["MAX_SAMPLES", "Resolution", "SearchResult", "chain_search"]

_ROT, _ARC, _RS = 0, 1, 2


MAX_SAMPLES = 4096
"""Cap on the arc-length samples of one boundary in the chain search (:meth:`Resolution.samples`).

Each sample carries 2 + ``headings`` configurations (18 at the default resolution, about
74 000 per capped boundary); a boundary longer than MAX_SAMPLES·b/samples_per_b (2048 b
at the default 2 per b) gets MAX_SAMPLES samples at spacing L/MAX_SAMPLES.
"""


@dataclass(frozen=True)
class Resolution:
    """Sampling of the search: ``samples_per_b`` samples per length b of each ∂P_j, ``headings`` grid headings.

    A boundary of length L gets ``samples_per_b · ⌈L/b⌉`` samples evenly in arc length
    (spacing ≤ b/samples_per_b), each with the two tangent headings and ``headings``
    evenly spaced ones, but at most :data:`MAX_SAMPLES` (then the spacing is L/MAX_SAMPLES,
    :meth:`spacing`; the planner reports it). :meth:`finer` doubles both, which nests the
    sample sets (and so the search graphs) while the cap binds at neither resolution; where
    it binds at both the sets are equal (the finer search is no finer on that boundary).
    """

    samples_per_b: int = 2
    headings: int = 16

    def __post_init__(self):
        for name in ("samples_per_b", "headings"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < (1 if name == "samples_per_b" else 0):
                raise InvalidParameterError(f"resolution.{name}",
                                            f"must be an integer ≥ {1 if name == 'samples_per_b' else 0}, got {v!r}")

    def samples(self, length: float, b: float) -> int:
        """Samples on a boundary of length L: ``samples_per_b · ⌈L/b⌉`` (at least 4), at most :data:`MAX_SAMPLES`."""
        cells = length / b - 1e-12
        if not math.isfinite(cells) or int(self.samples_per_b) * cells > MAX_SAMPLES:
            return MAX_SAMPLES
        return min(MAX_SAMPLES, max(4, int(self.samples_per_b) * int(math.ceil(cells))))

    def spacing(self, length: float, b: float) -> float:
        """The arc-length spacing of :meth:`samples` on a boundary of length L (> b/samples_per_b where capped)."""
        return length / self.samples(length, b)

    def finer(self) -> "Resolution":
        """The nested resolution: twice the samples, twice the headings."""
        return Resolution(2 * self.samples_per_b, max(2 * self.headings, 2))


@dataclass(frozen=True)
class SearchResult:
    """What :func:`chain_search` found: the best sampled chain under the bound (or none) and its accounting."""

    cost: float                       # inf where no sampled chain is cheaper than the bound
    path: Path | None
    chain: Chain | None
    exhaustive: bool                  # the search ran to its end (no expansion cap hit)
    bound: float
    resolution: Resolution
    nodes: int                        # sampled configurations (+ I and G)
    tube: int                         # configurations with d(I, v) + d(v, G) below the bound
    expanded: int
    checked: int                      # free-piece edges collision-checked
    seconds: float
    timings: dict = field(default_factory=dict)
    alternatives: tuple = ()          # further sampled chains to G below ``explore`` (other last contacts)


@dataclass
class _Nodes:
    """Sampled configurations as arrays; index 0 is I, 1 is G."""

    q: np.ndarray             # (N, 3)
    obstacle: np.ndarray      # -1 for I and G
    sample: np.ndarray        # global sample index (-1 for I and G)
    tclass: np.ndarray        # +1 / -1 on a tangent heading, 0 otherwise
    s: np.ndarray             # arc length on ∂P_obstacle
    by_sample: list           # sample index -> node indices
    sample_next: np.ndarray   # sample index -> next sample (CCW) on the same boundary
    sample_prev: np.ndarray
    sample_gap: np.ndarray    # arc length from the sample to the next one


def _build_nodes(scene, q0, q1, res: Resolution, extra, bound: float = math.inf) -> _Nodes:
    """The sampled configurations; with a finite ``bound``, only on the boundaries with a sample inside
    the tube's straight-line prefilter |p − p_I| + |p − p_G| < bound (every configuration of the
    others is left out of the tube in :func:`chain_search` anyway)."""
    b = scene.robot.b
    p0, p1 = np.asarray(q0[:2], dtype=float), np.asarray(q1[:2], dtype=float)
    grid = 2 * math.pi * np.arange(res.headings) / res.headings if res.headings else np.zeros(0)
    rows_q, rows_o, rows_smp, rows_c, rows_s = [np.array([q0, q1], dtype=float)], [[-1, -1]], [[-1, -1]], [[0, 0]], [
        [0.0, 0.0]]
    by_sample, nxt, prv, gap = [], [], [], []
    extra_by_obstacle: dict = {}
    for j, s, heads in extra:
        extra_by_obstacle.setdefault(int(j), []).append((float(s), tuple(float(h) for h in heads)))
    n_nodes = 2
    for j in range(len(scene.obstacles)):
        g = scene.grown(j)
        n = res.samples(g.length, b)
        base = np.arange(n) * (g.length / n)
        heads_at: dict = {}
        for s, hs in extra_by_obstacle.get(j, []):
            s = s % g.length
            heads_at.setdefault(s, set()).update(hs)
        s_all = np.unique(np.concatenate([base, np.array(sorted(heads_at), dtype=float)]))
        pose = g.pose(s_all)
        if math.isfinite(bound) and not np.any(np.hypot(*(pose[:, :2] - p0).T) + np.hypot(*(pose[:, :2] - p1).T)
                                               < bound):
            continue
        first = len(by_sample)
        for i, s in enumerate(s_all):
            tau = float(pose[i, 2])
            heads = [tau, tau + math.pi] + [float(h) for h in grid]
            cls = [1, -1] + [0] * len(grid)
            for h in sorted(heads_at.get(float(s), ())):
                heads.append(h)
                cls.append(0)
            k = len(heads)
            rows_q.append(np.column_stack([np.full(k, pose[i, 0]), np.full(k, pose[i, 1]), heads]))
            rows_o.append([j] * k)
            rows_smp.append([len(by_sample)] * k)
            rows_c.append(cls)
            rows_s.append([float(s)] * k)
            by_sample.append(np.arange(n_nodes, n_nodes + k))
            n_nodes += k
        m = len(s_all)
        idx = np.arange(first, first + m)
        nxt.append(np.roll(idx, -1))
        prv.append(np.roll(idx, 1))
        gap.append(np.diff(np.append(s_all, s_all[0] + g.length)))
    cat = (lambda xs, dt: np.concatenate([np.asarray(x, dtype=dt) for x in xs]) if xs else np.zeros(0, dt))
    return _Nodes(np.concatenate(rows_q), cat(rows_o, int), cat(rows_smp, int), cat(rows_c, int), cat(rows_s, float),
                  by_sample, cat(nxt, int), cat(prv, int), cat(gap, float))


def chain_search(scene, start, goal, *, bound: float = math.inf, resolution: Resolution = Resolution(),
                 extra=(), words: int = 1, max_expansions: int | None = None, batch: int = 64,
                 explore: float | None = None, alternatives: int = 0) -> SearchResult:
    """The cheapest chain of sampled contact configurations from ``start`` to ``goal`` below ``bound`` (module docstring).

    Parameters
    ----------
    scene : mwr.Scene
    start, goal : (x, y, θ), free configurations.
    bound : float
        Only chains cheaper than this are searched for (default: no bound).
    resolution : Resolution
    extra : iterable of (obstacle, s, headings)
        Additional samples (e.g. the contacts of a known path) with extra headings.
    words : int
        1: free pieces are RS-optimal words (or equal-cost ones); k > 1: up to the k
        cheapest RS words are tried per pair (an upper-bound, brute-force mode).
    max_expansions : int, optional
        Stop after this many expansions (then ``exhaustive`` is False).
    batch : int
        Free-piece edges checked per collision call.
    explore, alternatives : float, int
        With ``alternatives`` k > 0 the search runs on up to ``explore`` (≥ ``bound``) and
        returns, besides the cheapest chain, up to k further chains that reach G through
        other last configurations, cheapest first (``SearchResult.alternatives``): starts
        for the polish where sampling leaves the optimal chain's neighbours above the
        bound. The certificate's claim is unchanged: no sampled chain below ``bound``
        unless ``cost`` is below it.
    """
    t0 = time.perf_counter()
    b = scene.robot.b
    q0 = tuple(float(v) for v in start)
    q1 = tuple(float(v) for v in goal)
    nodes = _build_nodes(scene, q0, q1, resolution, extra, bound)
    Q = nodes.q
    N = len(Q)
    t_nodes = time.perf_counter()
    # static tube: d(I, v) + d(v, G) < bound, straight-line prefilter first
    h = np.full(N, math.inf)
    from_i = np.full(N, math.inf)
    p = Q[:, :2]
    cand = np.arange(N)
    if math.isfinite(bound):
        lin = np.hypot(*(p - p[0]).T) + np.hypot(*(p - p[1]).T)
        cand = np.nonzero(lin < bound)[0]
    detour = _detour_bound(scene)
    if len(cand):
        d = free_distance(np.concatenate([Q[cand], np.broadcast_to(Q[0], (len(cand), 3))]),
                          np.concatenate([np.broadcast_to(Q[1], (len(cand), 3)), Q[cand]]), b)
        geo = detour.lengths(np.concatenate([p[cand], np.broadcast_to(p[0], (len(cand), 2))]),
                             np.concatenate([np.broadcast_to(p[1], (len(cand), 2)), p[cand]]))
        d = np.maximum(d, geo)
        h[cand], from_i[cand] = d[:len(cand)], d[len(cand):]
    h[1] = 0.0
    tube = (from_i + h < bound)
    tube[0] = tube[1] = True
    t_tube = time.perf_counter()

    g_best = np.full(N, math.inf)          # best g of an entry with a known free edge
    closed = np.zeros(N, dtype=bool)
    parent: dict = {}                      # v -> (u, kind, piece)
    checked: dict = {}                     # (u, v, word) -> Path or None
    heap: list = []
    tick = 0
    explore = bound if explore is None or not alternatives else max(float(explore), bound)
    ratio = explore / bound if math.isfinite(bound) and bound > 0 else 1.0
    U = explore
    goals: list = []                           # (g, u, kind, piece) of each entry into G taken from the queue
    expanded = n_checked = pruned = 0
    exhaustive = True
    word_cache: dict = {}
    goal_g, goal_parent = math.inf, None       # the best checked-free edge into G

    def push(f, g, v, u, kind, word=0):
        nonlocal tick
        heapq.heappush(heap, (f, tick, g, v, u, kind, word))
        tick += 1

    g_best[0] = 0.0
    push(h[0], 0.0, 0, -1, _ROT)
    live = tube.copy()
    t_check = 0.0
    while heap:
        f, _, g, v, u, kind, word = heapq.heappop(heap)
        if f >= U:
            break
        if closed[v]:
            continue
        if kind == _RS:
            key = (u, v, word)
            if key not in checked:
                todo = [(f, g, v, u, kind, word)]
                back = []
                seen = {v}
                while heap and len(todo) < batch:
                    e = heapq.heappop(heap)
                    if e[0] >= U:
                        back.append(e)
                        break
                    if closed[e[3]]:
                        continue
                    if e[5] == _RS and e[3] not in seen and (e[4], e[3], e[6]) not in checked:
                        todo.append((e[0], e[2], e[3], e[4], e[5], e[6]))
                        seen.add(e[3])
                    else:
                        back.append(e)
                for e in back:
                    heapq.heappush(heap, e)
                tc = time.perf_counter()
                for a, pick in zip(todo, _check_pieces(scene, Q, [(x[3], x[2], x[5]) for x in todo], words,
                                                       word_cache)):
                    checked[(a[3], a[2], a[5])] = pick
                n_checked += len(todo)
                t_check += time.perf_counter() - tc
                for a in todo[1:]:
                    push(a[0], a[1], a[2], a[3], a[4], a[5])
            piece = checked[key]
            if piece is None:
                if words > 1 and word + 1 < words:
                    c_next = _word_cost(Q[u], Q[v], b, word + 1, word_cache)
                    if c_next is not None:
                        g2 = g - _word_cost(Q[u], Q[v], b, word, word_cache) + c_next
                        if g2 + h[v] < U:
                            push(g2 + h[v], g2, v, u, _RS, word + 1)
                continue
        else:
            piece = None
        if v == 1:
            goals.append((g, u, kind, piece))
            if len(goals) > alternatives:
                break
            continue
        closed[v] = True
        g_best[v] = min(g_best[v], g)
        parent[v] = (u, kind, piece)
        live[v] = False
        expanded += 1
        if max_expansions is not None and expanded > max_expansions:
            exhaustive = False
            break
        # rotations and arcs (free)
        if v >= 2:
            smp = nodes.sample[v]
            for w in nodes.by_sample[smp]:
                if w != v and not closed[w] and tube[w]:
                    c = b * abs(math.remainder(Q[w, 2] - Q[v, 2], 2 * math.pi))
                    if g + c < g_best[w] and g + c + h[w] < U:
                        g_best[w] = g + c
                        push(g + c + h[w], g + c, w, v, _ROT)
            if nodes.tclass[v] != 0:
                for nb, ds in ((nodes.sample_next[smp], nodes.sample_gap[smp]),
                               (nodes.sample_prev[smp], -nodes.sample_gap[nodes.sample_prev[smp]])):
                    w = next(x for x in nodes.by_sample[nb] if nodes.tclass[x] == nodes.tclass[v])
                    c = abs(ds)
                    if not closed[w] and tube[w] and g + c < g_best[w] and g + c + h[w] < U:
                        g_best[w] = g + c
                        push(g + c + h[w], g + c, w, v, _ARC, ds)
        # free pieces to every live configuration that can still beat U
        tgt = np.nonzero(live & (from_i + h < U))[0]
        tgt = tgt[tgt != v]
        if v >= 2:
            tgt = tgt[nodes.sample[tgt] != nodes.sample[v]]
        if not len(tgt):
            continue
        lin = np.hypot(*(p[tgt] - p[v]).T)
        tgt = tgt[g + lin + h[tgt] < U]
        if not len(tgt):
            continue
        d = free_distance(np.broadcast_to(Q[v], (len(tgt), 3)), Q[tgt], b)
        gn = g + d
        keep = (gn + h[tgt] < U) & (gn < g_best[tgt])
        if np.any(keep):
            # a free piece costs at least the detour around every obstacle: a cheaper word must collide
            k = np.nonzero(keep)[0]
            cut = d[k] < detour.lengths(p[v], p[tgt[k]]) - 1e-9 * (1.0 + d[k])
            keep[k[cut]] = False
            pruned += int(cut.sum())
        at_goal = np.nonzero(keep & (tgt == 1))[0]
        if len(at_goal) and (v, 1, 0) not in checked:
            # the edge to G is checked at once: a free one is a path, and its cost bounds everything after
            tc = time.perf_counter()
            checked[(v, 1, 0)] = _check_pieces(scene, Q, [(v, 1, 0)], words, word_cache)[0]
            n_checked += 1
            t_check += time.perf_counter() - tc
            if checked[(v, 1, 0)] is not None and float(gn[at_goal[0]]) < goal_g:
                goal_g, goal_parent = float(gn[at_goal[0]]), v
                U = min(U, goal_g * ratio * (1 + 1e-15) + 1e-300)
        for w, gw in zip(tgt[keep].tolist(), gn[keep].tolist()):
            push(gw + h[w], gw, w, v, _RS, 0)
    if not goals and goal_parent is not None and exhaustive:
        # the queue reached the cost of the best path known: that path is optimal in the graph
        goals.append((goal_g, goal_parent, _RS, checked[(goal_parent, 1, 0)]))
    seconds = time.perf_counter() - t0
    timings = {"nodes": t_nodes - t0, "tube": t_tube - t_nodes, "collision": t_check, "pruned_by_detour": pruned,
               "search": seconds - (t_tube - t0) - t_check}
    found = []
    for _, u, kind, piece in goals:
        parent[1] = (u, kind, piece)
        found.append(_assemble(scene, nodes, parent, q0, q1))
    if not found or not found[0][0].cost < bound:
        return SearchResult(math.inf, None, None, exhaustive, bound, resolution, N, int(tube.sum()), expanded,
                            n_checked, seconds, timings, tuple(c for _, c in found))
    path, chain = found[0]
    return SearchResult(path.cost, path, chain, exhaustive, bound, resolution, N, int(tube.sum()), expanded, n_checked,
                        seconds, timings, tuple(c for _, c in found[1:]))


_DETOURS: dict = {}


def _detour_bound(scene) -> DetourBound:
    """The scene's :class:`~mwr.detour.DetourBound` (polygon vertices b/2 apart; cached per scene object)."""
    hit = _DETOURS.get(id(scene))
    if hit is None or hit[0] is not scene:
        if len(_DETOURS) > 32:
            _DETOURS.clear()
        hit = _DETOURS[id(scene)] = (scene, DetourBound(scene, spacing=0.5 * scene.robot.b))
    return hit[1]


_CODE = {"S": 0, "P": 1, "L": 2, "R": 3}
_PIVOT = np.array([0.0, 0.0, 1.0, -1.0])
_TURN = np.array([0.0, 1.0, 1.0, -1.0])
_WORD_CODE = np.array([[_CODE[c] for c in cand.kinds] + [0] * (5 - len(cand.kinds)) for cand in CANDIDATES])


class _RSRows:
    """The RS-optimal words of many pairs as arrays (kinds, amounts, segment starts), before any Path is built."""

    def __init__(self, qa: np.ndarray, qb: np.ndarray, b: float, index=None):
        self.b = b
        self.qa = qa
        if index is not None and np.all(np.asarray(index) >= 0):     # a given word per row
            self.best = np.asarray(index, dtype=int)
        else:
            costs = candidate_costs(qa, qb, b)
            self.best = np.argmin(np.where(np.isnan(costs), np.inf, costs), axis=1)
            if index is not None:               # a given word per row (−1: the shortest)
                self.best = np.where(np.asarray(index, dtype=int) >= 0, index, self.best)
        x, y, phi = (np.ascontiguousarray(v, dtype=float) for v in to_local(qa, qb, b))
        unit = candidate_amounts(self.best, x, y, phi)
        m = len(qa)
        self.code = _WORD_CODE[self.best]
        self.valid = np.isfinite(unit) & (unit != 0.0)
        self.amount = np.where(self.valid, np.where(self.code == 0, unit * b, unit), 0.0)
        self.start = np.empty((m, 6, 3))
        self.start[:, 0] = qa
        for c in range(5):
            self.start[:, c + 1] = _advance(self.start[:, c], self.code[:, c], self.amount[:, c], b)

    def surely_colliding(self, scene, per_segment: int = 4) -> np.ndarray:
        """True where a point of the word's trace (``per_segment`` per segment) is inside an obstacle: exact, one-sided."""
        return self.depth(scene, per_segment) > 1e-9

    def depth(self, scene, per_segment: int = 12) -> np.ndarray:
        """Largest depth (≥ 0) of the word's sampled trace (``per_segment`` points a segment) inside an obstacle."""
        f = (np.arange(per_segment) + 0.5) / per_segment
        q = self.start[:, :5, None, :]
        pts = _advance(np.broadcast_to(q, q.shape[:2] + (per_segment, 3)).reshape(-1, 3),
                       np.repeat(self.code.ravel(), per_segment), (self.amount[:, :, None] * f).ravel(), self.b)
        m = np.asarray(scene.clearance(pts[:, :2])).reshape(len(self.qa), 5, per_segment)
        m = np.where(self.valid[:, :, None], m, np.inf)
        return np.maximum(0.0, -np.min(m, axis=(1, 2)))

    def exact_depth(self, scene) -> np.ndarray:
        """Depth (≥ 0) by which each word enters an obstacle: −(its exact minimum clearance), 0 where free."""
        rows, cols = np.nonzero(self.valid)
        out = np.zeros(len(self.qa))
        if not len(rows) or not scene.obstacles:
            return out
        res = batch_clearance(self.start[rows, cols], ["SPLR"[c] for c in self.code[rows, cols].tolist()],
                              self.amount[rows, cols], self.b, scene.obstacles, scene.robot.r,
                              contact=False, exact_min=True)
        np.maximum.at(out, rows, np.maximum(0.0, -np.asarray(res.min_clearance, dtype=float)))
        return out

    def path(self, i: int) -> Path:
        segs = tuple(Segment("SPLR"[c], float(a)) for c, a, ok in zip(self.code[i], self.amount[i], self.valid[i]) if ok)
        return Path(tuple(float(v) for v in self.qa[i]), segs, self.b)


def _advance(q: np.ndarray, code: np.ndarray, amount: np.ndarray, b: float) -> np.ndarray:
    """Configurations after segments (kind codes S P L R = 0..3) from q: the closed form of Segment.end, vectorised."""
    x, y, th = q[..., 0], q[..., 1], q[..., 2]
    d = _TURN[code] * amount
    rho = _PIVOT[code] * b
    straight = code == 0
    s = 2.0 * np.sin(0.5 * d)
    mid = th + 0.5 * d
    out = np.empty(q.shape)
    out[..., 0] = np.where(straight, x + amount * np.cos(th), x + rho * s * np.cos(mid))
    out[..., 1] = np.where(straight, y + amount * np.sin(th), y + rho * s * np.sin(mid))
    out[..., 2] = th + d
    return out


def _distinct_ties(costs: np.ndarray, d: np.ndarray, qa, qb, b: float) -> np.ndarray:
    """Rows where another candidate word of the optimal cost gives a different path (not the same one with a zero segment)."""
    tied = costs <= d[:, None] * (1 + 1e-9) + 1e-9 * b
    out = np.zeros(len(d), dtype=bool)
    for i in np.nonzero(tied.sum(axis=1) > 1)[0]:
        idx = np.nonzero(tied[i])[0]
        x, y, phi = (np.full(len(idx), float(v)) for v in to_local(qa[i], qb[i], b))
        unit = candidate_amounts(idx, x, y, phi)
        sigs = set()
        for k, row in zip(idx, unit):
            sigs.add(tuple((c, round(float(a), 9)) for c, a in zip(CANDIDATES[k].kinds, row)
                           if math.isfinite(a) and abs(a) > 1e-12))
        out[i] = len(sigs) > 1
    return out


def _word_list(qa, qb, b, cache):
    key = (tuple(qa), tuple(qb))
    hit = cache.get(key)
    if hit is None:
        hit = cache[key] = free_paths(tuple(qa), tuple(qb), b, tol=1e-15)
    return hit


def _word_cost(qa, qb, b, word, cache):
    ws = _word_list(qa, qb, b, cache)
    return ws[word].cost if word < len(ws) else None


def _check_pieces(scene, Q, edges, words, cache) -> list[Path | None]:
    """The first free path of each free-piece edge (u, v, word), or None: batched exact checks.

    Word 0 is the RS-optimal word, built for all edges at once as arrays (:class:`_RSRows`,
    with its one-sided sampled collision test first); only where it collides are the
    equal-cost alternatives tried (:func:`~mwr.chain.free_piece_candidates`, with the
    loose paths unless ``words`` > 1). Word k > 0 is the k-th cheapest RS word.
    """
    b = scene.robot.b
    out: list = [None] * len(edges)
    first = [i for i, (_, _, w) in enumerate(edges) if w == 0]
    paths: dict = {}
    doomed: set = set()
    if first:
        rows = _RSRows(Q[[edges[i][0] for i in first]], Q[[edges[i][1] for i in first]], b)
        hit = rows.surely_colliding(scene)
        doomed = {i for i, h in zip(first, hit) if h}
        paths.update((i, rows.path(k)) for k, i in enumerate(first) if not hit[k])
    for i, (u, v, w) in enumerate(edges):
        if w > 0:
            ws = _word_list(Q[u], Q[v], b, cache)
            if w < len(ws):
                paths[i] = ws[w].path
    idx = list(paths)
    ok = segments_free([paths[i] for i in idx], scene)
    # a word with a trace point inside an obstacle: only a nearby pair can have a free loose alternative worth trying
    retry = [i for i in sorted(doomed) if np.hypot(*(Q[edges[i][0], :2] - Q[edges[i][1], :2])) < b]
    for i, f in zip(idx, ok):
        if f:
            out[i] = paths[i]
        elif edges[i][2] == 0:
            retry.append(i)
    if retry:
        # alternatives exist only where another word ties with the optimum or the loose cost b|Δθ| equals it
        qa, qb = Q[[edges[i][0] for i in retry]], Q[[edges[i][1] for i in retry]]
        costs = candidate_costs(qa, qb, b)
        d = np.nanmin(costs, axis=1)
        ties = _distinct_ties(costs, d, qa, qb, b)
        turn = b * np.abs(np.remainder(qb[:, 2] - qa[:, 2] + math.pi, 2 * math.pi) - math.pi)
        if words == 1:
            ties |= np.abs(turn - d) <= 1e-9 * (b + d)
        retry = [i for i, t in zip(retry, ties) if t]
    if retry:
        alts = []
        for i in retry:
            u, v, _ = edges[i]
            word = paths[i].word if i in paths else shortest_free_path(tuple(Q[u]), tuple(Q[v]), b).word
            alts.append([c for c in free_piece_candidates(tuple(Q[u]), tuple(Q[v]), b, exhaustive=words == 1)
                         if c.word != word])
        flat = [c for cs in alts for c in cs]
        ok = segments_free(flat, scene)
        k = 0
        for i, cs in zip(retry, alts):
            out[i] = next((c for c, f in zip(cs, ok[k:k + len(cs)]) if f), None)
            k += len(cs)
    return out


def _assemble(scene, nodes: _Nodes, parent: dict, q0, q1) -> tuple[Path, Chain]:
    """The search's own path (its checked pieces, rotations and arcs) and the chain of its events."""
    b = scene.robot.b
    seq = [1]
    while seq[-1] != 0:
        seq.append(parent[seq[-1]][0])
    seq.reverse()
    Q = nodes.q
    path = Path(q0, (), b)
    events: list[ContactEvent] = []
    cur = None                                # the event being built: ["rotation"|"arc", ...]

    def close():
        nonlocal cur
        if cur is not None:
            events.append(cur)
            cur = None

    for a, z in zip(seq, seq[1:]):
        _, kind, piece = parent[z]
        here = tuple(path.junctions[-1])
        if kind == _RS:
            if cur is None and a >= 2:                # a contact entered and left by free pieces
                events.append(_point_event(nodes, a, here))
            close()
            path = path.concatenate(piece, tol=1e-9)
        elif kind == _ROT:
            delta = math.remainder(Q[z, 2] - Q[a, 2], 2 * math.pi)
            path = Path(path.start, path.segments + (Segment("P", delta),), b)
            if cur is not None and cur.kind == "rotation":
                cur = ContactEvent("rotation", cur.obstacle, cur.s, theta_a=cur.theta_a, theta_b=cur.theta_b + delta)
            else:
                close()
                cur = ContactEvent("rotation", int(nodes.obstacle[a]), float(nodes.s[a]), theta_a=here[2],
                                   theta_b=here[2] + delta)
        else:
            ds = _arc_ds(nodes, a, z)
            j = int(nodes.obstacle[a])
            g = scene.grown(j)
            seg = BoundarySegment(g, float(nodes.s[a]), ds, int(nodes.tclass[a]), j)
            path = Path(path.start, path.segments + (seg,), b)
            if cur is not None and cur.kind == "arc":
                cur = ContactEvent("arc", j, cur.s, cur.ds + ds, cur.heading_class)
            else:
                close()
                cur = ContactEvent("arc", j, float(nodes.s[a]), ds, int(nodes.tclass[a]))
    close()
    return path.simplified(tol=0.0), Chain(q0, q1, tuple(events))


def _arc_ds(nodes: _Nodes, a: int, z: int) -> float:
    sa, sz = nodes.sample[a], nodes.sample[z]
    return float(nodes.sample_gap[sa]) if nodes.sample_next[sa] == sz else -float(nodes.sample_gap[sz])


def _point_event(nodes: _Nodes, a: int, here) -> ContactEvent:
    j, s, c = int(nodes.obstacle[a]), float(nodes.s[a]), int(nodes.tclass[a])
    if c != 0:
        return ContactEvent("touch", j, s, 0.0, c)
    return ContactEvent("rotation", j, s, theta_a=here[2], theta_b=here[2])
