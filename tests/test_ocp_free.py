"""Obstacle-free: the uniform OCP against the Reeds–Shepp distance at radius b (issue 5, acceptance 4; MATH.md §2)."""

from __future__ import annotations

import numpy as np
import pytest

import mwr
import ocp
from ocp.seed import interpolation_seed
from tests.conftest import random_pairs

B, R = 0.5, 0.6
SCENE = mwr.Scene(mwr.Robot(B, R), [])


def _pairs(n, seed):
    q0, q1 = random_pairs(np.random.default_rng(seed), n, B, reach=12.0)
    return list(zip(q0, q1))


def _check_pair(q0, q1, N=200):
    rs = mwr.shortest_free_path(q0, q1, B)
    d = float(mwr.free_distance(q0, q1, B))
    assert abs(rs.cost - d) <= 1e-9 * max(1, d)
    res = ocp.solve_uniform(SCENE, rs, N=N)
    bound = res.discretisation_bound()
    assert res.success, res.status
    assert d - bound <= res.cost <= d * (1 + 1e-3), f"RS {d:.10g} vs OCP {res.cost:.10g} (bound {bound:.2g})"
    problem = res.problem
    T = res.T
    line = problem.solve(interpolation_seed(rs.start, rs.junctions[-1], N, T, B))
    # the second, independent start: where IPOPT does not converge from it there is nothing to compare, and the
    # caller counts those (a silent ``if line.success:`` once let every straight-line check be skipped)
    if line.success:
        assert line.cost >= d - line.discretisation_bound(), \
            f"straight-line seed went below the RS distance: {line.cost:.10g} < {d:.10g}"
    return res.cost - d, bool(line.success)


def test_free_pairs_fast():
    """All five straight-line seeds converge (measured 5 of 5): each was compared with the RS distance."""
    checked = [_check_pair(q0, q1)[1] for q0, q1 in _pairs(5, 11)]
    assert sum(checked) == 5, checked


@pytest.mark.slow
def test_free_pairs_fifty():
    checked = [_check_pair(q0, q1)[1] for q0, q1 in _pairs(50, 12)]
    assert len(checked) == 50 and sum(checked) >= 40, f"only {sum(checked)} straight-line seeds converged"
