"""Issue 4, acceptance 1, 2, 4 and 5 on random scenes (mwr.scenes.generate) and on every shipped scene.

Default run: 16 random scenes with 1–3 mixed obstacles, all binding (below). ``pytest -m slow``:
200 random scenes with 1–8 obstacles. Each plan is checked by the exact collision check and by
dense sampling with an independent distance (tests/oracles.py), for its end and its cost, and
against the brute-force reference planner (exact ≤ reference).
"""

from __future__ import annotations


import numpy as np
import pytest

import mwr
from mwr import scenes
from mwr.boundary_motion import BoundarySegment
from mwr.collision import path_clearance
from mwr.reference import plan_reference
from mwr.scenes.generate import random_scene

from . import oracles
from .conftest import heading_error

# The generic E5 jump points are refined by golden section to 1e-7·(1 + |∂P|) in arc
# length (mwr.graph.jumps); the lemma residuals are linear in that error.
LEMMA_TOL = 1e-6


# Issue 17, item 3: in 14 of the 24 scenes random_scene(seed, 1 + seed % 3), seed < 24, the plan was the
# obstacle-free RS distance, so those tests never exercised avoidance. The default scenes are now the first 16
# seeds whose obstacle-free RS-optimal path collides (test_fast_scenes_are_the_first_binding_seeds recomputes
# them), and every one of them must bind: plan cost ≥ RS distance + BINDS (measured: the smallest excess among
# them is 3.3e-3, seed 20; the median 0.12).
BINDS = 1e-3


def _rs_collides(seed, n):
    sc = random_scene(seed, n)
    return not path_clearance(mwr.shortest_free_path(sc.start, sc.goal, sc.robot.b), sc.obstacles, sc.robot.r).free


FAST_SEEDS = [1, 2, 4, 6, 8, 11, 16, 19, 20, 23, 27, 29, 32, 34, 35, 38]
FAST = [(seed, 1 + seed % 3) for seed in FAST_SEEDS]
SLOW_KNOWN: dict = {}     # seed -> reason, for a known gap (strict xfail); empty since the E9 touches fixed 1167
SLOW = [pytest.param(seed, 1 + seed % 8, marks=pytest.mark.xfail(strict=True, reason=SLOW_KNOWN[seed]))
        if seed in SLOW_KNOWN else (seed, 1 + seed % 8) for seed in range(1000, 1200)]


def check_plan(sc, p):
    """Acceptance 1: free (exact check and dense sampling), ends exactly at the goal, cost = Σ segment costs."""
    assert p.status == "optimal", p.reason
    end = np.array(p.path.end)
    assert np.abs(end[:2] - np.array(sc.goal[:2])).max() <= 1e-9
    assert heading_error(end[2], sc.goal[2]) <= 1e-9
    assert p.cost == pytest.approx(sum(s.cost(sc.robot.b) for s in p.path.segments), rel=0, abs=1e-9)
    assert p.cost >= mwr.free_distance(sc.start, sc.goal, sc.robot.b) - 1e-9
    for k, seg in enumerate(p.path.segments):
        if not isinstance(seg, BoundarySegment):
            sub = mwr.Path(tuple(p.path.junctions[k]), (seg,), sc.robot.b)
            assert path_clearance(sub, sc.obstacles, sc.robot.r).free, (k, seg)
    q = p.path.sample(max(2000, int(200 * p.path.duration)))
    assert float(np.min(oracles.clearance(sc, q[:, :2]))) >= -1e-9


