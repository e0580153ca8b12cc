"""Issue 13: extreme but valid input plans, bad input fails with one clear line, no warning escapes.

Every case listed in the issue is a test here, with the clean outcome it must have.
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

import mwr
from mwr import cli
from mwr.errors import InvalidConfigurationError, InvalidParameterError, InvalidSceneError, InvalidShapeError, \
    MwrError
from mwr.geometry import Disc
from mwr.scene import MAX_DEPTH, load_scene

SINGLE = json.loads(mwr.scenes.path("single_disc").read_text())


def _cli_error(argv, capsys) -> list[str]:
    """Run the CLI, expect exit 2 and return the stderr lines (each ``mwr: error: ...``, no traceback)."""
    assert cli.main(argv) == cli.EXIT_INPUT
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert lines and all(line.startswith("mwr: error: ") for line in lines), err
    return lines


def _write(tmp_path, name, text):
    p = tmp_path / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text, encoding="utf-8", errors="surrogatepass")
    return str(p)


# --- parsing: numbers, encodings, nesting, types -------------------------------------------------
@pytest.mark.parametrize("digits", [401, 5000])
def test_integers_without_a_float_value(tmp_path, capsys, digits):
    text = json.dumps(SINGLE).replace('"b": 0.5', '"b": ' + "1" * digits)
    with pytest.raises(InvalidParameterError, match=rf"robot: b: must be a number, got 1111111111…111111 "
                                                    rf"\(a {digits}-digit integer, too large for a float\)"):
        load_scene(text)
    [line] = _cli_error(["validate", _write(tmp_path, "big.json", text)], capsys)
    assert f"{digits}-digit integer" in line


def test_huge_python_int_in_a_dict():
    d = json.loads(json.dumps(SINGLE))
    d["obstacles"][0]["radius"] = 10 ** 400
    with pytest.raises(InvalidShapeError, match=r"obstacles\[0\]: disc: the field 'radius' must be numeric, got an "
                                                r"integer of 1329 bits \(too large for a float\)"):
        load_scene(d)


def test_float_literal_too_large_is_not_finite():
    text = json.dumps(SINGLE).replace('"goal": [4, 0, 0]', '"goal": [1e400, 0, 0]')
    with pytest.raises(InvalidConfigurationError, match=r"goal: must be finite, entry 0 is inf"):
        load_scene(text)


def test_not_utf8(tmp_path, capsys):
    data = json.dumps(SINGLE).replace("single_disc", "single\xe9").encode("latin-1")
    with pytest.raises(InvalidSceneError, match=r"not UTF-8 text \(byte 0xe9 at offset \d+ cannot be decoded\)"):
        load_scene(_write(tmp_path, "latin.json", data))
    [line] = _cli_error(["validate", _write(tmp_path, "latin.json", data)], capsys)
    assert "not UTF-8" in line
    assert load_scene(json.dumps(SINGLE).encode("utf-8")).name == "single_disc"      # bytes are read as UTF-8


@pytest.mark.parametrize("where", ["field", "obstacles"])
def test_deep_nesting(tmp_path, capsys, where):
    inner = "[" * 1000 + "]" * 1000
    text = ('{"robot": {"b": 0.5, "r": 0.6}, "x": ' + inner + "}" if where == "field"
            else '{"robot": {"b": 0.5, "r": 0.6}, "obstacles": [' + inner + "]}")
    with pytest.raises(InvalidSceneError, match=rf"nested 10\d\d levels deep \(lists and objects\); at most "
                                                rf"{MAX_DEPTH} are accepted"):
        load_scene(text)
    _cli_error(["validate", _write(tmp_path, "deep.json", text)], capsys)
    deep: list = []
    for _ in range(1000):
        deep = [deep]
    with pytest.raises(InvalidSceneError, match=rf"nested more than {MAX_DEPTH} levels deep"):
        load_scene({"robot": {"b": 0.5, "r": 0.6}, "obstacles": deep})
    shape = {"type": "disc", "center": [0, 0], "radius": 1}
    for _ in range(1000):
        shape = {"type": "minkowski", "shapes": [shape]}
    with pytest.raises(InvalidSceneError, match="nested more than"):
        load_scene({"robot": {"b": 0.5, "r": 0.6}, "obstacles": [shape]})


def test_type_of_the_wrong_json_kind(tmp_path, capsys):
    d = json.loads(json.dumps(SINGLE))
    d["obstacles"][0]["type"] = ["disc"]
    with pytest.raises(InvalidShapeError, match=r"obstacles\[0\]: 'type' must be a string naming the shape .*got "
                                                r"\['disc'\]"):
        load_scene(d)
    _cli_error(["validate", _write(tmp_path, "t.json", json.dumps(d))], capsys)
    for bad in ({}, 3, None, {"a": 1}):
        d["obstacles"][0]["type"] = bad
        with pytest.raises(InvalidShapeError, match="'type' must be a string"):
            load_scene(d)


def test_lone_surrogate_in_a_name(tmp_path, capsys):
    d = json.loads(json.dumps(SINGLE))
    d["name"] = "\ud800"
    text = json.dumps(d)                        # ASCII JSON with the escape \ud800
    with pytest.raises(InvalidSceneError, match=r"name must be valid Unicode text: it holds the lone surrogate "
                                                r"'\\ud800' at position 0"):
        load_scene(text)
    [line] = _cli_error(["validate", _write(tmp_path, "s.json", text)], capsys)
    assert "lone surrogate" in line
    d["name"] = "ok"
    d["queries"] = [{"name": "q\udfff", "start": [-4, 0, 0], "goal": [4, 0, 0]}]
    with pytest.raises(InvalidSceneError, match="lone surrogate"):
        load_scene(d)
    d["queries"] = []
    d["\ud800"] = 1                              # an unknown field named by a surrogate: still printable
    lines = _cli_error(["validate", _write(tmp_path, "k.json", json.dumps(d))], capsys)
    assert "unknown field '\\ud800'" in lines[0]


@pytest.mark.parametrize("kind, obstacle, typo", [
    ("ellipse", {"type": "ellipse", "center": [0, 0], "axes": [1.0, 0.5], "angel": 1.2}, "angel"),
    ("disc", {"type": "disc", "center": [0, 0], "radius": 1.0, "radious": 2}, "radious"),
    ("polygon", {"type": "polygon", "vertices": [[0, 0], [1, 0], [0, 1]], "angle": 0.1}, "angle"),
    ("superellipse", {"type": "superellipse", "center": [0, 0], "axes": [1, 1], "exponent": 4, "exp": 3}, "exp"),
    ("capsule", {"type": "capsule", "a": [0, 0], "b": [1, 0], "radius": 0.5, "c": [0, 1]}, "c"),
    ("rounded_box", {"type": "rounded_box", "center": [0, 0], "size": [2, 1], "radius": 0.2, "angles": 0},
     "angles"),
    ("hull", {"type": "hull", "points": [[0, 0], [1, 0], [0, 1]], "vertices": []}, "vertices"),
    ("minkowski", {"type": "minkowski", "shapes": [{"type": "disc", "center": [0, 0], "radius": 1}], "x": 1}, "x"),
])
def test_unknown_obstacle_fields_are_errors(kind, obstacle, typo):
    d = {"robot": {"b": 0.5, "r": 0.6}, "obstacles": [obstacle]}
    with pytest.raises(InvalidShapeError, match=rf"^scene: obstacles\[0\]: {kind}: unknown field '{typo}'; "
                                                rf"known: type, "):
        load_scene(d)


def test_unknown_field_inside_a_minkowski_summand():
    d = {"robot": {"b": 0.5, "r": 0.6},
         "obstacles": [{"type": "minkowski", "shapes": [{"type": "ellipse", "center": [0, 0], "axes": [1, 0.5],
                                                         "angel": 1}]}]}
    with pytest.raises(InvalidShapeError, match=r"shapes\[0\]: ellipse: unknown field 'angel'"):
        load_scene(d)


# --- validation reports every rule broken --------------------------------------------------------
def test_every_rule_broken_is_reported(tmp_path, capsys):
    d = {"robot": {"b": 0.5, "r": 0.6},
         "obstacles": [{"type": "disc", "center": [0, 0], "radius": 1},
                       {"type": "disc", "center": [0.5, 0], "radius": 1},
                       {"type": "blob"},
                       {"type": "disc", "center": [0, 0.5], "radius": 1},
                       {"type": "ellipse", "center": [9, 0], "axes": [1, 0.5], "angel": 1}],
         "start": [0, 0, 0], "goal": [4, 0, "x"], "bounds": [0, 0, 1],
         "queries": [{"name": "q", "start": [0, 0, 0], "goal": [4, 0, 0]}]}
    with pytest.raises(MwrError) as info:
        load_scene(d, name="bad.json")
    problems = info.value.problems
    expected = ["bad.json: obstacles[2]: unknown type 'blob'",
                "bad.json: obstacles[4]: ellipse: unknown field 'angel'",
                "bad.json: bounds: must be a list of 4 numbers",
                "bad.json: goal: must be a list of 3 numbers",
                "bad.json: grown obstacles 0 and 1 overlap",
                "bad.json: grown obstacles 0 and 3 overlap",
                "bad.json: grown obstacles 1 and 3 overlap",
                "bad.json: start is in collision with obstacle 0",
                "bad.json: query 'q': start is in collision with obstacle 0"]
    assert len(problems) == len(expected), problems
    for p, e in zip(problems, expected):
        assert p.startswith(e), (p, e)
    assert isinstance(info.value, InvalidShapeError)          # the first problem's class
    assert str(info.value).endswith("(3 more overlapping pairs, 5 more problems)")
    lines = _cli_error(["validate", _write(tmp_path, "bad.json", json.dumps(d))], capsys)
    assert len(lines) == len(expected)
    assert all("bad.json: " in line for line in lines)
    # mwr plan keeps the one-line error
    assert cli.main(["plan", _write(tmp_path, "bad.json", json.dumps(d))]) == cli.EXIT_INPUT
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_every_rule_broken_in_a_scene_built_in_python():
    from mwr.geometry import Disc

    with pytest.raises(InvalidSceneError) as info:
        mwr.Scene(mwr.Robot(0.5, 0.6), [Disc((0, 0), 1), Disc((1, 0), 1), Disc((9, 0), 1)], start=(9, 0, 0),
                  goal=(0.5, 0, 0))
    assert [p.split(" (")[0] for p in info.value.problems] == [
        "grown obstacles 0 and 1 overlap: their distance -1", "start is in collision with obstacle 2",
        "goal is in collision with obstacle 0"]


def test_many_overlapping_pairs_are_listed_up_to_a_cap():
    from mwr.geometry import Disc
    from mwr.scene import MAX_LISTED_OVERLAPS

    with pytest.raises(InvalidSceneError) as info:
        mwr.Scene(mwr.Robot(0.5, 0.6), [Disc((0, 0), 1)] * 1000)
    problems = info.value.problems
    assert len(problems) == MAX_LISTED_OVERLAPS + 1
    assert problems[0].startswith("grown obstacles 0 and 1 overlap")
    assert problems[-1] == (f"more than {MAX_LISTED_OVERLAPS} pairs of grown obstacles overlap; the check stopped "
                            f"after listing {MAX_LISTED_OVERLAPS}")


# --- the one tolerance for a touching start or goal ---------------------------------------------
def test_start_just_inside_the_grown_obstacle_is_rejected_by_validation_and_the_planner(capsys):
    scene = mwr.scenes.load("single_disc")
    inside = (-1.6 + 1e-9, 0.0, 0.0)              # 1e-9 inside ∂P (radius 1.6)
    with pytest.raises(InvalidSceneError, match=r"^start is in collision with obstacle 0"):
        scene.with_start_goal(inside, scene.goal)
    result = mwr.plan(scene, inside, scene.goal)
    assert result.status == "infeasible" and "start" in result.reason
    assert cli.main(["plan", "single_disc", "--start=-1.599999999,0,0"]) == cli.EXIT_INFEASIBLE
    assert capsys.readouterr().err.startswith("mwr: infeasible: start is in collision with obstacle 0")
    # on ∂P to rounding (well inside the stated allowance CONTACT_TOL·max(r, |x|, |y|)): free for both
    on = (-1.6 + 1e-14, 0.0, 0.0)
    assert scene.is_free(on)
    scene.with_start_goal(on, scene.goal)
    assert mwr.plan(scene, on, scene.goal).status == "optimal"


def test_the_allowance_scales_with_the_scene():
    scene = mwr.scenes.load("single_disc")
    for s in (1e-6, 1e6):
        big = scene.scaled(s)
        R = 1.6 * s
        assert big.is_free((-R * (1 - 1e-14), 0.0, 0.0))
        assert not big.is_free((-R * (1 - 1e-10), 0.0, 0.0))


# --- extreme headings and far goals --------------------------------------------------------------
def _ends_at(path, goal, rel=1e-9):
    e = path.end
    scale = 1.0 + max(abs(goal[0]), abs(goal[1]))
    assert abs(e[0] - goal[0]) <= rel * scale and abs(e[1] - goal[1]) <= rel * scale
    # heading modulo 2π, as the pose that cos/sin of the given float describe
    assert abs(math.remainder(e[2] - mwr._validate.heading(goal[2]), 2 * math.pi)) <= 1e-9


@pytest.mark.parametrize("start_heading, goal_heading", [(1e8, 0.0), (1e9, 0.0), (0.0, -1e9), (-1e9, 1e9), (1e15, 0.0)])
def test_extreme_headings_plan(start_heading, goal_heading):
    scene = mwr.scenes.load("single_disc")
    start, goal = (-4.0, 0.0, start_heading), (4.0, 0.0, goal_heading)
    result = mwr.plan(scene, start, goal)
    assert result.status == "optimal"
    _ends_at(result.path, goal)
    wrapped = mwr.plan(scene, (-4.0, 0.0, mwr._validate.heading(start_heading)),
                       (4.0, 0.0, mwr._validate.heading(goal_heading)))
    assert result.cost == pytest.approx(wrapped.cost, rel=1e-12)


def test_extreme_headings_in_the_cli(capsys):
    assert cli.main(["plan", "single_disc", "--start=-4,0,1e9", "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["start"][2] == pytest.approx(mwr._validate.heading(1e9), abs=1e-15)


@pytest.mark.parametrize("heading", [1e300, 1e15, -7.0])
def test_free_path_with_a_huge_heading_ends_at_the_goal(heading):
    for q0, q1 in (((0, 0, heading), (3, 1, 0)), ((0, 0, 0), (3, 1, heading)), ((0, 0, heading), (3, 1, heading))):
        path = mwr.shortest_free_path(q0, q1, 0.5)
        _ends_at(path, q1, rel=1e-12)
        assert path.cost == pytest.approx(mwr.free_distance(q0, q1, 0.5), rel=1e-12)
        assert mwr.free_distance(np.array([q0]), np.array([q1]), 0.5)[0] == pytest.approx(path.cost, rel=1e-12)


def test_free_distance_out_of_float_range_is_an_error():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidConfigurationError, match=r"q0, q1: are too far apart"):
            mwr.free_distance((0, 0, 0), (1e308, 1e308, 0), 0.5)
        with pytest.raises(InvalidConfigurationError, match=r"too far apart"):
            mwr.free_distance(np.zeros((2, 3)), np.array([[1e308, 1e308, 0], [1, 0, 0]]), 0.5)
        with pytest.raises(InvalidConfigurationError, match=r"too far apart"):
            mwr.shortest_free_path((-1e308, 0, 0), (1e308, 0, 0), 0.5)
        assert mwr.free_distance((0, 0, 0), (1e300, 0, 0), 0.5) == pytest.approx(1e300, rel=1e-12)


@pytest.mark.parametrize("x", [1e4, 1e5, 1e6])
def test_far_goals_plan(x):
    scene = mwr.scenes.load("single_disc")
    goal = (x, 5.0, 0.0)
    result = mwr.plan(scene, scene.start, goal)
    assert result.status == "optimal"
    _ends_at(result.path, goal)
    # past the disc the straight is the only sensible tail: the cost is the near part plus the distance
    assert result.cost >= mwr.free_distance(scene.start, goal, 0.5)


# --- no warning escapes --------------------------------------------------------------------------
def test_flat_ellipse_plans_without_warnings():
    from mwr.geometry import Ellipse

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scene = mwr.Scene(mwr.Robot(0.5, 0.6), [Ellipse((0, 0), (1e-12, 0.5))], start=(-4, 0, 0), goal=(4, 0, 0))
        e = scene.obstacles[0]
        th = np.linspace(-4, 4, 1001)
        d1, d2 = e.support_derivatives(th)
        assert np.all(np.isfinite(d1)) and np.all(np.isfinite(d2))
        assert np.allclose(d1, e.support_d(th)) and np.allclose(d2, e.support_dd(th))
        assert np.all(e.support(th) >= 0)
        result = mwr.plan(scene)
    assert result.status == "optimal"
    _ends_at(result.path, scene.goal)


def test_ellipse_angle_is_wrapped_without_changing_the_shape():
    from mwr.geometry import Ellipse

    for angle in (0.3, -3.0, math.pi):
        assert Ellipse((0, 0), (2, 1), angle).angle == angle          # unchanged on [−π, π]
    big = Ellipse((1, 2), (2, 1), 1e15)
    assert -math.pi <= big.angle <= math.pi
    th = np.linspace(-3, 3, 7)
    assert np.allclose(big.support(th), Ellipse((1, 2), (2, 1), math.remainder(1e15, 2 * math.pi)).support(th))


# --- ocp.crosscheck arguments ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def disc_plan():
    scene = mwr.scenes.load("single_disc")
    return scene, mwr.plan(scene)


def test_crosscheck_bad_N(disc_plan):
    ocp = pytest.importorskip("ocp")
    from ocp.errors import OcpInputError

    scene, result = disc_plan
    for bad, rule in (((), "at least one grid size"), ((200, "x"), "integer ≥ 2, got 'x'"), ("400", "sequence"),
                      ((1,), "integer ≥ 2, got 1"), (2.5, "sequence")):
        with pytest.raises(OcpInputError, match=rf"^N: .*{rule}"):
            ocp.crosscheck(result, scene, N=bad, phase=False, pmp=False)


def test_crosscheck_small_grids_run(disc_plan):
    ocp = pytest.importorskip("ocp")
    scene, result = disc_plan
    report = ocp.crosscheck(result, scene, N=(3,), phase=False, pmp=False)      # was a reshape ValueError
    assert set(report.uniform) == {3}
    assert math.isfinite(report.uniform[3]["cost"])
    assert set(ocp.crosscheck(result, scene, N=4, phase=False, pmp=False).uniform) == {4}


def test_crosscheck_start_equals_goal(disc_plan):
    ocp = pytest.importorskip("ocp")
    from ocp.errors import OcpInputError

    scene, _ = disc_plan
    still = mwr.plan(scene, scene.start, scene.start)
    assert still.status == "optimal" and still.cost == 0.0
    with pytest.raises(OcpInputError, match=r"^plan: has an empty path \(its start equals its goal"):
        ocp.crosscheck(still, scene)


# --- the normalised frame: plans are invariant under rigid motion and scaling ------------------
def _dyadic_two_discs():
    """Two discs with every number a multiple of 1/4: exactly representable after a shift by 1e9."""
    from mwr.geometry import Disc

    return mwr.Scene(mwr.Robot(0.5, 0.625), [Disc((0, 0), 1.0), Disc((4, 0.5), 1.25)],
                     start=(-3.5, -0.25, 0.0), goal=(8.0, 0.25, 0.5))


def _canonical(name):
    return _dyadic_two_discs() if name == "dyadic" else mwr.scenes.load(name)


_BASE_PLANS: dict = {}


def _base_cost(name, start, goal):
    key = (name, start, goal)
    if key not in _BASE_PLANS:
        _BASE_PLANS[key] = mwr.plan(_canonical(name), start, goal).cost
    return _BASE_PLANS[key]


def _check_invariance(name, scale, angle, shift, heading_turns):
    """Plan the image of the canonical scene under p ↦ R(angle)(scale·p) + shift (headings + angle, plus
    ``heading_turns`` added to the start heading) and compare with the canonical plan (1e-9 relative)."""
    base = _canonical(name)
    moved = base.scaled(scale).moved(angle, shift)
    start = (moved.start[0], moved.start[1], moved.start[2] + heading_turns)
    goal = moved.goal
    result = mwr.plan(moved, start, goal)
    assert result.status == "optimal"
    _ends_at(result.path, goal)
    # the canonical query with the same poses: the start heading as the float start[2] describes it
    q0 = (base.start[0], base.start[1], mwr._validate.heading(start[2]) - angle)
    expected = scale * _base_cost(name, q0, base.goal)
    assert result.cost == pytest.approx(expected, rel=1e-9)
    if scale != 1.0 or max(abs(shift[0]), abs(shift[1])) > 1e3:
        assert result.counts["frame"]["unit"] == pytest.approx(scale * base.robot.b)
    for jp in result.jump_points:           # mapped back onto the moved scene's grown boundaries
        m = float(moved.grown(jp.obstacle).signed_distance(np.array(jp.point)))
        assert abs(m) <= 1e-9 * scale + 1e-15 * max(map(abs, jp.point))      # rounding of a point at |p|
    return result


@pytest.mark.parametrize("name, scale, angle, shift, turns", [
    ("single_disc", 1e-6, 0.7, (3e-6, -2e-6), 0.0),
    ("two_discs", 1e9, -2.1, (5e9, 1e9), 1e15),
    ("dyadic", 1.0, 0.0, (1e9, -1e9), 0.0),
    ("polygons", 1e3, 0.3, (0.0, 0.0), -1e9),
])
def test_plans_are_invariant_under_motion_and_scaling(name, scale, angle, shift, turns):
    assert _check_invariance(name, scale, angle, shift, turns).jump_points


def test_scene_scaled_by_1e12():
    base = mwr.scenes.load("single_disc")
    big = base.scaled(1e12)                       # was "internal: the planned path ends 1.4e+13 away from the goal"
    result = mwr.plan(big)
    assert result.status == "optimal"
    _ends_at(result.path, big.goal)
    assert result.cost == pytest.approx(1e12 * mwr.plan(base).cost, rel=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["single_disc", "two_discs", "polygons", "mixed_shapes"])
@pytest.mark.parametrize("scale", [1e-6, 1e-3, 1.0, 1e3, 1e6, 1e9])
def test_plans_are_invariant_under_motion_and_scaling_full(name, scale):
    # a shift d leaves positions rounded by ulp(d) ≈ 1.1e-16·d, a cost change of about that over a cost
    # ~10·scale: 1e-9 relative needs d ≲ 1e8·scale (exactly representable images go farther, below)
    far = min(1e7 * scale, 1e9)
    for angle, shift, turns in ((0.0, (0.0, 0.0), 0.0), (0.7, (3 * scale, -2 * scale), 1e15),
                                (-2.5, (far, far), -1e9)):
        _check_invariance(name, scale, angle, shift, turns)


@pytest.mark.slow
@pytest.mark.parametrize("k", [-20, -10, 0, 10, 30])
@pytest.mark.parametrize("shift", [(1e9, 0.0), (-1e9, 1e9), (1e6, -1e6)])
def test_far_from_the_origin_full(k, shift):
    # dyadic scenes scaled by 2^k stay exact after a shift by 1e9 (their numbers are multiples of 2^(k-2))
    for name in ("single_disc", "dyadic"):
        _check_invariance(name, 2.0 ** k, 0.0, shift, 1e15)


# --- stated caps on the planner's grids -----------------------------------------------------------
# (b = 1e-4 on a unit disc, beyond the grids' caps but within precision, plans: tests/test_resolution_caps.py)
@pytest.mark.parametrize("b, radius", [(1e-12, 1.0), (0.5, 1e12)])
def test_obstacles_beyond_the_precision_cap_plan_by_the_limit(b, radius, capsys, tmp_path):
    # were MemoryErrors (585 TiB, 731 TiB): now the small-b limit, to the closed form (tests/test_limit.py)
    from .test_limit import _round_one_disc

    scene = mwr.Scene(mwr.Robot(b, 1.2 * b), [Disc((0, 0), radius)], start=(-3 * radius, 0, 0),
                      goal=(3 * radius, 0, 0))
    result = mwr.plan(scene)
    assert result.status == "optimal" and result.certificate.source == "limit"
    _ends_at(result.path, scene.goal)
    assert result.cost == pytest.approx(_round_one_disc(radius + 1.2 * b, 3 * radius), rel=1e-9)
    f = tmp_path / "big.json"
    scene.to_json(f)
    assert cli.main(["plan", str(f)]) == 0
    assert "Traceback" not in capsys.readouterr().err


def test_obstacle_count_cap():
    from mwr.scene import MAX_OBSTACLES

    with pytest.raises(InvalidSceneError, match=rf"^scene: obstacles: {MAX_OBSTACLES + 1} are more than the "
                                                rf"{MAX_OBSTACLES} a scene may hold$"):
        load_scene({"robot": {"b": 0.5, "r": 0.6}, "obstacles": [{}] * (MAX_OBSTACLES + 1)})


def test_depth_of_json_text_skips_strings():
    from mwr.scene import _text_depth

    assert _text_depth('{"a": "[[[", "b": [[1]]}') == 3
    assert _text_depth('{"a": "x\\\\\\"[[[", "b": [[{}]]}') == 4        # an escaped quote inside the string
    assert _text_depth('{"a": "]]]]]", "b": ' + "[" * 50 + "]" * 50 + "}") == 51
    assert _text_depth("[]") == 1 and _text_depth("3") == 0


def test_graph_of_a_normalised_plan_is_in_the_scene_frame():
    from mwr.graph.edges import Vertex

    scene = mwr.scenes.load("two_discs").scaled(1e6).moved(0.4, (2e6, -1e6))
    result = mwr.plan(scene)
    assert result.counts["frame"]["unit"] == pytest.approx(0.5e6)
    graph = result.graph
    assert graph.number_of_edges() > 10

    def pose(x):
        if x == "I":
            return np.array(scene.start)
        if x == "G":
            return np.array(scene.goal)
        return np.asarray(scene.grown(x.obstacle).pose(x.s), dtype=float)

    for u, v, data in graph.edges(data=True):
        path = data["path"]
        assert path.cost == pytest.approx(data["cost"], rel=1e-9)
        tail = data["tail"]
        head = v if tail == u else u
        for x, q in ((tail, np.array(path.start)), (head, path.end)):
            p = pose(x)
            assert np.hypot(*(q[:2] - p[:2])) <= 1e-9 * 1e6, (x, q, p)
            if isinstance(x, Vertex):                 # the tangent heading of class c, modulo 2π
                assert abs(math.remainder(q[2] - p[2] - (0 if x.c > 0 else math.pi), 2 * math.pi)) <= 1e-6
