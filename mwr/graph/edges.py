"""Candidate edges of the nonholonomic visibility graph (the paper's §V, completed), before collision checks.

Vertices are ``"I"``, ``"G"`` and boundary configurations ``Vertex(obstacle, s, c)``: the
point of ∂P_obstacle at arc length s with heading τ(s) (c = +1) or τ(s) + π (c = −1).
Every candidate carries a :class:`mwr.Path` from its first vertex to its second; the
planner keeps those that the exact collision check passes.

Implemented families: E1 bitangents (exact, via :func:`common_tangents`), E2 bitangent
with reversal (an arch slid along the tangent: the placements tried are the two ends,
the middle and the quarter points, on both sides — a finite candidate set, so a free
placement between them can be missed), E4 boundary edges, E5 start/goal edges of the
form ``C S`` (a swing about either wheel, then a straight on a common tangent of the
swing circle and ∂P_j; swings of both senses) here and every other arrival shape in
:mod:`mwr.graph.jumps` (first variation over all 44 RS candidates), E6 every RS word
start→goal, E7 loose members with leads 0, |Δθ|/2. E3, the equal-angle swing edges
between two boundaries, is in :mod:`mwr.graph.equal_angle`.

For a whole scene, :func:`all_pair_edges` solves the common tangents of all pairs together
and computes each boundary's vertices in one array call; an E2 edge is a
:class:`ReversalGroup` whose placements are collision-checked from closed-form rows
(:func:`reversal_rows`, bitwise the placements' Path junctions) and turned into a Path only
for the first free one (:func:`first_free`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..boundary_motion import BoundarySegment
from ..geometry.boundary import GrownBoundary
from ..geometry.disc import Disc
from ..loose import loose_paths
from ..path import Path, Segment, wrap_angle
from ..reeds_shepp import free_paths
from .tangents import common_tangents, common_tangents_many

__all__ = ["Vertex", "Candidate", "ReversalGroup", "vertex_at", "vertices_at", "boundary_edge", "bitangent_edges",
           "reversal_edges", "reversal_groups", "reversal_rows", "candidate_rows", "scene_free", "first_free", "pair_edges", "all_pair_edges",
           "pair_edges_many", "boundary_pairs",
           "boundary_edges", "terminal_edges", "terminal_edges_many", "terminal_pool", "terminal_pools", "direct_edges",
           "CandidatePool"]


@dataclass(frozen=True, order=True)
class Vertex:
    """A boundary configuration: obstacle index, arc length s on ∂P, heading class c (±1)."""

    obstacle: int
    s: float
    c: int
    _hash: int = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "_hash", hash((self.obstacle, self.s, self.c)))

    def __hash__(self) -> int:          # kept: graph and set operations hash vertices tens of thousands of times
        return self._hash


@dataclass(frozen=True)
class Candidate:
    """An edge u → v with the path that realises it (start at u, end at v) and its family."""

    u: object
    v: object
    path: Path
    family: str

    @property
    def cost(self) -> float:
        return self.path.cost


@dataclass(frozen=True)
class CandidatePool:
    """Candidate edges known by arrays, their :class:`Candidate` objects built only on demand.

    ``start`` and ``end`` are the (n, 3) configurations at the edges' first and second
    vertex, ``cost`` the (n,) path costs and ``family`` the (n,) family names;
    ``build(rows)`` returns the candidates of those rows, in that order. The planner
    bounds every candidate from these arrays and builds only those it checks.
    """

    start: np.ndarray
    end: np.ndarray
    cost: np.ndarray
    family: np.ndarray
    build: Callable[[np.ndarray], list]

    def __len__(self) -> int:
        return len(self.cost)

    @staticmethod
    def of(candidates: list) -> "CandidatePool":
        """A pool over built candidates."""
        cands = list(candidates)
        return CandidatePool(np.array([c.path.start for c in cands], dtype=float).reshape(-1, 3),
                             np.array([c.path.end for c in cands], dtype=float).reshape(-1, 3),
                             np.array([c.cost for c in cands], dtype=float),
                             np.array([c.family for c in cands], dtype=object),
                             lambda rows: [cands[int(i)] for i in rows])

    @staticmethod
    def joined(pools: list) -> "CandidatePool":
        """One pool over several (rows numbered in order)."""
        pools = [p for p in pools if len(p)]
        if not pools:
            return CandidatePool.of([])
        offsets = np.cumsum([0] + [len(p) for p in pools])

        def build(rows):
            rows = np.asarray(rows, dtype=int)
            k = np.searchsorted(offsets, rows, side="right") - 1
            out = [None] * len(rows)
            for m in np.unique(k):
                at = np.nonzero(k == m)[0]
                for i, c in zip(at, pools[m].build(rows[at] - offsets[m])):
                    out[i] = c
            return out
        return CandidatePool(np.concatenate([p.start for p in pools]), np.concatenate([p.end for p in pools]),
                             np.concatenate([p.cost for p in pools]), np.concatenate([p.family for p in pools]), build)


def _wrap(t: float) -> float:
    """:func:`mwr.path.wrap_angle` for one float (the same operations, without numpy)."""
    return math.pi - (math.pi - t) % (2.0 * math.pi)


def vertex_at(boundary: GrownBoundary, obstacle: int, point, heading: float) -> tuple[Vertex, tuple]:
    """The vertex at the ∂P point nearest ``point`` whose tangent class matches ``heading``.

    Returns the vertex and its exact configuration (boundary point, heading kept continuous
    with ``heading``).
    """
    return vertices_at(boundary, obstacle, [point], [heading])[0]


def vertices_at(boundary: GrownBoundary, obstacle: int, points, headings) -> list[tuple[Vertex, tuple]]:
    """:func:`vertex_at` for m points and headings at once (one inverse-normal and one pose call)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    headings = np.asarray(headings, dtype=float).ravel()
    if not len(points):
        return []
    s = _s_of_tangent_points(boundary, points, headings)
    pose = boundary.pose(s)
    out = []
    for si, (x, y, tau), h in zip(s.tolist(), pose.tolist(), headings.tolist()):
        c = 1 if math.cos(h - tau) > 0 else -1
        th = tau + (0.0 if c == 1 else math.pi)
        out.append((Vertex(obstacle, round(si, 12), c), (x, y, h + _wrap(th - h))))
    return out


