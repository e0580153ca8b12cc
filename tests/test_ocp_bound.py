"""ocp.discretisation_bound against measured convergence (issue 17, item 1).

The bound is the slack of every "the OCP found nothing cheaper" check: it claims the grid
solution lies at most that far *below* the continuous optimum.  Here the optimum is known
without the OCP — the closed-form Reeds–Shepp distance at radius b for obstacle-free
queries, and the certified plan of ``single_disc`` (exhaustive chain search; it is also
the taut-string closed form of ``tests/test_reference.py``) — so the gap J* − J_N is
measured at N and 2N and compared with the bound of each solution.

Measured when this file was written (uniform OCP seeded from the optimum, default
T = 1.25·duration): the gap falls as N⁻⁴ (×14–16 per doubling), e.g. 2.4e-5 → 1.7e-6 at
N = 10 → 20 on the first free pair and 6.0e-6 → 4.0e-7 at N = 25 → 50 on single_disc; the
bound is never below it, but it is 6e3–9e3 times the gap in free space and 6e4–1.3e5
times on single_disc (N = 25–100).  The issue asks for at most 10×: that does not hold
(``test_the_bound_is_within_ten_times_the_gap`` is a strict xfail with these figures; the
bound is sound here but loose — reported to the lead).  What is asserted: soundness at N
and 2N, the N⁻⁴ order of the gap, and the measured looseness as an envelope (a bound
grown by a large factor, or one that stops depending on N, fails here).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

import mwr
import ocp
from tests.conftest import random_pairs

B = 0.5
FREE = mwr.Scene(mwr.Robot(B, 0.6), [])
# bound / gap measured at most 1.3e5 (single_disc, N = 100; at N ≥ 50 its gap 2.4e-8 is down to IPOPT's tolerance); the envelope leaves a factor ~2 for other machines
ENVELOPE = 3e5


def _free_pair(k):
    q0, q1 = random_pairs(np.random.default_rng(3), 4, B, reach=8.0)
    return q0[k], q1[k]


@functools.lru_cache(maxsize=None)
def _measured(case, N):
    """(gap J* − J_N, bound, J*) of the uniform OCP at N, seeded from the known optimum."""
    if case == "single_disc":
        sc = mwr.scenes.load("single_disc")
        p = mwr.plan(sc)
        assert p.certificate.exhaustive          # the optimum is certified, not just planned
        best, path = p.cost, p.path
    else:
        q0, q1 = _free_pair(int(case.split("_")[1]))
        sc = FREE
        best = float(mwr.free_distance(q0, q1, B))
        path = mwr.shortest_free_path(q0, q1, B)
    res = ocp.solve_uniform(sc, path, N=N)
    assert res.success, (case, N, res.status)
    bound = ocp.discretisation_bound(res, sc)
    assert bound == res.discretisation_bound()
    return best - res.cost, bound, best


def _check(case, N):
    (g1, b1, J), (g2, b2, _) = _measured(case, N), _measured(case, 2 * N)
    # the gaps are measurable (above IPOPT's tolerance 1e-8·J), so the comparisons below mean something
    assert g1 > 10e-8 * J and g2 > 2e-8 * J, (case, g1, g2)
    assert b1 >= g1 and b2 >= g2, (case, N, g1, b1, g2, b2)               # sound at N and at 2N
    assert 8 <= g1 / g2 <= 32, (case, g1 / g2)                              # the gap is O(N⁻⁴) (16 per doubling)
    assert 8 <= b1 / b2 <= 32, (case, b1 / b2)                              # and so is the bound
    assert b1 <= ENVELOPE * g1 and b2 <= ENVELOPE * g2, (case, b1 / g1, b2 / g2)


@pytest.mark.parametrize("case, N", [("free_0", 10), ("single_disc", 25)])
def test_the_bound_covers_the_measured_gap(case, N):
    _check(case, N)


@pytest.mark.slow
@pytest.mark.parametrize("case, N", [("free_0", 20), ("free_1", 10), ("free_1", 20), ("free_3", 10)])
def test_the_bound_covers_the_measured_gap_more_cases(case, N):
    _check(case, N)


@pytest.mark.xfail(strict=True, reason="discretisation_bound is sound but 6e3-1.3e5 times the measured gap "
                                       "(issue 17 asks for at most 10x); reported, not fixed")
def test_the_bound_is_within_ten_times_the_gap():
    for case, N in (("free_0", 10), ("single_disc", 25)):
        g, bound, _ = _measured(case, N)
        assert bound <= 10 * g, (case, N, bound / g)


@pytest.mark.parametrize("k", [0, 1])
def test_the_free_gap_is_the_exact_flows_end_error(k):
    """Where the looseness comes from: without obstacles the gap is the RK4 error itself — the exact flow of the
    grid control (ocp.rollout) ends ε from the goal with ε within 0.5–2× the gap (measured 0.9–1.1 at N = 10,
    20, 40), while the bound's a-priori RK4 term 4·T(Δt/b)⁴/120 is ~1e4 times it. A bound built on the measured
    ε (and the measured dip, which on single_disc is 1.2–2× the gap) could meet the 10× of the issue."""
    q0, q1 = _free_pair(k)
    d = float(mwr.free_distance(q0, q1, B))
    for N in (10, 20):
        res = ocp.solve_uniform(FREE, mwr.shortest_free_path(q0, q1, B), N=N)
        eps = ocp.rollout(res, per_interval=16).end_error
        assert 0.5 <= eps / (d - res.cost) <= 2.0, (k, N, eps, d - res.cost)


def test_the_bound_of_a_free_solution_is_its_rk4_term():
    """Without obstacles only (ii) and IPOPT's share remain: 4·T(Δt/b)⁴/120 + 1e-8·J, recomputed here."""
    q0, q1 = _free_pair(0)
    res = ocp.solve_uniform(FREE, mwr.shortest_free_path(q0, q1, B), N=10)
    want = 4 * res.T * (res.T / res.N / B) ** 4 / 120 + 1e-8 * abs(res.cost)
    assert ocp.discretisation_bound(res, FREE) == pytest.approx(want, rel=1e-12)