def check_lemmas(p):
    """Acceptance 5 (MATH.md §5): heading tangent; tight: λ3 = 0, φ1 = φ2 = ±1; loose: a rotation in place."""
    for jp in p.jump_points:
        ext = jp.free_piece
        if jp.kind == "rotation":
            # a rotation in place at a contact (mwr.graph.contacts): the heading is free and
            # the costate may jump; each adjoining free piece is an extremal on its own
            assert ext is not None and ext.residual <= 1e-9 and ext.max_abs_phi <= 1 + LEMMA_TOL, jp
            continue
        if jp.kind == "touch":
            # a graze inside a segment (mwr.graph.touches, or the second contact bounding one): the
            # motion is tangent to ∂P there, the costate may jump, each side is an extremal on its own
            assert jp.tangent_error <= 1e-7, jp
            assert ext is not None and ext.residual <= 1e-9 and ext.max_abs_phi <= 1 + LEMMA_TOL, jp
            continue
        assert jp.tangent_error <= 1e-9
        if ext is None:
            continue
        if ext.kind == "tight":
            assert abs(jp.lambda3) <= LEMMA_TOL, jp
            assert abs(jp.phi[0] - jp.phi[1]) <= LEMMA_TOL and abs(abs(jp.phi[0]) - 1) <= LEMMA_TOL, jp
        else:
            # a loose free piece (turning one way, cost b·|Δθ|) is an extremal with c1 = c2 = 0 and
            # |c3| = 2b. The seed's Lemma 6 would make the whole path loose; plans leave a boundary
            # arc by a loose piece where the loose family stops existing for an earlier departure,
            # and the OCP agrees that they are locally optimal (test below): the costate jumps there.
            assert ext.kind in ("loose", "trivial"), ext.kind
            if ext.kind == "loose":
                assert ext.residual <= 1e-9 and ext.max_abs_phi <= 1 + LEMMA_TOL, ext


@pytest.fixture(scope="module")
def fast_plans():
    out = {}
    for seed, n in FAST:
        sc = random_scene(seed, n)
        out[seed] = (sc, mwr.plan(sc))
    return out


@pytest.mark.parametrize("seed", [s for s, _ in FAST])
def test_random_plan_is_free_exact_and_not_worse_than_the_reference(fast_plans, seed):
    sc, p = fast_plans[seed]
    check_plan(sc, p)
    ref = plan_reference(sc, resolution=1)
    assert p.cost <= ref.cost + 1e-9, (p.cost, ref.cost, ref.word)


def test_fast_scenes_are_the_first_binding_seeds():
    assert [seed for seed in range(FAST_SEEDS[-1] + 1) if _rs_collides(seed, 1 + seed % 3)] == FAST_SEEDS


def test_every_fast_scene_binds(fast_plans):
    """The count of binding scenes is asserted (all 16): a planner that ignored obstacles, or scenes that stopped
    putting them in the way, fails here."""
    excess = {seed: p.cost - mwr.free_distance(sc.start, sc.goal, sc.robot.b) for seed, (sc, p) in fast_plans.items()}
    binding = [seed for seed, e in excess.items() if e >= BINDS]
    assert len(binding) == len(FAST) == 16, excess


@pytest.mark.parametrize("seed", [s for s, _ in FAST])
def test_random_plan_satisfies_the_jump_lemmas(fast_plans, seed):
    check_lemmas(fast_plans[seed][1])


@pytest.mark.slow
def test_loose_departure_from_a_boundary_arc_is_locally_optimal_by_the_ocp(fast_plans):
    """random_scene(1, 2) leaves ∂P_1 by the loose piece R- L+ after a tight arc: no OCP nearby is cheaper.

    Slow (issue 17, item 9: 24 s of the default run); the default keeps the loose piece's extremal conditions
    (test_random_plan_satisfies_the_jump_lemmas[1]) and the OCP agreement on Fig. 4 (tests/test_contacts.py)."""
    ocp = pytest.importorskip("ocp")
    sc, p = fast_plans[1]
    assert any(isinstance(s, BoundarySegment) for s in p.path.segments)
    assert any(jp.free_piece is not None and jp.free_piece.kind == "loose" for jp in p.jump_points)
    res = ocp.solve_uniform(sc, p.path, N=400, time_factor=1.5)
    assert res.success, res.status
    assert res.cost >= p.cost - res.discretisation_bound() - 1e-9