def _s_of_tangent_points(boundary: GrownBoundary, points: np.ndarray, headings: np.ndarray) -> np.ndarray:
    """Arc lengths of ``points`` ∈ ∂P where the tangent directions are ``headings`` (mod π).

    The outward normal there is heading ∓ π/2, so ∂P's inverse normal map gives s
    directly (closed form on arcs, Newton on smooth pieces): of the two candidates the one
    whose point is nearer, if within 1e-9·(1 + |p|∞); on a flat the normal does not fix the
    point, and the nearest-point map is used.
    """
    cands = boundary.s_at_normal(np.column_stack([headings - 0.5 * math.pi, headings + 0.5 * math.pi]))
    d = boundary.point(cands) - points[:, None, :]
    err = np.hypot(d[..., 0], d[..., 1])
    i = np.argmin(err, axis=1)
    rows = np.arange(len(points))
    s = cands[rows, i]
    far = ~(err[rows, i] <= 1e-9 * (1.0 + np.max(np.abs(points), axis=1)))
    if np.any(far):
        s[far] = boundary.nearest(points[far])[0]
    return s


def _junctions(q, segments, b: float) -> list[tuple]:
    """Configurations at the segment boundaries from q, exactly as :class:`mwr.Path` computes them."""
    out = [q]
    for seg in segments:
        q = seg.end(q, b)
        out.append(q)
    return out


def _requests(tangents) -> tuple:
    """The (point, heading) vertex requests of a pair's tangents (see :func:`_pair_vertices`)."""
    th = [t.heading for t in tangents]
    back = [math.atan2(t.p_a[1] - t.p_b[1], t.p_a[0] - t.p_b[0]) for t in tangents]
    pa = [t.p_a for t in tangents for _ in range(3)]
    pb = [t.p_b for t in tangents for _ in range(3)]
    ha = [h for x, z in zip(th, back) for h in (x, x + math.pi, z + math.pi)]
    hb = [h for x, z in zip(th, back) for h in (x, x + math.pi, z)]
    return pa, ha, pb, hb, th, back


