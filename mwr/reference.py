"""A brute-force reference planner: slow and approximate on purpose (issue 4).

Every boundary ∂P_j is cut into ``resolution`` points evenly in arc length, each with both
tangent headings; every pair of these vertices (and the start and the goal to all of
them, and to each other) is joined by the cheapest of its ``words`` cheapest Reeds–Shepp
words that the exact collision check passes; consecutive vertices of one obstacle and
class are also joined along the boundary. Dijkstra on that graph gives a feasible path,
so its cost is an upper bound of the optimum that decreases towards it as the
resolution grows (not necessarily monotonically). The exact planner must never be worse.
"""

from __future__ import annotations

import math
import time

import networkx as nx
import numpy as np

from . import _validate
from .errors import MwrError
from .graph.edges import Candidate, Vertex, boundary_edges
from .planner import Plan, _add, _assemble, _paths_free, _verify
from .reeds_shepp import free_paths
from .scene import Scene

__all__ = ["plan_reference"]


def plan_reference(scene: Scene, start=None, goal=None, resolution: int = 16, *, words: int = 8) -> Plan:
    """Brute-force plan on boundaries discretised at ``resolution`` points per obstacle (approximate)."""
    if not isinstance(scene, Scene):
        raise MwrError(f"scene: must be an mwr.Scene, got {type(scene).__name__}")
    if not isinstance(resolution, int) or resolution < 2:
        raise MwrError(f"resolution: must be an integer ≥ 2, got {resolution!r}")
    t0 = time.perf_counter()
    q0 = _validate.configuration(scene.start if start is None else start, "start")
    q1 = _validate.configuration(scene.goal if goal is None else goal, "goal")
    b = scene.robot.b
    nodes: dict = {"I": q0, "G": q1}
    for j in range(len(scene.obstacles)):
        g = scene.grown(j)
        for s in np.arange(resolution) * g.length / resolution:
            p = g.point(s)
            tau = float(g.heading(s))
            for c in (1, -1):
                nodes[Vertex(j, round(float(s), 12), c)] = (float(p[0]), float(p[1]), tau + (0.0 if c == 1 else math.pi))
    keys = list(nodes)
    cands = []
    for i, u in enumerate(keys):
        for v in keys[i + 1:]:
            if isinstance(u, Vertex) and isinstance(v, Vertex) and u.obstacle == v.obstacle and u.s == v.s:
                continue
            cands.extend(Candidate(u, v, fp.path, "RS") for fp in free_paths(nodes[u], nodes[v], b)[:words])
    free = _paths_free([c.path for c in cands], scene)
    graph = nx.Graph()
    graph.add_nodes_from(["I", "G"])
    for c, ok in zip(cands, free):
        if ok:
            _add(graph, c)
    vertices = [k for k in keys if isinstance(k, Vertex)]
    for j in range(len(scene.obstacles)):
        for c in boundary_edges(j, scene.grown(j), vertices, b):
            _add(graph, c)
    try:
        route = nx.dijkstra_path(graph, "I", "G", weight="cost")
    except nx.NetworkXNoPath:
        return Plan("infeasible", math.inf, None, graph, reason="no path at this resolution")
    path = _assemble(graph, route, q0, b).simplified(tol=0.0)
    _verify(path, scene, q1)
    return Plan("optimal", path.cost, path, graph, timings={"total": time.perf_counter() - t0},
                counts={"vertices": len(vertices), "candidates": len(cands), "free": int(free.sum())})
