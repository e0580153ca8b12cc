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


def _golden_max(g, lo, hi, iterations=80):
    """max of a unimodal g on [lo, hi] by golden-section search (the bracket shrinks by 0.618 a step: 1e-17 at 80)."""
    phi = (math.sqrt(5) - 1) / 2
    c, d = hi - phi * (hi - lo), lo + phi * (hi - lo)
    gc, gd = g(c), g(d)
    for _ in range(iterations):
        if gc >= gd:
            hi, d, gd = d, c, gc
            c = hi - phi * (hi - lo)
            gc = g(c)
        else:
            lo, c, gc = c, d, gd
            d = lo + phi * (hi - lo)
            gd = g(d)
    return max(gc, gd)


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: type(s).__name__)
def test_constraint_maximised_over_direction_is_signed_distance(shape):
    """max_α min_i (constraint_i) = sd(p, O) − r, inside and outside O: the separating-direction form is exact.

    The maximum is located on a grid of 1001 directions and then refined by golden section in the grid
    cell around it; the refined value must be sd − r to 1e-12.  (This test used to stop at a grid of 1000
    directions with a tolerance 2e-3, which a form wrong by up to 2e-3 passed: the grid alone is 2.5e-3 low
    at a polygon's vertex normal; refined, every shape here agrees to 9e-16.)
    """
    r = 0.3
    sup = casadi_support(shape)
    disc = isinstance(shape, Disc)
    x, y, a = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("a")
    f = ca.Function("g", [x, y, a], [ca.vertcat(*point_constraints(sup, disc, x, y, a, r))])
    al = np.linspace(-math.pi, math.pi, 1001)
    fm = f.map(len(al))
    rng = np.random.default_rng(1)
    lo, hi = np.array(shape.bounding_box()[:2]) - 2, np.array(shape.bounding_box()[2:]) + 2
    inner = rng.uniform(lo + 2, hi - 2, (10, 2))               # the bounding box itself: most points inside O
    pts = np.vstack([rng.uniform(lo, hi, (25, 2)), inner])
    signs = set()
    for p in pts:
        sd = float(shape.signed_distance(p)) - r
        if disc:
            val = float(f(p[0], p[1], 0.0))
            R = shape.radius + r
            assert np.sign(val) == np.sign(sd) or abs(sd) < 1e-12
            assert abs(math.sqrt(val + R * R) - R - sd) < 1e-12
            continue
        vals = np.array(fm(np.full((1, len(al)), p[0]), np.full((1, len(al)), p[1]), al[None, :]))
        grid = np.min(vals, axis=0)
        k = int(np.argmax(grid))
        step = al[1] - al[0]
        best = _golden_max(lambda t: float(np.min(np.array(f(p[0], p[1], t)))), al[k] - step, al[k] + step)
        assert float(grid[k]) <= sd + 1e-12                   # never claims more clearance than there is
        assert abs(best - sd) <= 1e-12 * (1 + abs(sd)), (p, best - sd)
        signs.add(np.sign(float(shape.signed_distance(p))))
    assert disc or signs == {-1.0, 1.0}                       # points inside and outside O were both checked


def test_support_shape_is_unsupported_and_named():
    s = SupportShape(lambda t: 1.0 + 0 * t, lambda t: 0 * t, name="blob")
    scene = mwr.Scene(mwr.Robot(0.5, 0.6), [Disc((5, 5), 1.0), s], start=(-3, 0, 0), goal=(3, 3, 0))
    from ocp.shapes_casadi import scene_supports
    with pytest.raises(UnsupportedShapeError, match=r"obstacles\[1\]"):
        scene_supports(scene)


def test_mwr_never_imports_casadi():
    code = "import sys, mwr; mwr.plan(mwr.scenes.load('single_disc')); assert 'casadi' not in sys.modules, 'casadi'"
    subprocess.run([sys.executable, "-c", code], check=True)
