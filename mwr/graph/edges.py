"""Candidate edges of the nonholonomic visibility graph (MATH.md §6), before collision checks.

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..boundary_motion import BoundarySegment
from ..geometry.boundary import GrownBoundary
from ..geometry.disc import Disc
from ..loose import loose_paths
from ..path import Path, Segment, wrap_angle
from ..reeds_shepp import free_paths
from .tangents import common_tangents

__all__ = ["Vertex", "Candidate", "vertex_at", "bitangent_edges", "reversal_edges", "boundary_edges",
           "terminal_edges", "direct_edges"]


@dataclass(frozen=True, order=True)
class Vertex:
    """A boundary configuration: obstacle index, arc length s on ∂P, heading class c (±1)."""

    obstacle: int
    s: float
    c: int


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


def vertex_at(boundary: GrownBoundary, obstacle: int, point, heading: float) -> tuple[Vertex, tuple]:
    """The vertex at the ∂P point nearest ``point`` whose tangent class matches ``heading``.

    Returns the vertex and its exact configuration (boundary point, heading kept continuous
    with ``heading``).
    """
    point = np.asarray(point, dtype=float)
    s = _s_of_tangent_point(boundary, point, heading)
    tau = float(boundary.heading(s))
    c = 1 if math.cos(heading - tau) > 0 else -1
    p = boundary.point(s)
    th = tau + (0.0 if c == 1 else math.pi)
    th = heading + wrap_angle(th - heading)
    return Vertex(obstacle, round(s, 12), c), (float(p[0]), float(p[1]), th)


def _s_of_tangent_point(boundary: GrownBoundary, point: np.ndarray, heading: float) -> float:
    """Arc length of ``point`` ∈ ∂P where the tangent direction is ``heading`` (mod π).

    The outward normal there is heading ∓ π/2, so ∂P's inverse normal map gives s
    directly (closed form on arcs, Newton on smooth pieces); on a flat the normal does
    not fix the point, and the nearest-point map is used.
    """
    cands = boundary.s_at_normal(np.array([heading - 0.5 * math.pi, heading + 0.5 * math.pi]))
    pts = boundary.point(cands)
    err = np.hypot(*(pts - point).T)
    i = int(np.argmin(err))
    if err[i] <= 1e-9 * (1.0 + float(np.max(np.abs(point)))):
        return float(cands[i])
    s, _ = boundary.nearest(point)
    return float(s)


def bitangent_edges(j: int, bj: GrownBoundary, k: int, bk: GrownBoundary, b: float) -> list[Candidate]:
    """E1: for each common tangent, S+ along it in one heading and S- in the opposite heading."""
    out = []
    for t in common_tangents(bj.shape, bj.r, bk.shape, bk.r):
        th = t.heading
        for heading, gear in ((th, 1.0), (th + math.pi, -1.0)):
            vj, qj = vertex_at(bj, j, t.p_a, heading)
            vk, _ = vertex_at(bk, k, t.p_b, heading)
            path = Path(qj, (Segment("S", gear * t.length),), b)
            out.append(Candidate(vj, vk, path, "E1"))
    return out


def _arch(side: int) -> tuple[Segment, Segment]:
    q = 0.5 * math.pi
    return (Segment("L", q), Segment("R", -q)) if side > 0 else (Segment("R", q), Segment("L", -q))


def reversal_edges(j: int, bj: GrownBoundary, k: int, bk: GrownBoundary, b: float,
                   fractions=(0.0, 1.0, 0.5, 0.25, 0.75)) -> list[list[Candidate]]:
    """E2: (p_j, θ) → (p_k, θ + π) by S_{d1} · arch · S_{d3}, d1 + d3 = |p_k − p_j| − 2b (MATH.md §6).

    Returns, per tangent orientation, the list of placements (all of equal cost
    |p_k − p_j| + (π − 2)b) in the order to try; the planner keeps the first free one.
    """
    groups = []
    for t in common_tangents(bj.shape, bj.r, bk.shape, bk.r):
        for (ia, ba, pa), (ib, bb_, pb) in (((j, bj, t.p_a), (k, bk, t.p_b)), ((k, bk, t.p_b), (j, bj, t.p_a))):
            d = np.subtract(pb, pa)
            length = float(np.hypot(*d))
            if length < 2 * b:
                continue
            th = math.atan2(d[1], d[0])
            va, qa = vertex_at(ba, ia, pa, th)
            vb, _ = vertex_at(bb_, ib, pb, th + math.pi)
            free = length - 2 * b
            group = []
            for side in (1, -1):
                for f in fractions:
                    d1 = f * free
                    segs = (Segment("S", d1),) + _arch(side) + (Segment("S", -(free - d1)),)
                    group.append(Candidate(va, vb, Path(qa, segs, b).simplified(tol=0.0), "E2"))
            groups.append(group)
    return groups


def boundary_edges(j: int, bj: GrownBoundary, vertices, b: float) -> list[Candidate]:
    """E4: each vertex of ∂P_j to the next one counter-clockwise in its heading class.

    Forward CCW for c = +1, backward CCW for c = −1; the clockwise route between two
    vertices is the reversal of a chain of these (the graph is undirected).
    """
    out = []
    for c in (1, -1):
        vs = sorted({v for v in vertices if v.obstacle == j and v.c == c}, key=lambda v: v.s)
        if len(vs) < 2:
            continue
        for a, z in zip(vs, vs[1:] + vs[:1]):
            ds = (z.s - a.s) % bj.length
            p = bj.point(a.s)
            th = float(bj.heading(a.s)) + (0.0 if c == 1 else math.pi)
            seg = BoundarySegment(bj, a.s, ds, c, obstacle=j)
            out.append(Candidate(a, z, Path((float(p[0]), float(p[1]), th), (seg,), b), "E4"))
    return out


def terminal_edges(name: str, q, j: int, bj: GrownBoundary, b: float) -> list[Candidate]:
    """E5 of the form ``C S`` from configuration q (the start, or the goal read backwards).

    For each wheel, the swing circle (radius b about the wheel) and ∂P_j have up to four
    common tangents; a swing along the circle to the tangent point, either sense, then the
    straight along the tangent, arrives tangent to ∂P_j.
    """
    x, y, th0 = q
    n = np.array([-math.sin(th0), math.cos(th0)])
    out = []
    for kind, pivot_side in (("L", 1.0), ("R", -1.0)):
        w = np.array([x, y]) + pivot_side * b * n
        circle = Disc((float(w[0]), float(w[1])), b)
        for t in common_tangents(circle, 0.0, bj.shape, bj.r):
            tp = np.array(t.p_a)
            ang = math.atan2(tp[1] - w[1], tp[0] - w[0])
            th_t = ang + pivot_side * 0.5 * math.pi       # heading of the centre on the circle at tp
            d = np.array(t.p_b) - tp
            gear = 1.0 if d @ np.array([math.cos(th_t), math.sin(th_t)]) > 0 else -1.0
            dth = (th_t - th0) % (2 * math.pi)
            for delta in (dth, dth - 2 * math.pi):          # turn CCW or CW to the same point
                amount = delta if kind == "L" else -delta
                path = Path(q, (Segment(kind, amount), Segment("S", gear * t.length)), b).simplified(tol=0.0)
                v, _ = vertex_at(bj, j, t.p_b, path.junctions[-1, 2])
                out.append(Candidate(name, v, path, "E5"))
    return out


def direct_edges(q0, q1, b: float) -> list[Candidate]:
    """E6 (every RS word, cheapest first) and E7 (loose members) from the start to the goal."""
    out = [Candidate("I", "G", fp.path, "E6") for fp in free_paths(q0, q1, b)]
    dth = abs(wrap_angle(q1[2] - q0[2]))
    for lead in (0.0, 0.5 * dth):
        out.extend(Candidate("I", "G", p, "E7") for p in loose_paths(q0, q1, b, lead=lead))
    return out
