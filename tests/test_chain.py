"""Contact chains, exact polishing, the chain search, the detour bound and the certificate (issue 12)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import mwr
from mwr import scenes
from mwr.chain import Chain, ContactEvent
from mwr.chain_search import Resolution, _RSRows, chain_search
from mwr.collision import path_clearance
from mwr.detour import DetourBound
from mwr.geometry import Disc
from mwr.path import Path
from mwr.polish import polish
from mwr.reeds_shepp import shortest_free_path

from .conftest import heading_error

# the case of the completeness issue: two polygons, the start squeezed between them
ISSUE_CASE = {
    "robot": {"b": 0.5841186249934989, "r": 0.654954215059762},
    "obstacles": [
        {"type": "polygon", "vertices": [[-0.6080920930878323, 2.592349946572555], [-1.9990542743655793, 1.7589304270810082],
                                         [-1.0367990649399217, 0.1529437976039868], [0.3541631163378255, 0.9863633170955336]]},
        {"type": "polygon", "vertices": [[0.876117961153094, -0.24921871442909693], [-0.19348201255099814, -0.8900884002704231],
                                         [0.23223337815660747, -1.6005997269350796], [1.3018333518606997, -0.9597300410937533]]}],
    "bounds": [-6.56855, -8.661208, 4.301833, 5.59235],
    "start": [0.0, 0.0, 2.104641901309448], "goal": [-3.568549560477819, -5.66120801785872, -1.958738024980073]}


def _segments_free(path, scene):
    """Every primitive segment free by the exact check (boundary arcs are free by construction)."""
    q = path.junctions
    for k, seg in enumerate(path.segments):
        if isinstance(seg, mwr.Segment):
            assert path_clearance(Path(tuple(q[k]), (seg,), path.b), scene.obstacles, scene.robot.r).free


def _dense(path, scene, n=6000):
    return float(np.min(scene.clearance(path.sample(n)[:, :2])))


@pytest.fixture(scope="module")
def shipped_plans():
    return {n: (scenes.load(n), mwr.plan(scenes.load(n), resolution=None)) for n in scenes.names()}


@pytest.mark.parametrize("name", scenes.names())
def test_every_plan_reads_as_a_chain_and_back(shipped_plans, name):
    sc, p = shipped_plans[name]
    chain = Chain.from_path(p.path, sc)
    # the plan's free pieces are obstacle-free optima: the chain's cost is the plan's, up to the re-projection of
    # contacts that the families place within 1e-7 of ∂P onto it (a shift δ changes an RS distance by O(δ))
    assert chain.cost(sc) == pytest.approx(p.cost, abs=1e-7 * (1 + p.cost))
    back = chain.path(sc)
    assert back is not None
    assert back.cost == pytest.approx(chain.cost(sc), abs=1e-12 * (1 + p.cost))
    assert np.abs(np.array(back.end[:2]) - np.array(sc.goal[:2])).max() <= 1e-9
    assert heading_error(back.end[2], sc.goal[2]) <= 1e-9
    _segments_free(back, sc)
    assert len(chain.params) == sum(len(ev.params) for ev in chain.events)


def test_a_chain_has_the_events_of_its_plan(shipped_plans):
    """fig4's optimum is a touch then a rotation at a contact; two_discs' a boundary arc on each disc."""
    sc, p = shipped_plans["fig4_equal_angle"]
    assert "rotation" in Chain.from_path(p.path, sc).kinds
    sc, p = shipped_plans["two_discs"]
    assert Chain.from_path(p.path, sc).kinds == "arc@0 arc@1"


@pytest.mark.parametrize("name,shift", [("single_disc", 0.07), ("two_discs", -0.05), ("polygons", 0.04)])
def test_polish_recovers_the_jump_condition_from_a_perturbed_chain(shipped_plans, name, shift):
    """Arc ends moved off the jump points: polishing brings the cost back to the plan's (the exact tangent construction).

    The first arc is lengthened (its start moved back along the arc): shortening it would make
    the free piece before it cut into the obstacle, which is cheaper and not a path.
    """
    sc, p = shipped_plans[name]
    chain = Chain.from_path(p.path, sc)
    arc = chain.events[0]
    x = chain.params.copy()
    x[0] -= abs(shift) * math.copysign(1.0, arc.ds)
    moved = chain.with_params(x)
    assert moved.path(sc) is not None               # a feasible start
    assert moved.cost(sc) > p.cost + 1e-6          # the perturbation costs something
    res = polish(moved, sc)
    assert res.path is not None and res.improved
    assert res.cost == pytest.approx(p.cost, abs=1e-8)
    assert res.gradient_norm < 1e-5                # stationary: F'(s) = ±1 at every arc end
    _segments_free(res.path, sc)


def test_polish_of_a_stationary_chain_changes_nothing(shipped_plans):
    sc, p = shipped_plans["slalom"]
    res = polish(Chain.from_path(p.path, sc), sc)
    assert not res.improved and res.cost == pytest.approx(p.cost, abs=1e-10) and res.gradient_norm < 1e-6


def test_polish_of_a_rotation_never_returns_a_dearer_or_colliding_path(shipped_plans):
    sc, p = shipped_plans["fig4_equal_angle"]
    chain = Chain.from_path(p.path, sc)
    k = next(i for i, ev in enumerate(chain.events) if ev.kind == "rotation")
    ev = chain.events[k]
    moved = Chain(chain.start, chain.goal, chain.events[:k] + (ContactEvent(
        "rotation", ev.obstacle, ev.s, theta_a=ev.theta_a, theta_b=ev.theta_b + 0.05),) + chain.events[k + 1:])
    res = polish(moved, sc)
    start = moved.path(sc)
    assert res.path is not None
    assert res.cost <= (start.cost if start is not None else math.inf) + 1e-12
    assert res.cost >= p.cost - 1e-9             # the plan is the optimum here (OCP-checked in test_ocp_scenes)
    _segments_free(res.path, sc)


def test_the_issue_case_plans_to_the_contact_chain():
    """Completeness issue: the families gave 7.5628780; the chain through the other obstacle costs 7.5530487."""
    sc = mwr.load_scene(json.dumps(ISSUE_CASE))
    p = mwr.plan(sc)
    assert p.cost <= 7.5530488
    assert p.cost >= mwr.free_distance(sc.start, sc.goal, sc.robot.b)
    _segments_free(p.path, sc)
    assert _dense(p.path, sc) >= -1e-9
    assert np.abs(np.array(p.path.end[:2]) - np.array(sc.goal[:2])).max() <= 1e-9
    assert heading_error(p.path.end[2], sc.goal[2]) <= 1e-9
    cert = p.certificate
    assert cert.families_cost == pytest.approx(7.5628780, abs=1e-6)
    assert cert.final_cost == p.cost and cert.improved and cert.source != "families"
    assert "rotation" in cert.chain.kinds


def test_rs_rows_are_the_shortest_words_and_their_collision_test_is_one_sided():
    rng = np.random.default_rng(4)
    a, c = rng.uniform(-3, 3, (400, 3)), rng.uniform(-3, 3, (400, 3))
    rows = _RSRows(a, c, 0.45)
    for i in range(0, 400, 7):
        ref = shortest_free_path(a[i], c[i], 0.45)
        got = rows.path(i)
        assert got.cost == pytest.approx(ref.cost, abs=1e-12)
        assert np.abs(got.junctions[-1][:2] - c[i, :2]).max() <= 1e-12
    sc = scenes.load("cluttered")
    hit = rows.surely_colliding(sc)
    for i in np.nonzero(~hit)[0][:5].tolist() + np.nonzero(hit)[0][:40].tolist():
        free = path_clearance(rows.path(i), sc.obstacles, sc.robot.r).free
        assert not (hit[i] and free)               # 'surely colliding' is never said of a free word
    assert hit.sum() > 40


def test_detour_bound_is_the_closed_form_around_a_disc():
    R = 1.6
    sc = mwr.Scene(mwr.Robot(0.5, 0.6), (Disc((0.0, 0.0), 1.0),))
    db = DetourBound(sc, spacing=1e-3)
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(800):
        a, b = rng.uniform(-5, 5, 2), rng.uniform(-5, 5, 2)
        if np.hypot(*a) < R or np.hypot(*b) < R:
            continue
        d = b - a
        t = np.clip(-(a @ d) / (d @ d), 0, 1)
        if np.hypot(*(a + t * d)) >= R:
            exact = float(np.hypot(*d))
        else:
            da, dbb = np.hypot(*a), np.hypot(*b)
            arc = math.acos(np.clip(a @ b / (da * dbb), -1, 1)) - math.acos(R / da) - math.acos(R / dbb)
            exact = math.sqrt(da * da - R * R) + math.sqrt(dbb * dbb - R * R) + R * arc
            checked += 1
        got = float(db.lengths(a, b)[0])
        assert got <= exact + 1e-12                    # a lower bound ...
        assert got >= exact - 1e-6                     # ... tight at this polygon spacing
    assert checked > 100


def test_detour_bound_is_below_every_planned_cost():
    sc = scenes.load("cluttered")
    db = DetourBound(sc)
    p = mwr.plan(sc, resolution=None)
    assert float(db.lengths(sc.start, sc.goal)[0]) <= p.cost
    assert float(db.lengths(sc.start, sc.goal)[0]) > math.hypot(sc.goal[0] - sc.start[0], sc.goal[1] - sc.start[1])


def test_resolutions_nest_and_the_search_is_monotone(shipped_plans):
    sc, p = shipped_plans["single_disc"]
    coarse, fine = Resolution(1, 8), Resolution(1, 8).finer()
    assert fine == Resolution(2, 16)
    a = chain_search(sc, sc.start, sc.goal, resolution=coarse)
    b = chain_search(sc, sc.start, sc.goal, resolution=fine)
    assert a.exhaustive and b.exhaustive and math.isfinite(a.cost)
    assert p.cost - 1e-9 <= b.cost <= a.cost + 1e-12
    assert b.nodes > a.nodes
    # a bound below the sampled optimum: nothing is found, and the search says it looked everywhere below it
    none = chain_search(sc, sc.start, sc.goal, resolution=coarse, bound=p.cost - 1e-3)
    assert none.path is None and none.exhaustive


def test_chain_search_paths_are_exact_and_read_as_their_chain(shipped_plans):
    sc, _ = shipped_plans["two_discs"]
    r = chain_search(sc, sc.start, sc.goal, resolution=Resolution(1, 8))
    _segments_free(r.path, sc)
    assert np.abs(np.array(r.path.end[:2]) - np.array(sc.goal[:2])).max() <= 1e-9
    assert r.chain.cost(sc) <= r.cost + 1e-9


def test_certificate_reports_the_search_and_the_lemmas():
    sc = scenes.load("single_disc")
    p = mwr.plan(sc)
    c = p.certificate
    assert c.resolution == Resolution() and c.exhaustive and c.configurations > 0 and c.expanded >= 1
    assert c.max_tangent_error < 1e-9 and c.max_lambda3 < 1e-7 and c.max_residual < 1e-9
    assert c.max_abs_phi <= 1 + 1e-9
    assert c.final_cost == p.cost
    assert "exhaustive" in c.summary()
    off = mwr.plan(sc, resolution=None).certificate
    assert off.resolution is None and not off.exhaustive


def test_plan_reference_is_independent_of_the_planner():
    import ast
    import inspect

    import mwr.reference as ref

    tree = ast.parse(inspect.getsource(ref))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.endswith("planner"):
            assert all(not a.name.startswith("_") for a in node.names)
        if isinstance(node, ast.ImportFrom) and node.module:
            assert "graph" not in node.module.split(".")


@pytest.mark.parametrize("name", ["single_disc", "two_discs"])
def test_plan_reference_is_finite_monotone_and_converges_from_above(shipped_plans, name):
    sc, p = shipped_plans[name]
    r1 = mwr.plan_reference(sc, resolution=1)
    r2 = mwr.plan_reference(sc, resolution=2)
    assert r1.status == r2.status == "optimal" and math.isfinite(r1.cost)
    assert p.cost - 1e-9 <= r2.cost <= r1.cost + 1e-12
    # the tangent construction is the optimum on one and two discs: the reference approaches it
    assert r2.cost - p.cost < r1.cost - p.cost or r1.cost - p.cost < 1e-9
    assert r2.cost - p.cost < 2e-3 * p.cost


def test_an_expansion_cap_makes_the_search_say_it_is_not_exhaustive(shipped_plans):
    sc, p = shipped_plans["two_discs"]
    capped = chain_search(sc, sc.start, sc.goal, resolution=Resolution(1, 8), max_expansions=2)
    assert not capped.exhaustive and capped.expanded == 3 and capped.path is None
    full = chain_search(sc, sc.start, sc.goal, resolution=Resolution(1, 8))
    assert full.exhaustive and full.expanded > 3


def test_plans_are_memoised_by_scene_content_and_options():
    a = mwr.plan(scenes.load("single_disc"))
    assert mwr.plan(scenes.load("single_disc")) is a                      # a new Scene object, same content
    assert mwr.plan(scenes.load("single_disc"), cache=False) is not a
    off = mwr.plan(scenes.load("single_disc"), resolution=None)
    assert off is not a and off.certificate.resolution is None


def test_shortest_free_paths_is_shortest_free_path_pair_by_pair():
    from mwr.reeds_shepp import shortest_free_paths

    rng = np.random.default_rng(11)
    a, c = rng.uniform(-2, 2, (200, 3)), rng.uniform(-2, 2, (200, 3))
    for p, x, y in zip(shortest_free_paths(a, c, 0.35), a, c):
        ref = shortest_free_path(x, y, 0.35)
        # the same optimal cost, reaching y exactly (where two words tie, either may be returned)
        assert p.cost == pytest.approx(ref.cost, abs=1e-12)
        assert np.abs(p.junctions[-1][:2] - y[:2]).max() <= 1e-12
        assert heading_error(p.junctions[-1][2], y[2]) <= 1e-12


# --- free pieces with their own word, pinned rotations, the penalised polish, search alternatives --------------

def test_a_free_piece_keeps_a_non_shortest_word_through_the_chain():
    """A path whose free piece is the second-cheapest RS word reads as a chain that keeps that word.

    The chain's cost is then that word's closed-form cost (not the RS distance), and its path
    uses that word: were the word dropped, the cost would fall to the RS distance and the
    round trip would change the path.
    """
    from mwr.reeds_shepp import candidate_costs, candidate_paths

    b = 0.5
    sc = mwr.Scene(mwr.Robot(b=b, r=0.6), (Disc((0.0, 3.0), 0.4),))
    q0, q1 = (0.0, 0.0, 0.0), (2.0, 0.5, 1.0)
    costs = candidate_costs(np.array(q0), np.array(q1), b)[0]
    order = np.argsort(np.where(np.isnan(costs), np.inf, costs))
    second = next(k for k in order if costs[k] > costs[order[0]] * (1 + 1e-6))
    path = candidate_paths(np.array(q0), np.array(q1), b, np.array([second]))[0].simplified(tol=0.0)
    chain = Chain.from_path(path, sc)
    assert chain.events == () and chain.words == (int(second),)
    assert chain.cost(sc) == pytest.approx(path.cost, rel=1e-12)
    assert chain.cost(sc) > float(mwr.free_distance(q0, q1, b)) * (1 + 1e-6)
    back = chain.path(sc)
    assert back is not None and back.cost == pytest.approx(path.cost, rel=1e-12)
    assert back.word == path.word


def test_a_non_shortest_word_is_identified_when_its_candidate_has_a_vanishing_end_turn():
    """A free piece "L S" that is not shortest is read as a candidate word, at any pose.

    The candidates ending such a piece ("L S R", "L S L") carry a last turn that vanishes only up to
    round-off (~1e-13 b) at a generic start pose; were it compared unsimplified, the word would be
    missed, the chain would fall back to the shortest word (which may collide) and the polish would
    lose the piece.  Each identified word's closed-form cost must be the piece's cost.
    """
    from mwr.chain import _word_index
    from mwr.reeds_shepp import candidate_costs

    b = 0.5841186249934989
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(200):
        q0 = tuple(float(v) for v in rng.uniform(-3.0, 3.0, 3))
        p = Path(q0, (mwr.Segment("L", float(rng.uniform(-2.5, -0.5))), mwr.Segment("S", float(rng.uniform(-2.0, -0.3)))), b)
        q1 = p.junctions[-1]
        if p.cost <= float(mwr.free_distance(q0, q1, b)) * (1 + 1e-9):
            continue
        k = _word_index([(p.junctions[i], g) for i, g in enumerate(p.segments)], b)
        assert k >= 0, (q0, p)
        assert candidate_costs(np.array(q0), np.array(q1), b)[0][k] == pytest.approx(p.cost, rel=1e-9)
        checked += 1
    assert checked >= 20


def test_a_pinned_rotation_heading_is_the_tangent_and_leaves_the_parameters():
    sc = scenes.load("fig4_equal_angle") if "fig4_equal_angle" in scenes.names() else scenes.load(scenes.names()[0])
    g = sc.grown(0)
    ev = ContactEvent("rotation", 0, 0.3 * g.length, theta_a=0.1, theta_b=1.0)
    for pa, pb in ((1, 0), (-1, 0), (0, 1), (1, -1)):
        pin = ev.pinned(pa, pb, g)
        assert len(pin.params) == 1 + (pa == 0) + (pb == 0)
        tangent = float(g.heading(pin.s))
        for th, p in ((pin.theta_a, pa), (pin.theta_b, pb)):
            if p:
                assert abs(math.remainder(th - tangent - (0.0 if p == 1 else math.pi), 2 * math.pi)) < 1e-12
        moved = pin.with_params((pin.s + 0.1,) + pin.params[1:], g)
        t2 = float(g.heading(moved.s))
        if pa:
            assert abs(math.remainder(moved.theta_a - t2 - (0.0 if pa == 1 else math.pi), 2 * math.pi)) < 1e-12
        # the vectorised cost is the chain's cost, pinned headings included
        from mwr.polish import batch_cost
        ch = Chain(sc.start, sc.goal, (moved,))
        assert float(batch_cost(ch, sc, ch.params[None])[0]) == pytest.approx(ch.cost(sc), rel=1e-12)


def test_exact_depth_is_the_negated_exact_minimum_clearance():
    """_RSRows.exact_depth against dense sampling: never below the sampled depth, 0 exactly on free words."""
    sc = mwr.Scene(mwr.Robot(b=0.5, r=0.6), (Disc((1.5, 0.0), 0.4), Disc((-2.0, 2.0), 0.5)))
    rng = np.random.default_rng(3)
    qa = np.c_[rng.uniform(-4, 4, (60, 2)), rng.uniform(-math.pi, math.pi, 60)]
    qb = np.c_[rng.uniform(-4, 4, (60, 2)), rng.uniform(-math.pi, math.pi, 60)]
    rows = _RSRows(qa, qb, 0.5)
    depth = rows.exact_depth(sc)
    hits = 0
    for i in range(len(qa)):
        p = rows.path(i)
        sampled = max(0.0, -float(np.min(sc.clearance(p.sample(4000)[:, :2]))))
        assert depth[i] >= sampled - 1e-12
        assert depth[i] <= sampled + 1e-4 * (1 + p.cost)    # 4000 samples: the sampled minimum is within that
        assert (depth[i] == 0.0) == path_clearance(p, sc.obstacles, sc.robot.r).free
        hits += depth[i] > 0
    assert 5 <= hits <= 55                                   # both kinds are exercised


# the near-start adversarial scene 10: the chain read from the OCP's path (an arc on obstacle 1, a rotation in place
# at a contact with obstacle 0), whose shortest words enter the obstacles next to the contacts they join
OCP_CHAIN_10 = (("arc", 1, 4.322896070595261, 4.012932727266805 - 4.322896070595261, -1),
                ("rotation", 0, 3.0795652204790933, -3.655971648811524, -4.020533794873151))
OCP_COST_10 = 7.419779794440438        # ocp.solve_uniform(N=300, time_factor=1.5) seeded from the plan


def test_penalised_polish_reaches_the_ocp_chain_where_shortest_words_collide():
    """Polishing a chain whose shortest words collide: the penalised descent moves words and contacts until free.

    Before free pieces could keep a non-shortest word, this chain had no free realisation
    (``polish`` returned no path); the OCP's cost is the independent reference.
    """
    from mwr.polish import penetration
    from mwr.scenes.adversarial import adversarial_scene

    sc = adversarial_scene(10)
    (k1, j1, s1, ds1, c1), (k2, j2, s2, ta, tb) = OCP_CHAIN_10
    chain = Chain(sc.start, sc.goal, (ContactEvent(k1, j1, s1, ds1, c1), ContactEvent(k2, j2, s2, theta_a=ta, theta_b=tb)))
    assert chain.path(sc) is None and penetration(chain, sc, chain.params[None])[0] > 1e-4
    assert polish(chain, sc).path is None           # the feasible descent alone has no free point to start from
    res = polish(chain, sc, penalised=True)
    assert res.path is not None
    _segments_free(res.path, sc)
    assert np.allclose(res.path.junctions[-1][:2], sc.goal[:2], atol=1e-9)
    assert res.path.cost <= OCP_COST_10 + 1e-9
    assert res.path.cost == pytest.approx(res.chain.cost(sc), rel=1e-12)


def test_search_alternatives_leave_the_answer_and_come_after_it(shipped_plans):
    for name in ("fig4_equal_angle", "two_discs"):
        if name not in shipped_plans:
            continue
        sc, p = shipped_plans[name]
        base = chain_search(sc, sc.start, sc.goal, bound=p.cost * 1.1)
        more = chain_search(sc, sc.start, sc.goal, bound=p.cost * 1.1, explore=p.cost * 1.2, alternatives=3)
        assert more.cost == base.cost
        costs = [c.cost(sc) for c in more.alternatives]
        assert all(c >= more.cost - 1e-9 for c in costs)
        assert all(c.path(sc) is None or c.path(sc).cost <= p.cost * 1.2 + 1e-9 for c in more.alternatives)


@pytest.mark.parametrize("name", ["fig4_equal_angle", "two_discs"])
def test_thorough_plans_are_exact_and_never_dearer(shipped_plans, name):
    sc, _ = shipped_plans[name]
    default = mwr.plan(sc, cache=False)
    thorough = mwr.plan(sc, cache=False, thorough=True)
    assert thorough.status == "optimal"
    _segments_free(thorough.path, sc)
    assert np.allclose(thorough.path.junctions[-1][:2], sc.goal[:2], atol=1e-9)
    assert heading_error(thorough.path.junctions[-1][2], sc.goal[2]) <= 1e-9
    assert thorough.cost <= default.cost + 1e-12
    assert thorough.cost == pytest.approx(sum(s.cost(sc.robot.b) for s in thorough.path.segments), rel=1e-12)


@pytest.mark.parametrize("gap, expected", [(0.01, True), (0.1, False)])
def test_a_graze_is_found_where_the_exact_clearance_has_an_interior_minimum(gap, expected):
    """A straight passing over a disc at clearance gap·b: a graze (GRAZE = 0.05) at the top of the grown disc, with
    the tangent heading class of the motion there; the touches inserted at it lie at the stated offsets."""
    from mwr.completion import GRAZE, TOUCH_SHIFTS, _grazes, _touch_insertions
    b, r = 0.5, 0.6
    sc = mwr.Scene(mwr.Robot(b, r), (Disc((0.0, 0.0), 1.0),))
    y = 1.0 + r + gap * b
    path = Path((-3.0, y, 0.0), (mwr.path.Segment("S", 6.0),), b)
    chain = Chain.from_path(path, sc)
    assert chain.events == ()
    found = _grazes(sc, path, chain)
    assert bool(found) == expected and (gap < GRAZE) == expected
    if not expected:
        return
    (piece, j, s, cls), = found
    g = sc.grown(0)
    assert piece == 0 and j == 0
    assert np.allclose(g.pose(np.array([s]))[0, :2], (0.0, 1.0 + r), atol=1e-7)
    tangent = float(g.heading(s)) + (0.0 if cls == 1 else math.pi)
    assert abs(math.remainder(tangent - 0.0, 2 * math.pi)) < 1e-6          # the motion's heading, +x
    chains = _touch_insertions(sc, path, chain)
    assert [c.events[0].s - s for c in chains] == pytest.approx([d * b for d in TOUCH_SHIFTS])
    assert all(c.kinds == "touch@0" and c.events[0].heading_class == cls for c in chains)



def test_least_norm_point_of_a_hull_is_the_closed_form():
    from mwr.polish import _least_norm

    assert _least_norm(np.array([[1.0, 0.0], [0.0, 1.0]])) == pytest.approx([0.5, 0.5], abs=1e-6)
    assert _least_norm(np.array([[1.0, 1.0], [1.0, -1.0]])) == pytest.approx([1.0, 0.0], abs=1e-6)
    assert _least_norm(np.array([[1.0, 0.0], [-1.0, 1.0], [-1.0, -1.0]])) == pytest.approx([0.0, 0.0], abs=1e-6)
    assert _least_norm(np.array([[3.0, 4.0]])) == pytest.approx([3.0, 4.0], abs=1e-9)


def test_gradient_sampling_follows_an_oblique_kink_where_every_coordinate_move_climbs():
    """f = 10|x − y| + (x + y − 2)²: from (0, 0) every move along ±x, ±y climbs (a wall of the V), the minimum
    (1, 1) lies down the kink x = y. Gradient sampling reaches it; both properties are checked, not assumed."""
    from mwr.polish import _sampled_descent

    def f(X):
        X = np.atleast_2d(X)
        return 10 * np.abs(X[:, 0] - X[:, 1]) + (X[:, 0] + X[:, 1] - 2) ** 2

    x0 = np.zeros(2)
    for t in (1e-1, 1e-3, 1e-6):
        assert np.all(f(np.array([[t, 0], [-t, 0], [0, t], [0, -t]])) > f(x0))
    x, fx = _sampled_descent(f, x0, float(f(x0)[0]), np.ones(2), iterations=200)
    assert fx == pytest.approx(float(f(x[None])[0]), abs=0)
    assert np.allclose(x, [1.0, 1.0], atol=1e-4) and fx < 1e-6


def test_coalescing_merges_near_coincident_events_and_keeps_the_chain_ends():
    """An arc and a touch 1e-4·b past its end become one arc to the touch; two rotations at one point become one
    rotation through both headings; the merged chain arrives and departs where the original does (its other free
    pieces unchanged) and costs the same to within the dropped hop. Events apart, or on opposite tangent classes,
    are left alone (None)."""
    from mwr.completion import COALESCE, _coalesced

    b, r = 0.5, 0.6
    sc = mwr.Scene(mwr.Robot(b, r), (Disc((0.0, 0.0), 1.0),))
    q0, q1 = (-4.0, -3.0, 0.3), (4.0, 3.5, -0.2)
    hop = 1e-4 * b
    arc, touch = ContactEvent("arc", 0, 1.0, 1.0, 1), ContactEvent("touch", 0, 2.0 + hop, 0.0, 1)
    chain = Chain(q0, q1, (arc, touch))
    merged = _coalesced(sc, chain)
    assert merged is not None and merged.kinds == "arc@0"
    assert merged.events[0].s == 1.0 and merged.events[0].ds == pytest.approx(1.0 + hop, abs=1e-15)
    ends, new = chain.ends(sc), merged.ends(sc)
    assert np.allclose(new[0], ends[0], atol=1e-12) and np.allclose(new[-1], ends[-1], atol=1e-12)
    assert merged.cost(sc) == pytest.approx(chain.cost(sc), abs=2 * hop)
    assert abs(merged.cost(sc) - chain.cost(sc)) < COALESCE * b

    rot_a = ContactEvent("rotation", 0, 1.0, theta_a=0.3, theta_b=0.3)
    rot_b = ContactEvent("rotation", 0, 1.0, theta_a=1.0 + 2 * math.pi, theta_b=1.2 + 2 * math.pi)
    chain = Chain(q0, q1, (rot_a, rot_b))
    merged = _coalesced(sc, chain)
    assert merged is not None and merged.kinds == "rotation@0"
    ev = merged.events[0]
    assert ev.theta_a == 0.3 and ev.theta_b == pytest.approx(1.2, abs=1e-12)
    ends, new = chain.ends(sc), merged.ends(sc)
    assert np.allclose(new[0], ends[0], atol=1e-12) and np.allclose(new[-1][1], ends[-1][1], atol=1e-12)
    assert heading_error(new[-1][0][2], ends[-1][0][2]) <= 1e-12

    far = ContactEvent("touch", 0, 2.0 + 0.5 * b, 0.0, 1)
    other_class = ContactEvent("touch", 0, 2.0 + hop, 0.0, -1)
    assert _coalesced(sc, Chain(q0, q1, (arc, far))) is None
    assert _coalesced(sc, Chain(q0, q1, (arc, other_class))) is None


def test_earlier_minima_samples_merge_within_the_coalescing_distance():
    """The contacts of earlier chains (step 6c) that lie within COALESCE·b of a sample already there, or of each
    other, become one sample: a point a hair from the chain's own contact adds only its new headings to it, two
    near-equal points (also across the boundary's seam) count once, a point farther away stays a sample of its
    own; nothing is lost (every point is within COALESCE·b of a returned sample, every heading within 1e-3 rad of
    a returned heading there)."""
    from mwr.completion import COALESCE, _extra_samples, _merged_samples

    b, r = 0.5, 0.6
    sc = mwr.Scene(mwr.Robot(b, r), (Disc((0.0, 0.0), 1.0), Disc((5.0, 0.0), 1.0)))
    length = sc.grown(0).length
    anchors = [(0, 1.0, (0.3, 0.5))]
    tiny = 1e-4 * b
    samples = [(0, 1.0 + tiny, (0.3 + 1e-5, 2.0)), (0, 1.0 + 2 * COALESCE * b, (1.0, 1.1)),
               (0, 1.0 + 2 * COALESCE * b + tiny, (1.0 + 2 * math.pi, 1.5)), (0, length - tiny, ()),
               (0, tiny, (0.7,)), (1, 1.0, ())]
    out = _merged_samples(sc, samples, anchors)
    points = sorted((j, round(s, 9)) for j, s, _ in out)
    assert points == sorted([(0, round(1.0 + 2 * COALESCE * b, 9)), (0, round(length - tiny, 9)), (1, 1.0),
                             (0, 1.0)])
    heads = {(j, round(s, 9)): h for j, s, h in out}
    assert heads[(0, 1.0)] == (0.3, 0.5, 2.0)                      # the anchor, with its one new heading
    assert heads[(0, round(1.0 + 2 * COALESCE * b, 9))] == (1.0, 1.1, 1.5)
    assert heads[(0, round(length - tiny, 9))] == (0.7,)
    for j, s, hs in samples:
        near = [(s2, h2) for j2, s2, h2 in out + anchors
                if j2 == j and abs(math.remainder(s - s2, length if j == 0 else sc.grown(1).length)) < COALESCE * b]
        assert near, (j, s)
        for h in hs:
            assert any(abs(math.remainder(h - g, 2 * math.pi)) <= 1e-3 for _, h2 in near for g in h2), (j, s, h)

    # in _extra_samples: the others' contacts merge into the chain's own (an arc's ends, a rotation's point)
    q0, q1 = (-4.0, -3.0, 0.3), (9.0, 3.5, -0.2)
    chain = Chain(q0, q1, (ContactEvent("arc", 0, 1.0, 1.0, 1),))
    near = Chain(q0, q1, (ContactEvent("rotation", 0, 2.0 + tiny, theta_a=0.1, theta_b=0.4),))
    own = _extra_samples(sc, chain, q0, q1)
    both = _extra_samples(sc, chain, q0, q1, others=[near, near, chain])
    assert len(both) == len(own) + 1 and both[:len(own)] == own
    assert both[-1][0] == 0 and both[-1][1] == 2.0 and set(both[-1][2]) == {0.1, 0.4}
