"""Direct tests of ocp's public names that had none (issue 17, item 8): PhaseOCP, perturbed_seed, OcpError."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr
import ocp
from mwr.errors import MwrError
from ocp.seed import seed_from_path


@pytest.fixture(scope="module")
def planned():
    sc = mwr.scenes.load("single_disc")
    return sc, mwr.plan(sc)


def test_phase_ocp_reproduces_a_certified_plan(planned):
    """PhaseOCP built directly (not through solve_phase): the seed's word with free durations, exact flows.
    Seeded from the certified optimum of single_disc it must stay there: the cost to 1e-9 (measured 3e-14 through
    crosscheck), an end on the goal, a re-built path of the same word that is free by mwr's exact check."""
    sc, p = planned
    prob = ocp.PhaseOCP(sc, p.path)
    res = prob.solve()
    assert isinstance(res, ocp.PhaseResult) and res.problem is prob
    assert res.success, res.status
    assert abs(res.cost - p.cost) <= 1e-9, res.cost - p.cost
    assert res.max_violation <= 1e-8
    assert [s.kind for s in res.path.segments] == [s.kind for s in prob.path.segments]
    assert np.abs(np.array(res.path.end[:2]) - np.array(sc.goal[:2])).max() <= 1e-7
    assert res.path.cost == pytest.approx(res.cost, abs=1e-7)
    assert len(res.switch_times) == len(res.durations) + 1 and res.switch_times[-1] == pytest.approx(res.durations.sum())
    assert len(res.contacts) == sum(s.kind == "B" for s in prob.path.segments) >= 1


def test_phase_ocp_rejects_a_colliding_seed(planned):
    sc, _ = planned
    through = mwr.shortest_free_path(sc.start, sc.goal, sc.robot.b)           # straight through the disc
    with pytest.raises(ocp.OcpInputError):
        ocp.PhaseOCP(sc, through)
    with pytest.raises(MwrError):
        ocp.PhaseOCP(sc, "not a path")


def test_perturbed_seed_keeps_the_ends_and_is_linear_in_the_amplitude(planned):
    """The state noise is Σ_{m=1..3} c_m sin(mπs) with c_m ~ N(0, a/m): zero at both ends, a combination of
    those three modes exactly, proportional to the amplitude for the same generator state; controls in [−1, 1]."""
    sc, p = planned
    base = seed_from_path(p.path, 60, 1.25 * p.path.duration)
    one = ocp.perturbed_seed(base, np.random.default_rng(4), 0.1)
    two = ocp.perturbed_seed(base, np.random.default_rng(4), 0.2, label="x")
    n1, n2 = one.X - base.X, two.X - base.X
    assert one.N == base.N and one.T == base.T and two.label == "x" and "noise(0.1)" in one.label
    assert np.abs(n1[[0, -1]]).max() <= 1e-15 and np.abs(n1).max() > 1e-3
    np.testing.assert_allclose(n2, 2 * n1, atol=1e-15)
    s = np.linspace(0.0, 1.0, base.N + 1)
    modes = np.column_stack([np.sin(m * math.pi * s) for m in (1, 2, 3)])
    coef, *_ = np.linalg.lstsq(modes, n1, rcond=None)
    np.testing.assert_allclose(modes @ coef, n1, atol=1e-14)
    assert np.all(np.abs(one.U) <= 1.0) and not np.array_equal(one.U, base.U)
    again = ocp.perturbed_seed(base, np.random.default_rng(4), 0.1)
    np.testing.assert_array_equal(again.X, one.X)                          # reproducible from the generator


def test_ocp_error_is_an_mwr_error_distinct_from_bad_input():
    """OcpError (internal failures) is caught by ``except MwrError`` like every mwr error, and is not the
    bad-input error: callers can tell a construction failure from their own mistake."""
    assert issubclass(ocp.OcpError, MwrError)
    assert not issubclass(ocp.OcpError, ocp.OcpInputError) and not issubclass(ocp.OcpInputError, ocp.OcpError)
    assert issubclass(ocp.OcpInputError, mwr.errors.InvalidInputError)
    with pytest.raises(MwrError, match="internal"):
        raise ocp.OcpError("internal: the NLP has no variables")


def test_solve_converged_stops_at_the_first_converged_grid(planned):
    """On a scene where every grid converges the ladder is one solve, the default N = 300, T = 1.5·duration."""
    sc, p = planned
    solved = ocp.solve_converged(sc, p.path)
    assert solved.success and solved.attempts == ((300, 1.5, solved.result.status),)
    assert solved.result.N == 300 and solved.result.T == pytest.approx(1.5 * p.path.duration)
    assert solved.result.cost >= p.cost - solved.result.discretisation_bound() - 1e-9


def test_solve_converged_goes_down_the_ladder_past_a_failed_solve(planned):
    """A grid where IPOPT stops (here: one IPOPT iteration allowed) is followed by the next rung, and an unconverged
    answer says so: every rung tried, ``success`` False, the last attempt's result kept."""
    sc, p = planned
    starved = ocp.solve_converged(sc, p.path, ladder=((50, 1.5), (60, 1.25)), ipopt_options={"max_iter": 1})
    assert not starved.success and [a[:2] for a in starved.attempts] == [(50, 1.5), (60, 1.25)]
    assert all(a[2] != "Solve_Succeeded" for a in starved.attempts)
    assert starved.result.N == 60 and not starved.result.success


@pytest.mark.slow
def test_solve_converged_answers_where_the_first_grid_fails():
    """Adversarial scene 160: IPOPT hits its iteration limit at N = 300, T = 1.5·duration (measured 2026-12-22) and
    converges on the next rung, within its discretisation bound of the plan."""
    from mwr.scenes.adversarial import adversarial_scene
    sc = adversarial_scene(160)
    p = mwr.plan(sc)
    solved = ocp.solve_converged(sc, p.path)
    assert solved.success and len(solved.attempts) >= 2, solved.attempts
    assert solved.result.cost >= p.cost - solved.result.discretisation_bound() - 1e-9
