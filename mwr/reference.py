"""The reference planner: the unbounded chain search, an independent upper bound of the optimum (approximate).

``plan_reference(scene, start, goal, resolution)`` runs :func:`mwr.chain_search.chain_search`
without a bound: every sampled contact configuration (``resolution`` samples per length
b of each ∂P_j, each with its two tangent headings and ``8·resolution`` grid headings) is
joined to every other by its free RS-optimal word or, failing that, by one of its
``words`` cheapest RS words that is free; rotations in place at a sample and arcs
between neighbouring tangent samples are edges too. Its answer is the exact optimum of
that graph, so its cost is an upper bound of the true optimum; the graphs of
resolutions k and 2k are nested, so the cost never increases from k to 2k, and it
converges to the optimum from above where the optimal chain's events can be sampled.

Independence: this module shares no code with the edge families (:mod:`mwr.graph`) or
with the planner's assembly and verification (:mod:`mwr.planner`): the search builds its
own path from RS words, rotations and boundary arcs, and the answer is verified here by
the exact collision check of :mod:`mwr.collision` (primitive segments; boundary arcs
are free by construction) and an endpoint check. So it can
disagree with what it is used to check.
"""

from __future__ import annotations

import math
import time

import networkx as nx
import numpy as np

from . import _validate
from .boundary_motion import BoundarySegment
from .chain_search import Resolution, chain_search
from .collision import batch_clearance
from .errors import InvalidParameterError, MwrError
from .path import Segment, wrap_angle
from .planner import Plan
from .scene import Scene

__all__ = ["plan_reference", "reference_resolution"]


def reference_resolution(resolution: int) -> Resolution:
    """The chain-search sampling of reference level ``resolution``: that many samples per b, 8× as many headings."""
    if not isinstance(resolution, (int, np.integer)) or isinstance(resolution, bool) or resolution < 1:
        raise InvalidParameterError("resolution", f"must be an integer ≥ 1, got {resolution!r}")
    return Resolution(int(resolution), 8 * int(resolution))


def plan_reference(scene: Scene, start=None, goal=None, resolution: int = 1, *, words: int = 1,
                   max_expansions: int | None = None) -> Plan:
    """Brute-force plan by the unbounded chain search at reference level ``resolution`` (module docstring).

    Returns a :class:`~mwr.planner.Plan` ("optimal" meaning: optimal in the sampled graph;
    "infeasible" where the sampled graph has no path or ``max_expansions`` stopped it
    first). Its ``counts`` give the configurations and expansions.
    """
    if not isinstance(scene, Scene):
        raise MwrError(f"scene: must be an mwr.Scene, got {type(scene).__name__}")
    if not isinstance(words, (int, np.integer)) or words < 1:
        raise InvalidParameterError("words", f"must be an integer ≥ 1, got {words!r}")
    res = reference_resolution(resolution)
    t0 = time.perf_counter()
    q0 = _validate.configuration(scene.start if start is None else start, "start")
    q1 = _validate.configuration(scene.goal if goal is None else goal, "goal")
    for name, q in (("start", q0), ("goal", q1)):
        if scene.obstacles and float(scene.clearance(np.array(q[:2]))) < -1e-9:
            return Plan("infeasible", math.inf, None, nx.Graph(), reason=f"{name} {q} is in collision")
    found = chain_search(scene, q0, q1, resolution=res, words=int(words), max_expansions=max_expansions)
    counts = {"configurations": found.nodes, "expanded": found.expanded, "checked": found.checked}
    if found.path is None:
        why = "no path at this resolution" if found.exhaustive else "stopped by max_expansions"
        return Plan("infeasible", math.inf, None, nx.Graph(), reason=why, counts=counts)
    path = found.path
    _check(path, scene, q1)
    return Plan("optimal", path.cost, path, nx.Graph(), timings={"total": time.perf_counter() - t0}, counts=counts)


def _check(path, scene: Scene, goal) -> None:
    """The reference's own verification: ends at the goal, boundary pieces on ∂P, every segment free (exact)."""
    e = path.junctions[-1]
    gap = max(abs(e[0] - goal[0]), abs(e[1] - goal[1]), abs(wrap_angle(e[2] - goal[2])))
    if gap > 1e-9 * (1 + max(abs(goal[0]), abs(goal[1]))):
        raise MwrError(f"internal: the reference path ends {gap:.3g} away from the goal")
    q = path.junctions
    for k, seg in enumerate(path.segments):
        if isinstance(seg, BoundarySegment) and abs(float(seg.boundary.signed_distance(np.array(q[k][:2])))) > 1e-9:
            raise MwrError(f"internal: reference boundary segment {k} does not start on ∂P")
    prim = [(q[k], seg) for k, seg in enumerate(path.segments) if isinstance(seg, Segment)]
    if scene.obstacles and prim:
        res = batch_clearance(np.array([a for a, _ in prim]), [s.kind for _, s in prim],
                              np.array([s.amount for _, s in prim]), path.b, scene.obstacles, scene.robot.r,
                              contact=False)
        if not np.all(res.free):
            raise MwrError(f"internal: the reference path collides (clearance {res.min_clearance.min():.3g})")
