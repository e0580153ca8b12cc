"""The OCPs against the exact planner on the shipped scenes (issue 5, acceptance 1).

* phase OCP seeded from the plan: its optimum equals the graph cost to ≤ 1e-6 relative;
* uniform grid: within 1e-3 relative at N = 400 and the gap shrinks as N doubles
  (or sits at the solver's noise floor, 1e-6 relative);
* never cheaper than the graph beyond the discretisation bound — if it is, that is a
  planner gap: the test fails and prints both costs (never widen the tolerance; known
  gaps are strict xfails naming the costs).
"""

from __future__ import annotations

import functools

import pytest

import mwr
import ocp

KNOWN_GAPS: dict[str, str] = {
    # scene name -> reason (strict xfail). fig4_equal_angle was one until the planner's E3/E8 commit
    # (df9d3fc): the plan cost 3.3307 while the uniform OCP found a verified 2.7717; the plan is now 2.70669.
}
NOISE_FLOOR = 1e-6


@functools.lru_cache(maxsize=None)
def planned(name):
    scene = mwr.scenes.load(name)
    plan = mwr.plan(scene)
    return scene, plan


def _scenes():
    out = []
    for name in mwr.scenes.names():
        marks = [pytest.mark.xfail(strict=True, reason=KNOWN_GAPS[name])] if name in KNOWN_GAPS else []
        out.append(pytest.param(name, marks=marks, id=name))
    return out


# The default run checks the uniform grid's convergence on single_disc; two_discs (the same check on a second
# scene) runs under ``pytest -m slow``, with every shipped scene at N = 400, 800 (test_uniform_grid_converges_all_scenes).
FAST_UNIFORM = ["single_disc", pytest.param("two_discs", marks=pytest.mark.slow)]


def _not_cheaper(scene, plan, res, label):
    bound = res.discretisation_bound()
    assert res.cost >= plan.cost - bound, (
        f"{label}: OCP found a path CHEAPER than the graph beyond the discretisation bound "
        f"(planner bug?): OCP {res.cost:.12g} vs graph {plan.cost:.12g} (bound {bound:.3g})")


def test_enough_scenes_are_planned():
    ok = [n for n in mwr.scenes.names() if planned(n)[1].status == "optimal"]
    assert len(ok) >= 8, ok


@pytest.mark.parametrize("name", _scenes())
def test_phase_ocp_returns_graph_cost(name):
    scene, plan = planned(name)
    res = ocp.solve_phase(scene, plan.path)
    assert res.success, f"{name}: phase OCP {res.status} ({res.collision})"
    rel = (res.cost - plan.cost) / plan.cost
    assert abs(rel) <= 1e-6, f"{name}: phase OCP {res.cost:.12g} vs graph {plan.cost:.12g} (rel {rel:.2e})"
    assert res.path is not None and abs(res.path.cost - res.cost) <= 1e-9 * plan.cost


def _uniform_gaps(name, Ns, time_factor=1.25):
    scene, plan = planned(name)
    gaps = {}
    for N in Ns:
        res = ocp.solve_uniform(scene, plan.path, N=N, time_factor=time_factor)
        assert res.success, f"{name} N={N}: {res.status}"
        _not_cheaper(scene, plan, res, f"{name} N={N}")
        gaps[N] = (res.cost - plan.cost) / plan.cost
    return gaps


def _check_gaps(name, gaps):
    assert abs(gaps[400]) <= 1e-3, f"{name}: uniform N=400 relative gap {gaps[400]:.3e}"
    Ns = sorted(gaps)
    for a, b in zip(Ns, Ns[1:]):
        assert abs(gaps[b]) <= max(abs(gaps[a]), NOISE_FLOOR), f"{name}: gap grew from N={a} to N={b}: {gaps}"


@pytest.mark.parametrize("name", FAST_UNIFORM)
def test_uniform_grid_converges_fast(name):
    _check_gaps(name, _uniform_gaps(name, (200, 400)))


@pytest.mark.parametrize("name", ["single_disc"])
def test_uniform_grid_gap_shrinks_with_a_tight_horizon(name):
    """With T equal to the path's duration the switch times cannot slide onto grid nodes, so the
    grid error is visible: the gap is positive and at least halves when N doubles."""
    gaps = _uniform_gaps(name, (200, 400), time_factor=1.0)
    assert gaps[200] > NOISE_FLOOR, gaps
    assert 0 < gaps[400] <= 0.5 * gaps[200], gaps


@pytest.mark.slow
@pytest.mark.parametrize("name", _scenes())
def test_uniform_grid_converges_all_scenes(name):
    _check_gaps(name, _uniform_gaps(name, (400, 800)))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["cluttered", "two_discs", "fig3_bitangents", "enclosed_start"])
def test_uniform_grid_gap_shrinks_with_a_tight_horizon_more_scenes(name):
    gaps = _uniform_gaps(name, (200, 400, 800), time_factor=1.0)
    assert abs(gaps[400]) <= 1e-3, gaps
    for a, b in ((200, 400), (400, 800)):
        assert abs(gaps[b]) <= max(0.5 * abs(gaps[a]), NOISE_FLOOR), gaps


# fig4_equal_angle (a rotation in place at a contact) by default; single_disc under ``pytest -m slow``.
@pytest.mark.parametrize("name", [pytest.param("single_disc", marks=pytest.mark.slow), "fig4_equal_angle"])
def test_grid_solution_is_a_real_path(name):
    """The exact flow of the grid control (no RK4) ends at the goal and stays clear up to the sagitta
    between constrained points: the grid cost is the cost of a (nearly) feasible path, which is what makes
    a cheaper-than-graph result a planner gap, not an artefact."""
    scene, plan = planned(name)
    res = ocp.solve_uniform(scene, plan.path, N=400)
    assert res.success, res.status
    ro = ocp.rollout(res, per_interval=32)
    assert ro.end_error <= 1e-7
    # between constrained points (≤ ℓ/2 apart, ℓ the longest step) the flow may dip by a sagitta
    ell = float((0.5 * abs(res.U[:, 0] + res.U[:, 1])).max() * res.dt)
    assert ro.min_clearance >= -ell * ell / (8.0 * scene.robot.r) - 1e-9
    assert abs(ro.cost - res.cost) <= 1e-7 * res.cost