def _assemble(va: list, vb: list, th: list, back: list) -> list[tuple]:
    return [(tuple(va[3 * i:3 * i + 3]), tuple(vb[3 * i:3 * i + 3]), th[i], back[i]) for i in range(len(th))]


def _pair_vertices(j: int, bj: GrownBoundary, k: int, bk: GrownBoundary, tangents) -> list[tuple]:
    """Per common tangent (p_a ∈ ∂P_j, p_b ∈ ∂P_k, θ = direction p_a → p_b, θ' = direction p_b → p_a):
    the vertices of p_a with headings θ, θ + π, θ' + π and of p_b with θ, θ + π, θ'."""
    if not tangents:
        return []
    pa, ha, pb, hb, th, back = _requests(tangents)
    return _assemble(vertices_at(bj, j, pa, ha), vertices_at(bk, k, pb, hb), th, back)


def all_pair_edges(boundaries, b: float) -> tuple[list[Candidate], list[ReversalGroup]]:
    """E1 candidates and E2 groups of every pair j < k of ``boundaries`` (pair order, as :func:`pair_edges`)."""
    n = len(boundaries)
    return pair_edges_many(dict(enumerate(boundaries)), [(j, k) for j in range(n) for k in range(j + 1, n)], b)


def pair_edges_many(boundaries, pairs, b: float) -> tuple[list[Candidate], list[ReversalGroup]]:
    """E1 candidates and E2 groups of the given obstacle pairs (j, k), in pair order.

    ``boundaries`` maps an obstacle index to its ∂P. The common tangents of all pairs are
    solved together (:func:`common_tangents_many`) and the vertices of each boundary
    computed in one :func:`vertices_at` call; every row is computed on its own, so a pair
    gets the same edges whatever other pairs share the call.
    """
    pairs = [(int(j), int(k)) for j, k in pairs]
    tangents = common_tangents_many([(boundaries[j].shape, boundaries[j].r, boundaries[k].shape, boundaries[k].r)
                                     for j, k in pairs])
    points: dict = {}
    headings: dict = {}
    spans = []
    for (j, k), ts in zip(pairs, tangents):
        pa, ha, pb, hb, th, back = _requests(ts)
        pj, hj = points.setdefault(j, []), headings.setdefault(j, [])
        pk, hk = points.setdefault(k, []), headings.setdefault(k, [])
        spans.append((len(pj), len(pk), th, back))
        pj += pa
        hj += ha
        pk += pb
        hk += hb
    verts = {i: vertices_at(boundaries[i], i, points[i], headings[i]) for i in points}
    e1, e2 = [], []
    for (j, k), ts, (oj, ok, th, back) in zip(pairs, tangents, spans):
        m = 3 * len(ts)
        pv = _assemble(verts[j][oj:oj + m], verts[k][ok:ok + m], th, back)
        e1 += _bitangents(j, k, b, ts, pv)
        e2 += reversal_groups(j, boundaries[j], k, boundaries[k], b, tangents=ts, _verts=pv)
    return e1, e2


def _tangents(bj: GrownBoundary, bk: GrownBoundary, tangents):
    return common_tangents(bj.shape, bj.r, bk.shape, bk.r) if tangents is None else tangents


def bitangent_edges(j: int, bj: GrownBoundary, k: int, bk: GrownBoundary, b: float, *,
                    tangents=None) -> list[Candidate]:
    """E1: for each common tangent, S+ along it in one heading and S- in the opposite heading.

    ``tangents``: the pair's :func:`common_tangents`, if already computed.
    """
    tangents = _tangents(bj, bk, tangents)
    return _bitangents(j, k, b, tangents, _pair_vertices(j, bj, k, bk, tangents))


