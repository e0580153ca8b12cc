"""Metric properties of the free-space optimum, by hypothesis (issue acceptance 2)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

import mwr

from .conftest import heading_error

coord = st.floats(-8.0, 8.0, allow_nan=False)
heading = st.floats(-math.pi, math.pi, allow_nan=False)
config = st.tuples(coord, coord, heading)
half_axle = st.floats(0.1, 2.0)
TOL = 1e-9


def close(a, b):
    return abs(a - b) <= TOL * (1.0 + abs(a))


def not_tiny(q0, q1, b):
    """Pairs farther apart than 1e-6·b (or turning more than 1e-6).

    Rotating, translating or scaling a query rounds its coordinates (ε ≈ 1e-16·|q|), and
    at very short range the RS distance is only Hölder-½ (module docstring of
    mwr.reeds_shepp): the result may move by ~8·sqrt(b·ε), more than 1e-9. Those pairs
    are covered by ``test_tiny_moves_change_by_at_most_the_holder_bound``.
    """
    return math.hypot(q1[0] - q0[0], q1[1] - q0[1]) >= 1e-6 * b or abs(q1[2] - q0[2]) >= 1e-6


def moved(q, angle, tx, ty):
    c, s = math.cos(angle), math.sin(angle)
    return (c * q[0] - s * q[1] + tx, s * q[0] + c * q[1] + ty, q[2] + angle)


@settings(max_examples=300, deadline=None)
@given(config, config, half_axle)
def test_symmetric(q0, q1, b):
    assume(not_tiny(q0, q1, b))
    assert close(mwr.free_distance(q0, q1, b), mwr.free_distance(q1, q0, b))


@settings(max_examples=300, deadline=None)
@given(config, config, half_axle, heading, coord, coord)
def test_invariant_under_rigid_motions(q0, q1, b, angle, tx, ty):
    assume(not_tiny(q0, q1, b))
    d = mwr.free_distance(q0, q1, b)
    assert close(d, mwr.free_distance(moved(q0, angle, tx, ty), moved(q1, angle, tx, ty), b))


@settings(max_examples=300, deadline=None)
@given(config, config, half_axle)
def test_invariant_under_reflection(q0, q1, b):
    mirror = lambda q: (q[0], -q[1], -q[2])          # noqa: E731
    assert close(mwr.free_distance(q0, q1, b), mwr.free_distance(mirror(q0), mirror(q1), b))


@settings(max_examples=300, deadline=None)
@given(config, config, half_axle, st.floats(0.05, 20.0))
def test_scales_with_positions_and_b(q0, q1, b, s):
    assume(not_tiny(q0, q1, b))
    scale = lambda q: (s * q[0], s * q[1], q[2])     # noqa: E731
    assert close(s * mwr.free_distance(q0, q1, b), mwr.free_distance(scale(q0), scale(q1), s * b))


@settings(max_examples=300, deadline=None)
@given(config, config, config, half_axle)
def test_triangle_inequality(q0, q1, q2, b):
    d = mwr.free_distance
    assert d(q0, q2, b) <= d(q0, q1, b) + d(q1, q2, b) + TOL * (1 + d(q0, q2, b))


@settings(max_examples=300, deadline=None)
@given(config, config, half_axle)
def test_lower_bounds(q0, q1, b):
    d = mwr.free_distance(q0, q1, b)
    dth = float(heading_error(q1[2], q0[2]))         # the independent wrap of conftest, not mwr.wrap_angle
    assert d >= math.hypot(q1[0] - q0[0], q1[1] - q0[1]) - TOL
    assert d >= b * dth - TOL


@settings(max_examples=300, deadline=None)
@given(config, config, half_axle)
def test_shortest_path_cost_is_the_distance(q0, q1, b):
    p = mwr.shortest_free_path(q0, q1, b)
    assert math.isclose(p.cost, mwr.free_distance(q0, q1, b), rel_tol=1e-12, abs_tol=1e-15)
    e = np.array(p.end)
    assert np.abs(e[:2] - np.array(q1[:2])).max() <= TOL
    assert heading_error(e[2], q1[2]) <= TOL


@settings(max_examples=200, deadline=None)
@given(config, config, half_axle)
def test_time_reversed_path_is_optimal_back(q0, q1, b):
    assume(not_tiny(q0, q1, b))
    p = mwr.shortest_free_path(q0, q1, b).reversed()
    assert close(p.cost, mwr.free_distance(q1, q0, b))
    assert np.abs(np.array(p.end[:2]) - np.array(q0[:2])).max() <= TOL


@settings(max_examples=300, deadline=None)
@given(config, st.floats(-1e-9, 1e-9), st.floats(-1e-9, 1e-9), st.floats(-1e-9, 1e-9), half_axle, heading)
@example(q0=(0.0, 2.0, 0.0), dx=1e-13, dy=0.0, dth=0.0, b=0.25, angle=1.0)      # found by hypothesis
def test_tiny_moves_change_by_at_most_the_holder_bound(q0, dx, dy, dth, b, angle):
    """At short range a rounding-level change ε of the query moves d by at most ~8·sqrt(b·ε)."""
    q1 = (q0[0] + dx, q0[1] + dy, q0[2] + dth)
    d = mwr.free_distance(q0, q1, b)
    eps = 4e-16 * (1.0 + max(abs(v) for v in q0 + q1) + 1.0)
    holder = 8.0 * math.sqrt(b * eps)
    assert abs(d - mwr.free_distance(moved(q0, angle, 0.5, -0.5), moved(q1, angle, 0.5, -0.5), b)) <= holder
    assert abs(d - mwr.free_distance(q1, q0, b)) <= holder
    assert d <= 8.0 * math.sqrt(b * max(abs(dx), abs(dy))) + b * abs(dth) + abs(dx) + abs(dy) + holder
