"""Common tangents of grown shapes (E1 geometry) and motion along ∂P as a path segment."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mwr import Path, Robot
from mwr.boundary_motion import BoundarySegment
from mwr.errors import InvalidInputError
from mwr.geometry import Disc, Ellipse, GrownBoundary, Polygon
from mwr.graph import common_tangents


def test_two_disc_tangents_match_closed_form():
    rng = np.random.default_rng(1)
    for _ in range(200):
        r = rng.uniform(0.2, 1.0)
        a = Disc(tuple(rng.uniform(-3, 3, 2)), rng.uniform(0.1, 1.5))
        direction = rng.uniform(0, 2 * math.pi)
        gap = a.radius + rng.uniform(0.1, 1.5) + 2 * r + rng.uniform(0.05, 3)
        b = Disc(tuple(np.array(a.center) + gap * np.array([math.cos(direction), math.sin(direction)])),
                 rng.uniform(0.1, 1.5))
        if math.dist(a.center, b.center) <= a.radius + b.radius + 2 * r:
            continue
        ts = common_tangents(a, r, b, r)
        d = math.dist(a.center, b.center)
        ra, rb = a.radius + r, b.radius + r
        outer = sorted(t.length for t in ts if t.kind == "outer")
        inner = sorted(t.length for t in ts if t.kind == "inner")
        assert outer == pytest.approx([math.sqrt(d * d - (ra - rb) ** 2)] * 2, rel=1e-12)
        assert inner == pytest.approx([math.sqrt(d * d - (ra + rb) ** 2)] * 2, rel=1e-12)


@pytest.mark.parametrize("a, b", [
    (Ellipse((0, 0), (1.5, 0.5), 0.4), Polygon([(3, 3), (5, 3), (5, 5), (3, 5)])),
    (Polygon([(0, 0), (1, 0), (0, 1)]), Disc((4, -1), 0.7)),
    (Ellipse((0, 0), (0.3, 1.2), -0.2), Ellipse((3.5, 0.5), (1.0, 0.4), 1.0)),
])
def test_tangent_lines_support_both_grown_sets(a, b):
    r = 0.4
    ts = common_tangents(a, r, b, r)
    assert sorted(t.kind for t in ts) == ["inner", "inner", "outer", "outer"]
    for t in ts:
        d = np.subtract(t.p_b, t.p_a) / t.length
        n = np.array([-d[1], d[0]])
        for shape, touch in ((a, t.p_a), (b, t.p_b)):
            g = GrownBoundary(shape, r)
            assert abs(shape.signed_distance(np.array(touch)) - r) <= 1e-12      # touch point on ∂P
            side = (g.point(np.linspace(0, g.length, 4001)) - np.array(t.p_a)) @ n
            assert np.all(side >= -1e-12) or np.all(side <= 1e-12)            # ∂P on one side of the line
        sa = ((GrownBoundary(a, r).point(np.linspace(0, 1, 5)) - t.p_a) @ n).mean()
        sb = ((GrownBoundary(b, r).point(np.linspace(0, 1, 5)) - t.p_a) @ n).mean()
        assert (sa * sb > 0) == (t.kind == "outer")


def integrate(path: Path, r: float) -> np.ndarray:
    robot = Robot(path.b, r)
    t_switch = path.switch_times()
    q = np.array(path.start)
    for k in range(len(path.segments)):
        f = lambda t, z: robot.velocity(z, *(float(w) for w in path.wheel_speeds(t)))   # noqa: E731
        sol = solve_ivp(f, (t_switch[k], t_switch[k + 1]), q, rtol=1e-11, atol=1e-12,
                        max_step=(t_switch[k + 1] - t_switch[k]) / 400)
        q = sol.y[:, -1]
    return q


# Each case costs 1–2 s (the ODE calls Path.wheel_speeds at every step). The default run takes, on each shape, both
# heading classes and both directions along ∂P, and between the two shapes all four (class, direction) pairs;
# ``pytest -m slow`` runs the other four of the 2 × 4 grid.
_SHAPES = {"disc": Disc((0, 0), 1.0), "polygon": Polygon([(0, 0), (2, 0), (2.5, 1), (0.5, 2)])}
_DEFAULT_MOTIONS = {("disc", 1, 1.7), ("disc", -1, -0.6), ("polygon", 1, -2.3), ("polygon", -1, 1.1)}
_MOTIONS = [pytest.param(_SHAPES[name], hc, ds, id=f"{name}-{hc}-{ds}",
                         marks=() if (name, hc, ds) in _DEFAULT_MOTIONS else pytest.mark.slow)
            for name in _SHAPES for hc, ds in ((1, 1.7), (1, -2.3), (-1, 1.1), (-1, -0.6))]


@pytest.mark.parametrize("shape, heading_class, ds", _MOTIONS)
def test_boundary_motion_is_the_wheel_integral(shape, heading_class, ds):
    b, r = 0.5, 0.8
    g = GrownBoundary(shape, r)
    s0 = 0.4
    p0 = g.point(s0)
    th0 = float(g.heading(s0)) + (0.0 if heading_class == 1 else math.pi)
    seg = BoundarySegment(g, s0, ds, heading_class)
    path = Path((p0[0], p0[1], th0), (seg,), b)
    assert path.cost == pytest.approx(abs(ds))
    assert path.duration == pytest.approx(abs(ds) + b * seg.turning())
    end = path.junctions[-1]
    assert np.allclose(end[:2], g.point(s0 + ds), atol=1e-12)
    # heading stays tangent along the way
    states = path.sample(50)
    sn, m = g.nearest(states[:, :2])
    assert np.abs(m).max() <= 1e-9
    tangent = g.heading(sn) + (0.0 if heading_class == 1 else math.pi)
    assert np.abs(np.remainder(states[:, 2] - tangent + math.pi, 2 * math.pi) - math.pi).max() <= 1e-9
    # the exported wheel speeds drive the robot to the same end (independent ODE)
    assert np.abs(integrate(path, r) - end).max() <= 1e-7
    u1, u2 = path.wheel_speeds(np.linspace(0, path.duration, 101)[:-1])
    assert np.allclose(np.maximum(np.abs(u1), np.abs(u2)), 1.0)
    back = path.reversed()
    assert np.allclose(back.junctions[-1], path.start, atol=1e-12)


def test_boundary_segment_rejects_bad_input():
    g = GrownBoundary(Disc((0, 0), 1.0), 0.5)
    with pytest.raises(InvalidInputError, match="heading_class"):
        BoundarySegment(g, 0.0, 1.0, 0)
    with pytest.raises(InvalidInputError, match="ds"):
        BoundarySegment(g, 0.0, 100.0, 1)
