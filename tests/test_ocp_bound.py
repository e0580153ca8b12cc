"""ocp.discretisation_bound against measured convergence (issue 17, item 1).

The bound is the slack of every "the OCP found nothing cheaper" check: it claims the grid
solution lies at most that far *below* the continuous optimum.  Here the optimum is known
without the OCP — the closed-form Reeds–Shepp distance at radius b for obstacle-free
queries, the taut-string length of the one- and two-disc scenes of
``tests/test_reference.py`` (computed there from tangent lines and arcs alone), and the
certified plan of the shipped ``single_disc`` — so the gap J* − J_N is measured at N and
2N and compared with the bound of each solution.

The bound (ocp/bound.py) is 2·E + 1e-8·|J_N| with E = |μ_xy||δ_xy| + |μ_θ||δ_θ| + S_r·d,
the first-order estimate of V(q_g) − V_{r−d}(q_e) from the exact flow's end error δ and
dip d and the NLP's sensitivities μ_{N−1} (to the goal) and S_r (to the robot radius).
Its two sensitivities are checked here against independent derivatives: the RS distance
to the exact flow's end (free space) and the closed form's derivative in the radius.

Measured when this file was written (seeded from the optimum, T = 1.25·duration): the
gap falls as N⁻⁴ (×12–17 per doubling); E/gap is 1.05–1.35 and bound/gap 2.1–3.3 at the
default cases below, E/gap up to 1.64 and bound/gap up to 6.9 (single_disc, N = 100, a gap
of 2.4e-8) in the slow ones (``pytest tests/test_ocp_bound.py -m "slow or not slow" -s``
prints them); the a-priori bound of earlier versions was 6e3–6e5 times the gap there.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

import mwr
import ocp
from tests.conftest import random_pairs
from tests.test_reference import CASES, ROBOT, _optimum, _scene

B = 0.5
FREE = mwr.Scene(mwr.Robot(B, 0.6), [])


def _free_pair(k):
    q0, q1 = random_pairs(np.random.default_rng(3), 4, B, reach=8.0)
    return q0[k], q1[k]


def _grown(name, dr=0.0):
    centres, radii, _, _ = CASES[name]
    return [(np.array(c), rr + ROBOT.r + dr) for c, rr in zip(centres, radii)]


@functools.lru_cache(maxsize=None)
def _case(case):
    """(scene, seed path, known optimum J*) of a case."""
    if case == "single_disc":
        sc = mwr.scenes.load("single_disc")
        p = mwr.plan(sc)
        assert p.certificate.exhaustive          # the optimum is certified, not just planned
        return sc, p.path, p.cost
    if case in CASES:
        centres, radii, a, b = CASES[case]
        sc, length = _scene(ROBOT, centres, radii, a, b, _grown(case))
        p = mwr.plan(sc)
        assert abs(p.cost - length) <= 1e-9      # the seed is the closed-form optimum (tests/test_reference.py)
        return sc, p.path, length
    q0, q1 = _free_pair(int(case.split("_")[1]))
    return FREE, mwr.shortest_free_path(q0, q1, B), float(mwr.free_distance(q0, q1, B))


@functools.lru_cache(maxsize=None)
def _measured(case, N):
    """(gap J* − J_N, bound, J*, terms, result) of the uniform OCP at N, seeded from the known optimum."""
    sc, path, best = _case(case)
    res = ocp.solve_uniform(sc, path, N=N)
    assert res.success, (case, N, res.status)
    bound = ocp.discretisation_bound(res, sc)
    assert bound == res.discretisation_bound()
    return best - res.cost, bound, best, ocp.bound_terms(res), res


def _check(case, N):
    rows = [_measured(case, n) for n in (N, 2 * N)]
    (g1, _, J, _, _), (g2, _, _, _, _) = rows
    for n, (g, bound, _, t, res) in zip((N, 2 * N), rows):
        prior = ocp.discretisation_bound(res, res.problem.scene, method="a-priori")
        print(f"{case} N={n}: gap {g:.3e}  E/gap {t['estimate'] / g:.3f}  bound/gap {bound / g:.2f}"
              f"  (a-priori bound/gap {prior / g:.1e})")
        # the gap is ten times the solve's noise (|J* − J_N| ≤ 1.4e-9 ≈ 2e-10·J measured at N = 80–100, where
        # the discretisation error is below it), so the ratios below compare the bound with a real gap
        assert g > 2e-9 * J, (case, n, g, J)
        assert bound >= g, (case, n, g, bound)                                  # never below the observed gap
        assert bound <= 10 * g, (case, n, bound / g)                            # and at most 10 times it
        assert t["estimate"] >= g, (case, n, t["estimate"] / g)                 # the factor 2 is a margin here
    assert 8 <= g1 / g2 <= 32, (case, g1 / g2)                                  # the gap is O(N⁻⁴)


@pytest.mark.parametrize("case, N", [("free_0", 10), ("free_0", 20), ("one_disc", 20), ("two_discs", 20),
                                     ("single_disc", 25)])
def test_the_bound_is_between_the_gap_and_ten_times_it(case, N):
    _check(case, N)


@pytest.mark.slow
@pytest.mark.parametrize("case, N", [("free_1", 10), ("free_1", 20), ("free_3", 10), ("one_disc", 10),
                                     ("two_discs", 25), ("single_disc", 50)])
def test_the_bound_is_between_the_gap_and_ten_times_it_more_cases(case, N):
    _check(case, N)


@pytest.mark.parametrize("k", [0, 1])
def test_the_end_sensitivity_is_the_gradient_of_the_value(k):
    """Without obstacles V(q) is the RS distance (closed form), and the exact flow of the grid control is a real
    path to its end q_e of cost J_N, so J_N ≥ V(q_e) and the gap is at most V(q_g) − V(q_e) — exactly, with no
    assumption; measured, it is that difference to 3e-3 (the grid control is an optimal path to q_e: the whole
    free gap is the RK4 end error). The bound's end term replaces the difference by μ_{N−1}·δ (δ = q_g − q_e,
    μ_{N−1} = λ(T)/2 with the sign of ocp.costates): measured equal to 1e-5 relative, and by Cauchy–Schwarz
    the end term is at least it."""
    q0, q1 = _free_pair(k)
    for N in (10, 20):
        g, _, best, t, res = _measured(f"free_{k}", N)
        q_e = ocp.rollout(res, per_interval=16).states[-1]
        exact = best - float(mwr.free_distance(q0, q_e, B))
        print(f"free_{k} N={N}: gap / (V(q_g) - V(q_e)) = {g / exact:.4f}, "
              f"mu.delta / (V(q_g) - V(q_e)) - 1 = {float(res.mu[-1] @ t['delta']) / exact - 1:.1e}")
        assert 0.99 * exact <= g <= exact + 1e-9 * best, (k, N, g, exact)
        linear = float(res.mu[-1] @ t["delta"])
        assert abs(linear - exact) <= 1e-4 * exact, (k, N, linear, exact)
        assert t["end"] >= abs(linear) * (1 - 1e-12)
        assert t["dip"] == 0.0 and t["obstacle"] == 0.0


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_radius_sensitivity_is_the_derivative_of_the_optimum(name):
    """S_r = ∂J_N/∂r from the obstacle multipliers against two derivatives that do not use them: the central
    difference of the closed-form optimum in the grown radii (h = 1e-4; the string's wrap angle) and of the OCP
    cost itself re-solved at r ± h. Measured agreement 1e-7 and 2e-5 relative."""
    sc, path, _ = _case(name)
    res = _measured(name, 40)[4]
    h = 1e-4
    _, _, a, b = CASES[name]
    closed = (_optimum(a, b, _grown(name, h))[0] - _optimum(a, b, _grown(name, -h))[0]) / (2 * h)
    assert closed > 0.5                                                  # the discs bind: a real sensitivity
    assert res.radius_sensitivity == pytest.approx(closed, rel=1e-5)
    costs = []
    for s in (1, -1):
        moved = mwr.Scene(mwr.Robot(ROBOT.b, ROBOT.r + s * h), sc.obstacles, start=sc.start, goal=sc.goal)
        other = ocp.solve_uniform(moved, path, N=40, check_free=False)
        assert other.success, other.status
        costs.append(other.cost)
    fd = (costs[0] - costs[1]) / (2 * h)
    print(f"{name}: S_r {res.radius_sensitivity:.9f}, closed form {closed:.9f}, OCP difference {fd:.9f}")
    assert res.radius_sensitivity == pytest.approx(fd, rel=1e-3)


def test_the_a_priori_bound_is_kept():
    """The Δt-only bound of earlier versions, under method="a-priori": without obstacles only its RK4 term and
    IPOPT's share remain, 4·T(Δt/b)⁴/120 + 1e-8·J, recomputed here; it is far above the a-posteriori one."""
    res = _measured("free_0", 10)[4]
    want = 4 * res.T * (res.T / res.N / B) ** 4 / 120 + 1e-8 * abs(res.cost)
    assert ocp.discretisation_bound(res, FREE, method="a-priori") == pytest.approx(want, rel=1e-12)
    assert ocp.a_priori_bound(res, FREE) == pytest.approx(want, rel=1e-12)
    assert want > 1e3 * ocp.discretisation_bound(res, FREE)
    with pytest.raises(ValueError, match="method"):
        ocp.discretisation_bound(res, FREE, method="exact")


def test_the_bound_is_its_formula():
    """2·E + 1e-8·|J_N| with E the sum of its measured terms (a bound that drops a term fails here)."""
    _, bound, _, t, res = _measured("single_disc", 25)
    assert t["dip"] > 0 and t["radius_sensitivity"] > 0 and t["end"] > 0
    assert t["estimate"] == pytest.approx(t["end"] + t["radius_sensitivity"] * t["dip"], rel=1e-15)
    assert bound == pytest.approx(2 * t["estimate"] + 1e-8 * abs(res.cost), rel=1e-15)


def _arc_curvatures(res, scene):
    """Curvature ω/v of the grid control on the intervals with both nodes on ∂P (m ≤ 1e-6)."""
    on = np.asarray(scene.clearance(res.X[:, :2])) <= 1e-6
    k = np.flatnonzero(on[:-1] & on[1:])
    u1, u2 = res.U[k, 0], res.U[k, 1]
    return (u2 - u1) / (scene.robot.b * (u1 + u2))


def test_nodes_only_cut_the_boundary_arc_and_the_bound_sees_it():
    """The trap of docs/theory.md, "The numerical counterpart": with m ≥ 0 imposed at the nodes only
    (``half_steps=False``) the boundary arc of single_disc becomes alternating steps — the curvature of the grid
    control alternates instead of being 1/(R + r) = 1/1.6 — whose exact flow dips into the disc between the
    nodes, and the cost falls below the optimum as N⁻² (×4–5 per doubling, measured 2.7e-3 at N = 25) instead of
    N⁻⁴ (6.0e-6). The a-posteriori bound measures that dip, so it still covers the gap (measured 6.3 and 8.6 times
    it at N = 25, 50)."""
    sc, path, best = _case("single_disc")
    rows = []
    for N in (25, 50):
        nodes = ocp.solve_uniform(sc, path, N=N, half_steps=False)
        assert nodes.success, nodes.status
        t = ocp.bound_terms(nodes)
        g, bound = best - nodes.cost, nodes.discretisation_bound()
        g_half = _measured("single_disc", N)[0]
        kappa, kappa_half = _arc_curvatures(nodes, sc), _arc_curvatures(_measured("single_disc", N)[4], sc)
        print(f"nodes only N={N}: gap {g:.3e} (half-steps {g_half:.3e}), dip {t['dip']:.3e}, bound/gap {bound / g:.2f},"
              f" arc curvature {kappa.min():.3f}..{kappa.max():.3f}"
              f" (half-steps {kappa_half.min():.4f}..{kappa_half.max():.4f})")
        assert g > 100 * g_half and t["dip"] > g                     # a real cut, far below the half-step grid's
        assert g <= bound <= 10 * g, (N, g, bound)
        assert len(kappa) >= 4 and kappa.max() - kappa.min() > 0.5   # alternating steps on the arc
        assert np.abs(kappa_half - 1 / 1.6).max() <= 1e-3             # one circle of the grown disc's curvature
        rows.append(g)
    assert 3 <= rows[0] / rows[1] <= 6                                # O(N⁻²), not O(N⁻⁴)
