"""Shared fixtures: random configuration pairs and the OMPL oracle."""

from __future__ import annotations

import math

import numpy as np
import pytest


def random_pairs(rng: np.random.Generator, n: int, b, reach: float = 20.0):
    """n pairs of configurations with positions up to ``reach·b`` apart, headings in [-π, π)."""
    b = np.broadcast_to(np.asarray(b, dtype=float), (n,))
    q0 = np.column_stack([rng.uniform(-reach / 2, reach / 2, (n, 2)) * b[:, None], rng.uniform(-math.pi, math.pi, n)])
    q1 = np.column_stack([rng.uniform(-reach / 2, reach / 2, (n, 2)) * b[:, None], rng.uniform(-math.pi, math.pi, n)])
    return q0, q1


def heading_error(a, b):
    """|a − b| modulo 2π, elementwise."""
    return np.abs(np.remainder(np.asarray(a) - np.asarray(b) + math.pi, 2 * math.pi) - math.pi)


@pytest.fixture(scope="session")
def ompl_distance():
    """OMPL's Reeds–Shepp distance at turning radius b, as a plain function of (q0, q1, b).

    One ``ReedsSheppStateSpace(1)`` serves every b through the exact scaling
    d_b(q0, q1) = b·d_1(q0/b, q1/b) (OMPL normalises by its radius the same way);
    thousands of state spaces would take minutes to destroy at teardown.
    """
    ob = pytest.importorskip("ompl.base")
    sp = ob.ReedsSheppStateSpace(1.0)
    s0, s1 = sp.allocState(), sp.allocState()       # the Python wrappers own the states

    def distance(q0, q1, b):
        b = float(b)
        for s, q in ((s0, q0), (s1, q1)):
            s.setX(float(q[0]) / b)
            s.setY(float(q[1]) / b)
            s.setYaw(float(np.remainder(q[2] + math.pi, 2 * math.pi) - math.pi))   # OMPL wants [-π, π)
        return b * sp.distance(s0, s1)

    yield distance
    del s0, s1, sp
