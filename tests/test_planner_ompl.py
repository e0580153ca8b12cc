"""mwr.plan against OMPL's asymptotically optimal planners (benchmarks/ompl_peer.py).

OMPL runs in a subprocess with a conservative motion validator, and its cost is the sum
of our own Reeds–Shepp distances over its states; every path it returns is re-checked
with the exact collision check. So a valid OMPL path cheaper than ``plan.cost`` would
mean the planner missed a better path. The slow test checks that on every shipped scene
with a path; the fast one checks the oracle's wiring in free space.
"""

from __future__ import annotations

import os
import sys

import pytest

import mwr

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "benchmarks"))
from ompl_peer import ompl_available, ompl_plan

pytestmark = pytest.mark.skipif(not ompl_available(), reason="ompl is not installed (pip install ompl)")


def test_ompl_peer_cost_is_sane_in_free_space():
    scene = mwr.scenes.load("free_space")
    d = mwr.free_distance(scene.start, scene.goal, scene.robot.b)
    res = ompl_plan(scene, "InformedRRTstar", 1.0, seed=1)
    assert res.ok, res.status
    assert res.verified
    assert res.states >= 2
    assert res.cost >= d - 1e-9                      # no path beats the free-space optimum
    assert res.cost <= 1.05 * d                      # and OMPL gets close to it in 1 s


def _scenes_with_path():
    out = []
    for name in mwr.scenes.names():
        if name == "free_space":
            continue
        out.append(name)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", _scenes_with_path())
def test_ompl_never_beats_the_planner(name):
    scene = mwr.scenes.load(name)
    p = mwr.plan(scene)
    if p.status != "optimal":
        pytest.skip(f"{name}: no path ({p.status}: {p.reason})")
    res = ompl_plan(scene, "InformedRRTstar", 20.0, seed=0)
    if not res.ok:
        pytest.skip(f"{name}: OMPL found no exact solution in 20 s ({res.status})")
    assert res.verified, f"{name}: OMPL's path failed the exact collision re-check"
    assert res.cost >= p.cost - 1e-6, (f"{name}: OMPL found a cheaper valid path, {res.cost:.9f} < plan.cost "
                                       f"{p.cost:.9f}")
