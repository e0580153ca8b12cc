"""Segments and paths: closed-form integration against an ODE oracle, and the path algebra."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from mwr import Path, Robot, Segment
from mwr.errors import IncompatiblePathsError, InvalidInputError, InvalidParameterError

from .conftest import heading_error

segment = st.builds(Segment, st.sampled_from("SPLR"), st.floats(-3.0, 3.0))
word = st.lists(segment, min_size=1, max_size=6)
start = st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-math.pi, math.pi))
half_axle = st.floats(0.1, 2.0)


def integrate(path: Path) -> np.ndarray:
    """Independent oracle: RK45 on q̇ = u1 f1 + u2 f2 with the path's wheel speeds, segment by segment."""
    robot = Robot(path.b, 2 * path.b)
    q = np.array(path.start)
    for seg in path.segments:
        T = seg.duration(path.b)
        if T == 0:
            continue
        u1, u2 = seg.wheels
        sol = solve_ivp(lambda t, z: robot.velocity(z, u1, u2), (0, T), q, rtol=1e-12, atol=1e-12)
        q = sol.y[:, -1]
    return q


@settings(max_examples=60, deadline=None)
@given(word, start, half_axle)
def test_closed_form_endpoint_matches_ode(segs, q0, b):
    p = Path(q0, tuple(segs), b)
    q = integrate(p)
    assert np.abs(p.junctions[-1] - q).max() <= 1e-8 * (1 + p.duration)


