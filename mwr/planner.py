"""The exact planner: the nonholonomic visibility graph and its shortest path.

The theory is in docs/theory.md, "Jump points and the paper's lemmas" and "The planner's
completion stage".

``plan(scene, start, goal)`` builds the graph of :mod:`mwr.graph.edges`,
:mod:`mwr.graph.equal_angle`, :mod:`mwr.graph.jumps`, :mod:`mwr.graph.contacts` and
:mod:`mwr.graph.touches` — vertices on the grown obstacles' boundaries with tangent
headings, edges that are free motions (E1, E2, E3, E5, E6, E7; E8: a drive into ∂P, a
rotation in place at the contact, and a free piece on; E9: a start word and a goal
word meeting at a touch of ∂P) or boundary arcs (E4) — keeps the candidates that the
exact collision check of :mod:`mwr.collision` passes, and searches it (A* with the
straight distance to the goal, :func:`_shortest`; the graph is a networkx graph).

The scene part (E1–E4 between obstacles, the jump grids) is built once per scene and
obstacle pair, when a query first needs the pair (:class:`_PairStore`; :func:`build_graph`
builds every pair), and on scenes of more than :data:`RESTRICT_ABOVE` obstacles a query
uses only the obstacles and pairs that a path below a bound can use
(:func:`_families_bounded`); a query adds its edges to a fork of it, family by family, each
time against the cost ``ub`` of the best path so far: the free direct words (E6, E7);
the ``C S`` arrivals (E5) at every obstacle that a path cheaper than ``ub`` can touch (its
cost is at least the shortest curve from p_I to p_G through ∂P_j around P_j,
:mod:`mwr.graph.geodesic`); the generic E5 jump edges (first variation,
:mod:`mwr.graph.jumps`); the E8 contact edges; the E9 touches. Within a family the
candidates are collision-checked cheapest-bound first and only while they can beat
``ub`` (:func:`_admit`; the bound is the edge's cost plus the RS distances from q_I to
it and from it to q_G, :func:`_through_bound`), so the candidates left unchecked
cannot change the answer; they are counted in ``counts["unchecked"]`` and are not in
``Plan.graph``.
The answer is verified again before it
is returned: collision-free (primitive segments by the exact check; boundary arcs are
free by construction, since a point of ∂P_j is at distance r from O_j and, the grown
obstacles being disjoint, farther than r from every other O_i), the end equal to the
goal, the cost equal to the sum of the segment costs.

After the families, :mod:`mwr.completion` polishes the answer read as a contact chain,
restarts the families from its contact rotations, and runs the bounded chain search of
:mod:`mwr.chain_search`; ``Plan.certificate`` (:mod:`mwr.certificate`) records what
that proves.

Completeness: every path of the graph is feasible, so the answer is an upper bound of
the optimum; it is the optimum when the graph holds the optimal path's edges. Known
gaps of the families alone (the completion stage covers part of them, at its resolution): a departure/arrival or an E3 root that the grids do not bracket (stated in
:mod:`mwr.graph.jumps` and :mod:`mwr.graph.equal_angle`), E3 with more than two arches,
arrivals made of k > 1 zig-zags longer than an RS word (more than two cusps), and
paths through more than two touches.
The test suite checks Lemmas 2–4 at every tangent jump point and that every free piece
is an extremal, and compares with the brute-force reference planner and the OCP. The
seed's Lemma 6 (a loose piece makes the whole path loose) assumes a continuous costate;
plans that rotate in place at a contact (E8), touch an obstacle inside a segment (E9)
or leave a boundary arc by a loose piece break it, and the OCP agrees with them
(fig4 in ``tests/test_ocp_scenes.py``; a loose departure and the two touches of
``random_scene(1167, 8)`` in ``tests/test_planner_random.py``).
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass, field, replace

import networkx as nx
import numpy as np

from . import _validate
from .boundary_motion import BoundarySegment
from .certificate import Certificate
from .chain import segments_free
from .chain_search import Resolution
from .collision import batch_clearance
from .completion import complete
from .errors import MwrError
from .extremal import Extremal, extremal
from .geometry import Disc
from .graph.contacts import contact_edges
from .graph.edges import (Candidate, CandidatePool, Vertex, boundary_edge, boundary_pairs, direct_edges,
                          pair_edges_many, scene_free, terminal_pools)
from .graph.equal_angle import equal_angle_edges
from .graph.geodesic import geodesic_to_boundary
from .graph.jumps import _grid_poses, jump_pool
from .graph.touches import split_at_touches, touch_edges
from .path import Path, Segment, wrap_angle
from .reeds_shepp import free_distance
from .robot import Robot
from .scene import Scene

__all__ = ["Plan", "JumpPoint", "SceneGraph", "plan", "build_graph"]


@dataclass(frozen=True)
class JumpPoint:
    """Where the path joins or leaves ∂P_j (seed Def. 1), with the PMP data of the free piece there.

    ``free_piece`` is the extremal of the adjoining maximal free piece (S/P/L/R segments);
    ``lambda3`` and ``phi`` are its λ3 and (φ1, φ2) at the jump point. ``kind`` is
    "tangent" where the adjoining boundary piece is motion along ∂P (or a touch at a
    segment's end), "rotation" where it is a rotation in place at a contact point
    (mwr.graph.contacts; the loose boundary piece of seed Lemma 5, with the heading free
    and the costate allowed to jump), and "touch" where a free motion grazes ∂P inside
    a segment (mwr.graph.touches; the costate may jump there too).
    """

    obstacle: int
    s: float
    point: tuple[float, float]
    heading: float
    tangent_error: float        # |heading − tangent heading| modulo π
    joins: bool                 # True where the path arrives at ∂P_j, False where it leaves
    free_piece: Extremal | None
    lambda3: float | None
    phi: tuple[float, float] | None
    kind: str = "tangent"


@dataclass(frozen=True)
class Plan:
    """The result of :func:`plan` (like scipy's OptimizeResult: everything worth inspecting).

    ``status`` "optimal" means: the shortest path of the graph that was built, polished as a
    contact chain, and not beaten by any sampled chain of the bounded chain search;
    :attr:`certificate` says at which resolution, whether that search was exhaustive, and
    how well the first-order conditions hold. It can still exceed the true optimum (a
    chain whose events fall between the samples) — see ``docs/theory.md`` §6.
    ``graph`` holds the scene's edges and the query's free edges that were checked (the
    others could not shorten the path, module docstring); it is frozen, and its edge data
    dicts are shared with the cached scene graph (copy it with ``nx.Graph(plan.graph)`` to
    change it). ``counts`` gives per family
    (candidates, free edges in the graph), ``unchecked`` (candidates never checked),
    ``vertices`` and ``obstacles_pruned``.
    """

    status: str                       # "optimal" or "infeasible"
    cost: float
    path: Path | None
    graph: nx.Graph
    jump_points: tuple[JumpPoint, ...] = ()
    reason: str = ""
    timings: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    certificate: Certificate | None = None

    @property
    def word(self) -> str:
        return self.path.word if self.path is not None else ""


@dataclass(frozen=True)
class SceneGraph:
    """The scene-only part of the graph: boundary vertices, the free E1/E2/E3 edges and the E4 edges between them.

    ``graph`` holds all of them (nodes "I" and "G" without edges), frozen; a query forks
    it (sharing the edge data) and adds its own edges.
    """

    scene: Scene
    candidates: tuple[Candidate, ...]
    boundary: tuple[Candidate, ...]
    graph: nx.Graph = field(repr=False, compare=False)
    counts: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    @property
    def vertices(self) -> set:
        vs = set()
        for c in self.candidates:
            vs.update(x for x in (c.u, c.v) if isinstance(x, Vertex))
        return vs


def _paths_free(paths: list[Path], scene: Scene) -> np.ndarray:
    """Whether each path's primitive segments are free, by one batched exact collision check (deciding only)."""
    return segments_free(paths, scene)


def _segments_free(starts: np.ndarray, kinds, amounts: np.ndarray, scene: Scene) -> np.ndarray:
    """Whether each primitive segment is free (the exact check, deciding only; ``exact_min=False``)."""
    if not len(starts) or not scene.obstacles:
        return np.ones(len(starts), dtype=bool)
    return _segments_check(starts, kinds, amounts, scene).free


def _segments_check(starts: np.ndarray, kinds, amounts: np.ndarray, scene: Scene):
    return batch_clearance(starts, kinds, amounts, scene.robot.b, scene.obstacles, scene.robot.r, contact=False,
                           exact_min=False)


_CACHE: dict = {}
_PAIRS: dict = {}


@dataclass
class _PairStore:
    """The pair edges of a scene computed so far (mutable, one per scene object; queries only add to it).

    Per obstacle pair j < k: the free E1 bitangents, the first free placement of each E2
    reversal group, the free E3 arches (``kept``), and how many candidates were built and
    checked (``tried``: E1 candidates, E2 groups, E3 candidates; kept E1, E2, E3).
    A pair's edges depend on the two obstacles and the exact collision check against the
    whole scene only, so they are computed once, whichever query first needs them.
    """

    scene: Scene
    kept: dict = field(default_factory=dict)
    tried: dict = field(default_factory=dict)


def _pair_store(scene: Scene) -> _PairStore:
    hit = _PAIRS.get(id(scene))
    if hit is None or hit.scene is not scene:
        if len(_PAIRS) > 32:
            _PAIRS.clear()
        hit = _PAIRS[id(scene)] = _PairStore(scene)
    return hit


def _pair_of(c) -> tuple[int, int]:
    """The obstacle pair (j < k) of a pair edge (a Candidate or a ReversalGroup: both have vertices u, v)."""
    j, k = c.u.obstacle, c.v.obstacle
    return (j, k) if j < k else (k, j)


_PAIR_CHUNK = 1000
"""Pairs whose edges are built and checked together (bounds the memory of the batched collision check)."""


def _line_witness(starts, kinds, amounts, scene: Scene):
    """For straight rows: the exact clearance at a point of each (a witness of collision where it is
    below −tol) and its fraction along the row (+inf where the row is free).

    The point is where the deciding check (``exact_min=False``) found the row's clearance
    lowest; its clearance is evaluated again exactly at that point (``Scene.clearance``),
    so a witness never rests on the check's bounds.
    """
    n = len(starts)
    if not n or not scene.obstacles:
        return np.full(n, np.inf), np.zeros(n)
    res = _segments_check(starts, kinds, amounts, scene)
    th = starts[:, 2]
    f = np.asarray(res.fraction, dtype=float)
    pts = starts[:, :2] + (f * amounts)[:, None] * np.column_stack([np.cos(th), np.sin(th)])
    return np.where(res.free, np.inf, np.asarray(scene.clearance(pts), dtype=float)), f


def _build_pairs(scene: Scene, pairs, timings: dict) -> _PairStore:
    """Compute, check and store the edges of the pairs not yet in the scene's :class:`_PairStore`
    (:data:`_PAIR_CHUNK` pairs at a time)."""
    store = _pair_store(scene)
    todo = [p for p in pairs if p not in store.kept]
    for a in range(0, len(todo), _PAIR_CHUNK):
        _build_chunk(scene, store, todo[a:a + _PAIR_CHUNK], timings)
    return store


def _build_chunk(scene: Scene, store: _PairStore, todo: list, timings: dict) -> None:
    t0 = time.perf_counter()
    b = scene.robot.b
    grown = {i: scene.grown(i) for p in todo for i in p}
    e1, e2_groups = pair_edges_many(grown, todo, b)
    e3 = []
    for j, k in todo:
        e3 += equal_angle_edges(j, grown[j], k, grown[k], b)
    t1 = time.perf_counter()
    # E1, E3 and every E2 placement (rows from closed-form junctions) in one check; E2 keeps its first free placement
    free1, free3, chosen = scene_free(e1, e3, e2_groups, lambda *rows: _segments_free(*rows, scene),
                                      locate=lambda *rows: _line_witness(*rows, scene))
    kept = {p: [] for p in todo}
    tried = {p: [0, 0, 0, 0, 0, 0] for p in todo}
    for col, (cands, free) in enumerate(((e1, free1), (e3, free3))):
        for c, ok in zip(cands, free):
            t = tried[_pair_of(c)]
            t[2 * col] += 1
            if ok:
                kept[_pair_of(c)].append(c)
                t[2 * col + 1] += 1
    for g, i in zip(e2_groups, chosen):
        t = tried[_pair_of(g)]
        t[4] += 1
        if i >= 0:
            kept[_pair_of(g)].append(g.candidate(int(i)))
            t[5] += 1
    for p in todo:
        store.kept[p] = tuple(kept[p])
        store.tried[p] = tuple(tried[p])
    timings["tangents"] = timings.get("tangents", 0.0) + t1 - t0
    timings["collision"] = timings.get("collision", 0.0) + time.perf_counter() - t1


def build_graph(scene: Scene) -> SceneGraph:
    """The scene part of the graph (cached per scene): the free E1 bitangents, E2 reversals and E3 arches,
    the E4 edges between their vertices, and the boundaries' jump grids."""
    if not isinstance(scene, Scene):
        raise MwrError(f"scene: must be an mwr.Scene, got {type(scene).__name__}")
    return _scene_graph(scene, None)


def _scene_graph(scene: Scene, subset, pairs=None) -> SceneGraph:
    """The scene graph among the obstacles of ``subset`` (sorted indices; None: all of them), cached.

    Its pair edges are those of every pair within ``subset`` (or of the given ``pairs``
    j < k), from the scene's :class:`_PairStore`, computed on first use; its E4 edges join
    the vertices that they put on each boundary. With every obstacle it is :func:`build_graph`.
    """
    n = len(scene.obstacles)
    members = tuple(range(n)) if subset is None else tuple(subset)
    if pairs is None:
        pairs = [(j, k) for a, j in enumerate(members) for k in members[a + 1:]]
        key = (id(scene), None if len(members) == n else members)
    else:
        pairs = list(pairs)
        key = (id(scene), members, tuple(pairs))
    hit = _CACHE.get(key)
    if hit is not None and hit.scene is scene:
        return hit
    t0 = time.perf_counter()
    b = scene.robot.b
    timings: dict = {"tangents": 0.0, "collision": 0.0}
    store = _build_pairs(scene, pairs, timings)
    keep = [c for p in pairs for c in store.kept[p] if c.family == "E1"]
    keep += [c for p in pairs for c in store.kept[p] if c.family == "E3"]
    keep += [c for p in pairs for c in store.kept[p] if c.family == "E2"]
    t2 = time.perf_counter()
    graph, e4 = _graph(keep, scene, b)
    nx.freeze(graph)                           # queries fork it (_fork), never change it
    for j in members:                          # the jump grids of every query (mwr.graph.jumps) depend on the scene only
        _grid_poses(scene.grown(j), b)
    t3 = time.perf_counter()
    tried = np.array([store.tried[p] for p in pairs], dtype=int).reshape(-1, 6).sum(axis=0)
    counts = {"E1": (int(tried[0]), int(tried[1])), "E2": (int(tried[4]), int(tried[5])),
              "E3": (int(tried[2]), int(tried[3])), "E4": (len(e4), len(e4)), "scene_obstacles": len(members),
              "scene_pairs": len(pairs)}
    timings["boundary"] = t3 - t2
    timings["pairs"] = t2 - t0
    sg = SceneGraph(scene, tuple(keep), tuple(e4), graph, counts, timings)
    if len(_CACHE) > 32:
        _CACHE.clear()
    _CACHE[key] = sg
    return sg


class _EdgeData(dict):
    """An edge's data dict; an E4 edge's ``"path"`` is built when first read (the search needs its cost only).

    The planner's graphs make their edge dicts with this class (networkx's
    ``edge_attr_dict_factory``); ``data["path"]`` of an E4 edge added by
    :func:`_add` from a :class:`_BoundaryEdge` is built from its ``"_e4"`` entry and kept.
    """

    __slots__ = ()

    def __missing__(self, key):
        if key == "path" and "_e4" in self:
            j, bj, a, z, b = dict.__getitem__(self, "_e4")
            path = self["path"] = boundary_edge(j, bj, a, z, b).path
            return path
        raise KeyError(key)


@dataclass(frozen=True)
class _BoundaryEdge:
    """E4 from vertex ``u`` counter-clockwise along ∂P_j to ``v`` (same heading class), without its Path.

    Its cost is the arc length (z.s − a.s) mod |∂P_j|, the cost of the one
    :class:`~mwr.boundary_motion.BoundarySegment` that :func:`~mwr.graph.edges.boundary_edge`
    builds (the same float); ``path`` builds that edge. A scene graph has several E4 edges
    per vertex, and building each one's path (integrating its end pose) took most of the
    graph's construction time on scenes of a few hundred obstacles.
    """

    u: Vertex
    v: Vertex
    obstacle: int
    boundary: object = field(repr=False)
    b: float
    family = "E4"

    @property
    def cost(self) -> float:
        return abs((self.v.s - self.u.s) % self.boundary.length)

    @property
    def path(self) -> Path:
        return boundary_edge(self.obstacle, self.boundary, self.u, self.v, self.b).path


def _boundary_edges(j: int, bj, vertices, b: float) -> list[_BoundaryEdge]:
    """:func:`~mwr.graph.edges.boundary_edges` as :class:`_BoundaryEdge` records (the same vertex pairs)."""
    return [_BoundaryEdge(a, z, j, bj, b) for a, z in boundary_pairs(j, vertices)]


def _new_graph() -> nx.Graph:
    graph = nx.Graph()
    graph.edge_attr_dict_factory = _EdgeData
    return graph


def _add(graph: nx.Graph, c) -> None:
    """Add the edge of ``c`` (a Candidate or a _BoundaryEdge), or replace a dearer one between the same
    vertices (by a new data dict)."""
    data = graph.get_edge_data(c.u, c.v)
    cost = c.cost
    if data is not None:
        if cost >= data["cost"]:
            return
        graph.remove_edge(c.u, c.v)           # never updated in place: _fork shares the data dicts
    if isinstance(c, _BoundaryEdge):
        graph.add_edge(c.u, c.v, cost=cost, family="E4", tail=c.u, _e4=(c.obstacle, c.boundary, c.u, c.v, c.b))
    else:
        graph.add_edge(c.u, c.v, cost=cost, family=c.family, path=c.path, tail=c.u)


def _fork(graph: nx.Graph) -> nx.Graph:
    """A copy of ``graph`` to add edges to, sharing its edge-data dicts (which :func:`_add` never changes).

    networkx's ``copy`` rebuilds every data dict; here only the adjacency dicts are
    copied, so the scene graph that a query starts from stays as it was.
    """
    out = _new_graph()
    out.graph.update(graph.graph)
    out._node.update(graph._node)
    out._adj.update((u, dict(nbrs)) for u, nbrs in graph._adj.items())
    return out


def plan(scene: Scene, start=None, goal=None, *, verify: bool = True,
         resolution: Resolution | None = Resolution(), slack: float = 0.0, max_expansions: int | None = 1000,
         cache: bool = True, thorough: bool = False) -> Plan:
    """Minimum wheel-rotation path from ``start`` to ``goal`` among the scene's obstacles.

    Parameters
    ----------
    scene : mwr.Scene
        Robot and obstacles (validated: r > b, grown obstacles disjoint).
    start, goal : (x, y, θ), optional
        Default: the scene's own start and goal. Headings are wrapped to [−π, π] on input
        (the same pose; ``Plan.path`` starts with the wrapped heading and ends at the goal's,
        to rounding). A start or goal is free when ``scene.is_free`` says so: the
        tolerance of scene validation, ``mwr.scene.CONTACT_TOL``, relative.
    verify : bool
        Re-check the answer (collision, endpoint, cost) before returning it (default True).
    resolution : mwr.chain_search.Resolution or None
        Sampling of the bounded chain search run after the edge families
        (:mod:`mwr.completion`); ``None`` skips the search (polishing and the restarts
        from contacts still run).
    slack : float
        The chain search looks for chains cheaper than (1 + slack)·U, U the best cost so
        far (default 0: only strictly cheaper sampled chains).
    max_expansions : int or None
        Cap on the configurations one chain search expands (default 1000; None: no cap).
        A search stopped by it is reported as not exhaustive in the certificate. (At 200,
        adversarial scenes 25 and 36 stopped at the cap just short of chains 0.8 % and 0.4 %
        cheaper; random 10-obstacle scenes expand under 200 and are unaffected.)
    cache : bool
        Return the memoised plan of an identical earlier call (same scene content, query
        and options; the 64 most recent are kept). Plans are immutable, so this changes
        only the time; benchmarks pass False.
    thorough : bool
        Spend more time in the completion stage (:func:`mwr.completion.complete`): the
        penalised polish that lets free pieces change word and contacts slide past
        constraints active at the optimum, polishing of further sampled chains near the
        bound, and dropping contacts one at a time (default False; typically 2–10× the
        time of the completion stage; costs only go down).

    Returns
    -------
    Plan
        ``status`` "optimal" with the path and its :class:`~mwr.certificate.Certificate`,
        or "infeasible" with a ``reason`` (start or goal in collision). Invalid input
        raises the documented :mod:`mwr.errors` exception.

    Raises
    ------
    mwr.errors.ResourceLimitError
        An obstacle more than ``MAX_SCALE_RATIO`` b across (too large relative to b for
        double precision) in a query that the small-b limit (:func:`_limit_plan`, which
        plans such scenes) bounds only to worse than 1e-9 relative. Below that size,
        boundaries too long for the grids' caps are planned at the coarser spacing the cap
        gives, reported in ``counts["grid_spacing"]`` and the certificate
        (:func:`_check_grids`).

    Notes
    -----
    A scene whose numbers are far from O(1) (b outside ``FRAME_B`` or its obstacles
    centred more than ``FRAME_OFFSET``·b from the origin) is planned in the normalised
    frame p ↦ (p − c)/b (b = 1, the obstacles around the origin) and the answer is
    mapped back (:func:`_from_frame`); ``counts["frame"]`` then records b and c. Costs
    are invariant: a scene moved and scaled by s plans to s times the cost.
    """
    if not isinstance(scene, Scene):
        raise MwrError(f"scene: must be an mwr.Scene, got {type(scene).__name__}")
    q0 = _validate.wrapped_configuration(scene.start if start is None else start, "start")
    q1 = _validate.wrapped_configuration(scene.goal if goal is None else goal, "goal")
    for name, q in (("start", q0), ("goal", q1)):
        if not scene.is_free(q):          # the scene's one rule for a touching start or goal (mwr.scene.CONTACT_TOL)
            m = float(scene.clearance(np.array(q[:2])))
            return Plan("infeasible", math.inf, None, nx.Graph(),
                        reason=f"{name} {q} is in collision (clearance {m:.3g} < 0)")
    huge = _beyond_precision(scene)
    if huge is not None:
        return _limit_plan(scene, q0, q1, huge)
    capped = _check_grids(scene, resolution)
    options = dict(verify=verify, resolution=resolution, slack=slack, max_expansions=max_expansions, cache=cache,
                   thorough=bool(thorough))
    frame = _frame(scene)
    if frame is None:
        out = _plan(scene, q0, q1, **options)
    else:
        norm, centre, unit = frame
        out = _from_frame(_plan(norm, _to_frame(q0, centre, unit), _to_frame(q1, centre, unit), **options),
                          scene, norm, q0, q1, centre, unit)
    if capped:                           # the resolution the answer had where a cap bound (scene units)
        cert = None if out.certificate is None else replace(out.certificate, grid_spacing=capped)
        out = replace(out, counts={**out.counts, "grid_spacing": capped}, certificate=cert)
    return out


def _plan(scene: Scene, q0, q1, *, verify: bool, resolution, slack: float, max_expansions, cache: bool,
          thorough: bool = False) -> Plan:
    """:func:`plan` for validated, wrapped and free q0, q1 in the frame the scene is given in."""
    t_start = time.perf_counter()
    for name, q in (("start", q0), ("goal", q1)):
        if not scene.is_free(q):
            m = float(scene.clearance(np.array(q[:2])))
            return Plan("infeasible", math.inf, None, nx.Graph(),
                        reason=f"{name} {q} is in collision (clearance {m:.3g} < 0)")
    key = _plan_key(scene, q0, q1, verify, resolution, slack, max_expansions, thorough) if cache else None
    hit = _PLANS.get(key) if key is not None else None
    if hit is not None:
        return hit
    fam = _families_bounded(scene, q0, q1)
    if fam.path is None:
        return Plan("infeasible", math.inf, None, fam.graph, reason="no path in the graph (no free edge chain)",
                    counts=fam.counts)
    t4 = time.perf_counter()
    done = complete(scene, fam.path, q0, q1, resolution=resolution, slack=slack, max_expansions=max_expansions,
                    families=lambda qa, qb: _families_bounded(scene, qa, qb).path, thorough=thorough)
    path = done.path
    t5 = time.perf_counter()
    if verify:
        _verify(path, scene, q1)
    jps = tuple(jump_points(path, scene))
    t6 = time.perf_counter()
    timings = {**fam.timings, "families": t4 - t_start, **done.timings, "verify": t6 - t5, "total": t6 - t_start}
    out = Plan("optimal", path.cost, path, fam.graph, jps, timings=timings, counts=fam.counts,
               certificate=done.certificate(jps))
    if key is not None:
        if len(_PLANS) >= 64:
            _PLANS.pop(next(iter(_PLANS)))
        _PLANS[key] = out
    return out


_PLANS: dict = {}

# --- the normalised frame ---------------------------------------------------------------------------
FRAME_B = (0.1, 10.0)
"""A scene is planned as given when b is in this range and its centre is within FRAME_OFFSET·b of the origin."""
FRAME_OFFSET = 1e3
_FRAMES: dict = {}


def _frame(scene: Scene):
    """(normalised scene, centre c, unit b) for a scene whose numbers are far from O(1), else None.

    The normalised scene is the image of the scene under p ↦ (p − c)/b, with c the centre
    of the obstacles' bounding boxes: b = 1 and the obstacles around the origin, so the
    planner's absolute tolerances (1e-9 at junctions and in the collision check) mean the
    same for every scale and position. Headings are unchanged; no rotation is applied
    (it would not change the numbers' magnitudes). A scene that cannot be scaled (a
    shape without a JSON form or a ``scaled`` method) is planned as given.
    """
    hit = _FRAMES.get(id(scene))
    if hit is not None and hit[0] is scene:
        return hit[1]
    b = scene.robot.b
    if scene.obstacles:
        boxes = np.array([o.bounding_box() for o in scene.obstacles])
        centre = (0.5 * (boxes[:, 0].min() + boxes[:, 2].max()), 0.5 * (boxes[:, 1].min() + boxes[:, 3].max()))
    else:
        centre = (0.0, 0.0)
    centre = (float(centre[0]), float(centre[1]))
    frame = None
    if not (FRAME_B[0] <= b <= FRAME_B[1]) or math.hypot(*centre) > FRAME_OFFSET * b:
        try:
            frame = (_scene_in_frame(scene, centre, b), centre, b)
        except MwrError:
            frame = None
    if len(_FRAMES) > 32:
        _FRAMES.clear()
    _FRAMES[id(scene)] = (scene, frame)
    return frame


def _scene_in_frame(scene: Scene, centre, unit: float) -> Scene:
    """The scene's robot and obstacles under p ↦ (p − centre)/unit (no query)."""
    return Scene(Robot(scene.robot.b / unit, scene.robot.r / unit),
                 [_shape_to_frame(o, centre, unit, i) for i, o in enumerate(scene.obstacles)])


def _shape_to_frame(shape, centre, b: float, i: int):
    from .scene import _scale_shape

    return _scale_shape(shape.moved(0.0, (-centre[0], -centre[1])), 1.0 / b, f"obstacle {i}")


def _to_frame(q, centre, b: float):
    return ((q[0] - centre[0]) / b, (q[1] - centre[1]) / b, q[2])


def _point_from_frame(p, centre, b: float):
    return (centre[0] + b * float(p[0]), centre[1] + b * float(p[1]))


def _from_frame(out: Plan, scene: Scene, norm: Scene, q0, q1, centre, b: float) -> Plan:
    """The plan of the normalised scene mapped back: path, cost, jump points and certificate costs.

    ``graph`` is mapped too (:func:`_graph_from_frame`); the certificate's ``chain`` stays
    in the normalised frame (recorded in ``counts["frame"]`` as the unit b and the centre
    c: p = c + b·p'), and the jump points' ``free_piece`` is None (its costate is the
    normalised frame's).
    """
    counts = {**out.counts, "frame": {"unit": b, "centre": centre}}
    if out.path is None:
        return Plan(out.status, out.cost, None, out.graph, (), out.reason, out.timings, counts, out.certificate)
    segs = []
    q = out.path.junctions
    for k, g in enumerate(out.path.segments):
        if isinstance(g, BoundarySegment):
            G = scene.grown(g.obstacle)
            s0, _ = G.nearest(np.array([_point_from_frame(q[k], centre, b)]))
            segs.append(BoundarySegment(G, float(np.ravel(s0)[0]), g.ds * b, g.heading_class, g.obstacle))
        else:
            segs.append(g.scaled(b))
    path = Path(tuple(q0), tuple(segs), scene.robot.b)
    e = path.end
    gap = max(abs(e[0] - q1[0]), abs(e[1] - q1[1]))
    if gap > 1e-9 * (1.0 + max(abs(q1[0]), abs(q1[1]), path.cost)) or abs(wrap_angle(e[2] - q1[2])) > 1e-9:
        raise MwrError(f"internal: the plan mapped back from the normalised frame ends {gap:.3g} away from the goal")
    jps = []
    for jp in out.jump_points:
        p = _point_from_frame(jp.point, centre, b)
        s_j, _ = scene.grown(jp.obstacle).nearest(np.array([p]))
        jps.append(replace(jp, s=float(np.ravel(s_j)[0]), point=p, free_piece=None,
                           lambda3=None if jp.lambda3 is None else jp.lambda3 * b))
    cert = out.certificate
    if cert is not None:
        cert = replace(cert, families_cost=cert.families_cost * b, polished_cost=cert.polished_cost * b,
                       search_cost=cert.search_cost * b, final_cost=path.cost, bound=cert.bound * b,
                       max_lambda3=cert.max_lambda3 * b, limit_gap=cert.limit_gap * b)
    graph = _graph_from_frame(out.graph, scene, norm, q0, q1, centre, b)
    return Plan(out.status, path.cost, path, graph, tuple(jps), out.reason, out.timings, counts, cert)


def _graph_from_frame(graph: nx.Graph, scene: Scene, norm: Scene, q0, q1, centre, b: float) -> nx.Graph:
    """The normalised plan's graph mapped back: vertices re-located on the scene's boundaries, edge paths mapped.

    Each vertex and each boundary piece's start becomes the nearest point of the scene's
    ∂P_j to its mapped point (one batched ``nearest`` per obstacle); edge costs scale by b.
    """
    want: dict[int, dict] = {}                 # obstacle -> {normalised point: original arc length}
    vertices = [x for x in graph.nodes if isinstance(x, Vertex)]
    vpoint = {}
    for j in {x.obstacle for x in vertices}:
        mine = [x for x in vertices if x.obstacle == j]
        pts = np.atleast_2d(norm.grown(j).point(np.array([x.s for x in mine])))
        for x, p in zip(mine, pts):
            vpoint[x] = (float(p[0]), float(p[1]))
            want.setdefault(j, {})[vpoint[x]] = None
    for _, _, data in graph.edges(data=True):
        q = data["path"].junctions
        for k, g in enumerate(data["path"].segments):
            if isinstance(g, BoundarySegment):
                want.setdefault(g.obstacle, {})[(float(q[k][0]), float(q[k][1]))] = None
    for j, table in want.items():
        keys = list(table)
        s_orig, _ = scene.grown(j).nearest(np.array([_point_from_frame(p, centre, b) for p in keys]))
        table.update(zip(keys, (float(v) for v in np.ravel(s_orig))))
    node = {x: Vertex(x.obstacle, want[x.obstacle][vpoint[x]], x.c) if isinstance(x, Vertex) else x
            for x in graph.nodes}
    out = nx.Graph()
    out.add_nodes_from(node.values())
    for u, v, data in graph.edges(data=True):
        path = data["path"]
        q = path.junctions
        segs = []
        for k, g in enumerate(path.segments):
            if isinstance(g, BoundarySegment):
                s0 = want[g.obstacle][(float(q[k][0]), float(q[k][1]))]
                segs.append(BoundarySegment(scene.grown(g.obstacle), s0, g.ds * b, g.heading_class, g.obstacle))
            else:
                segs.append(g.scaled(b))
        tail = data["tail"]
        x, y = _point_from_frame(path.start, centre, b)
        start = {"I": q0, "G": q1}.get(tail, (x, y, float(path.start[2]))) if isinstance(tail, str) \
            else (x, y, float(path.start[2]))
        out.add_edge(node[u], node[v], cost=data["cost"] * b, family=data["family"],
                     path=Path(tuple(start), tuple(segs), scene.robot.b), tail=node[tail])
    return nx.freeze(out)


def _check_grids(scene: Scene, resolution) -> dict:
    """The spacings of the planner's boundary grids on the obstacles where a stated cap bound them (scene units).

    Returns {obstacle: {grid: spacing}}, only the obstacles and grids whose cap bound:
    ``"jumps"`` (the E5/E9 jump grid and the touch bounds, b/8 below
    ``mwr.graph.jumps.MAX_GRID_POINTS``), ``"equal_angle"`` (the E3 seeds, b/16, with two
    or more obstacles), ``"chain_search"`` (``resolution.samples_per_b`` per b below
    ``mwr.chain_search.MAX_SAMPLES``) and ``"detour"`` (the chain search's inscribed
    polygons, b/2 along curved pieces below ``mwr.detour.MAX_VERTICES``; a lower bound at
    any spacing, so it does not change the answer, only the search's speed). Empty for
    every scene whose boundaries are under about 250 b around (the detour's cap, on curved
    boundaries other than discs; 2048 b for the chain search at its default resolution).

    Scenes with an obstacle beyond :data:`MAX_SCALE_RATIO` b are planned by the limit
    (:func:`_limit_plan`) and never reach this.
    """
    from .chain_search import MAX_SAMPLES
    from .detour import MAX_VERTICES
    from .graph.jumps import grid_capped, grid_size

    b = scene.robot.b
    out: dict = {}
    for j in range(len(scene.obstacles)):
        g = scene.grown(j)
        length = g.length
        mine = {}
        if grid_capped(length, b, 8):
            mine["jumps"] = length / grid_size(length, b, 8)
        if len(scene.obstacles) > 1 and grid_capped(length, b, 16):
            mine["equal_angle"] = length / grid_size(length, b, 16)
        if resolution is not None and resolution.samples(length, b) == MAX_SAMPLES \
                and resolution.spacing(length, b) > b / resolution.samples_per_b:
            mine["chain_search"] = resolution.spacing(length, b)
        curved = sum(piece.length for piece in g._pieces if piece.kind != "flat")
        room = max(MAX_VERTICES - len(g._pieces), len(g._pieces))
        if resolution is not None and curved / (0.5 * b) > room and not isinstance(scene.obstacles[j], Disc):
            mine["detour"] = curved / room
        if mine:
            out[j] = mine
    return out


MAX_SCALE_RATIO = 1e7
"""Largest size of a grown obstacle (its bounding box's diagonal + 2r), in half axles b.

In the frame where b = 1 a coordinate X carries a rounding of about 1.1e-16·X, and the RS
words' angles lose more (an arccos near 1 keeps only ~1e-8), while the junction and
collision tolerances are 1e-9 there. Measured on one disc of radius R with b = 0.5,
r = 0.6, start and goal 1.2 R from its centre: R = 2e7 (1.1e8 b across by this measure)
plans, R = 5e7 (2.8e8 b) fails to join its pieces; the cap leaves a factor of 11.
Scenes with a larger obstacle are planned by the small-b limit (:func:`_limit_plan`).
``tests/test_resolution_caps.py`` checks both sides of the cap.
"""


def _beyond_precision(scene: Scene):
    """(index, size) of the first obstacle more than :data:`MAX_SCALE_RATIO` b across, else None."""
    b = scene.robot.b
    for j, ob in enumerate(scene.obstacles):
        x0, y0, x1, y1 = ob.bounding_box()
        size = math.hypot(x1 - x0, y1 - y0) + 2.0 * scene.robot.r       # the grown obstacle's diameter, at most
        if not size <= MAX_SCALE_RATIO * b:
            return j, size
    return None


_LIMIT_ON_BOUNDARY = 1e-10     # frame units: a terminal this close to ∂P_j starts on it (the junction tolerance)


def _limit_plan(scene: Scene, q0, q1, huge) -> Plan:
    """:func:`plan` for a scene with an obstacle beyond :data:`MAX_SCALE_RATIO` b: the small-b limit (:mod:`mwr.limit`).

    Planned in the frame p ↦ (p − c)/L (L the extent of the obstacles and terminals, c its
    centre: coordinates O(1), b/L tiny) and mapped back. The answer is the Euclidean
    shortest path of the centre with rotations in place at its ends; every path costs at
    least its length E, so the plan is within ``certificate.limit_gap`` = cost − E of the
    optimum. Where that gap exceeds ``mwr.limit.GAP_REL``·E (start and goal within about
    1e9 b of each other next to such an obstacle) the query is refused.

    Raises
    ------
    mwr.errors.ResourceLimitError
        The limit's gap is above ``GAP_REL``·E for this query, or a terminal lies inside a
        grown obstacle (within the scene's rounding allowance) by more than 1e-10 of the
        scene's extent.
    """
    from .chain import Chain
    from .errors import ResourceLimitError
    from .limit import GAP_REL, limit_path

    t0 = time.perf_counter()
    j, size = huge
    b, r = scene.robot.b, scene.robot.r
    boxes = np.array([ob.bounding_box() for ob in scene.obstacles] + [(q[0], q[1], q[0], q[1]) for q in (q0, q1)],
                     dtype=float)
    lo, hi = boxes[:, :2].min(axis=0), boxes[:, 2:].max(axis=0)
    centre = (float(0.5 * (lo[0] + hi[0])), float(0.5 * (lo[1] + hi[1])))
    unit = float(max(hi - lo)) + 2.0 * r
    norm = _scene_in_frame(scene, centre, unit)
    f0, f1 = _to_frame(q0, centre, unit), _to_frame(q1, centre, unit)
    # a terminal within the junction tolerance of ∂P_j is on it; one deeper inside (the scene's rounding
    # allowance CONTACT_TOL·max(r, |x|, |y|) admits up to 1e-6 at 1e6 from the origin) has no exact path round P_j
    for name, q in (("start", f0), ("goal", f1)):
        depth = -float(norm.clearance(np.array(q[:2])))
        if depth > _LIMIT_ON_BOUNDARY:
            raise ResourceLimitError(
                f"{name}: it is {depth * unit:.3g} inside a grown obstacle (within the scene's rounding allowance), "
                f"deeper than the small-b limit's {_LIMIT_ON_BOUNDARY:.0e} of the scene's extent for a start on "
                f"the boundary (obstacle {j} is beyond mwr.planner.MAX_SCALE_RATIO b)")
    found = limit_path(norm, f0, f1, on_boundary=_LIMIT_ON_BOUNDARY)
    counts = {"limit": {"obstacle": j, "size_in_b": size / b}}
    if found is None:
        return Plan("infeasible", math.inf, None, nx.Graph(), counts=counts,
                    reason="no path: the goal cannot be reached by the robot's centre (small-b limit)")
    if not found.gap <= GAP_REL * found.length:
        raise ResourceLimitError(
            f"obstacle {j}: its grown boundary is {size:.4g} across, {size / b:.3g} half axles (b = {b:.4g}), beyond "
            f"the {MAX_SCALE_RATIO:.0e} b that double precision resolves (mwr.planner.MAX_SCALE_RATIO); the small-b "
            f"limit bounds this query's optimum only to {found.gap / found.length:.2g} relative (it needs "
            f"≤ {GAP_REL:.0e}: start and goal farther apart)")
    _verify(found.path, norm, f1)
    nan = math.nan
    cert = Certificate(families_cost=nan, polished_cost=nan, search_cost=math.inf, final_cost=found.path.cost,
                       source="limit", resolution=None, bound=nan, exhaustive=False, configurations=0, tube=0,
                       expanded=0, checked=0, chain=Chain(tuple(f0), tuple(f1), ()), gradient_norm=nan,
                       max_tangent_error=nan, max_lambda3=nan, max_residual=nan, max_abs_phi=nan,
                       limit_gap=found.gap)
    t = time.perf_counter() - t0
    out = Plan("optimal", found.path.cost, found.path, nx.Graph(), (), timings={"limit": t, "total": t},
               counts=counts, certificate=cert)
    return _from_frame(out, scene, norm, q0, q1, centre, unit)


def _plan_key(scene: Scene, q0, q1, *options):
    """The memo key of a query: the scene's JSON form (None where it has none, e.g. a SupportShape), query, options."""
    try:
        text = scene.to_json()
    except (MwrError, TypeError, ValueError):
        return None
    return (text, tuple(q0), tuple(q1), options)


@dataclass(frozen=True)
class _Families:
    """The edge families' answer to one query: the graph's shortest path (None: none), the graph, counts, timings."""

    path: Path | None
    graph: nx.Graph
    counts: dict
    timings: dict


def _families(scene: Scene, q0, q1, subset=None, cap: float = math.inf, touches_p=None, pairs=None) -> _Families:
    """The visibility-graph query of the module docstring (the families E1–E9 and the graph search).

    With ``subset`` (sorted obstacle indices) the graph is built on those obstacles only
    (pair edges among them, terminal edges to them; collisions are still checked against
    every obstacle), and every bound that decides which candidates are generated is
    capped at ``cap``; with ``pairs`` too, only those pairs' edges are built. If every
    obstacle that a path of cost ≤ ``cap`` can touch is in ``subset``, every pair whose
    edges such a path can use is in ``pairs``, and the answer costs ≤ ``cap``, it is the
    answer of the whole graph (:func:`_families_bounded`).
    """
    t_start = time.perf_counter()
    b = scene.robot.b
    sg = build_graph(scene) if subset is None else _scene_graph(scene, subset, pairs)
    t1 = time.perf_counter()

    members = range(len(scene.obstacles)) if subset is None else subset
    boundaries = [(j, scene.grown(j)) for j in members]
    graph = _fork(sg.graph)
    to_goal = _to_goal(scene, q0, q1)
    # a path touching P_j costs at least the length of its centre's trace through ∂P_j (_touch_bound):
    # the E5 C S edges are built only for obstacles that a path cheaper than the free direct words can touch
    touches_p = touches_p or _touch_test(scene, b, q0, q1)
    direct = CandidatePool.of(direct_edges(q0, q1, b))
    first_direct = _admit(graph, direct, scene, b, q0, q1, math.inf, None, heuristic=to_goal)
    reach = [(j, g) for j, g in boundaries if touches_p(j, min(first_direct.cost, cap))]
    terminals = CandidatePool.joined(terminal_pools([("I", q0), ("G", q1)], reach, b))
    first = _admit(graph, terminals, scene, b, q0, q1, first_direct.cost, first_direct.nodes, heuristic=to_goal)
    ub = min(first.cost, cap)
    t2 = time.perf_counter()

    # generic E5 (first variation, mwr.graph.jumps) only where a path touching P_j can beat ub, then
    # E8 (contacts) where one can beat the cost after E5
    tasks = [(name, q, j, g, other) for j, g in boundaries if touches_p(j, ub)
             for name, q, other in (("I", q0, q1), ("G", q1, q0))]
    skipped = len(boundaries) - len(tasks) // 2
    grid = {}                                  # RS costs to the jump grids, shared by E5 and E9
    jumps = jump_pool(tasks, b, bound=ub + 1e-9, cache=grid)
    second_jumps = _admit(graph, jumps, scene, b, q0, q1, first.cost, first.nodes, heuristic=to_goal)
    ub_j = min(second_jumps.cost, cap)
    contacts = []
    for j, g in boundaries:
        if touches_p(j, ub_j):
            for name, q, other, oname in (("I", q0, q1, "G"), ("G", q1, q0, "I")):
                contacts += contact_edges(name, q, j, g, b, other=(oname, other), bound=ub_j + 1e-9,
                                          boundaries=boundaries)
    contacts = CandidatePool.of(contacts)
    second = _admit(graph, contacts, scene, b, q0, q1, second_jumps.cost, second_jumps.nodes, heuristic=to_goal)
    # E9 touches (mwr.graph.touches) against the second search's cost
    ub2 = min(second.cost, cap)
    near = [(j, g) for j, g in boundaries if touches_p(j, ub2)]
    touches = (touch_edges(q0, q1, near, b, ub2, lambda paths: _paths_free(paths, scene), scene=scene, cache=grid,
                           free_segments=lambda *rows: _segments_free(*rows, scene))
               if near else [])
    touches = CandidatePool.of(touches)
    third = _admit(graph, touches, scene, b, q0, q1, second.cost, second.nodes, heuristic=to_goal)
    nodes = third.nodes
    t3 = time.perf_counter()

    stages = (first_direct, first, second_jumps, second, third)
    kept = [c for st in stages for c in st.kept]
    e4 = list(sg.boundary) + [c for st in stages for c in st.boundary]
    counts = dict(sg.counts)
    counts["E4"] = (len(e4), len(e4))
    for fam in ("E5", "E8", "E9", "E6", "E7"):
        counts[fam] = (sum(int(np.sum(p.family == fam)) for p in (direct, terminals, jumps, contacts, touches)),
                       sum(c.family == fam for c in kept))
    counts["unchecked"] = sum(st.unchecked for st in stages)
    counts["vertices"] = sum(isinstance(v, Vertex) for v in graph.nodes)
    counts["obstacles_pruned"] = skipped
    path = None if nodes is None else _assemble(graph, nodes, q0, b).simplified(tol=0.0)
    t4 = time.perf_counter()
    timings = {"scene_graph": t1 - t_start, "query_edges": t2 - t1, "graph": t3 - t2, "search": t4 - t3}
    return _Families(path, nx.freeze(graph), counts, timings)


def _useful_pairs(scene: Scene, subset, q0, q1, bound: float) -> list[tuple[int, int]]:
    """The pairs j < k of ``subset`` whose edges a path from q0 to q1 of cost ≤ ``bound`` can use.

    Such a path's centre passes a point a of ∂P_j and then a point z of ∂P_k (or z, then a),
    so its cost is at least |p0 − a| + |a − z| + |z − p1|; with ∂P_i inside the disc
    D_i = (c_i, R_i) about its bounding box (the box of O_i, half diagonal plus r), that is
    at least (|p0 − c_j| − R_j)⁺ + (|c_j − c_k| − R_j − R_k)⁺ + (|c_k − p1| − R_k)⁺. Pairs
    whose bound (the smaller of the two orders) exceeds ``bound`` are left out: their
    edges are on no such path, and the E4 edges between the remaining vertices of a
    boundary are the chains of the full graph's E4 edges through the vertices left out.
    """
    idx = np.asarray(subset, dtype=int)
    if len(idx) < 2:
        return []
    box = np.array([scene.obstacles[j].bounding_box() for j in idx.tolist()], dtype=float)
    c = 0.5 * (box[:, :2] + box[:, 2:])
    R = 0.5 * np.hypot(box[:, 2] - box[:, 0], box[:, 3] - box[:, 1]) + scene.robot.r
    R = R * (1.0 + 1e-12) + 1e-12
    d0 = np.maximum(0.0, np.hypot(*(c - np.asarray(q0[:2], dtype=float)).T) - R)
    d1 = np.maximum(0.0, np.hypot(*(c - np.asarray(q1[:2], dtype=float)).T) - R)
    a, z = np.triu_indices(len(idx), 1)
    gap = np.maximum(0.0, np.hypot(*(c[a] - c[z]).T) - R[a] - R[z])
    lower = gap + np.minimum(d0[a] + d1[z], d0[z] + d1[a])
    keep = lower <= bound + 1e-9 * (1.0 + bound)
    return list(zip(idx[a[keep]].tolist(), idx[z[keep]].tolist()))


RESTRICT_ABOVE = 16
"""Scenes with more obstacles than this are queried on the obstacles a cheap enough path can touch
(:func:`_families_bounded`); smaller ones on the whole scene graph (the same answer, fewer graphs)."""
_FIRST_BOUND = (1.02, 0.5)
"""The first bound of :func:`_families_bounded`: 1.02 times the RS distance plus b/2."""
_GROW = 1.25
"""Without an answer below the bound, :func:`_families_bounded` multiplies it by this."""


def _families_bounded(scene: Scene, q0, q1) -> _Families:
    """:func:`_families` on the obstacles that a path of bounded cost can touch, with the bound raised until it holds.

    Let U be a bound and T(U) the obstacles that a path from q0 to q1 of cost ≤ U can
    touch (:func:`_touch_test`: its centre's trace must reach ∂P_j, which costs at
    least the shortest curve from p_0 to p_1 through ∂P_j). Every path of the full
    graph of cost ≤ U runs along and between obstacles of T(U) only, and every bound
    that decides which candidate edges the families generate is at least the answer's
    cost; so if the graph on T(U), with those bounds capped at U, answers with a cost
    C ≤ U, then C is the full graph's answer (a cheaper full path would use only edges
    that the restricted graph has). Otherwise U becomes C (a feasible cost: one more
    round then succeeds) or, without an answer, 1.25 U, until T(U) is every obstacle. The
    first U is 1.02 times the RS distance plus b/2: tight, so that the last round's T(U)
    is about T(answer), the least set any such argument needs. Within T(U) only the
    pairs whose edges a path of cost ≤ U can use are built (:func:`_useful_pairs`). The pair edges are computed once per
    scene, for the pairs a query needs (:class:`_PairStore`), so growing T(U) adds only
    the new pairs. Scenes of at most :data:`RESTRICT_ABOVE` obstacles use the whole graph.
    """
    n = len(scene.obstacles)
    if n <= RESTRICT_ABOVE:
        return _families(scene, q0, q1)
    b = scene.robot.b
    touches_p = _touch_test(scene, b, q0, q1)
    rs = float(np.asarray(free_distance(np.asarray(q0, dtype=float), np.asarray(q1, dtype=float), b)).ravel()[0])
    bound = _FIRST_BOUND[0] * rs + _FIRST_BOUND[1] * b
    while True:
        subset = tuple(j for j in range(n) if touches_p(j, bound))
        if len(subset) == n:
            return _families(scene, q0, q1, touches_p=touches_p)
        fam = _families(scene, q0, q1, subset=subset, cap=bound, touches_p=touches_p,
                        pairs=_useful_pairs(scene, subset, q0, q1, bound))
        if fam.path is not None and fam.path.cost <= bound:
            fam.counts["bound"] = bound
            return fam
        bound = fam.path.cost if fam.path is not None else _GROW * bound


def _graph(candidates: list[Candidate], scene: Scene, b: float) -> tuple[nx.Graph, list[_BoundaryEdge]]:
    """The graph of the given free candidates plus the E4 boundary edges between their vertices (paths on demand)."""
    graph = _new_graph()
    graph.add_nodes_from(["I", "G"])
    for c in candidates:
        _add(graph, c)
    by_obstacle: dict = {}
    for v in graph.nodes:
        if isinstance(v, Vertex):
            by_obstacle.setdefault(v.obstacle, []).append(v)
    e4 = []
    for j in sorted(by_obstacle):
        e4 += _boundary_edges(j, scene.grown(j), by_obstacle[j], b)
    for c in e4:
        _add(graph, c)
    return graph, e4


def _touch_bound(g, b: float, q0, q1) -> float:
    """A lower bound of the cost of any path from q0 to q1 whose centre touches ∂P.

    The cost is at least the length of the centre's trace (cost rate max(|v|, b|ω|) ≥ |v|),
    which avoids the interior of P: at least min over γ(s) ∈ ∂P of the shortest distances
    around P from p0 and from p1 (:func:`~mwr.graph.geodesic.geodesic_to_boundary`). That
    function of the arc length is 2-Lipschitz, so its minimum over the jump grid
    (spacing h) minus h bounds it below.
    """
    s, pose = _grid_poses(g, b)
    h = g.length / len(s)
    d = geodesic_to_boundary(g, q0, s, pose) + geodesic_to_boundary(g, q1, s, pose)
    return float(d.min()) - h


def _touch_test(scene: Scene, b: float, q0, q1):
    """``can(j, cost)``: whether a path from q0 to q1 touching ∂P_j can cost at most ``cost`` (+1e-9).

    First by the straight-line version of :func:`_touch_bound` (min over the jump grid of
    |p0 − γ| + |γ − p1|, minus h: also 2-Lipschitz, and below the geodesic), and only
    where that cannot decide by :func:`_touch_bound` itself; both are kept per obstacle.
    """
    cheap: dict = {}
    exact: dict = {}
    p0, p1 = np.asarray(q0[:2], dtype=float), np.asarray(q1[:2], dtype=float)

    def can(j: int, cost: float) -> bool:
        g = scene.grown(j)
        if j not in cheap:
            s, pose = _grid_poses(g, b)
            d = np.hypot(*(pose[:, :2] - p0).T) + np.hypot(*(pose[:, :2] - p1).T)
            cheap[j] = float(d.min()) - g.length / len(s)
        if cheap[j] > cost + 1e-9:
            return False
        if math.isinf(cost):
            return True
        if j not in exact:
            exact[j] = _touch_bound(g, b, q0, q1)
        return exact[j] <= cost + 1e-9
    return can


def _extend(graph: nx.Graph, candidates: list[Candidate], scene: Scene, b: float) -> list[Candidate]:
    """Add free candidates to the graph, and E4 edges from each new vertex to its neighbours on ∂P.

    Each new vertex is joined to the previous and the next vertex of its obstacle and
    heading class (counter-clockwise, as in :func:`~mwr.graph.edges.boundary_edges`). The
    E4 edges already there stay: an edge between two vertices that are no longer
    consecutive is still a motion along ∂P (through the new vertex), of the same cost as
    the chain of the new edges, so the shortest paths are those of the full E4 set.
    """
    before = {v for v in graph.nodes if isinstance(v, Vertex)}
    for c in candidates:
        _add(graph, c)
    groups: dict = {}
    for v in graph.nodes:
        if isinstance(v, Vertex):
            groups.setdefault((v.obstacle, v.c), []).append(v)
    e4 = []
    for (j, c), vs in groups.items():
        if len(vs) < 2 or all(v in before for v in vs):
            continue
        vs.sort(key=lambda v: v.s)
        bj = scene.grown(j)
        pairs = set()
        for i, v in enumerate(vs):
            if v not in before:
                pairs.add((vs[i - 1], v))
                pairs.add((v, vs[(i + 1) % len(vs)]))
        e4 += [_BoundaryEdge(a, z, j, bj, b) for a, z in sorted(pairs)]
    for c in e4:
        _add(graph, c)
    return e4


@dataclass(frozen=True)
class _Admitted:
    """What :func:`_admit` added: the free candidates, their E4 edges, the shortest path after, how many were skipped."""

    kept: tuple[Candidate, ...]
    boundary: tuple[Candidate, ...]
    cost: float
    nodes: list | None
    unchecked: int


_JUNCTION_TOL = 1e-9          # the largest gap between consecutive edges that _assemble accepts


def _through_bound(pool: CandidatePool, q0, q1, b: float) -> np.ndarray:
    """A lower bound of the cost of every I → G path of the graph that uses each candidate edge.

    Such a path runs from q_I to one end of the edge, along it, and from the other end
    to q_G; each part costs at least the obstacle-free optimum between its end
    configurations, the RS distance d (docs/theory.md, "Model and cost"): the bound is
    ``cost + min(d(q_I, start) + d(end, q_G), d(q_I, end) + d(start, q_G))``. Consecutive
    edges of a graph path meet only to within ``_JUNCTION_TOL``, and d grows like
    √(b·gap) there (a sideways shift), so 1e-3·√b — ten such gaps of the largest size
    — is taken off.
    """
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    start, end = pool.start, pool.end
    n = len(pool)
    # a shortest path leaves q_I at once and reaches q_G last: an edge at either runs in one direction only
    at_start = np.all(start == q0, axis=1)
    at_goal = np.all(start == q1, axis=1) & ~at_start
    i_a, i_b = np.nonzero(at_start)[0], np.nonzero(at_goal)[0]
    i_c = np.nonzero(~at_start & ~at_goal)[0]
    Q0, Q1 = np.broadcast_to(q0, (len(i_c), 3)), np.broadcast_to(q1, (len(i_c), 3))
    # one RS call: (end, q_G) for edges from q_I, (q_I, end) for edges from q_G, all four for the others
    pairs = [(end[i_a], np.broadcast_to(q1, (len(i_a), 3))), (np.broadcast_to(q0, (len(i_b), 3)), end[i_b]),
             (Q0, start[i_c]), (end[i_c], Q1), (Q0, end[i_c]), (start[i_c], Q1)]
    d = free_distance(np.concatenate([p for p, _ in pairs]), np.concatenate([q for _, q in pairs]), b)
    cut = np.cumsum([0] + [len(p) for p, _ in pairs])
    part = [d[cut[i]:cut[i + 1]] for i in range(len(pairs))]
    via = np.empty(n)
    via[i_a], via[i_b] = part[0], part[1]
    via[i_c] = np.minimum(part[2] + part[3], part[4] + part[5])
    # a gap g between edges changes d by about 2√2·√(b·g) < √(10·b·g); ten gaps of the largest size
    return pool.cost + via - 10.0 * math.sqrt(10.0 * b * _JUNCTION_TOL)


def _admit(graph: nx.Graph, pool: CandidatePool, scene: Scene, b: float, q0, q1, cost: float, nodes,
           first: int = 32, heuristic=None) -> _Admitted:
    """Add the free candidates of ``pool`` that can shorten the I → G path of ``graph`` (cost ``cost``).

    Candidates are checked by the exact collision test in increasing order of
    :func:`_through_bound`, in chunks of ``first``, 2·``first``, …; after each chunk the
    free ones join the graph (with their E4 edges, :func:`_extend`) and the shortest path
    is searched again. Checking stops at the first candidate whose bound exceeds the
    current shortest cost: every edge of a cheaper path has a bound below that path's
    cost, so the candidates left out cannot change the answer (they are counted as
    ``unchecked``, and neither built nor put in the graph).
    """
    if not len(pool):
        return _Admitted((), (), cost, nodes, 0)
    bound = _through_bound(pool, q0, q1, b)
    order = np.argsort(bound, kind="stable")
    kept, e4 = [], []
    i, size = 0, first
    while i < len(order) and bound[order[i]] <= cost + 1e-9:
        take = order[i:i + size]
        take = take[bound[take] <= cost + 1e-9]
        cands = pool.build(take)
        ok = _paths_free([c.path for c in cands], scene)
        new = [_goal_last(c) for c, f in zip(cands, ok) if f]
        i += len(take)
        size *= 2
        if new:
            kept += new
            e4 += _extend(graph, new, scene, b)
            cost, nodes = _shortest(graph, heuristic)
    return _Admitted(tuple(kept), tuple(e4), cost, nodes, len(order) - i)


def _goal_last(c: Candidate) -> Candidate:
    """Edges built from the goal outwards (or towards the start) read in the direction I → … → G."""
    if c.u == "G":
        return Candidate(c.v, "G", c.path.reversed(), c.family)
    if c.v == "I":
        return Candidate("I", c.u, c.path.reversed(), c.family)
    return c


def _shortest(graph: nx.Graph, heuristic=None) -> tuple[float, list | None]:
    """(cost, nodes) of the shortest I → G path, (inf, None) when there is none.

    Dijkstra with a binary heap, or A* with ``heuristic(node)``, a consistent lower bound
    of the cost to G (:func:`_to_goal`). Written out rather than networkx's: the query
    searches its graph several times, and the plain loop over the adjacency dicts takes
    half the time.
    """
    adj = graph._adj
    if "I" not in adj or "G" not in adj:
        return math.inf, None
    h = heuristic or (lambda v: 0.0)
    dist = {"I": 0.0}
    prev: dict = {}
    done = set()
    heap = [(h("I"), 0, 0.0, "I")]
    tick = 1
    while heap:
        _, _, d, u = heapq.heappop(heap)
        if u in done:
            continue
        if u == "G":
            nodes = ["G"]
            while nodes[-1] != "I":
                nodes.append(prev[nodes[-1]])
            return float(d), nodes[::-1]
        done.add(u)
        for v, data in adj[u].items():
            nd = d + data["cost"]
            if v not in done and nd < dist.get(v, math.inf):
                dist[v] = nd
                prev[v] = u
                heapq.heappush(heap, (nd + h(v), tick, nd, v))
                tick += 1
    return math.inf, None


def _to_goal(scene: Scene, q0, q1):
    """A* heuristic: the straight distance from a node to the goal's position (memoised per node).

    Consistent: an edge costs at least the length of its centre's trace, which is at
    least the distance between its ends.
    """
    gx, gy = float(q1[0]), float(q1[1])
    memo = {"G": 0.0, "I": max(0.0, math.hypot(float(q0[0]) - gx, float(q0[1]) - gy) - 1e-9)}

    def h(v):
        hit = memo.get(v)
        if hit is None:
            _, x, y, _ = scene.grown(v.obstacle)._scalar(v.s)
            hit = memo[v] = max(0.0, math.hypot(x - gx, y - gy) - 1e-9)      # junctions meet to ~1e-12
        return hit
    return h


def _assemble(graph: nx.Graph, nodes: list, q0, b: float) -> Path:
    """The graph path as one Path from q0; consecutive edges must meet within the junction tolerance.

    The tolerance is ``_JUNCTION_TOL``·(1 + |e|) at the junction e plus 1e-12 times the
    piece's cost: an edge run backwards starts where its forward integration ended, off
    by rounding that grows with its length (a goal 1e4 away: ~8e-9). The path is then
    re-integrated from q0, and :func:`_verify` checks its end and its collisions.
    """
    path = Path(q0, (), b)
    for a, z in zip(nodes, nodes[1:]):
        data = graph.edges[a, z]
        piece = data["path"] if data["tail"] == a else data["path"].reversed()
        e = path.end
        tol = _JUNCTION_TOL + 1e-12 * piece.cost / (1.0 + max(abs(e[0]), abs(e[1])))
        path = path.concatenate(piece, tol=tol)
    return path


def _verify(path: Path, scene: Scene, goal) -> None:
    e = path.junctions[-1]
    gap = max(abs(e[0] - goal[0]), abs(e[1] - goal[1]), abs(wrap_angle(e[2] - goal[2])))
    if gap > 1e-9 * (1 + max(abs(goal[0]), abs(goal[1]), path.cost)):      # rounding grows with the length too
        raise MwrError(f"internal: the planned path ends {gap:.3g} away from the goal")
    q = path.junctions
    travelled = 0.0                      # rounding of a junction grows with the path's length before it
    for k, seg in enumerate(path.segments):
        if isinstance(seg, BoundarySegment):
            m = float(seg.boundary.signed_distance(np.array(q[k][:2])))
            if abs(m) > 1e-9 * (1.0 + 1e-3 * travelled):
                raise MwrError(f"internal: boundary segment {k} does not start on the boundary (m = {m:.3g})")
        travelled += seg.cost(path.b)
    sub = [(q[k], s) for k, s in enumerate(path.segments) if isinstance(s, Segment)]
    if sub and scene.obstacles:
        res = batch_clearance(np.array([a for a, _ in sub]), [s.kind for _, s in sub],
                              np.array([s.amount for _, s in sub]), path.b, scene.obstacles, scene.robot.r,
                              contact=False)
        if not np.all(res.free):
            i = int(np.argmin(res.min_clearance))
            raise MwrError(f"internal: planned segment {sub[i][1]} collides (clearance {res.min_clearance[i]:.3g})")


def jump_points(path: Path, scene: Scene) -> list[JumpPoint]:
    """Jump points of a planned path: every junction where a free piece meets ∂P_j.

    The free pieces are the maximal runs of primitive segments between boundary pieces:
    boundary arcs (B) and rotations in place at a contact point (a P segment whose
    centre lies on ∂P), kind "tangent" and "rotation" respectively. A free piece that
    touches ∂P_j at its end (clearance 0 there) counts as well, so a bitangent touching
    an obstacle without following it gives a join and a leave. A segment that touches an
    obstacle inside (an E9 touch, or the second contact that bounds one) is cut there:
    kind "touch", where the costate may jump (a state constraint active at one instant)
    and each side is an extremal of its own.
    """
    out: list[JumpPoint] = []
    if not scene.obstacles:
        return out
    path, touches = split_at_touches(path, scene.obstacles, scene.robot.r)
    q = path.junctions
    segs = path.segments

    def boundary_piece(k):
        seg = segs[k]
        if isinstance(seg, BoundarySegment):
            return "tangent"
        if seg.kind == "P" and scene.nearest_boundary(q[k])[1] <= 1e-7:
            return "rotation"
        return None

    kinds = [boundary_piece(k) for k in range(len(segs))]
    runs = []                          # maximal runs of free segments: (first, last)
    k = 0
    while k < len(segs):
        if kinds[k] is None:
            j = k
            while j + 1 < len(segs) and kinds[j + 1] is None and (j + 1) not in touches:
                j += 1
            runs.append((k, j))
            k = j + 1
        else:
            k += 1
    for first, last in runs:
        piece = Path(tuple(q[first]), segs[first:last + 1], path.b)
        ext = extremal(piece) if piece.segments else None
        for idx, joins in ((last + 1, True), (first, False)):
            if idx == 0 or idx == len(segs):
                continue
            point = q[idx]
            j, dist = scene.nearest_boundary(point)
            if dist > 1e-7:
                continue
            kind = "touch" if idx in touches else (kinds[idx] if joins else kinds[idx - 1])
            g = scene.grown(j)
            s, _ = g.nearest(point[:2])
            tau = float(g.heading(s))
            terr = abs(math.remainder(point[2] - tau, math.pi))
            lam3 = phi = None
            if ext is not None and ext.kind != "trivial":
                lam = ext.costate(point)
                lam3 = float(lam[2])
                p1, p2 = ext.switching(point)
                phi = (float(p1), float(p2))
            out.append(JumpPoint(j, float(s), (float(point[0]), float(point[1])), float(point[2]), terr, joins,
                                 ext, lam3, phi, kind or "tangent"))
    return out
