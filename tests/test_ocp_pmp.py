"""Costates and the PMP report on the uniform grid (issue 5, acceptance 3; MATH.md §3–5, §7)."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import mwr
import ocp
from ocp.pmp import TOLERANCES


@functools.lru_cache(maxsize=None)
def solved(name, N=400):
    scene = mwr.scenes.load(name)
    plan = mwr.plan(scene)
    return scene, plan, ocp.solve_uniform(scene, plan.path, N=N)


def test_costate_convention_lambda_is_plus_two_mu():
    """λ = +2μ needs no rescaling (scale 1) and gives H = 0; the opposite sign does not give max|φ| = 1 with H = 0."""
    _, _, res = solved("single_disc")
    cs = ocp.costates(res, normalise=False)
    assert abs(np.max(np.abs(cs.phi[cs.free])) - 1.0) <= 1e-5
    assert np.max(np.abs(cs.H[cs.free])) <= 1e-5
    flipped = -cs.phi
    U = res.U
    H_flipped = U[:, 0] * flipped[:, 0] + U[:, 1] * flipped[:, 1] - np.abs(U).sum(axis=1)
    assert np.max(np.abs(H_flipped[cs.free])) > 0.5


def test_costates_on_the_bitangent_point_along_the_straight():
    """On a straight bitangent (λ1, λ2) has norm 2 and the direction of travel (MATH.md §7)."""
    _, plan, res = solved("two_discs")
    rep = ocp.pmp_report(res, plan.path)
    straight = [a for a in rep.free_arcs if a.graph_piece and a.graph_piece.startswith("S") and " " not in a.graph_piece]
    assert straight
    for a in straight:
        assert abs(np.hypot(a.c[0], a.c[1]) - 2.0) <= 1e-4
        k = (a.k0 + a.k1) // 2
        th = res.X[k, 2]
        assert abs(a.c[0] * np.sin(th) - a.c[1] * np.cos(th)) <= 1e-4


@pytest.mark.parametrize("name", ["single_disc", "two_discs"])
def test_pmp_report_passes_and_matches_graph_constants(name):
    _, plan, res = solved(name)
    rep = ocp.pmp_report(res, plan.path)
    assert rep.passed, rep.table()
    compared = [a for a in rep.free_arcs if a.c_graph is not None]
    assert len(compared) >= 2
    assert all(a.c_error <= 1e-3 for a in compared), rep.table()
    assert len(rep.contacts) == len({jp.obstacle for jp in plan.jump_points})
    assert "c_graph" in rep.table()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["fig3_bitangents", "mixed_shapes", "polygons", "slalom", "enclosed_start",
                                  "narrow_passage", "free_space", "cluttered", "fig4_equal_angle"])
def test_pmp_report_more_scenes(name):
    _, plan, res = solved(name)
    rep = ocp.pmp_report(res, plan.path)
    assert rep.passed, rep.table()
    for a in rep.free_arcs:
        if a.c_graph is not None:
            assert a.c_error <= TOLERANCES["c vs graph"], rep.table()


def test_loose_free_path_is_recognised():
    """A one-way turn whose optimum is b|Δθ| (MATH.md §4): c = (0, 0, 2b) numerically, report 'loose'."""
    scene = mwr.Scene(mwr.Robot(0.5, 0.6), [])
    rs = mwr.shortest_free_path((0, 0, 0), (0.3, 0.2, 2.0), 0.5)
    assert mwr.extremal(rs).kind == "loose"
    res = ocp.solve_uniform(scene, rs, N=200)
    rep = ocp.pmp_report(res, rs)
    assert rep.loose and rep.passed, rep.table()
    assert abs(res.cost - rs.cost) <= 1e-6 * rs.cost
    c = rep.free_arcs[0].c
    assert abs(c[0]) + abs(c[1]) <= 1e-6 and abs(c[2] - 2 * 0.5) <= 1e-6
