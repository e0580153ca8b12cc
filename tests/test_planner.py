"""The exact planner (issue 4): what holds now, and the known gap against the reference planner."""

from __future__ import annotations


import numpy as np
import pytest

import mwr
from mwr import scenes
from mwr.boundary_motion import BoundarySegment
from mwr.collision import path_clearance
from mwr.planner import plan
from mwr.reference import plan_reference

from .conftest import heading_error

SHIPPED = [n for n in scenes.names()]


def dense_clearance(path, scene, n=4000):
    """Independent dense check: min over samples of min_i sd − r, sd from each shape's own function."""
    q = path.sample(n)
    return float(np.min(scene.clearance(q[:, :2])))


@pytest.fixture(scope="module")
def plans():
    return {n: plan(scenes.load(n)) for n in SHIPPED}


@pytest.mark.parametrize("name", SHIPPED)
def test_plans_are_free_exact_and_consistent(plans, name):
    sc = scenes.load(name)
    p = plans[name]
    assert p.status == "optimal", p.reason
    end = np.array(p.path.end)
    assert np.abs(end[:2] - np.array(sc.goal[:2])).max() <= 1e-9
    assert heading_error(end[2], sc.goal[2]) <= 1e-9
    assert np.allclose(p.path.start, sc.start, atol=0)
    assert p.cost == pytest.approx(sum(s.cost(sc.robot.b) for s in p.path.segments), rel=1e-12)
    assert p.cost >= mwr.free_distance(sc.start, sc.goal, sc.robot.b) - 1e-9
    prim = [(k, s) for k, s in enumerate(p.path.segments) if not isinstance(s, BoundarySegment)]
    for k, seg in prim:
        sub = mwr.Path(tuple(p.path.junctions[k]), (seg,), sc.robot.b)
        assert path_clearance(sub, sc.obstacles, sc.robot.r).free
    assert dense_clearance(p.path, sc) >= -1e-9


@pytest.mark.parametrize("name", ["single_disc", "two_discs", "fig3_bitangents", "narrow_passage"])
def test_invariances(plans, name):
    sc = scenes.load(name)
    p = plans[name]
    moved = sc.moved(0.7, (1.5, -2.0))
    assert plan(moved).cost == pytest.approx(p.cost, rel=1e-9)
    assert plan(sc.scaled(1.7)).cost == pytest.approx(1.7 * p.cost, rel=1e-9)
    assert plan(sc, sc.goal, sc.start).cost == pytest.approx(p.cost, rel=1e-9)


@pytest.mark.parametrize("name", ["single_disc", "two_discs", "fig3_bitangents", "narrow_passage"])
def test_never_worse_than_the_reference(plans, name):
    ref = plan_reference(scenes.load(name), resolution=12)
    assert plans[name].cost <= ref.cost + 1e-9


def test_fig4_contact_rotation_beats_the_reference(plans):
    """Seed Fig. 4 scene: the optimum rotates in place at a contact (mwr.graph.contacts, family E8)."""
    p = plans["fig4_equal_angle"]
    ref = plan_reference(scenes.load("fig4_equal_angle"), resolution=8)
    assert p.cost <= ref.cost + 1e-9
    assert any(jp.kind == "rotation" for jp in p.jump_points)


def test_goal_in_collision_is_infeasible():
    sc = scenes.load("single_disc")
    p = plan(sc, sc.start, (sc.obstacles[0].center[0], sc.obstacles[0].center[1], 0.0))
    assert p.status == "infeasible" and "goal" in p.reason and p.path is None


def test_free_space_plan_is_the_rs_optimum():
    sc = scenes.load("free_space")
    p = plan(sc)
    assert p.cost == pytest.approx(mwr.free_distance(sc.start, sc.goal, sc.robot.b), rel=1e-12)