def _bitangents(j, k, b, tangents, verts) -> list[Candidate]:
    out = []
    for t, (va, vb, _, _) in zip(tangents, verts):
        for i, gear in ((0, 1.0), (1, -1.0)):
            path = Path(va[i][1], (Segment("S", gear * t.length),), b)
            out.append(Candidate(va[i][0], vb[i][0], path, "E1"))
    return out


def _arch(side: int) -> tuple[Segment, Segment]:
    q = 0.5 * math.pi
    return (Segment("L", q), Segment("R", -q)) if side > 0 else (Segment("R", q), Segment("L", -q))


_SIDES = (1, -1)
_ARCHES = {side: _arch(side) for side in _SIDES}


@dataclass(frozen=True)
class ReversalGroup:
    """One E2 edge u → v and its placements in the order to try: arch side +1 then −1, each
    with d1 = f · free for f in ``fractions`` (free = |p_v − p_u| − 2b).

    Placement i is S_{d1} · arch · S_{−(free − d1)} with the zero-length straights dropped
    (what ``Path.simplified(tol=0)`` leaves); all placements cost |p_v − p_u| + (π − 2)b.
    Paths are built only on request (:meth:`candidate`).
    """

    u: Vertex
    v: Vertex
    start: tuple
    free: float
    b: float
    fractions: tuple

    @property
    def count(self) -> int:
        return len(_SIDES) * len(self.fractions)

    def segments(self, i: int) -> tuple[Segment, ...]:
        side, f = _SIDES[i // len(self.fractions)], self.fractions[i % len(self.fractions)]
        d1 = f * self.free
        segs = (Segment("S", d1),) + _ARCHES[side] + (Segment("S", -(self.free - d1)),)
        return tuple(s for s in segs if abs(s.amount) > 0.0)

    def junctions(self, i: int) -> list[tuple]:
        """Configurations at the boundaries of placement i's segments (as its Path has them)."""
        return _junctions(self.start, self.segments(i), self.b)

    def candidate(self, i: int) -> Candidate:
        return Candidate(self.u, self.v, Path(self.start, self.segments(i), self.b), "E2")


def reversal_groups(j: int, bj: GrownBoundary, k: int, bk: GrownBoundary, b: float, *, tangents=None,
                    fractions=(0.0, 1.0, 0.5, 0.25, 0.75), _verts=None) -> list[ReversalGroup]:
    """E2: (p_j, θ) → (p_k, θ + π) by S_{d1} · arch · S_{d3}, d1 + d3 = |p_k − p_j| − 2b (the paper's §V; no straight between the swings).

    One group per tangent orientation with |p_k − p_j| ≥ 2b; the placements are both
    arch sides times ``fractions`` (d1 = f · (|p_k − p_j| − 2b)); the planner keeps the
    first free one.
    """
    tangents = _tangents(bj, bk, tangents)
    verts = _pair_vertices(j, bj, k, bk, tangents) if _verts is None else _verts
    groups = []
    for t, (vj, vk, th, back) in zip(tangents, verts):
        for pa, pb, (va, qa), (vb, _) in ((t.p_a, t.p_b, vj[0], vk[1]), (t.p_b, t.p_a, vk[2], vj[2])):
            d = np.subtract(pb, pa)
            length = float(np.hypot(*d))
            if length < 2 * b:
                continue
            groups.append(ReversalGroup(va, vb, qa, length - 2 * b, float(b), tuple(fractions)))
    return groups


def reversal_rows(groups, gi, pi) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Collision rows of placements ``pi[m]`` of ``groups[gi[m]]``: (starts (N, 3), kinds, amounts, owners).

    ``owners[:, 0]`` is the placement m a row belongs to, ``owners[:, 1]`` a second one or −1:
    the first straight S_{d1} is the same row for both arch sides, so it is listed once.

    The starts are bitwise those of the placements' Paths: a straight along heading θ0
    ends at x0 + d·cos θ0, and each arch swing adds an offset that depends on the
    heading only (the same for every placement of a group and side), so the sums are
    formed in the same order as :meth:`mwr.Segment.end` forms them.
    """
    gi, pi = np.asarray(gi, dtype=int), np.asarray(pi, dtype=int)
    if not len(gi):
        return np.zeros((0, 3)), np.zeros(0, dtype="U1"), np.zeros(0), np.zeros((0, 2), dtype=int)
    nf = len(groups[0].fractions)
    if any(len(g.fractions) != nf for g in groups):
        raise ValueError("reversal_rows: all groups must have the same number of fractions")
    consts = []
    for g in groups:
        x, y, th = g.start
        row = [x, y, th, math.cos(th), math.sin(th), g.free, *g.fractions]
        for side in _SIDES:                        # offsets and headings of the two swings (from the origin)
            s1, s2 = _ARCHES[side]
            x1, y1, th1 = s1.end((0.0, 0.0, th), g.b)
            x2, y2, th2 = s2.end((0.0, 0.0, th1), g.b)
            row += [x1, y1, th1, x2, y2, th2]
        consts.append(row)
    c = np.array(consts, dtype=float).reshape(len(groups), -1)[gi]
    side = pi // max(nf, 1)                           # 0: arch side +1, 1: side −1
    base = 6 + nf
    arch = np.where((side == 0)[:, None], c[:, base:base + 6], c[:, base + 6:base + 12])
    x0, y0, th0, cos0, sin0, free = c[:, :6].T
    d1 = c[np.arange(len(gi)), 6 + pi % max(nf, 1)] * free
    d3 = -(free - d1)
    moved = d1 != 0.0
    x1 = np.where(moved, x0 + d1 * cos0, x0)
    y1 = np.where(moved, y0 + d1 * sin0, y0)
    x2, y2 = x1 + arch[:, 0], y1 + arch[:, 1]
    x3, y3 = x2 + arch[:, 3], y2 + arch[:, 4]
    q = 0.5 * math.pi
    first = np.where(side == 0, "L", "R")
    second = np.where(side == 0, "R", "L")
    owner = np.arange(len(gi))
    # the first straight does not depend on the arch side: one row for both sides' placements
    twin = np.full(len(gi), -1)
    other = {(g, i): m for m, (g, i, sd) in enumerate(zip(gi.tolist(), pi.tolist(), side.tolist())) if sd == 1}
    for m in np.flatnonzero(side == 0):
        twin[m] = other.get((int(gi[m]), int(pi[m]) + nf), -1)
    shared = np.zeros(len(gi), dtype=bool)
    shared[twin[twin >= 0]] = True
    blocks = [(moved & ~shared, np.column_stack([x0, y0, th0]), np.full(len(gi), "S"), d1),
              (np.ones(len(gi), bool), np.column_stack([x1, y1, th0]), first, np.full(len(gi), q)),
              (np.ones(len(gi), bool), np.column_stack([x2, y2, arch[:, 2]]), second, np.full(len(gi), -q)),
              (d3 != 0.0, np.column_stack([x3, y3, arch[:, 5]]), np.full(len(gi), "S"), d3)]
    starts = np.concatenate([s[m] for m, s, _, _ in blocks])
    kinds = np.concatenate([k[m] for m, _, k, _ in blocks]).astype("U1")
    amounts = np.concatenate([a[m] for m, _, _, a in blocks])
    owners = np.concatenate([owner[m] for m, _, _, _ in blocks])
    twins = np.concatenate([twin[blocks[0][0]]] + [np.full(int(np.sum(m)), -1) for m, _, _, _ in blocks[1:]])
    return starts, kinds, amounts, np.column_stack([owners, twins])


def candidate_rows(candidates) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Collision rows (start, kind, amount) of the candidates' primitive segments, and their owner index."""
    starts, kinds, amounts, owner = [], [], [], []
    for i, c in enumerate(candidates):
        q = c.path.junctions
        for k, seg in enumerate(c.path.segments):
            if isinstance(seg, Segment):
                starts.append(q[k])
                kinds.append(seg.kind)
                amounts.append(seg.amount)
                owner.append(i)
    return (np.array(starts, dtype=float).reshape(-1, 3), np.array(kinds, dtype="U1"),
            np.array(amounts, dtype=float), np.array(owner, dtype=int))


def scene_free(e1, e3, groups, check, locate=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Free masks of the E1 and E3 candidates and the first free placement of each E2 group (−1: none).

    ``check(starts, kinds, amounts)`` returns the free mask of collision rows; all rows go
    into one call (a batched check has a fixed cost per call). A candidate is free when all
    its primitive segments are; a group's placements are tried in order.

    ``locate(starts, kinds, amounts)``, if given, returns for straight rows the exact
    clearance at one point of each and that point's fraction along it; each group's whole
    line p_a → p_b (length |p_b − p_a| = free + 2b) is located first. A placement's
    straights cover [0, d1] and [d1 + 2b, |p_b − p_a|] of that line (the arch advances 2b
    along it, see :func:`reversal_rows`), so where the line's point x* is in collision
    (clearance below −2·10⁻⁹, beyond any rounding of the rows) and lies outside the arch
    window (d1, d1 + 2b), the placement collides at x* and is not checked; the others are,
    as without ``locate``.
    """
    s1, k1, a1, o1 = candidate_rows(e1)
    s3, k3, a3, o3 = candidate_rows(e3)
    counts = [g.count for g in groups]
    gi = np.repeat(np.arange(len(groups)), counts).astype(int)
    pi = np.concatenate([np.arange(c) for c in counts]).astype(int) if groups else np.zeros(0, dtype=int)
    skip = np.zeros(len(gi), dtype=bool)
    if locate is not None and groups:
        length = np.array([g.free + 2.0 * g.b for g in groups])
        line = np.array([g.start for g in groups], dtype=float).reshape(-1, 3)
        low, frac = locate(line, np.full(len(groups), "S"), length)
        x_star = (np.asarray(frac, dtype=float) * length)[gi]
        deep = (np.asarray(low, dtype=float) < -2e-9)[gi]
        fr = np.array([g.fractions for g in groups], dtype=float).reshape(len(groups), -1)
        d1 = fr[gi, pi % fr.shape[1]] * np.array([g.free for g in groups])[gi]
        two_b = 2.0 * np.array([g.b for g in groups])[gi]
        margin = 1e-9 * (1.0 + length[gi])
        skip = deep & ((x_star < d1 - margin) | (x_star > d1 + two_b + margin))
    s2, k2, a2, o2 = reversal_rows(groups, gi[~skip], pi[~skip])
    keep_at = np.flatnonzero(~skip)
    if len(o2):                                         # owners back to placement numbers of gi/pi
        o2 = np.where(o2 >= 0, keep_at[np.maximum(o2, 0)], -1)
    n1, n3 = len(s1), len(s3)
    free1, free3, free2 = (np.ones(m, dtype=bool) for m in (len(e1), len(e3), len(gi)))
    free2[skip] = False
    if n1 + n3 + len(s2):
        ok = np.asarray(check(np.concatenate([s1, s3, s2]), np.concatenate([k1, k3, k2]),
                              np.concatenate([a1, a3, a2])), dtype=bool)
        free1[o1[~ok[:n1]]] = False
        free3[o3[~ok[n1:n1 + n3]]] = False
        bad = o2[~ok[n1 + n3:]].ravel()
        free2[bad[bad >= 0]] = False
    chosen = np.full(len(groups), -1)
    first = np.concatenate([[0], np.cumsum(counts)]).astype(int)
    for n, (a, z) in enumerate(zip(first[:-1], first[1:])):
        hit = np.flatnonzero(free2[a:z])
        if len(hit):
            chosen[n] = hit[0]
    return free1, free3, chosen


def first_free(groups, check) -> np.ndarray:
    """Index of the first free placement of each group (−1: none), every placement in one ``check`` call.

    (Checking the first placements first and the rest only for the groups they leave
    undecided saves rows but not time: about half of the groups have no free placement at
    all, and each call has a fixed cost.)
    """
    return scene_free([], [], groups, check)[2]


def reversal_edges(j: int, bj: GrownBoundary, k: int, bk: GrownBoundary, b: float,
                   fractions=(0.0, 1.0, 0.5, 0.25, 0.75), *, tangents=None) -> list[list[Candidate]]:
    """E2 as lists of candidates: per tangent orientation, the placements of :func:`reversal_groups`
    (all of equal cost |p_k − p_j| + (π − 2)b) in the order to try."""
    return [[g.candidate(i) for i in range(g.count)]
            for g in reversal_groups(j, bj, k, bk, b, tangents=tangents, fractions=fractions)]


def pair_edges(j: int, bj: GrownBoundary, k: int, bk: GrownBoundary, b: float, *,
               tangents=None) -> tuple[list[Candidate], list[ReversalGroup]]:
    """E1 candidates and E2 groups of one obstacle pair, from one set of common tangents and vertices."""
    tangents = _tangents(bj, bk, tangents)
    verts = _pair_vertices(j, bj, k, bk, tangents)
    return _bitangents(j, k, b, tangents, verts), reversal_groups(j, bj, k, bk, b, tangents=tangents, _verts=verts)


def boundary_edges(j: int, bj: GrownBoundary, vertices, b: float) -> list[Candidate]:
    """E4: each vertex of ∂P_j to the next one counter-clockwise in its heading class.

    Forward CCW for c = +1, backward CCW for c = −1; the clockwise route between two
    vertices is the reversal of a chain of these (the graph is undirected).
    """
    return [boundary_edge(j, bj, a, z, b) for a, z in boundary_pairs(j, vertices)]


def boundary_pairs(j: int, vertices) -> list[tuple[Vertex, Vertex]]:
    """The (vertex, next vertex counter-clockwise) pairs of ∂P_j's vertices, per heading class (+1, then −1)."""
    out = []
    for c in (1, -1):
        vs = sorted({v for v in vertices if v.obstacle == j and v.c == c}, key=lambda v: v.s)
        if len(vs) >= 2:
            out += list(zip(vs, vs[1:] + vs[:1]))
    return out


def boundary_edge(j: int, bj: GrownBoundary, a: Vertex, z: Vertex, b: float) -> Candidate:
    """E4 from vertex a counter-clockwise along ∂P_j to vertex z (same heading class)."""
    pose = bj.pose(a.s)
    th = float(pose[2]) + (0.0 if a.c == 1 else math.pi)
    seg = BoundarySegment(bj, a.s, (z.s - a.s) % bj.length, a.c, obstacle=j)
    return Candidate(a, z, Path((float(pose[0]), float(pose[1]), th), (seg,), b), "E4")


def terminal_edges(name: str, q, j: int, bj: GrownBoundary, b: float) -> list[Candidate]:
    """E5 of the form ``C S`` from configuration q (the start, or the goal read backwards).

    For each wheel, the swing circle (radius b about the wheel) and ∂P_j have up to four
    common tangents; a swing along the circle to the tangent point, either sense, then the
    straight along the tangent, arrives tangent to ∂P_j.
    """
    return terminal_edges_many(name, q, [(j, bj)], b)[0]


def terminal_edges_many(name: str, q, obstacles, b: float) -> list[list[Candidate]]:
    """:func:`terminal_edges` for several (j, ∂P_j) at once: the tangents of both swing circles
    and every boundary solved together, the vertices of each boundary in one call."""
    pool = terminal_pool(name, q, obstacles, b)
    owner = pool.owner
    built = iter(pool.build(np.arange(len(pool))))
    return [[next(built) for _ in range(int(np.sum(owner == m)))] for m in range(len(obstacles))]


@dataclass(frozen=True)
class _TerminalPool(CandidatePool):
    owner: np.ndarray = None          # (n,) position in ``obstacles`` of each row's boundary


def terminal_pool(name: str, q, obstacles, b: float) -> CandidatePool:
    """:func:`terminal_edges_many` as a :class:`CandidatePool`: costs and end configurations in closed form.

    Row order is that of :func:`terminal_edges_many` (obstacle, wheel, tangent, sense).
    A row's path is ``C S`` from q: the swing to the tangent point (amount δ or δ − 2π),
    then the straight of the tangent's length, ending at the boundary point with
    heading θ0 + δ; its vertex is found when the row is built.
    """
    return terminal_pools([(name, q)], obstacles, b)[0]


def _wheels(q, b: float) -> list:
    """(kind, side, pivot, swing circle) of the swings about the left and the right wheel from q."""
    x, y, th0 = (float(v) for v in q)
    n = np.array([-math.sin(th0), math.cos(th0)])
    out = []
    for kind, pivot_side in (("L", 1.0), ("R", -1.0)):
        w = np.array([x, y]) + pivot_side * b * n
        out.append((kind, pivot_side, w, Disc((float(w[0]), float(w[1])), b)))
    return out


def terminal_pools(terminals, obstacles, b: float) -> list:
    """:func:`terminal_pool` for several (name, q) at once: the common tangents of all in one solve."""
    wheels = [_wheels(q, b) for _, q in terminals]
    items = [(circle, 0.0, bj.shape, bj.r) for wh in wheels for _, bj in obstacles for *_, circle in wh]
    tangents = common_tangents_many(items)
    per = 2 * len(obstacles)
    return [_terminal_pool(name, q, obstacles, b, wh, tangents[k * per:(k + 1) * per])
            for k, ((name, q), wh) in enumerate(zip(terminals, wheels))]


def _terminal_pool(name: str, q, obstacles, b: float, wheels, tangents) -> CandidatePool:
    x, y, th0 = (float(v) for v in q)
    rows = []                                  # (owner, kind, swing amount, straight amount, end x, end y, end heading)
    for m in range(len(obstacles)):
        for (kind, pivot_side, w, _), ts in zip(wheels, tangents[2 * m:2 * m + 2]):
            for t in ts:
                tp = t.p_a
                ang = math.atan2(tp[1] - w[1], tp[0] - w[0])
                th_t = ang + pivot_side * 0.5 * math.pi       # heading of the centre on the circle at tp
                dx, dy = t.p_b[0] - tp[0], t.p_b[1] - tp[1]
                gear = 1.0 if dx * math.cos(th_t) + dy * math.sin(th_t) > 0 else -1.0
                dth = (th_t - th0) % (2 * math.pi)
                for delta in (dth, dth - 2 * math.pi):          # turn CCW or CW to the same point
                    rows.append((m, kind, delta if kind == "L" else -delta, gear * t.length, t.p_b[0], t.p_b[1],
                                 th0 + delta))
    owner = np.array([r[0] for r in rows], dtype=int)
    swing = np.array([r[2] for r in rows], dtype=float)
    straight = np.array([r[3] for r in rows], dtype=float)
    end = np.array([r[4:7] for r in rows], dtype=float).reshape(-1, 3)
    cost = b * np.abs(swing) + np.abs(straight)
    start = np.broadcast_to(np.array([x, y, th0]), (len(rows), 3))

    def build(idx):
        idx = np.asarray(idx, dtype=int)
        out = [None] * len(idx)
        for m in np.unique(owner[idx]):
            at = np.nonzero(owner[idx] == m)[0]
            j, bj = obstacles[m]
            paths = [Path(q, (Segment(rows[i][1], rows[i][2]), Segment("S", rows[i][3])), b).simplified(tol=0.0)
                     for i in idx[at]]
            verts = vertices_at(bj, j, [rows[i][4:6] for i in idx[at]], [p.junctions[-1, 2] for p in paths])
            for k, (v, _), path in zip(at, verts, paths):
                out[k] = Candidate(name, v, path, "E5")
        return out
    return _TerminalPool(start, end, cost, np.full(len(rows), "E5", dtype=object), build, owner)


def direct_edges(q0, q1, b: float) -> list[Candidate]:
    """E6 (every RS word, cheapest first) and E7 (loose members) from the start to the goal."""
    out = [Candidate("I", "G", fp.path, "E6") for fp in free_paths(q0, q1, b)]
    dth = abs(wrap_angle(q1[2] - q0[2]))
    for lead in (0.0, 0.5 * dth):
        out.extend(Candidate("I", "G", p, "E7") for p in loose_paths(q0, q1, b, lead=lead))
    return out
