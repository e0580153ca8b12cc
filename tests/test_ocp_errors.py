"""Bad input raises mwr.errors-style errors naming the input; IPOPT failures are reported, not hidden (acceptance 6)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr
import ocp
from mwr.errors import InvalidConfigurationError, InvalidInputError, MwrError
from mwr.geometry import Disc, SupportShape
from ocp.errors import OcpInputError, UnsupportedShapeError
from ocp.seed import Seed, seed_from_path


@pytest.fixture(scope="module")
def disc_case():
    scene = mwr.scenes.load("single_disc")
    return scene, mwr.plan(scene)


def test_path_in_collision(disc_case):
    scene, _ = disc_case
    through = mwr.Path.from_word("S+8", scene.start, scene.robot.b)
    for call in (ocp.solve_uniform, ocp.solve_phase):
        with pytest.raises(OcpInputError, match=r"^path: is not collision-free") as e:
            call(scene, through)
        assert isinstance(e.value, MwrError) and isinstance(e.value, ValueError)
        assert e.value.argument == "path"


def test_horizon_shorter_than_the_path(disc_case):
    scene, plan = disc_case
    with pytest.raises(OcpInputError, match=r"^T: must be at least the seed path's duration"):
        ocp.solve_uniform(scene, plan.path, N=50, T=0.5 * plan.path.duration)
    with pytest.raises(OcpInputError, match=r"^T:"):
        ocp.solve_uniform(scene, plan.path, N=50, T=math.nan)
    with pytest.raises(OcpInputError, match=r"^time_factor:"):
        ocp.solve_uniform(scene, plan.path, N=50, time_factor=0.9)


def test_bad_N(disc_case):
    scene, plan = disc_case
    for bad in (1, 2.5, "400", True):
        with pytest.raises(OcpInputError, match=r"^N:"):
            ocp.solve_uniform(scene, plan.path, N=bad)


def test_unsupported_shape_named():
    blob = SupportShape(lambda t: 0.8 + 0 * t, lambda t: 0 * t, name="blob")
    scene = mwr.Scene(mwr.Robot(0.5, 0.6), [Disc((0, 4), 1.0), blob.moved(0.0, (0.0, -4.0))],
                      start=(-4, 0, 0), goal=(4, 0, 0))
    path = mwr.shortest_free_path(scene.start, scene.goal, 0.5)
    with pytest.raises(UnsupportedShapeError, match=r"^obstacles\[1\]: shape type 'support'"):
        ocp.solve_uniform(scene, path, N=50)


def test_nan_inputs(disc_case):
    scene, plan = disc_case
    with pytest.raises(InvalidConfigurationError, match=r"^start:"):
        ocp.UniformOCP(scene, (math.nan, 0, 0), scene.goal, 50)
    problem = ocp.UniformOCP(scene, scene.start, scene.goal, 50)
    s = seed_from_path(plan.path, 50, plan.path.duration * 1.25)
    X = s.X.copy()
    X[3, 1] = math.nan
    with pytest.raises(OcpInputError, match=r"^seed: has non-finite"):
        problem.solve(Seed(X, s.U, s.T))
    with pytest.raises(OcpInputError, match=r"^scene:"):
        ocp.solve_uniform("single_disc", plan.path)
    with pytest.raises(InvalidInputError):
        ocp.solve_phase(scene, "R+0.4 S+3")


def test_ipopt_failure_is_reported(disc_case):
    scene, plan = disc_case
    res = ocp.solve_uniform(scene, plan.path, N=100, ipopt_options={"max_iter": 2})
    assert res.success is False
    assert "Maximum_Iterations_Exceeded" in res.status
    assert np.all(np.isfinite(res.X))                 # the last iterate is returned, not hidden
    ph = ocp.solve_phase(scene, plan.path, ipopt_options={"max_iter": 0})
    assert ph.success is False and ph.status
