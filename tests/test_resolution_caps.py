"""Stated caps on the grids that grow with |∂P|/b (issue 13): valid scenes with obstacles huge relative to b plan,
at the coarser spacing the cap gives, and report it; beyond the precision bound a clear error names the obstacle."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr
from mwr.boundary_motion import BoundarySegment
from mwr.chain_search import MAX_SAMPLES, Resolution
from mwr.collision import batch_clearance
from mwr.detour import MAX_VERTICES, DetourBound
from mwr.errors import ResourceLimitError
from mwr.geometry import Disc, Ellipse
from mwr.graph import equal_angle
from mwr.graph.jumps import MAX_GRID_POINTS, boundary_grid, grid_capped, grid_size
from mwr.path import Segment, wrap_angle
from mwr.planner import MAX_SCALE_RATIO
from mwr.reeds_shepp import free_distance


def _disc_scene(b: float, r: float, radius: float, far: float) -> mwr.Scene:
    return mwr.Scene(mwr.Robot(b, r), [Disc((0.0, 0.0), radius)], start=(-far, 0.0, 0.0), goal=(far, 0.0, 0.0))


def _around(R: float, d: float, b: float) -> tuple[float, float]:
    """Closed-form bounds of the optimum from (−d, 0, 0) to (d, 0, 0) around a grown disc of radius R at the origin.

    Below: the shortest curve around the disc (two tangents and the arc), which the centre's
    trace cannot beat (cost rate ≥ |v|). Above: rotate in place onto the tangent (b·α), the
    tangent, the arc along ∂P (cost = its length, b·κ < 1), the other tangent, rotate back.
    """
    alpha = math.asin(R / d)
    length = 2.0 * math.sqrt(d * d - R * R) + R * (math.pi - 2.0 * math.acos(R / d))
    return length, length + 2.0 * b * alpha


def _check_capped_plan(scene: mwr.Scene, radius: float, far: float):
    b, r = scene.robot.b, scene.robot.r
    p = mwr.plan(scene, cache=False)
    assert p.status == "optimal"
    e, q1 = p.path.end, scene.goal
    scale = 1.0 + far
    assert max(abs(e[0] - q1[0]), abs(e[1] - q1[1])) <= 1e-9 * scale
    assert abs(wrap_angle(e[2] - q1[2])) <= 1e-9
    # collision-free: the exact check on the free pieces, boundary pieces start on ∂P, and (independently) the
    # centre's distance from the disc's centre at dense samples
    q = p.path.junctions
    sub = [(q[k], s) for k, s in enumerate(p.path.segments) if isinstance(s, Segment)]
    res = batch_clearance(np.array([a for a, _ in sub]), [s.kind for _, s in sub], np.array([s.amount for _, s in sub]),
                          b, scene.obstacles, r, contact=False)
    assert np.all(res.free)
    for k, s in enumerate(p.path.segments):
        if isinstance(s, BoundarySegment):
            assert abs(float(s.boundary.signed_distance(np.array(q[k][:2])))) <= 1e-9 * scale
    states = p.path.state_at(np.linspace(0.0, p.path.duration, 20001))
    assert np.min(np.hypot(states[:, 0], states[:, 1])) >= (radius + r) * (1.0 - 1e-12) - 1e-9 * scale
    # the cost: at least the RS distance, and between the closed-form bounds around the disc
    assert p.cost >= float(free_distance(scene.start, scene.goal, b)) - 1e-12 * p.cost
    lo, hi = _around(radius + r, far, b)
    assert lo * (1.0 - 1e-12) <= p.cost <= hi * (1.0 + 1e-12)
    # the capped resolution is reported: the jump grid's spacing is |∂P| / MAX_GRID_POINTS, coarser than b/8
    length = scene.grown(0).length
    grids = p.counts["grid_spacing"][0]
    assert grids["jumps"] == pytest.approx(length / MAX_GRID_POINTS, rel=1e-15)
    assert grids["jumps"] > b / 8
    assert grids["chain_search"] == pytest.approx(length / MAX_SAMPLES, rel=1e-15)
    assert p.certificate.grid_spacing == p.counts["grid_spacing"]
    assert "capped grids" in p.certificate.summary()
    return p


def test_a_small_half_axle_plans_at_the_capped_spacing():
    # single_disc with b = 1e-4 (r unchanged): 1e5 b around, the b/8 grid would need 8e5 points
    base = mwr.scenes.load("single_disc")
    scene = mwr.Scene(mwr.Robot(1e-4, base.robot.r), list(base.obstacles), start=base.start, goal=base.goal)
    _check_capped_plan(scene, 1.0, 4.0)


def test_a_huge_disc_plans_at_the_capped_spacing():
    _check_capped_plan(_disc_scene(0.5, 0.6, 1e6, 4e6), 1e6, 4e6)


@pytest.mark.slow
def test_the_largest_disc_under_the_precision_cap_plans():
    # about 1.75e6 with b = 0.5: 2√2·R + 2r just under MAX_SCALE_RATIO·b; start and goal 1.2 R from the centre
    # (from 4 R, 1.4e7 b from the tangent points, the E5 words' ends miss their vertices by ~1e-9 of their length)
    radius = 0.99 * (MAX_SCALE_RATIO * 0.5 - 1.2) / (2.0 * math.sqrt(2.0))
    _check_capped_plan(_disc_scene(0.5, 0.6, radius, 1.2 * radius), radius, 1.2 * radius)


def test_capped_plans_scale():
    # a scene and its copies scaled by s (b, r, obstacles, start and goal) plan to costs in the ratio s
    a = mwr.plan(_disc_scene(0.5, 0.6, 1e6, 4e6), cache=False)
    for s in (1e-3, 1e3):
        z = mwr.plan(_disc_scene(0.5 * s, 0.6 * s, 1e6 * s, 4e6 * s), cache=False)
        assert z.cost == pytest.approx(s * a.cost, rel=1e-9)
        assert z.counts["grid_spacing"][0]["jumps"] == pytest.approx(s * a.counts["grid_spacing"][0]["jumps"],
                                                                     rel=1e-12)


@pytest.mark.slow
def test_capped_plans_scale_small_b():
    base = _disc_scene(1e-4, 0.6, 1.0, 4.0)
    a = mwr.plan(base, cache=False)
    z = mwr.plan(_disc_scene(1e-1, 600.0, 1e3, 4e3), cache=False)
    assert z.cost == pytest.approx(1e3 * a.cost, rel=1e-9)


# Far beyond the cap (b = 1e-12 of a unit disc, a disc of radius 1e12) the small-b limit plans: tests/test_limit.py.
def test_just_beyond_the_precision_cap_is_the_error():
    # beyond the cap but too close for the small-b limit's 1e-9 (its gap ~b, E ~ 1e7 b): refused
    radius = 1.01 * (MAX_SCALE_RATIO * 0.5 - 1.2) / (2.0 * math.sqrt(2.0))
    with pytest.raises(ResourceLimitError, match="MAX_SCALE_RATIO"):
        mwr.plan(_disc_scene(0.5, 0.6, radius, 1.2 * radius))


def test_ordinary_scenes_report_no_capped_grid():
    p = mwr.plan(mwr.scenes.load("mixed_shapes"))
    assert "grid_spacing" not in p.counts
    assert p.certificate.grid_spacing == {}
    assert "capped" not in p.certificate.summary()


def test_the_jump_grid_cap():
    b = 0.5
    short = 100.0 * b                         # 800 points at b/8
    assert grid_size(short, b) == 800 and not grid_capped(short, b)
    long = 1e5 * b
    assert grid_size(long, b) == MAX_GRID_POINTS and grid_capped(long, b)
    assert grid_size(math.inf, b) == MAX_GRID_POINTS
    g = mwr.Scene(mwr.Robot(b, 0.6), [Disc((0, 0), 1e4)]).grown(0)
    s = boundary_grid(g, b)
    assert len(s) == MAX_GRID_POINTS
    assert np.allclose(np.diff(s), g.length / MAX_GRID_POINTS, rtol=1e-9, atol=0)


def test_the_chain_search_sample_cap():
    res = Resolution()
    b = 0.5
    assert res.samples(10.3 * b, b) == 2 * 11                         # samples_per_b · ⌈L/b⌉ below the cap
    assert res.samples(1e6 * b, b) == MAX_SAMPLES
    assert res.samples(math.inf, b) == MAX_SAMPLES
    assert res.spacing(1e6 * b, b) == pytest.approx(1e6 * b / MAX_SAMPLES)
    # where the cap binds at both resolutions the finer one has the same samples
    assert res.finer().samples(1e6 * b, b) == res.samples(1e6 * b, b)


def test_the_detour_polygon_cap_keeps_an_inscribed_polygon():
    # an ellipse 2e5 b around: b/2 vertices would be 4e5; the polygon keeps at most MAX_VERTICES, all inside P
    scene = mwr.Scene(mwr.Robot(0.5, 0.6), [Ellipse((0.0, 0.0), (2e4, 1e4), 0.3)])
    db = DetourBound(scene, spacing=0.25)
    [(v, _, _, _)] = db.polys
    assert 8 <= len(v) <= MAX_VERTICES
    assert np.all(scene.grown(0).signed_distance(v) < 0)
    # a lower bound of the cost of a free path: at most the length of the taut curve around the grown ellipse,
    # here bounded above by a path over its bounding box's corner
    a, z = np.array([[-4e4, 0.0]]), np.array([[4e4, 0.0]])
    box = 2.0 * math.hypot(4e4, 2.2e4)
    assert 8e4 < float(db.lengths(a, z)[0]) <= box


def test_sparse_close_pairs_agree_with_the_dense_matrix(monkeypatch):
    # the equal-angle seeds from the k-d tree (large grids) equal those from the dense distance matrix
    scene = mwr.scenes.load("fig4_equal_angle")
    b = scene.robot.b
    gj, gk = scene.grown(0), scene.grown(1)
    dense = equal_angle.equal_angle_roots_all(gj, gk, b, (1, 2))
    monkeypatch.setattr(equal_angle, "_DENSE_PAIRS", 0)
    sparse = equal_angle.equal_angle_roots_all(gj, gk, b, (1, 2))
    assert dense == sparse and sum(len(v) for v in dense.values()) > 0
