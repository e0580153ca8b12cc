"""The small-half-axle limit: the Euclidean shortest path of the centre, rotations in place at its ends.

For obstacles far larger than b (more than :data:`mwr.planner.MAX_SCALE_RATIO` b across)
the planner's b-scale constructions cannot be resolved in double precision, but they are
not needed: the optimum is then known to within a proven margin far below the planner's
1e-9 tolerance.

**Lower bound.** Any path's cost is ∫ (|u1| + |u2|)/2 dt ≥ ∫ |v| dt, the length of the
centre's trace (docs/theory.md, "Model and cost"), and the trace avoids the interiors of
the grown obstacles P_j. So every path costs at least E, the length of the Euclidean
shortest path from p_I to p_G in the plane minus the open P_j.

**Upper bound.** E is attained by a chain of tangent straights and arcs of ∂P_j (for
disjoint convex P_j, the classical visibility-graph result: the shortest path is made of
common tangent segments, tangent segments from p_I and p_G, and boundary arcs between
their touch points). The robot follows it with its heading on the direction of travel
(or opposite it, driving backwards), turning only in place at the start and at the goal:
the straights and boundary arcs cost their length (boundary motion costs |ds|), the two
rotations b|α_I| + b|α_G|. So the path found costs E + b(|α_I| + |α_G|) with
|α_I| + |α_G| ≤ 2π, and it is within ``gap`` = b(|α_I| + |α_G|) of the optimum:

    E ≤ J* ≤ cost = E + gap.

The planner uses this only where the gap is below 1e-9·E (:func:`limit_path`); for the
queries it serves (obstacles 1e7 b or more across) the gap is typically 1e-12·E or less.

The graph: nodes (j, s, σ) at the touch points of the tangents (arc length s on ∂P_j,
σ = +1 when the obstacle is on the left, i.e. the path turns counter-clockwise round
it), directed arcs between consecutive nodes of one boundary in the direction σ, and
the tangent straights (from p_I, to p_G, common tangents in both directions) that the
exact collision check passes. Dijkstra (networkx) finds E.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import networkx as nx
import numpy as np

from .boundary_motion import BoundarySegment
from .collision import batch_clearance
from .graph.tangents import common_tangents_many
from .path import Path, Segment, wrap_angle

__all__ = ["LimitPath", "euclidean_shortest", "limit_path"]

_ON_BOUNDARY = 1e-12        # a terminal this close to ∂P_j (frame units) is on it

GAP_REL = 1e-9
"""The limit answers a query only when its proven gap is at most GAP_REL·E."""


@dataclass(frozen=True)
class LimitPath:
    """The limit's answer: the robot's ``path``, the Euclidean length E (a lower bound of every path's
    cost, so of the optimum J*) and ``gap`` = cost − E, so that cost − J* ≤ gap."""

    path: Path
    length: float
    gap: float


class _Point:
    """A point as a convex set for :func:`~mwr.graph.tangents.common_tangents_many`: h(φ) = p·u(φ)."""

    def __init__(self, p):
        self.p = np.array(p, dtype=float)

    def support(self, phi):
        phi = np.asarray(phi, dtype=float)
        return self.p[0] * np.cos(phi) + self.p[1] * np.sin(phi)

    def support_point(self, phi):
        phi = np.asarray(phi, dtype=float)
        return np.broadcast_to(self.p, phi.shape + (2,)).copy()

    def pieces(self):
        return ()


def _side(normal_angle: float, direction) -> int:
    """σ of a set lying on the side x·u ≤ c of its tangent line (u the unit normal), travelled along ``direction``:
    +1 when the set is on the left of the direction."""
    u = (math.cos(normal_angle), math.sin(normal_angle))
    left = (-direction[1], direction[0])
    return 1 if u[0] * left[0] + u[1] * left[1] < 0.0 else -1


def euclidean_shortest(scene, p0, p1, on_boundary: float = _ON_BOUNDARY):
    """E and the pieces of the Euclidean shortest path from p0 to p1 among the grown obstacles (module docstring).

    Returns ``(length, pieces)`` with pieces ``("S", a, b)`` (a straight from point a to
    point b) and ``("B", j, s0, ds)`` (∂P_j from arc length s0, signed ds > 0
    counter-clockwise), or ``(inf, None)`` when p1 cannot be reached. A terminal within
    ``on_boundary`` of ∂P_j (either side: the scene's rounding allowance for a touching
    start or goal) is a node of ∂P_j.
    """
    p0 = (float(p0[0]), float(p0[1]))
    p1 = (float(p1[0]), float(p1[1]))
    n = len(scene.obstacles)
    r = scene.robot.r
    straights = [("I", "G", p0, p1)]
    items, owners = [], []
    for j in range(n):
        for name, p in (("I", p0), ("G", p1)):
            items.append((_Point(p), 0.0, scene.obstacles[j], r))
            owners.append((name, j))
    for j in range(n):
        # a terminal on ∂P_j has no tangent to P_j (a double root): it is a node of ∂P_j itself, both ways round
        for name, p in (("I", p0), ("G", p1)):
            if abs(float(scene.grown(j).signed_distance(np.array([p]))[0])) <= on_boundary:
                for sigma in (1, -1):
                    straights.append(("I", (j, p, sigma), p, p) if name == "I" else ((j, p, sigma), "G", p, p))
        for k in range(j + 1, n):
            items.append((scene.obstacles[j], r, scene.obstacles[k], r))
            owners.append((j, k))
    for (a, k), tangents in zip(owners, common_tangents_many(items)):
        for t in tangents:
            d = (t.p_b[0] - t.p_a[0], t.p_b[1] - t.p_a[1])
            if math.hypot(*d) == 0.0:
                continue
            if isinstance(a, str):
                if t.kind != "outer":           # a point's inner tangents are its outer ones, reversed
                    continue
                vk = (k, t.p_b, _side(t.phi, d))
                straights.append(("I", vk, t.p_a, t.p_b) if a == "I" else (_reversed(vk), "G", t.p_b, t.p_a))
            else:
                va = (a, t.p_a, _side(t.phi, d))
                vb = (k, t.p_b, _side(t.phi + (math.pi if t.kind == "inner" else 0.0), d))
                straights.append((va, vb, t.p_a, t.p_b))
                straights.append((_reversed(vb), _reversed(va), t.p_b, t.p_a))
    keep = _free_straights(scene, straights)
    graph = nx.DiGraph()
    on_boundary: dict = {}
    key = {}
    for (u, v, a, z), ok in zip(straights, keep):
        if not ok:
            continue
        ends = []
        for node in (u, v):
            if isinstance(node, str):
                ends.append(node)
                continue
            j, point, sigma = node
            s = float(np.ravel(scene.grown(j).nearest(np.array([point]))[0])[0])
            nid = (j, round(s, 13), sigma)
            key[nid] = s
            on_boundary.setdefault((j, sigma), set()).add(nid)
            ends.append(nid)
        graph.add_edge(ends[0], ends[1], cost=math.hypot(z[0] - a[0], z[1] - a[1]), piece=("S", a, z))
    for (j, sigma), nodes in on_boundary.items():
        length = scene.grown(j).length
        order = sorted(nodes, key=lambda v: key[v])
        if sigma < 0:
            order = order[::-1]
        for u, v in zip(order, order[1:] + order[:1]):
            if u == v:
                continue
            ds = (sigma * (key[v] - key[u])) % length
            graph.add_edge(u, v, cost=ds, piece=("B", j, key[u], sigma * ds))
    if "I" not in graph or "G" not in graph:
        return math.inf, None
    try:
        nodes = nx.dijkstra_path(graph, "I", "G", weight="cost")
    except nx.NetworkXNoPath:
        return math.inf, None
    steps = [graph.edges[u, v] for u, v in itertools.pairwise(nodes)]
    return float(sum(e["cost"] for e in steps)), [e["piece"] for e in steps]


def _reversed(node):
    """The same touch point travelled the other way: σ flips."""
    j, point, sigma = node
    return (j, point, -sigma)


def _free_straights(scene, straights) -> np.ndarray:
    """Which straights the exact collision check passes (touching a boundary is free)."""
    if not scene.obstacles:
        return np.ones(len(straights), dtype=bool)
    starts = np.array([(a[0], a[1], math.atan2(z[1] - a[1], z[0] - a[0])) for _, _, a, z in straights], dtype=float)
    lengths = np.array([math.hypot(z[0] - a[0], z[1] - a[1]) for _, _, a, z in straights], dtype=float)
    res = batch_clearance(starts, ["S"] * len(straights), lengths, scene.robot.b, scene.obstacles, scene.robot.r,
                          contact=False)
    return np.asarray(res.free, dtype=bool) | (lengths == 0.0)


def _direction(scene, piece) -> float | None:
    """The travel direction at the start of a piece (None for a straight of length 0)."""
    if piece[0] == "S":
        _, a, z = piece
        if a == z:
            return None
        return math.atan2(z[1] - a[1], z[0] - a[0])
    _, j, s0, ds = piece
    return float(np.ravel(scene.grown(j).heading(np.array([s0])))[0]) + (0.0 if ds > 0 else math.pi)


def _robot_path(scene, q0, q1, pieces, backwards: bool) -> Path:
    """The pieces driven with the heading on the travel direction (or opposite it), rotations only at the ends."""
    b = scene.robot.b
    flip = math.pi if backwards else 0.0
    gear = -1.0 if backwards else 1.0
    segs = []
    moving = [piece for piece in pieces if _direction(scene, piece) is not None]
    if moving:
        turn = wrap_angle(_direction(scene, moving[0]) + flip - float(q0[2]))
        if turn != 0.0:
            segs.append(Segment("P", float(turn)))
    for piece in moving:
        if piece[0] == "S":
            _, a, z = piece
            segs.append(Segment("S", gear * math.hypot(z[0] - a[0], z[1] - a[1])))
        else:
            _, j, s0, ds = piece
            heading_class = int(math.copysign(1.0, ds)) * (-1 if backwards else 1)
            segs.append(BoundarySegment(scene.grown(j), s0, ds, heading_class, j))
    path = Path(tuple(q0), tuple(segs), b)
    turn = wrap_angle(float(q1[2]) - float(path.junctions[-1][2]))
    if turn != 0.0:
        path = Path(tuple(q0), tuple(segs) + (Segment("P", float(turn)),), b)
    return path


def limit_path(scene, q0, q1, on_boundary: float = _ON_BOUNDARY) -> LimitPath | None:
    """The limit's path from q0 to q1 (module docstring), or None when p_G cannot be reached.

    Of the two ways to drive the Euclidean path (forwards, backwards) the cheaper is
    returned; ``gap`` is its rotation cost, so cost − J* ≤ gap and J* ≥ ``length``.
    """
    length, pieces = euclidean_shortest(scene, q0, q1, on_boundary)
    if pieces is None:
        return None
    best = min((_robot_path(scene, q0, q1, pieces, back) for back in (False, True)), key=lambda p: p.cost)
    return LimitPath(best, length, max(0.0, best.cost - length))
