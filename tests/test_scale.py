"""Issue 14: the bounded query finds the whole graph's answer, and the chain search's node restriction is exact.

The planner answers a query on a scene of more than ``RESTRICT_ABOVE`` obstacles from the
graph on the obstacles that a path of cost ≤ U can touch, U raised until the answer is
below it (``mwr.planner._families_bounded``). The argument that this is the full graph's
answer is in its docstring; these tests compare the two on scenes where the restriction
leaves obstacles out (asserted, so that the comparison is not vacuous): random forests,
a warehouse of shelves and a cluster of discs, and (slow) the 200 random scenes of the
slow planner test with the restriction forced on.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr
from mwr import planner
from mwr.chain_search import Resolution, _build_nodes
from mwr.geometry import Disc, RoundedBox
from mwr.scenes.generate import random_scene

from .test_planner_random import SLOW


def _warehouse(rows: int, cols: int) -> mwr.Scene:
    """Shelves (rounded boxes 3 × 0.6) in a grid, aisles 2 and 1.5 wide; start and goal in opposite corners."""
    shelves = [RoundedBox((4.5 * i, 2.6 * k), (3.0, 0.6), 0.1, 0.0) for i in range(cols) for k in range(rows)]
    return mwr.Scene(mwr.Robot(0.5, 0.6), tuple(shelves), start=(-3.0, -1.3, 0.3),
                     goal=(4.5 * cols - 1.0, 2.6 * rows - 1.3, 2.0))


def _discs(n: int, seed: int) -> mwr.Scene:
    """n discs of radius 0.3–0.8 on a jittered lattice (gaps just above 2r in places)."""
    rng = np.random.default_rng(seed)
    side = int(math.ceil(math.sqrt(n)))
    discs = []
    for i in range(n):
        c = np.array([2.9 * (i % side), 2.9 * (i // side)]) + rng.uniform(-0.15, 0.15, 2)
        discs.append(Disc(tuple(float(v) for v in c), float(rng.uniform(0.3, 0.8))))
    far = 2.9 * (side - 1)
    return mwr.Scene(mwr.Robot(0.4, 0.45), tuple(discs), start=(-1.5, -1.5, 0.7), goal=(far + 1.5, far + 1.5, -2.0))


SCENES = {"random_30_0": lambda: random_scene(0, 30), "random_24_3": lambda: random_scene(3, 24),
          "random_20_7": lambda: random_scene(7, 20), "warehouse_4x5": lambda: _warehouse(4, 5),
          "discs_25": lambda: _discs(25, 2)}


@pytest.mark.parametrize("name", sorted(SCENES))
def test_bounded_query_finds_the_full_graphs_answer(name):
    sc = SCENES[name]()
    assert len(sc.obstacles) > planner.RESTRICT_ABOVE
    full = planner._families(sc, sc.start, sc.goal)
    bounded = planner._families_bounded(sc, sc.start, sc.goal)
    assert full.path is not None and bounded.path is not None
    # the restriction really left obstacles out, and its answer is the full graph's
    assert bounded.counts["scene_obstacles"] < len(sc.obstacles)
    assert bounded.path.cost == pytest.approx(full.path.cost, rel=1e-12, abs=1e-12)
    assert bounded.path.cost <= bounded.counts["bound"]


def test_plan_on_a_bounded_query_is_verified_and_not_above_the_families():
    sc = random_scene(7, 20)
    full = planner._families(sc, sc.start, sc.goal)
    p = mwr.plan(sc, cache=False)          # the whole planner (completion stage included) on the bounded query
    assert p.status == "optimal" and p.cost <= full.path.cost + 1e-12
    assert p.counts["scene_obstacles"] < len(sc.obstacles)


def test_pair_edges_are_computed_once_per_scene():
    sc = random_scene(5, 30)
    planner._families_bounded(sc, sc.start, sc.goal)
    store = planner._pair_store(sc)
    before = dict(store.kept)
    assert before
    again = planner._families_bounded(sc, sc.start, sc.goal)
    assert store.kept == before and again.timings["scene_graph"] >= 0
    # the scene graph on every obstacle reads the same store and adds the missing pairs only
    sg = mwr.build_graph(sc)
    n = len(sc.obstacles)
    assert len(store.kept) == n * (n - 1) // 2
    assert all(store.kept[p] is before[p] for p in before)
    assert sg.counts["scene_obstacles"] == n


def test_chain_search_nodes_outside_the_tube_prefilter_are_the_only_ones_left_out():
    sc = random_scene(0, 30)
    q0, q1 = sc.start, sc.goal
    bound = 1.05 * float(np.ravel(mwr.free_distance(q0, q1, sc.robot.b))[0])
    res = Resolution()
    every = _build_nodes(sc, q0, q1, res, (), math.inf)
    some = _build_nodes(sc, q0, q1, res, (), bound)

    def inside(nodes):
        p = nodes.q[:, :2]
        lin = np.hypot(*(p - p[0]).T) + np.hypot(*(p - p[1]).T)
        keep = lin < bound
        return {tuple(q) for q in nodes.q[keep].tolist()}

    assert len(some.q) < len(every.q)
    assert inside(some) == inside(every) and len(inside(every)) > 2


@pytest.mark.slow
@pytest.mark.parametrize("seed,n", [p if isinstance(p, tuple) else p.values for p in SLOW])
def test_forced_bounded_query_on_the_slow_random_scenes(seed, n, monkeypatch):
    """The 200 random scenes of tests/test_planner_random.py's slow set, restriction forced on (RESTRICT_ABOVE = 0)."""
    sc = random_scene(seed, n)
    full = planner._families(sc, sc.start, sc.goal)
    monkeypatch.setattr(planner, "RESTRICT_ABOVE", 0)
    bounded = planner._families_bounded(sc, sc.start, sc.goal)
    if full.path is None:
        assert bounded.path is None
        return
    assert bounded.path.cost == pytest.approx(full.path.cost, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("name", ["random_30_0", "warehouse_4x5"])
def test_edges_left_out_of_a_bounded_query_are_on_no_path_below_its_bound(name):
    """Every kept pair edge of the full build that the bounded query leaves out (its pair pruned by
    _useful_pairs, or an obstacle outside T(U)) costs, with the RS distances from q_I to it and from it
    to q_G (the obstacle-free optimum, a lower bound of any path), more than the bound U."""
    sc = SCENES[name]()
    q0, q1 = sc.start, sc.goal
    fam = planner._families_bounded(sc, q0, q1)
    bound = fam.counts["bound"]
    touches = planner._touch_test(sc, sc.robot.b, q0, q1)
    subset = tuple(j for j in range(len(sc.obstacles)) if touches(j, bound))
    used = set(planner._useful_pairs(sc, subset, q0, q1, bound))
    mwr.build_graph(sc)                                  # every pair's edges into the store
    store = planner._pair_store(sc)
    left = [c for p, cands in store.kept.items() if p not in used for c in cands]
    assert len(left) > 100 and len(used) > 0
    start = np.array([c.path.start for c in left])
    end = np.array([c.path.end for c in left])
    cost = np.array([c.cost for c in left])
    b = sc.robot.b
    d = lambda a, z: np.asarray(mwr.free_distance(a, z, b), dtype=float)      # noqa: E731
    Q0, Q1 = np.broadcast_to(q0, start.shape), np.broadcast_to(q1, start.shape)
    through = cost + np.minimum(d(Q0, start) + d(end, Q1), d(Q0, end) + d(start, Q1))
    assert np.all(through > bound), (through.min(), bound)
