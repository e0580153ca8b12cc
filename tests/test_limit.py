"""The small-b limit (mwr.limit): obstacles beyond mwr.planner.MAX_SCALE_RATIO half axles across.

Oracles: the closed-form Euclidean shortest path round one disc; the b-scale planner at
ratios it resolves, whose cost must lie in the limit's proven bracket [E, E + gap]
(two constructions that share no code beyond the collision check); scaling and rigid
motions; the exact collision check.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr
from mwr import cli
from mwr.boundary_motion import BoundarySegment
from mwr.collision import is_free
from mwr.errors import ResourceLimitError
from mwr.geometry import Disc
from mwr.limit import GAP_REL, limit_path
from mwr.path import wrap_angle
from mwr.planner import MAX_SCALE_RATIO
from mwr.scene import Scene

from . import oracles


def _disc_scene(b, r, radius, far):
    return Scene(mwr.Robot(b, r), [Disc((0.0, 0.0), radius)], start=(-far, 0.0, 0.0), goal=(far, 0.0, 0.0))


def _round_one_disc(rg: float, d: float) -> float:
    """Shortest path between two points at distance d from the centre of a disc of radius rg, opposite each other."""
    return 2.0 * math.sqrt(d * d - rg * rg) + rg * (math.pi - 2.0 * math.acos(rg / d))


def _check(scene, plan):
    """An optimal limit plan: ends at the goal, free by the exact check, E ≤ cost ≤ E + gap, gap ≤ GAP_REL·E."""
    assert plan.status == "optimal"
    c = plan.certificate
    assert c.source == "limit" and "small-b limit" in c.summary()
    e = plan.path.end
    scale = 1.0 + max(abs(scene.goal[0]), abs(scene.goal[1]), plan.cost)
    assert max(abs(e[0] - scene.goal[0]), abs(e[1] - scene.goal[1])) <= 1e-12 * scale
    assert abs(wrap_angle(e[2] - scene.goal[2])) <= 1e-12
    assert plan.cost == pytest.approx(sum(s.cost(plan.path.b) for s in plan.path.segments), rel=1e-15)
    assert 0.0 <= c.limit_gap <= GAP_REL * (plan.cost - c.limit_gap)
    q = plan.path.junctions
    for k, seg in enumerate(plan.path.segments):
        if isinstance(seg, BoundarySegment):
            assert abs(float(seg.boundary.signed_distance(np.array(q[k][:2])))) <= 1e-12 * scale
        else:
            sub = mwr.Path(tuple(q[k]), (seg,), plan.path.b)
            assert is_free(sub, scene.obstacles, scene.robot.r, tol=1e-9 * scale), (k, seg)
    dense = plan.path.sample(4001)
    assert float(np.min(oracles.clearance(scene, dense[:, :2]))) >= -1e-9 * scale
    return plan.cost - c.limit_gap


@pytest.mark.parametrize("b, r, radius", [(1e-12, 0.6, 1.0), (0.5, 0.6, 1e12), (1e-12, 1.2e-12, 1.0),
                                          (1e-9, 0.6, 1.0)])
def test_a_disc_far_beyond_the_cap_plans_to_the_closed_form(b, r, radius, capsys, tmp_path):
    # the b = 1e-12 and disc of radius 1e12 (were MemoryErrors): 2√(d² − R²) + R(π − 2 acos(R/d))
    scene = _disc_scene(b, r, radius, 3.0 * radius)
    plan = mwr.plan(scene)
    length = _check(scene, plan)
    exact = _round_one_disc(radius + r, 3.0 * radius)
    assert length == pytest.approx(exact, rel=1e-13)
    assert plan.cost == pytest.approx(exact, rel=1e-9)
    f = tmp_path / "big.json"
    scene.to_json(f)
    assert cli.main(["plan", str(f)]) == 0
    out = capsys.readouterr()
    assert "Traceback" not in out.err and "small-b limit" in out.out


# two_discs (9 s) and slalom (250 s: walls 180 b long) under -m slow
@pytest.mark.parametrize("name, b", [("single_disc", 1e-2), pytest.param("two_discs", 1e-2, marks=pytest.mark.slow),
                                     ("polygons", 5e-2), pytest.param("slalom", 5e-2, marks=pytest.mark.slow)])
def test_the_planner_lies_in_the_limits_bracket(name, b):
    # where both apply, the b-scale planner's optimum J*(b) must satisfy E ≤ J*(b) ≤ E + gap(b)
    base = mwr.scenes.load(name)
    scene = Scene(mwr.Robot(b, base.robot.r), list(base.obstacles), start=base.start, goal=base.goal)
    found = limit_path(scene, scene.start, scene.goal)
    plan = mwr.plan(scene, cache=False)
    assert found.length - 1e-12 <= plan.cost <= found.path.cost + 1e-9
    assert found.gap > 0.0 and plan.cost - found.length < found.gap        # the bracket is not vacuous here


@pytest.mark.parametrize("name", ["cluttered", "mixed_shapes", "polygons", "slalom"])
@pytest.mark.parametrize("scale, angle, shift, turns", [(1.0, 0.0, (0.0, 0.0), 0.0), (1e-6, 0.7, (3e-6, -2e-6), 0.0),
                                                        (1e9, -2.1, (5e9, 1e9), 1e15)])
def test_limit_plans_of_shipped_scenes_are_invariant(name, scale, angle, shift, turns):
    # b = 1e-12 of the scene's size: beyond the cap; the moved and scaled copy plans to scale × the cost
    base = mwr.scenes.load(name)
    tiny = Scene(mwr.Robot(1e-12, base.robot.r), list(base.obstacles), start=base.start, goal=base.goal)
    ref = mwr.plan(tiny)
    _check(tiny, ref)
    moved = tiny.scaled(scale).moved(angle, shift)
    start = (moved.start[0], moved.start[1], moved.start[2] + turns)
    plan = mwr.plan(moved, start, moved.goal)
    assert plan.status == "optimal" and plan.certificate.source == "limit"
    _check(Scene(moved.robot, list(moved.obstacles), start=start, goal=moved.goal), plan)
    assert plan.cost == pytest.approx(scale * ref.cost, rel=1e-9)


def test_a_start_on_the_boundary_goes_round_it():
    # the start touches the disc: no tangent from it, the path leaves along the boundary itself
    scene = _disc_scene(1e-12, 0.6, 1.0, 3.0)
    on = Scene(scene.robot, list(scene.obstacles), start=(-1.6, 0.0, 0.5 * math.pi), goal=(1.6, 0.0, -0.5 * math.pi))
    plan = mwr.plan(on)
    length = _check(on, plan)
    assert length == pytest.approx(math.pi * 1.6, rel=1e-13)


def test_beyond_the_cap_with_start_and_goal_too_close_is_a_clear_error(capsys, tmp_path):
    # b = 1e-12 of a unit disc, start and goal 1e3 b apart: the limit's gap (~πb) is above 1e-9 of E
    scene = Scene(mwr.Robot(1e-12, 0.6), [Disc((0.0, 0.0), 1.0)], start=(-2.0, 0.0, 0.0), goal=(-2.0, 1e-9, 3.0))
    with pytest.raises(ResourceLimitError, match=r"^obstacle 0: .* beyond the 1e\+07 b .*MAX_SCALE_RATIO.*small-b "
                                                 r"limit bounds this query's optimum only to .* relative"):
        mwr.plan(scene)
    f = tmp_path / "close.json"
    scene.to_json(f)
    assert cli.main(["plan", str(f)]) == cli.EXIT_INPUT
    err = capsys.readouterr().err
    assert "Traceback" not in err
    [line] = err.strip().splitlines()
    assert line.startswith("mwr: error: obstacle 0:")


def test_the_band_between_the_cap_and_the_limit_is_a_clear_error():
    # just beyond the cap (1.01e7 b across) the limit's gap is ~1.7e-8 of E: refused, naming both rules;
    # from about 1e9 b the limit answers (the planner itself resolves up to the cap: test_resolution_caps.py)
    radius = 1.01 * (MAX_SCALE_RATIO * 0.5 - 1.2) / (2.0 * math.sqrt(2.0))
    with pytest.raises(ResourceLimitError, match=r"MAX_SCALE_RATIO.*only to 1\.7e-08 relative"):
        mwr.plan(_disc_scene(0.5, 0.6, radius, 4.0 * radius))
    far = _disc_scene(0.5, 0.6, 1e3 * radius, 4e3 * radius)
    assert mwr.plan(far).certificate.source == "limit"


def test_the_limit_path_drives_backwards_when_that_turns_less():
    # start and goal heading π: driving backwards turns by asin(1.6/3) at each end, forwards by π − that
    scene = Scene(mwr.Robot(1e-12, 0.6), [Disc((0.0, 0.0), 1.0)], start=(-3.0, 0.0, math.pi), goal=(3.0, 0.0, math.pi))
    found = limit_path(scene, scene.start, scene.goal)
    gears = {math.copysign(1.0, s.amount) for s in found.path.segments if getattr(s, "kind", "") == "S"}
    assert gears == {-1.0}
    assert found.gap == pytest.approx(1e-12 * 2 * math.asin(1.6 / 3.0), rel=1e-9)
    assert np.isfinite(found.length)


def test_the_cli_exports_and_draws_a_huge_curved_boundary_within_its_caps(tmp_path, capsys):
    # an ellipse 2e12 across: its boundary piece is ~5e11 long; the wheel-speed samples and the drawn points are capped
    import json

    from mwr.geometry import Ellipse
    from mwr.plot import SEGMENT_MAX_SAMPLES, _segment_times

    scene = Scene(mwr.Robot(0.5, 0.6), [Ellipse((0.0, 0.0), (1e12, 5e11), 0.3)], start=(-3e12, 0.0, 0.0),
                  goal=(3e12, 0.0, 0.0))
    plan = mwr.plan(scene)
    _check(scene, plan)
    f = tmp_path / "ellipse.json"
    scene.to_json(f)
    out, fig = tmp_path / "plan.json", tmp_path / "plan.png"
    assert cli.main(["plan", str(f), "--json", str(out), "--plot", str(fig)]) == 0
    capsys.readouterr()
    doc = json.loads(out.read_text())
    sampled = [w for w in doc["wheel_speeds"] if w["kind"] == "B" and w["law"] == "sampled"]
    assert sampled and all(len(w["t"]) <= cli.WHEEL_MAX_SAMPLES for w in sampled)
    assert fig.stat().st_size > 0
    [arc] = [s for s in plan.path.segments if s.kind == "B"]
    assert len(_segment_times(0.0, 1.0, arc, plan.path.b)) == SEGMENT_MAX_SAMPLES


def test_a_start_just_inside_the_allowance_goes_round_the_boundary():
    # the scene accepts a start up to CONTACT_TOL·max(r, |x|, |y|) inside a grown obstacle: near the origin that is
    # within the junction tolerance, a node of the boundary, and the path goes round; far from the origin (1e-6
    # inside at 1e6) the limit cannot start exactly on the boundary and says so
    from mwr.scene import CONTACT_TOL

    for x, plans in ((0.0, True), (1e6, False)):
        inside = 1.6 - 0.5 * CONTACT_TOL * max(1.6, x)
        scene = Scene(mwr.Robot(1e-12, 0.6), [Disc((x, 0.0), 1.0)], start=(x - inside, 0.0, 0.5 * math.pi),
                      goal=(x + 1.6, 0.0, -0.5 * math.pi))
        assert scene.clearance(np.array(scene.start[:2])) < 0.0 and scene.is_free(scene.start)
        if plans:
            plan = mwr.plan(scene)
            assert plan.status == "optimal"
            assert plan.cost - plan.certificate.limit_gap == pytest.approx(math.pi * 1.6, rel=1e-11)
        else:
            with pytest.raises(ResourceLimitError, match=r"^start: it is .* inside a grown obstacle"):
                mwr.plan(scene)
