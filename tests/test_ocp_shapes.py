"""CasADi support functions of every mwr shape agree with mwr's own; the constraint encodes sd(p, O) ≥ r."""

from __future__ import annotations

import math
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest

import mwr
from mwr.geometry import (Capsule, ConvexHull, Disc, Ellipse, MinkowskiSum, Polygon, RoundedBox, Superellipse,
                          SupportShape)
from ocp.errors import UnsupportedShapeError
from ocp.shapes_casadi import casadi_support, point_constraints

SHAPES = [
    Disc((0.3, -0.2), 1.1),
    Polygon([(0, 0), (2, 0.3), (1.5, 1.7), (-0.4, 1.0)]),
    ConvexHull([(0, 0), (1, 0), (0.5, 0.2), (1, 1), (0, 1), (0.4, 0.5)]),
    Ellipse((1.0, 2.0), (2.0, 0.7), 0.4),
    Superellipse((0.5, -1.0), (1.2, 0.8), 3.0, 0.3),
    Superellipse((0.0, 0.0), (1.0, 0.6), 1.5, -0.2),
    Capsule((0, 0), (2, 1), 0.4),
    RoundedBox((1, 1), (2.0, 1.0), 0.2, 0.5),
    MinkowskiSum((Polygon([(0, 0), (1, 0), (0, 1)]), Ellipse((1, 1), (1.0, 0.5), 0.3))),
    MinkowskiSum((Capsule((0, 0), (1, 0), 0.2), RoundedBox((0, 0), (1.0, 0.6), 0.1, 0.2))),
]


def _h_function(sup):
    a = ca.SX.sym("a")
    return ca.Function("h", [a], [sup.h(a)])


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: type(s).__name__)
def test_support_matches_mwr(shape):
    h = _h_function(casadi_support(shape))
    th = np.linspace(-7.0, 7.0, 301)
    got = np.array([float(h(t)) for t in th])
    assert np.max(np.abs(got - shape.support(th))) <= 1e-12 * max(1.0, float(np.max(np.abs(got))))


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: type(s).__name__)
def test_constraint_maximised_over_direction_is_signed_distance(shape):
    """max_α min_i (constraint_i) = sd(p, O) − r: the separating-direction form is exact (MATH.md §7)."""
    r = 0.3
    sup = casadi_support(shape)
    disc = isinstance(shape, Disc)
    x, y, a = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("a")
    f = ca.Function("g", [x, y, a], [ca.vertcat(*point_constraints(sup, disc, x, y, a, r))])
    alphas = np.linspace(-math.pi, math.pi, 20001)
    fm = f.map(len(alphas[::20]))
    rng = np.random.default_rng(1)
    lo, hi = np.array(shape.bounding_box()[:2]) - 2, np.array(shape.bounding_box()[2:]) + 2
    pts = rng.uniform(lo, hi, (25, 2))
    for p in pts:
        sd = float(shape.signed_distance(p)) - r
        if disc:
            val = float(f(p[0], p[1], 0.0))
            R = shape.radius + r
            assert np.sign(val) == np.sign(sd) or abs(sd) < 1e-12
            assert abs(math.sqrt(val + R * R) - R - sd) < 1e-12
            continue
        al = alphas[::20]
        vals = np.array(fm(np.full((1, len(al)), p[0]), np.full((1, len(al)), p[1]), al[None, :]))
        best = float(np.max(np.min(vals, axis=0)))
        assert best <= sd + 1e-9                              # never claims more clearance than there is
        if sd > 0:
            assert best >= sd - 2e-3 * (1 + abs(sd))          # and reaches it (grid of 1000 directions)


def test_support_shape_is_unsupported_and_named():
    s = SupportShape(lambda t: 1.0 + 0 * t, lambda t: 0 * t, name="blob")
    scene = mwr.Scene(mwr.Robot(0.5, 0.6), [Disc((5, 5), 1.0), s], start=(-3, 0, 0), goal=(3, 3, 0))
    from ocp.shapes_casadi import scene_supports
    with pytest.raises(UnsupportedShapeError, match=r"obstacles\[1\]"):
        scene_supports(scene)


def test_mwr_never_imports_casadi():
    code = "import sys, mwr; mwr.plan(mwr.scenes.load('single_disc')); assert 'casadi' not in sys.modules, 'casadi'"
    subprocess.run([sys.executable, "-c", code], check=True)
