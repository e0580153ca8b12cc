"""Loose optimal paths (MATH.md §4): they exist exactly where the optimum is b·|Δθ|, and reach the goal."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr
from mwr.errors import InvalidParameterError

from .conftest import heading_error


def pivot_profile_goal(rng, b):
    """A goal reached by rotating about random axle points ρ ∈ [−b, b] in one direction (|Δ| < π).

    dp = ρ (cos θ, sin θ) dθ integrates exactly to ρ (E(θ_end) − E(θ_start)), E = (sin, −cos).
    """
    th0 = rng.uniform(-math.pi, math.pi)
    delta = rng.uniform(-math.pi, math.pi)
    k = int(rng.integers(1, 6))
    fractions = np.diff(np.r_[0, np.sort(rng.uniform(0, 1, k - 1)), 1])
    rho = rng.uniform(-b, b, k)
    if rng.random() < 0.5:
        rho = np.sign(rho) * b          # include bang-bang profiles: the boundary of the reachable set
    p, th = rng.uniform(-3, 3, 2), th0
    q0 = (p[0], p[1], th0)
    for f, r in zip(fractions, rho):
        th1 = th + f * delta
        p = p + r * np.array([math.sin(th1) - math.sin(th), math.cos(th) - math.cos(th1)])
        th = th1
    return q0, (p[0], p[1], th), delta


def test_every_loose_goal_gets_members():
    rng = np.random.default_rng(8)
    for _ in range(1500):
        b = rng.uniform(0.2, 2.0)
        q0, q1, delta = pivot_profile_goal(rng, b)
        assert mwr.free_distance(q0, q1, b) == pytest.approx(b * abs(delta), abs=1e-12)
        members = mwr.loose_paths(q0, q1, b)
        assert members, (q0, q1, b)
        for p in members:
            assert p.cost == pytest.approx(b * abs(delta), abs=1e-12)
            assert np.abs(np.array(p.end[:2]) - q1[:2]).max() <= 1e-9
            assert heading_error(p.end[2], q1[2]) <= 1e-9
            turns = {math.copysign(1, s.delta_theta) for s in p.segments}
            assert all(s.kind in "PLR" for s in p.segments) and len(turns) == 1


def test_no_members_where_loose_is_not_optimal():
    assert mwr.loose_paths((0, 0, 0), (3, 0, 0), 0.5) == []
    assert mwr.loose_paths((0, 0, 0), (1, 2, 0.5), 0.5) == []


def test_pure_rotation_and_half_turn():
    members = mwr.loose_paths((1, 2, 0), (1, 2, 1.0), 0.5)
    assert any(p.word == "P+1.00" for p in members)
    both = mwr.loose_paths((0, 0, 0), (0, 0, math.pi), 0.5)
    assert {math.copysign(1, p.segments[0].delta_theta) for p in both} == {1.0, -1.0}


def test_lead_rotation_family():
    rng = np.random.default_rng(3)
    b = 0.5
    q0, q1, delta = pivot_profile_goal(rng, b)
    found = 0
    for lead in np.linspace(0, abs(delta), 7):
        for p in mwr.loose_paths(q0, q1, b, lead=lead):
            found += 1
            if lead > 0:
                assert p.segments[0].kind == "P" and abs(p.segments[0].amount) >= lead - 1e-12
            assert p.cost == pytest.approx(b * abs(delta))
    assert found
    with pytest.raises(InvalidParameterError, match="lead"):
        mwr.loose_paths(q0, q1, b, lead=-1)
