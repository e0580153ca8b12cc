"""The exact planner (issue 4): what holds now, and the known gap against the reference planner."""

from __future__ import annotations


import numpy as np
import pytest

import mwr
from mwr import scenes
from mwr.boundary_motion import BoundarySegment
from mwr.collision import path_clearance
from mwr.planner import plan
from mwr.reference import plan_reference

from . import oracles
from .conftest import heading_error

SHIPPED = [n for n in scenes.names()]


def dense_clearance(path, scene, n=4000):
    """Independent dense check: min over samples of min_i sd − r, sd from tests/oracles.py (each shape's closed
    form or shapely, never mwr's own signed distances, which the planner's exact check also relies on)."""
    q = path.sample(n)
    return float(np.min(oracles.clearance(scene, q[:, :2])))


@pytest.fixture(scope="module")
def plans():
    return {n: plan(scenes.load(n)) for n in SHIPPED}


@pytest.mark.parametrize("name", SHIPPED)
def test_plans_are_free_exact_and_consistent(plans, name):
    sc = scenes.load(name)
    p = plans[name]
    assert p.status == "optimal", p.reason
    end = np.array(p.path.end)
    assert np.abs(end[:2] - np.array(sc.goal[:2])).max() <= 1e-9
    assert heading_error(end[2], sc.goal[2]) <= 1e-9
    assert np.allclose(p.path.start, sc.start, atol=0)
    assert p.cost == pytest.approx(sum(s.cost(sc.robot.b) for s in p.path.segments), rel=1e-12)
    assert p.cost >= mwr.free_distance(sc.start, sc.goal, sc.robot.b) - 1e-9
    prim = [(k, s) for k, s in enumerate(p.path.segments) if not isinstance(s, BoundarySegment)]
    for k, seg in prim:
        sub = mwr.Path(tuple(p.path.junctions[k]), (seg,), sc.robot.b)
        assert path_clearance(sub, sc.obstacles, sc.robot.r).free
    assert dense_clearance(p.path, sc) >= -1e-9


@pytest.mark.parametrize("name", ["single_disc", "two_discs", "fig3_bitangents", "narrow_passage"])
def test_invariances(plans, name):
    sc = scenes.load(name)
    p = plans[name]
    moved = sc.moved(0.7, (1.5, -2.0))
    assert plan(moved).cost == pytest.approx(p.cost, rel=1e-9)
    assert plan(sc.scaled(1.7)).cost == pytest.approx(1.7 * p.cost, rel=1e-9)
    assert plan(sc, sc.goal, sc.start).cost == pytest.approx(p.cost, rel=1e-9)


@pytest.mark.parametrize("name", ["single_disc", "two_discs", "fig3_bitangents", "narrow_passage"])
def test_never_worse_than_the_reference(plans, name):
    """Exact ≤ reference, and the reference is a real answer near it: finite, and above the plan by at most 1e-3
    relative (measured at resolution 2: 1.3e-4 on two_discs, 8.5e-5 single_disc, 8e-6 fig3, 0 narrow_passage —
    its sampling error). ``p.cost <= ref.cost`` alone passed with an infinite reference."""
    ref = plan_reference(scenes.load(name), resolution=2)
    assert ref.status == "optimal" and np.isfinite(ref.cost)
    assert plans[name].cost <= ref.cost + 1e-9
    assert ref.cost - plans[name].cost <= 1e-3 * plans[name].cost, ref.cost - plans[name].cost


def test_fig4_contact_rotation_beats_the_reference(plans):
    """Seed Fig. 4 scene: the optimum rotates in place at a contact (mwr.graph.contacts, family E8)."""
    p = plans["fig4_equal_angle"]
    ref = plan_reference(scenes.load("fig4_equal_angle"), resolution=2)
    # "beats": by a clear margin (measured 0.086 of 2.71; the reference has no contact rotations), and against a
    # finite reference
    assert np.isfinite(ref.cost) and p.cost <= ref.cost - 0.03, (p.cost, ref.cost)
    assert any(jp.kind == "rotation" for jp in p.jump_points)


def test_goal_in_collision_is_infeasible():
    sc = scenes.load("single_disc")
    p = plan(sc, sc.start, (sc.obstacles[0].center[0], sc.obstacles[0].center[1], 0.0))
    assert p.status == "infeasible" and "goal" in p.reason and p.path is None


def test_free_space_plan_is_the_rs_optimum():
    sc = scenes.load("free_space")
    p = plan(sc)
    assert p.cost == pytest.approx(mwr.free_distance(sc.start, sc.goal, sc.robot.b), rel=1e-12)


