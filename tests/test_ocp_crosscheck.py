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
    # Tolerances from the measured errors (about 100x above them, so a real disagreement fails): the uniform OCP
    # at N = 400 ends 1.1e-9 above the plan, the phase OCP 3e-14 from it; the jump points of the phase OCP are
    # 3e-13 from the plan's and those of the uniform OCP 3.0e-6 (its grid: O(T/N) in the contact's position).
    # The 1e-4 that once absorbed "an 8e-6 rad swing artefact" is gone: no artefact is left to absorb.
    assert abs(cc.uniform[400]["gap"]) <= 1e-7
    assert cc.phase["success"] and abs(cc.phase["gap"]) <= 1e-10
    assert all(ok for _, _, ok in cc.pmp_summary.values()), cc.table()
    assert len(cc.jump_points) == len(plan.jump_points) >= 2
    for j in cc.jump_points:                      # jump points: graph vs OCP positions
        assert j["phase_distance"] <= 1e-10
        assert j["uniform_distance"] <= 3e-5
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
    """Four seeds by default (issue 17, item 9: ten took 20 s); single_disc's ten are in the slow set below."""
    ms = _multistart("single_disc", 4, 150)
    assert abs(ms.best["cost"] - ms.graph_cost) <= 1e-3 * ms.graph_cost


def _scenes():
    out = []
    for name in ["single_disc", "two_discs", "fig3_bitangents", "narrow_passage", "enclosed_start", "polygons", "mixed_shapes",
                 "slalom", "free_space", "fig4_equal_angle"]:
        marks = [pytest.mark.xfail(strict=True, reason=KNOWN_GAPS[name])] if name in KNOWN_GAPS else []
        out.append(pytest.param(name, marks=marks, id=name))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", _scenes())
def test_multistart_ten_seeds(name):
    _multistart(name, 10, 200)
