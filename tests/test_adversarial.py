"""Completeness on adversarial scenes (issue 12): starts at obstacles, thin walls, clusters, channels, pockets.

Scenes come from :func:`mwr.scenes.adversarial.adversarial_scene` (the layouts in turn, robots
with r close to b and r ≫ b). For each plan:

* it is collision-free by the exact check and by dense sampling, ends at the goal, and its cost
  is the sum of its segments' (``check_plan``);
* the uniform OCP (N = 300, seeded from the plan, horizon 1.5× its duration) converges and finds
  nothing cheaper than the plan by more than its discretisation bound
  (:func:`ocp.discretisation_bound`: the a-posteriori estimate of :mod:`ocp.bound` from the exact
  flow's end error and dip and the NLP's sensitivities, 2.1–6.9× the measured gap on known optima);
* the reference planner (the unbounded chain search, :mod:`mwr.reference`) at levels 1 and 2 is
  never below the plan − 1e-9.

Default run: one scene of each layout (plan checks and the level-1 reference; the OCP on seed 2, and on
seed 0 too under ``-m slow``); the scenes that closed one gap each are in ``test_adversarial_cases.py``.
``pytest -m slow``: 300 scenes with all checks, and multi-start OCP (10 seeds) on 20 of them.
"""

from __future__ import annotations

import pytest

import mwr
from mwr.reference import plan_reference
from mwr.scenes.adversarial import ADVERSARIAL_KINDS, adversarial_scene

from .test_planner_random import check_plan

FAST = list(range(len(ADVERSARIAL_KINDS)))
# Known gaps on the 300 (issue 12, open), measured 2026-12-22 after the earlier-minima samples were merged
# (mwr.completion._merged_samples) with ``python benchmarks/adversarial_check.py --first 0 --n 150 --no-reference``
# and ``--first 150 --n 150`` (the same OCP as the test, ocp.solve_converged: N = 300 and on down its ladder where
# IPOPT fails): the OCP seeded from the plan is cheaper beyond its bound on 15 scenes (up to 3.1e-2, scene 120).
# 173 is new: the last refinement pass (completion step 6c) lowered its plan 10.901132 -> 10.901035, and the OCP
# seeded from the new plan finds 10.900819 (from the old one it stopped at a dearer 10.905847).
# Strict: a fix makes them pass and the marks must go.
SLOW_KNOWN = {41: "OCP 4.9e-06 below", 42: "OCP 5.4e-03 below", 53: "OCP 3.1e-04 below", 78: "OCP 2.3e-03 below",
              117: "OCP 1.6e-03 below", 120: "OCP 3.1e-02 below", 137: "OCP 7.3e-04 below",
              147: "OCP 2.2e-03 below", 172: "OCP 6.2e-08 below", 173: "OCP 2.0e-05 below",
              178: "OCP 8.8e-04 below", 199: "OCP 1.7e-03 below", 263: "OCP 1.4e-03 below",
              279: "OCP 1.3e-03 below", 282: "OCP 2.7e-04 below"}
SLOW = [pytest.param(s, marks=pytest.mark.xfail(strict=True, reason="issue 12 gap: " + SLOW_KNOWN[s]))
        if s in SLOW_KNOWN else s for s in range(300)]
# Known completeness gaps (issue 12, open): a multi-start OCP is below the plan beyond its discretisation bound
# (measured 2026-12-22 after the swing contacts closed seeds 45, 75, 90 and 225: scene 120 plan 2.255010, OCP 2.183675
# from every seed; scene 135 plan 2.785009, OCP 2.761127 from the RS and interpolation seeds; scene 120's plan is
# 2.252981 since, not re-measured with the multistart).
# Strict: a fix makes them pass and the marks must go.
MULTI_KNOWN = {120: "OCP 3.2e-2 below", 135: "OCP 8.6e-3 below"}
MULTI = [pytest.param(s, marks=pytest.mark.xfail(strict=True, reason="issue 12 gap: " + MULTI_KNOWN[s]))
         if s in MULTI_KNOWN else s for s in range(0, 300, 15)]           # 20 scenes, every layout


def _ocp_not_cheaper(sc, p):
    ocp = pytest.importorskip("ocp")
    solved = ocp.solve_converged(sc, p.path)      # N = 300, T = 1.5·duration first; other grids only if IPOPT fails
    res = solved.result
    assert res.success, (sc.name, solved.attempts)
    bound = res.discretisation_bound()
    assert res.cost >= p.cost - bound - 1e-9, (sc.name, p.cost, res.cost, bound)
    return res, bound