@settings(max_examples=100, deadline=None)
@given(word, start, half_axle)
def test_cost_duration_and_sampling(segs, q0, b):
    p = Path(q0, tuple(segs), b)
    assert p.cost == pytest.approx(sum(s.cost(b) for s in segs), rel=1e-14)
    # cost = ∫ (|u1|+|u2|)/2 dt with the exported wheel speeds (midpoints of each segment)
    t = p.switch_times()
    mid = 0.5 * (t[:-1] + t[1:])
    u1, u2 = p.wheel_speeds(mid)
    assert np.sum(0.5 * (np.abs(u1) + np.abs(u2)) * np.diff(t)) == pytest.approx(p.cost, rel=1e-12, abs=1e-15)
    s = p.sample(50)
    assert s.shape == (50, 3)
    np.testing.assert_allclose(s[0], q0, atol=1e-12)
    np.testing.assert_allclose(s[-1], p.junctions[-1], atol=1e-12)
    c = p.sample_by_cost(50)
    np.testing.assert_allclose(c[-1], p.junctions[-1], atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(word, start, half_axle)
def test_time_reversal(segs, q0, b):
    p = Path(q0, tuple(segs), b)
    r = p.reversed()
    assert r.cost == pytest.approx(p.cost)
    np.testing.assert_allclose(r.junctions[-1], q0, atol=1e-9)
    assert r.reversed() == p or np.allclose(r.reversed().junctions, p.junctions, atol=1e-9)
    # the reversed path visits the same configurations in the opposite order
    np.testing.assert_allclose(r.sample(31)[::-1], p.sample(31), atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(word, start, half_axle, st.floats(-math.pi, math.pi), st.floats(-5, 5), st.floats(-5, 5))
def test_rigid_motion_commutes_with_integration(segs, q0, b, angle, tx, ty):
    p = Path(q0, tuple(segs), b)
    m = p.transformed(angle, (tx, ty))
    c, s = math.cos(angle), math.sin(angle)
    e = p.junctions[-1]
    expect = (c * e[0] - s * e[1] + tx, s * e[0] + c * e[1] + ty, e[2] + angle)
    np.testing.assert_allclose(m.junctions[-1], expect, atol=1e-9)
    assert m.cost == pytest.approx(p.cost)


@settings(max_examples=100, deadline=None)
@given(word, start, half_axle, st.floats(0.1, 10))
def test_mirror_and_scale(segs, q0, b, k):
    p = Path(q0, tuple(segs), b)
    e = p.junctions[-1]
    np.testing.assert_allclose(p.mirrored().junctions[-1], (e[0], -e[1], -e[2]), atol=1e-9)
    sc = p.scaled(k)
    np.testing.assert_allclose(sc.junctions[-1], (k * e[0], k * e[1], e[2]), atol=1e-8 * k)
    assert sc.cost == pytest.approx(k * p.cost)


def test_primitive_table():
    b = 0.5
    q = (1.0, 2.0, 0.3)
    # swings pivot on a wheel: that wheel does not move
    robot = Robot(b, 0.6)
    for kind, wheel in (("L", 0), ("R", 1)):
        for a in (0.7, -1.1):
            end = Segment(kind, a).end(q, b)
            np.testing.assert_allclose(robot.wheel_positions(np.array(end))[wheel],
                                       robot.wheel_positions(np.array(q))[wheel], atol=1e-14)
    assert Segment("L", 0.7).delta_theta == 0.7 and Segment("R", 0.7).delta_theta == -0.7
    assert Segment("L", 0.7).wheels == (0.0, 1.0) and Segment("R", -0.7).wheels == (-1.0, 0.0)
    assert Segment("P", -0.7).wheels == (1.0, -1.0) and Segment("S", -2.0).wheels == (-1.0, -1.0)
    assert Segment("P", 0.4).end(q, b) == pytest.approx((1.0, 2.0, 0.7))
    assert Segment("L", 1.0).duration(b) == pytest.approx(2 * Segment("L", 1.0).cost(b))
    assert Segment("P", 1.0).duration(b) == pytest.approx(Segment("P", 1.0).cost(b))


def test_word_round_trip_and_concatenation():
    p = Path.from_word("L+0.52 R-0.52 S-1.30", (0, 0, 0), 0.5)
    assert p.word == "L+0.52 R-0.52 S-1.30"
    q = Path.from_word("P+1.00 S+2.00", p.junctions[-1], 0.5)
    pq = p + q
    assert pq.word == "L+0.52 R-0.52 S-1.30 P+1.00 S+2.00"
    assert pq.cost == pytest.approx(p.cost + q.cost)
    with pytest.raises(IncompatiblePathsError, match="ends at"):
        q + p
    with pytest.raises(InvalidInputError, match="word"):
        Path.from_word("X+1", (0, 0, 0), 0.5)
    with pytest.raises(InvalidParameterError, match="amount"):
        Segment("S", math.nan)
    with pytest.raises(InvalidParameterError, match="n"):
        p.sample(1)


def test_headings_stay_continuous():
    p = Path.from_word("P+3.00 P+3.00 P+3.00", (0, 0, 3.0), 0.5)
    th = p.sample(200)[:, 2]
    assert np.all(np.diff(th) > 0) and th[-1] == pytest.approx(12.0)
    assert heading_error(p.end[2], 12.0) < 1e-12 and -math.pi < p.end[2] <= math.pi


@settings(max_examples=300, deadline=None)
@given(st.floats(-1e6, 1e6, allow_nan=False))
def test_wrap_angle_is_the_representative_in_minus_pi_to_pi(t):
    """mwr.wrap_angle (direct test, issue 17): the result lies in (−π, π] and differs from t by a multiple of 2π
    (the multiple found here by rounding, independently of mwr's modulo)."""
    from mwr import wrap_angle
    w = wrap_angle(t)
    assert isinstance(w, float)
    assert -math.pi < w <= math.pi
    k = round((t - w) / (2 * math.pi))
    assert abs(t - w - 2 * math.pi * k) <= 4e-16 * (abs(t) + 1) * 8
    assert heading_error(w, t) <= 1e-15 * (abs(t) + 1) * 8


def test_wrap_angle_edges_and_arrays():
    from mwr import wrap_angle
    assert wrap_angle(math.pi) == math.pi and wrap_angle(-math.pi) == math.pi     # (−π, π]: −π maps to π
    assert wrap_angle(0.0) == 0.0 and wrap_angle(3 * math.pi) == pytest.approx(math.pi, abs=1e-15)
    t = np.array([[-7.0, 0.5], [4.0, 2 * math.pi]])
    w = wrap_angle(t)
    assert isinstance(w, np.ndarray) and w.shape == t.shape
    np.testing.assert_allclose(w, [[-7.0 + 2 * math.pi, 0.5], [4.0 - 2 * math.pi, 0.0]], atol=1e-15)