def test_queries_leave_the_scene_graph_and_each_other_unchanged():
    """A query adds its edges to a fork of the cached scene graph: the scene graph, and the answers of
    later queries, are those of a fresh scene."""
    import networkx as nx
    sc = scenes.load("mixed_shapes")
    sg = mwr.build_graph(sc)
    before = sorted((repr(u), repr(v), d["cost"], d["family"]) for u, v, d in sg.graph.edges(data=True))
    x0, y0, t0 = sc.start
    x1, y1, t1 = sc.goal
    queries = [(sc.start, sc.goal), (sc.goal, sc.start), (sc.start, (x1, y1, t1 + 1.3)), ((x0, y0, t0 - 2.0), sc.goal)]
    costs = [plan(sc, a, z).cost for a, z in queries]
    assert mwr.build_graph(sc) is sg
    assert nx.is_frozen(sg.graph) and nx.is_frozen(plan(sc).graph)
    assert sorted((repr(u), repr(v), d["cost"], d["family"]) for u, v, d in sg.graph.edges(data=True)) == before
    fresh = [plan(scenes.load("mixed_shapes"), a, z, cache=False).cost for a, z in queries]    # not the memo
    np.testing.assert_allclose(costs, fresh, rtol=1e-12)
    assert costs[0] == pytest.approx(costs[1], rel=1e-9)            # time reversal


def test_the_planners_dijkstra_agrees_with_networkx():
    import networkx as nx

    from mwr.planner import _shortest
    rng = np.random.default_rng(5)
    for trial in range(40):
        n = int(rng.integers(3, 60))
        g = nx.gnm_random_graph(n, int(rng.integers(n, 4 * n)), seed=int(rng.integers(1 << 30)))
        g = nx.relabel_nodes(g, {0: "I", 1: "G"})
        for u, v in g.edges:
            g.edges[u, v]["cost"] = float(rng.choice([rng.uniform(0, 3), 1.0]))   # ties on purpose
        cost, nodes = _shortest(g)
        try:
            want = nx.dijkstra_path_length(g, "I", "G", weight="cost")
        except nx.NetworkXNoPath:
            assert cost == float("inf") and nodes is None
            continue
        assert cost == pytest.approx(want, rel=1e-12, abs=1e-12)
        assert nodes[0] == "I" and nodes[-1] == "G"
        assert sum(g.edges[a, z]["cost"] for a, z in zip(nodes, nodes[1:])) == pytest.approx(cost, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("name", SHIPPED)
def test_the_through_edge_bound_never_exceeds_the_plan(plans, name):
    """Query edges are checked only while _through_bound can beat the best path: on the optimal path itself
    every edge's bound is at most the plan's cost (else the planner could have skipped one of them)."""
    from mwr.graph.edges import Candidate, CandidatePool
    from mwr.planner import _through_bound
    p = plans[name]
    assert p.path is not None, p.reason          # every shipped scene has a plan (no silent pass on a missing one)
    sc = scenes.load(name)
    g = p.graph
    cost, nodes = mwr.planner._shortest(g)
    assert cost == pytest.approx(p.cost, rel=1e-9)
    edges = []
    for a, z in zip(nodes, nodes[1:]):
        d = g.edges[a, z]
        path = d["path"] if d["tail"] == a else d["path"].reversed()
        edges.append(Candidate(a, z, path, d["family"]))
    bound = _through_bound(CandidatePool.of(edges), np.array(sc.start, float), np.array(sc.goal, float), sc.robot.b)
    assert np.all(bound <= p.cost + 1e-9), (name, bound - p.cost)


def test_the_planners_astar_agrees_with_networkx():
    """With the straight-distance heuristic (edges cost at least the distance between their ends) A* finds
    the cost of Dijkstra."""
    import networkx as nx

    from mwr.planner import _shortest
    rng = np.random.default_rng(6)
    for trial in range(30):
        n = int(rng.integers(3, 80))
        pos = rng.uniform(0, 10, (n, 2))
        g = nx.random_geometric_graph(n, 3.0, pos={k: tuple(p) for k, p in enumerate(pos)}, seed=int(rng.integers(1 << 30)))
        g = nx.relabel_nodes(g, {0: "I", 1: "G"})
        where = {("I" if k == 0 else "G" if k == 1 else k): pos[k] for k in range(n)}
        for u, v in g.edges:
            g.edges[u, v]["cost"] = float(np.hypot(*(where[u] - where[v]))) * float(rng.choice([1.0, rng.uniform(1, 2)]))
        cost, nodes = _shortest(g, lambda v: float(np.hypot(*(where[v] - where["G"]))))
        try:
            want = nx.dijkstra_path_length(g, "I", "G", weight="cost")
        except nx.NetworkXNoPath:
            assert nodes is None
            continue
        assert cost == pytest.approx(want, rel=1e-12, abs=1e-12)
        assert sum(g.edges[a, z]["cost"] for a, z in zip(nodes, nodes[1:])) == pytest.approx(cost, rel=1e-12)