def test_the_generator_draws_every_layout_reproducibly():
    for seed in FAST:
        a, b = adversarial_scene(seed), adversarial_scene(seed)
        assert a.to_dict() == b.to_dict()
        assert a.name.startswith(f"adversarial_{ADVERSARIAL_KINDS[seed]}")
    near = adversarial_scene(0)                     # near_start: the start 0–0.06 from a grown obstacle
    assert min(abs(float(near.grown(j).signed_distance(near.start[:2]))) for j in range(len(near.obstacles))) <= 0.06
    with pytest.raises(mwr.errors.InvalidParameterError, match="kind"):
        adversarial_scene(0, "maze")


@pytest.fixture(scope="module")
def fast_plans():
    return {s: (adversarial_scene(s), mwr.plan(adversarial_scene(s))) for s in FAST}


@pytest.mark.parametrize("seed", FAST)
def test_adversarial_plan_is_exact_and_not_above_the_reference(fast_plans, seed):
    sc, p = fast_plans[seed]
    check_plan(sc, p)
    ref = plan_reference(sc, resolution=1)
    assert ref.status == "optimal"
    assert ref.cost >= p.cost - 1e-9, (sc.name, p.cost, ref.cost)
    c = p.certificate
    # the search is exhaustive unless the planner's expansion cap (200) stopped it, and it says which
    assert c is not None and c.configurations > 0 and (c.exhaustive or c.expanded > 200)


# The OCP on seed 2 (cluster: three boundary arcs, the chain search stopped by its cap) runs by default; seed 0
# (near start, 10 s of the default suite's OCP time) runs under ``pytest -m slow`` (here, and in
# test_300_adversarial_scenes[0]).
@pytest.mark.parametrize("seed", [pytest.param(0, marks=pytest.mark.slow), 2])
def test_adversarial_plan_is_not_beaten_by_the_ocp(fast_plans, seed):
    sc, p = fast_plans[seed]
    _ocp_not_cheaper(sc, p)


@pytest.mark.slow
@pytest.mark.parametrize("seed", SLOW)
def test_300_adversarial_scenes(seed):
    sc = adversarial_scene(seed)
    p = mwr.plan(sc)
    check_plan(sc, p)
    _ocp_not_cheaper(sc, p)
    for level in (1, 2):
        ref = plan_reference(sc, resolution=level)
        assert ref.cost >= p.cost - 1e-9, (sc.name, level, p.cost, ref.cost)


@pytest.mark.slow
@pytest.mark.parametrize("seed", MULTI)
def test_multistart_finds_nothing_cheaper(seed):
    ocp = pytest.importorskip("ocp")
    sc = adversarial_scene(seed)
    p = mwr.plan(sc)
    ms = ocp.multistart(sc, p, n_seeds=10, N=200, progress=False)
    assert len(ms.runs) == 10 and ms.feasible, ms.table()
    assert not ms.cheaper, ms.table()


@pytest.mark.slow
def test_scene_25_is_closed_by_default_and_thorough_is_never_dearer():
    """Scene 25 (near start): the default plan was 0.8 % above the OCP (8.242700 against 8.178788) while the
    chain search stopped at 200 expansions; with the cap at 1000 it reaches the OCP's optimum (8.178534), and
    ``thorough=True`` is exact and never dearer. The OCP (seeded from the plan) is the independent reference.
    """
    sc = adversarial_scene(25)
    default = mwr.plan(sc, cache=False)
    check_plan(sc, default)
    _ocp_not_cheaper(sc, default)
    thorough = mwr.plan(sc, cache=False, thorough=True)
    check_plan(sc, thorough)
    assert thorough.cost <= default.cost


@pytest.mark.slow
def test_scene_120_is_closed_in_thorough_mode():
    """Scene 120 (near start), the largest default gap (plan 2.252981, the OCP 2.183680: 3.1e-2): the optimum is
    rotation → touch on one obstacle, the default chain a detour of zero rotations and an arc there. Thorough mode
    (penalised rounds, dropped events) reaches the OCP's optimum: the OCP seeded from the thorough plan is not
    cheaper beyond its bound, and the thorough plan is exact and not dearer than the default one (~3 min)."""
    sc = adversarial_scene(120)
    default = mwr.plan(sc)
    thorough = mwr.plan(sc, thorough=True)
    check_plan(sc, thorough)
    assert thorough.cost <= default.cost
    _ocp_not_cheaper(sc, thorough)
