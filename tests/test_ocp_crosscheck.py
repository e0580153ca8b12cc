"""One-call cross-check and multi-start (issue 5, acceptance 2 and the crosscheck structure)."""

from __future__ import annotations

import functools

import pytest

import mwr
import ocp
from tests.test_ocp_scenes import KNOWN_GAPS


@functools.lru_cache(maxsize=None)
def planned(name):
    scene = mwr.scenes.load(name)
    return scene, mwr.plan(scene)


def test_crosscheck_single_disc():
    scene, plan = planned("single_disc")
    cc = ocp.crosscheck(plan, scene, N=(200, 400))
    assert cc.graph_cost == plan.cost
    assert cc.found_cheaper is False
    assert set(cc.uniform) == {200, 400}
    assert all(u["success"] for u in cc.uniform.values())
    assert abs(cc.uniform[400]["gap"]) <= 1e-3
    assert cc.phase["success"] and abs(cc.phase["gap"]) <= 1e-6
    assert all(ok for _, _, ok in cc.pmp_summary.values()), cc.table()
    assert len(cc.jump_points) == len(plan.jump_points) >= 2
    for j in cc.jump_points:                      # jump points: graph vs OCP positions
        assert j["phase_distance"] <= 1e-4          # the plan carries a 8e-6 rad swing artefact at one end
        assert j["uniform_distance"] <= 1e-3
    text = cc.table()
    for word in ("graph cost", "uniform N=400", "phase", "PMP residuals", "jump points"):
        assert word in text


def _multistart(name, n_seeds, N):
    scene, plan = planned(name)
    ms = ocp.multistart(scene, plan, n_seeds=n_seeds, N=N, progress=False)
    assert len(ms.runs) == n_seeds
    assert ms.feasible, ms.table()
    assert not ms.cheaper, "multi-start found a path cheaper than the graph (planner bug?):\n" + ms.table()
    return ms


def test_multistart_fast():
    ms = _multistart("single_disc", 10, 150)
    assert abs(ms.best["cost"] - ms.graph_cost) <= 1e-3 * ms.graph_cost


def _scenes():
    out = []
    for name in ["two_discs", "fig3_bitangents", "narrow_passage", "enclosed_start", "polygons", "mixed_shapes",
                 "slalom", "free_space", "fig4_equal_angle"]:
        marks = [pytest.mark.xfail(strict=True, reason=KNOWN_GAPS[name])] if name in KNOWN_GAPS else []
        out.append(pytest.param(name, marks=marks, id=name))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", _scenes())
def test_multistart_ten_seeds(name):
    _multistart(name, 10, 200)