@pytest.mark.parametrize("name", scenes.names())
def test_shipped_plans_satisfy_the_jump_lemmas(name):
    p = mwr.plan(scenes.load(name))
    check_lemmas(p)


@pytest.fixture(scope="module")
def two_touches():
    sc = random_scene(1167, 8)
    return sc, mwr.plan(sc)


def test_touch_fixed_by_a_second_contact_beats_the_reference(two_touches):
    """random_scene(1167, 8): the reference planner found R S R·R L S R, touching ∂P_2 inside a swing with no
    boundary travel, its position fixed where the second swing starts to cut into P_2. The E9 touch family
    (mwr.graph.touches) must reach it; its jump points are touches with an extremal on each side."""
    sc, p = two_touches
    check_plan(sc, p)
    check_lemmas(p)
    assert p.counts["E9"][1] > 0
    assert sum(jp.kind == "touch" for jp in p.jump_points) >= 2
    ref = plan_reference(sc, resolution=1)
    assert p.cost <= ref.cost + 1e-9, (p.cost, ref.cost, ref.word)


@pytest.mark.slow
def test_two_touch_plan_is_the_limit_of_the_ocp(two_touches):
    """The uniform OCP seeded from that plan: any cheaper OCP solution must be discretisation error, so the gap
    shrinks as N doubles (it did not, −2.98e-5 → −2.93e-5 relative, while the second touch kept the goal word).

    Slow (issue 17, item 9: 29 s, N = 400 and 800); the default keeps the plan of this scene against the reference
    and its touch lemmas (test_touch_fixed_by_a_second_contact_beats_the_reference)."""
    ocp = pytest.importorskip("ocp")
    sc, p = two_touches
    gaps = []
    for n in (400, 800):
        res = ocp.solve_uniform(sc, p.path, N=n, time_factor=1.5)
        assert res.success, res.status
        assert res.cost >= p.cost - res.discretisation_bound() - 1e-9
        gaps.append(p.cost - res.cost)
    assert gaps[1] <= max(0.5 * gaps[0], 1e-9), gaps


# Seed 1 (its three re-plans cost 4 s, the most of the four) runs under ``pytest -m slow``; seeds 2, 4 and 6, each
# with a boundary arc, by default.
@pytest.mark.parametrize("seed", [pytest.param(s, marks=pytest.mark.slow) if s == 1 else s for s in FAST_SEEDS[:4]])
def test_random_invariances(fast_plans, seed):
    """Acceptance 4: rigid motion, scaling and time reversal leave the cost unchanged (scaled by the factor)."""
    sc, p = fast_plans[seed]
    assert mwr.plan(sc.moved(-1.1, (3.0, 0.5))).cost == pytest.approx(p.cost, rel=1e-9)
    assert mwr.plan(sc.scaled(0.6)).cost == pytest.approx(0.6 * p.cost, rel=1e-9)
    assert mwr.plan(sc, sc.goal, sc.start).cost == pytest.approx(p.cost, rel=1e-9)


def test_random_scene_is_reproducible_and_valid():
    a, b = random_scene(5, 6), random_scene(5, 6)
    assert a.to_dict() == b.to_dict() and len(a.obstacles) == 6
    assert float(a.clearance(np.array(a.start[:2]))) > 0 and float(a.clearance(np.array(a.goal[:2]))) > 0
    with pytest.raises(mwr.errors.InvalidParameterError, match="n_obstacles"):
        random_scene(0, -1)


@pytest.mark.slow
@pytest.mark.parametrize("seed,n", SLOW)
def test_200_random_scenes_against_the_reference(seed, n):
    sc = random_scene(seed, n)
    p = mwr.plan(sc)
    check_plan(sc, p)
    check_lemmas(p)
    ref = plan_reference(sc, resolution=1)
    assert p.cost <= ref.cost + 1e-9, (p.cost, ref.cost, ref.word)
