"""Contact rotations (mwr.graph.contacts, family E8): the geometry, and the OCP's agreement on Fig. 4's scene."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr
from mwr import scenes
from mwr.collision import path_clearance
from mwr.graph.contacts import _tangent_swings, contact_edges, first_contacts


@pytest.mark.parametrize("name", ["fig4_equal_angle", "mixed_shapes", "polygons"])
def test_first_contacts_end_on_the_boundary_and_are_free_before(name):
    sc = scenes.load(name)
    b = sc.robot.b
    found = 0
    for j in range(len(sc.obstacles)):
        g = sc.grown(j)
        for seg in first_contacts(sc.start, g, b):
            p = mwr.Path(sc.start, (seg,), b)
            assert abs(float(g.signed_distance(np.array(p.end[:2])))) <= 1e-9
            shorter = mwr.Path(sc.start, (type(seg)(seg.kind, seg.amount * (1 - 1e-6)),), b)
            assert float(np.min(g.signed_distance(shorter.sample(2000)[:, :2]))) >= -1e-9   # first contact
            found += 1
    assert found > 0


def test_tangent_swings_arrive_tangentially():
    sc = scenes.load("fig4_equal_angle")
    b = sc.robot.b
    seg = first_contacts(sc.goal, sc.grown(0), b)[0]
    e = mwr.Path(sc.goal, (seg,), b).end
    swings = _tangent_swings(e, 1, sc.grown(1), b)
    assert swings
    g = sc.grown(1)
    for path, v in swings:
        end = path.end
        assert abs(float(g.signed_distance(np.array(end[:2])))) <= 1e-9
        tau = float(g.heading(v.s)) + (0.0 if v.c == 1 else math.pi)
        assert abs(math.remainder(end[2] - tau, 2 * math.pi)) <= 1e-7
        assert [s.kind for s in path.segments] == ["P", path.segments[1].kind] and path.segments[1].kind in "LR"


def test_contact_candidates_reach_their_vertices():
    """Counts both kinds of candidate it checks: an empty ``contact_edges`` (or one that lost either kind) fails
    here instead of passing with nothing checked."""
    sc = scenes.load("fig4_equal_angle")
    b = sc.robot.b
    to_goal = to_vertex = 0
    for c in contact_edges("I", sc.start, 0, sc.grown(0), b, other=("G", sc.goal),
                           boundaries=[(k, sc.grown(k)) for k in range(2)]):
        if c.u == "I":
            assert np.abs(np.array(c.path.start) - np.array(sc.start)).max() <= 1e-12
        if c.v == "G":
            assert np.abs(np.array(c.path.end[:2]) - sc.goal[:2]).max() <= 1e-9
            to_goal += 1
        elif c.u == "I":
            g = sc.grown(c.v.obstacle)
            assert np.abs(np.array(c.path.end[:2]) - g.point(c.v.s)).max() <= 1e-9
            to_vertex += 1
    assert to_vertex > 0 and to_goal > 0, (to_goal, to_vertex)


def test_fig4_plan_agrees_with_the_uniform_ocp():
    """The OCP seeded from the plan neither finds anything cheaper beyond its bound nor stays above it."""
    ocp = pytest.importorskip("ocp")
    sc = scenes.load("fig4_equal_angle")
    p = mwr.plan(sc)
    assert path_clearance(p.path, sc.obstacles, sc.robot.r).free
    res = ocp.solve_uniform(sc, p.path, N=400, time_factor=1.5)
    assert res.success, res.status
    assert res.cost >= p.cost - res.discretisation_bound() - 1e-9
    assert res.cost <= p.cost * (1 + 1e-3)
