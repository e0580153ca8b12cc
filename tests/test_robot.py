"""The model: kinematics of seed eq. (1)–(2), the cost identity L = max(|v|, b|ω|), conversions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mwr import Robot
from mwr.errors import InvalidParameterError

wheel = st.floats(-1.0, 1.0)


@given(wheel, wheel, st.floats(0.05, 3.0))
def test_cost_identity(u1, u2, b):
    r = Robot(b, 2 * b)
    v, w = r.to_unicycle(u1, u2)
    assert r.cost_rate(u1, u2) == pytest.approx(max(abs(v), b * abs(w)), abs=1e-15)
    back = r.to_wheels(v, w)
    assert back[0] == pytest.approx(u1, abs=1e-15) and back[1] == pytest.approx(u2, abs=1e-15)


def test_vector_fields():
    r = Robot(0.5, 0.8)
    q = np.array([[1.0, 2.0, 0.3], [0.0, 0.0, -2.0]])
    f1, f2 = r.f1(q), r.f2(q)
    np.testing.assert_allclose(f1[:, :2], 0.5 * np.c_[np.cos(q[:, 2]), np.sin(q[:, 2])])
    # two statements: `assert_allclose(...) and assert_allclose(...)` never ran the second (the first returns None)
    np.testing.assert_allclose(f1[:, 2], -1.0 / (2 * r.b))
    np.testing.assert_allclose(f2[:, 2], 1.0 / (2 * r.b))
    np.testing.assert_allclose(f2[:, :2], f1[:, :2])
    # u1 = u2 = 1 drives straight at unit speed; u1 = -u2 rotates in place at 1/b
    np.testing.assert_allclose(r.velocity(q[0], 1, 1), [math.cos(0.3), math.sin(0.3), 0.0])
    np.testing.assert_allclose(r.velocity(q[0], -1, 1), [0, 0, 2.0])
    left, right = r.wheel_positions(q[0])
    assert np.hypot(*(left - right)) == pytest.approx(1.0)


@pytest.mark.parametrize("b, r, text", [(0.5, 0.5, "r > b"), (0.6, 0.5, "r > b"), (0.0, 1.0, "b"),
                                        (math.nan, 1.0, "b"), (0.5, math.inf, "r")])
def test_invalid_robot(b, r, text):
    with pytest.raises(InvalidParameterError, match=text):
        Robot(b, r)
