"""Scenes (validation, JSON, transforms), the shipped example scenes, and shape_distance."""

from __future__ import annotations

import doctest
import importlib
import itertools
import json
import math
import zlib

import numpy as np
import pytest

import mwr
from mwr import Robot, Scene, load_scene
from mwr.errors import InvalidConfigurationError, InvalidParameterError, InvalidSceneError, InvalidShapeError, \
    MwrError
from mwr.geometry import Disc, Ellipse, Polygon
from mwr.geometry.distance import shape_distance

shapely = pytest.importorskip("shapely")

ROBOT = Robot(0.5, 0.6)


# --- shipped scenes ---------------------------------------------------------------------------
def test_names_lists_at_least_ten_sorted_scenes():
    names = mwr.scenes.names()
    assert len(names) >= 10
    assert names == sorted(names)
    for required in ("fig3_bitangents", "fig4_equal_angle", "single_disc", "two_discs", "polygons", "mixed_shapes",
                     "narrow_passage", "corridor", "slalom", "cluttered", "enclosed_start"):
        assert required in names
    assert not any(n.startswith("invalid_") for n in names)


@pytest.mark.parametrize("name", mwr.scenes.names())
def test_every_shipped_scene_loads_and_validates(name):
    scene = mwr.scenes.load(name)
    assert isinstance(scene, Scene)
    assert scene.name == name
    assert len(scene.description) > 40
    assert scene.start is not None and scene.goal is not None
    assert scene.is_free(scene.start) and scene.is_free(scene.goal)
    assert mwr.scenes.path(name).name == f"{name}.json"
    r = scene.robot.r
    for a, b in itertools.combinations(scene.obstacles, 2):        # validation really held
        assert shape_distance(a, b).distance > 2 * r
    x0, y0, x1, y1 = scene.bounds
    for q in (scene.start, scene.goal):
        assert x0 <= q[0] <= x1 and y0 <= q[1] <= y1


@pytest.mark.parametrize("name", mwr.scenes.names())
def test_json_round_trip(name, tmp_path):
    scene = mwr.scenes.load(name)
    text = scene.to_json(tmp_path / "s.json")
    again = load_scene(tmp_path / "s.json")
    assert again == scene
    assert load_scene(text) == scene
    assert load_scene(json.loads(text)) == scene
    assert again.obstacles == scene.obstacles and again.robot == scene.robot
    assert again.bounds == scene.bounds and again.start == scene.start and again.goal == scene.goal
    assert again.queries == scene.queries


def test_round_trip_with_default_bounds():
    scene = Scene(ROBOT, [Disc((0, 0), 1.0), Polygon([(2, 3), (3, 3), (3, 4)]), Ellipse((5, 1), (1.0, 0.5), 0.3)],
                  start=(-2, 0, 0), goal=(8, 0, 1))
    d = scene.to_dict()
    assert "bounds" not in d                        # defaults are recomputed, not frozen in
    again = load_scene(scene.to_json())
    assert again == scene and again.bounds == scene.bounds
    x0, y0, x1, y1 = scene.bounds
    for o in scene.obstacles:                       # the grown obstacles fit in the default bounds
        bx0, by0, bx1, by1 = o.bounding_box()
        assert x0 <= bx0 - 0.6 and y0 <= by0 - 0.6 and bx1 + 0.6 <= x1 and by1 + 0.6 <= y1
    assert x1 >= 8.6 and x0 <= -2.6


def test_unknown_scene_name():
    with pytest.raises(InvalidParameterError, match="no shipped scene 'nope'; known: .*single_disc"):
        mwr.scenes.load("nope")


def test_invalid_demo_scenes_raise_their_documented_errors():
    assert set(mwr.scenes.invalid_names()) == {"invalid_enclosure", "invalid_overlap"}
    with pytest.raises(InvalidSceneError, match=r"invalid_enclosure\.json: grown obstacles 0 and 1 overlap: their "
                                                r"distance 1\.1 is not more than 2r = 1\.2; the method needs disjoint "
                                                r"P_i \(5 more overlapping pairs\)"):
        mwr.scenes.load("invalid_enclosure")


def test_schema_example_is_invalid_and_says_why():
    # the example of the scene schema: the disc and the triangle are 1.0 apart, not more than 2r = 1.2
    example = {"robot": {"b": 0.5, "r": 0.6},
               "obstacles": [{"type": "disc", "center": [0, 0], "radius": 1.0},
                             {"type": "polygon", "vertices": [[2, 0], [3, 0], [3, 1]]},
                             {"type": "ellipse", "center": [5, 1], "axes": [1.0, 0.5], "angle": 0.3}],
               "bounds": [-3, -3, 8, 4], "start": [-2, 0, 0], "goal": [7, 0, 0]}
    with pytest.raises(InvalidSceneError) as info:
        load_scene(example, name="scene.json")
    assert str(info.value) == ("scene.json: grown obstacles 0 and 1 overlap: their distance 1 is not more than "
                               "2r = 1.2; the method needs disjoint P_i (1 more overlapping pair)")
    with pytest.raises(InvalidSceneError, match="invalid_overlap.json: grown obstacles 0 and 1 overlap"):
        mwr.scenes.load("invalid_overlap")
    example["robot"] = {"b": 0.4, "r": 0.45}        # a smaller robot makes the same obstacles valid
    assert len(load_scene(example).obstacles) == 3


def test_enclosed_start_has_a_path_and_an_invalid_query():
    scene = mwr.scenes.load("enclosed_start")
    gaps = [shape_distance(a, b).distance - 2 * scene.robot.r for a, b in itertools.combinations(scene.obstacles, 2)]
    assert min(gaps) == pytest.approx(0.02, abs=1e-6)          # narrow, but open: a path exists
    assert scene.query("escape") == scene
    bad = next(q for q in scene.queries if q.name == "goal_in_collision")
    assert not bad.valid
    with pytest.raises(InvalidSceneError, match=r"goal is in collision with obstacle 0 \(distance -1 < r = 0\.6; "
                                                r"the centre is inside the obstacle\)"):
        scene.query("goal_in_collision")
    with pytest.raises(InvalidParameterError, match="no query 'x'"):
        scene.query("x")


def test_geometry_of_the_figure_scenes():
    s3 = mwr.scenes.load("fig3_bitangents")
    t = np.linspace(0, 1, 2001)[:, None]
    a, b = np.array(s3.start[:2]), np.array(s3.goal[:2])
    seg = a + t * (b - a)
    for i in range(2):                  # the straight route is blocked by both obstacles
        assert np.min(s3.obstacles[i].signed_distance(seg)) < s3.robot.r
    s4 = mwr.scenes.load("fig4_equal_angle")
    gap = shape_distance(*s4.obstacles).distance - 2 * s4.robot.r
    assert 0 < gap < 2 * s4.robot.b
    sp = mwr.scenes.load("narrow_passage")
    gap = shape_distance(*sp.obstacles).distance - 2 * sp.robot.r
    assert 0 < gap <= 0.05 + 1e-12


# --- validation: one test per rule ---------------------------------------------------------------
def test_obstacle_not_a_shape():
    with pytest.raises(InvalidSceneError, match=r"^obstacle 3 is not a convex shape: got list$"):
        Scene(ROBOT, [Disc((0, 0), 1), Disc((5, 0), 1), Disc((10, 0), 1), [1, 2]])


def test_empty_scene_is_allowed():
    scene = Scene(ROBOT, [], start=(0, 0, 0), goal=(1, 1, 1))
    assert scene.obstacles == () and scene.is_free((3, 4))
    assert np.isinf(scene.clearance([[0, 0], [1, 1]])).all()
    assert Scene(ROBOT).bounds == (-3.0, -3.0, 3.0, 3.0)


def test_overlapping_grown_obstacles_named_with_numbers():
    obstacles = [Disc((0, 10), 1.0), Disc((0, 0), 1.0), Polygon([(-20, -20), (-19, -20), (-19, -19)]),
                 Disc((2.73, 0), 1.0)]
    with pytest.raises(InvalidSceneError) as info:
        Scene(ROBOT, obstacles)
    assert str(info.value) == ("grown obstacles 1 and 3 overlap: their distance 0.73 is not more than 2r = 1.2; "
                               "the method needs disjoint P_i")


def test_overlap_of_the_obstacles_themselves_and_touching_grown_obstacles():
    with pytest.raises(InvalidSceneError, match=r"grown obstacles 0 and 1 overlap: their distance -0\.5 \(the "
                                                r"obstacles themselves overlap by 0\.5\) is not more than 2r = 1\.2"):
        Scene(ROBOT, [Disc((0, 0), 1.0), Disc((1.5, 0), 1.0)])
    robot = Robot(0.5, 0.75)                                            # 2r = 1.5, exact in binary
    with pytest.raises(InvalidSceneError, match="distance 1.5 is not more than 2r = 1.5"):
        Scene(robot, [Disc((0, 0), 1.0), Disc((3.5, 0), 1.0)])         # touching grown discs: rejected
    Scene(robot, [Disc((0, 0), 1.0), Disc((3.5 + 1e-9, 0), 1.0)])      # barely apart: fine


def test_distance_near_threshold_is_printed_with_enough_digits():
    with pytest.raises(InvalidSceneError, match=r"their distance 1\.1999999 is not more than 2r = 1\.2;"):
        Scene(ROBOT, [Disc((0, 0), 1.0), Disc((3.1999999, 0), 1.0)])


@pytest.mark.parametrize("b, r", [(0.5, 0.4), (0.5, 0.5)])
def test_r_not_more_than_b(b, r):
    with pytest.raises(InvalidParameterError, match=rf"r \(robot radius\): must exceed the half axle length b "
                                                    rf"\(r > b\), got r = {r} and b = {b}"):
        Robot(b, r)
    with pytest.raises(InvalidParameterError, match=rf"^scene\.json: robot: r \(robot radius\): must exceed .*"
                                                    rf"got r = {r} and b = {b}"):
        load_scene({"robot": {"b": b, "r": r}}, name="scene.json")


def test_start_in_collision_names_obstacle_and_distance():
    obstacles = [Disc((10, 0), 1.0), Disc((0, 0), 1.0)]
    with pytest.raises(InvalidSceneError, match=r"^start is in collision with obstacle 1 \(distance 0\.2 < r = 0\.6\)$"):
        Scene(ROBOT, obstacles, start=(1.2, 0, 0))


def test_goal_in_collision_names_obstacle_and_distance():
    obstacles = [Disc((10, 0), 1.0), Polygon([(0, 0), (2, 0), (2, 2), (0, 2)])]
    with pytest.raises(InvalidSceneError, match=r"^goal is in collision with obstacle 1 \(distance 0\.3 < r = 0\.6\)$"):
        Scene(ROBOT, obstacles, start=(-3, 0, 0), goal=(2.3, 1, 0))
    with pytest.raises(InvalidSceneError, match=r"goal is in collision with obstacle 0 \(distance -0\.5 < r = 0\.6; "
                                                r"the centre is inside"):
        Scene(ROBOT, obstacles, goal=(10.5, 0, 0))


def test_start_touching_an_obstacle_is_allowed():
    scene = Scene(ROBOT, [Disc((0, 0), 1.0), Ellipse((6, 0), (1.5, 0.7), 0.4)], start=(1.6, 0, 0))
    assert scene.is_free(scene.start) and float(scene.clearance(scene.start)) == pytest.approx(0.0, abs=1e-15)
    on_boundary = scene.grown(1).point(np.linspace(0, scene.grown(1).length, 7))   # points computed on ∂P
    for p in on_boundary:
        scene.with_start_goal((p[0], p[1], 0.0), (p[0], p[1], 1.0))
    assert np.all(scene.is_free(on_boundary))
    with pytest.raises(InvalidSceneError, match="start is in collision with obstacle 0"):
        Scene(ROBOT, [Disc((0, 0), 1.0)], start=(1.6 - 1e-9, 0, 0))


def test_nan_in_start():
    with pytest.raises(InvalidConfigurationError, match=r"^start: must be finite, entry 0 is nan$"):
        Scene(ROBOT, [Disc((0, 0), 1.0)], start=(float("nan"), 3, 0))
    with pytest.raises(InvalidConfigurationError, match=r"^scene\.json: goal: must be finite, entry 2 is nan$"):
        load_scene('{"robot": {"b": 0.5, "r": 0.6}, "goal": [1, 2, NaN]}', name="scene.json")


def test_nan_in_an_obstacle_field():
    with pytest.raises(InvalidParameterError, match=r"disc center: must be finite"):
        Disc((float("nan"), 0.0), 1.0)
    text = '{"robot": {"b": 0.5, "r": 0.6}, "obstacles": [{"type": "disc", "center": [0, 0], "radius": 1}, ' \
           '{"type": "ellipse", "center": [5, 0], "axes": [1, NaN]}]}'
    with pytest.raises(InvalidShapeError, match=r"^scene\.json: obstacles\[1\]: ellipse: ellipse axes: must be finite"):
        load_scene(text, name="scene.json")


def test_unknown_obstacle_type():
    d = {"robot": {"b": 0.5, "r": 0.6}, "obstacles": [{"type": "disc", "center": [0, 0], "radius": 1},
                                                      {"type": "disc", "center": [5, 0], "radius": 1},
                                                      {"type": "blob", "size": "big"}]}
    with pytest.raises(InvalidShapeError, match=r"^scene\.json: obstacles\[2\]: unknown type 'blob'; known: .*disc"):
        load_scene(d, name="scene.json")
    d["obstacles"][2] = [1, 2]
    with pytest.raises(InvalidShapeError, match=r"obstacles\[2\]: must be an object with a 'type', got list"):
        load_scene(d, name="scene.json")


def test_missing_robot_and_missing_fields():
    with pytest.raises(InvalidSceneError, match=r"^scene\.json: missing the field 'robot'"):
        load_scene({"obstacles": []}, name="scene.json")
    with pytest.raises(InvalidSceneError, match=r"scene\.json: robot: missing the field 'r'"):
        load_scene({"robot": {"b": 0.5}}, name="scene.json")
    with pytest.raises(InvalidShapeError, match=r"obstacles\[0\]: disc needs the field 'radius'"):
        load_scene({"robot": {"b": 0.5, "r": 0.6}, "obstacles": [{"type": "disc", "center": [0, 0]}]})


def test_malformed_json_text(tmp_path):
    with pytest.raises(InvalidSceneError, match=r"^scene JSON: not valid JSON: .* at line 1 column \d+$"):
        load_scene('{"robot": {"b": 0.5,, "r": 0.6}}')
    path = tmp_path / "broken.json"
    path.write_text('{"robot": {"b": 0.5, "r": 0.6}\n "obstacles": []}')
    with pytest.raises(InvalidSceneError, match=r"broken\.json: not valid JSON: Expecting ',' delimiter at line 2"):
        load_scene(path)
    with pytest.raises(InvalidSceneError, match=r"missing\.json: cannot read the scene file"):
        load_scene(tmp_path / "missing.json")


def test_wrong_field_types():
    base = {"robot": {"b": 0.5, "r": 0.6}}
    cases = [
        ({**base, "robot": {"b": "0.5", "r": 0.6}}, InvalidParameterError, r"scene: robot: b: must be a number, got \"0\.5\""),
        ({**base, "robot": [0.5, 0.6]}, InvalidSceneError, r"scene: robot must be an object"),
        ({**base, "obstacles": {"type": "disc"}}, InvalidSceneError, r"scene: obstacles must be a list, got dict"),
        ({**base, "obstacles": [{"type": "disc", "center": [0, 0], "radius": "1"}]}, InvalidShapeError,
         r"scene: obstacles\[0\]: disc: the field 'radius' must be numeric, got \"1\""),
        ({**base, "obstacles": [{"type": "disc", "center": [0, True], "radius": 1}]}, InvalidShapeError,
         r"the field 'center' must be numeric, got true"),
        ({**base, "start": ["0", 1, 2]}, InvalidConfigurationError,
         r"scene: start: must be a list of 3 numbers \[x, y, theta\], got \[\"0\", 1, 2\]"),
        ({**base, "goal": [0, 1]}, InvalidConfigurationError, r"scene: goal: must be a list of 3 numbers"),
        ({**base, "bounds": [0, 0, 1]}, InvalidSceneError, r"scene: bounds: must be a list of 4 numbers"),
        ({**base, "bounds": [0, 0, -1, 1]}, InvalidSceneError, r"scene: bounds must have xmin < xmax"),
        ({**base, "name": 3}, InvalidSceneError, r"scene: name must be a string, got int"),
        ({**base, "obstacle": []}, InvalidSceneError, r"scene: unknown field 'obstacle'; known: "),
        ({**base, "queries": [{"name": "q", "start": [0, 0, 0]}]}, InvalidSceneError,
         r"scene: queries\[0\]: missing the field 'goal'"),
    ]
    for data, error, pattern in cases:
        with pytest.raises(error, match=pattern):
            load_scene(data)
    with pytest.raises(InvalidSceneError, match="load_scene needs a path, a JSON string or a dict, got int"):
        load_scene(3)


def test_polygon_rules_through_the_scene_loader():
    def load(vertices):
        return load_scene({"robot": {"b": 0.5, "r": 0.6},
                           "obstacles": [{"type": "disc", "center": [-9, 0], "radius": 1},
                                         {"type": "polygon", "vertices": vertices}]}, name="scene.json")

    with pytest.raises(InvalidShapeError, match=r"^scene\.json: obstacles\[1\]: polygon: is not convex: the boundary "
                                                r"turns the other way at vertex 2"):
        load([[0, 0], [2, 0], [1, 0.5], [2, 2], [0, 2]])
    star = [[math.cos(2 * math.pi * 2 * k / 5), math.sin(2 * math.pi * 2 * k / 5)] for k in range(5)]
    with pytest.raises(InvalidShapeError, match=r"obstacles\[1\]: polygon: is self-intersecting \(its edges turn "
                                                r"by 2 full turns\)"):
        load(star)
    with pytest.raises(InvalidShapeError, match=r"obstacles\[1\]: polygon: has collinear vertices at vertex 1; drop it"):
        load([[0, 0], [1, 0], [2, 0], [1, 1]])
    with pytest.raises(InvalidShapeError, match=r"obstacles\[1\]: polygon: is degenerate"):
        load([[0, 0], [1, 1], [2, 2]])


def test_bad_constructor_arguments():
    with pytest.raises(InvalidSceneError, match="robot must be a mwr.Robot, got tuple"):
        Scene((0.5, 0.6), [])
    with pytest.raises(InvalidSceneError, match="obstacles must be a sequence of convex shapes, got Disc"):
        Scene(ROBOT, Disc((0, 0), 1))
    with pytest.raises(InvalidSceneError, match=r"bounds must be finite"):
        Scene(ROBOT, [], bounds=(0, 0, float("inf"), 1))
    with pytest.raises(InvalidConfigurationError, match=r"start: must have shape \(3,\)"):
        Scene(ROBOT, [], start=(0, 0))
    with pytest.raises(InvalidSceneError, match="queries: the name 'a' is used twice"):
        Scene(ROBOT, [], queries=[{"name": "a", "start": [0, 0, 0], "goal": [1, 0, 0]}] * 2)


def test_errors_are_one_family():
    for call in (lambda: load_scene("{"), lambda: load_scene({"robot": {"b": 1, "r": 0.5}}),
                 lambda: load_scene({"robot": {"b": 0.5, "r": 0.6}, "obstacles": [{"type": "x"}]})):
        with pytest.raises(MwrError):
            call()
        with pytest.raises(ValueError):
            call()


# --- scene methods -------------------------------------------------------------------------------
def test_clearance_is_free_and_grown():
    scene = Scene(ROBOT, [Disc((0, 0), 1.0), Polygon([(3, -1), (5, -1), (5, 1), (3, 1)])])
    assert float(scene.clearance((2.0, 0.0))) == pytest.approx(0.4)
    assert float(scene.clearance((2.0, 0.0, 1.3))) == pytest.approx(0.4)        # a configuration
    pts = np.array([[[2.0, 0.0], [0.0, 0.0]], [[4.0, 3.0], [6.0, 0.0]]])
    c = scene.clearance(pts)
    assert c.shape == (2, 2)
    np.testing.assert_allclose(c, [[0.4, -1.6], [1.4, 0.4]], atol=1e-12)
    assert scene.is_free((2, 0)) is True and scene.is_free((1.5, 0, 0)) is False
    np.testing.assert_array_equal(scene.is_free(pts), [[True, False], [True, True]])
    g = scene.grown(1)
    assert g is scene.grown(1) and g.r == 0.6 and g.shape == scene.obstacles[1]
    assert g.length == pytest.approx(8 + 2 * math.pi * 0.6)
    with pytest.raises(InvalidParameterError, match=r"i: must be an obstacle index in \[0, 2\), got 2"):
        scene.grown(2)
    with pytest.raises(InvalidConfigurationError, match="points: must have shape"):
        scene.clearance([1, 2, 3, 4])


def test_with_start_goal_validates_and_keeps_the_rest():
    scene = mwr.scenes.load("two_discs")
    other = scene.with_start_goal((-4, 2, 1), (9, -2, 0))
    assert other.start == (-4.0, 2.0, 1.0) and other.goal == (9.0, -2.0, 0.0)
    assert other.obstacles == scene.obstacles and other.robot == scene.robot and other.bounds == scene.bounds
    assert scene.start == (-3.5, -0.3, 0.0)                                        # unchanged (immutable)
    with pytest.raises(InvalidSceneError, match="goal is in collision with obstacle 1"):
        scene.with_start_goal((-4, 2, 1), (4, 0.6, 0))
    with pytest.raises(AttributeError):
        scene.start = (0, 0, 0)


@pytest.mark.parametrize("name", mwr.scenes.names())
def test_moved_scene_keeps_validity_and_clearance(name):
    scene = mwr.scenes.load(name)
    angle, t = 0.7, np.array([1.5, -2.0])
    moved = scene.moved(angle, t)
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    rng = np.random.default_rng(3)
    x0, y0, x1, y1 = scene.bounds
    pts = rng.uniform([x0, y0], [x1, y1], (200, 2))
    c0, c1 = scene.clearance(pts), moved.clearance(pts @ rot.T + t)
    if np.all(np.isfinite(c0)):
        np.testing.assert_allclose(c1, c0, atol=1e-9)
    np.testing.assert_allclose(moved.start[:2], rot @ np.array(scene.start[:2]) + t, atol=1e-12)
    assert moved.goal[2] == pytest.approx(scene.goal[2] + angle)
    mx0, my0, mx1, my1 = moved.bounds
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]) @ rot.T + t
    assert mx0 <= corners[:, 0].min() + 1e-9 and mx1 >= corners[:, 0].max() - 1e-9
    assert load_scene(moved.to_json()) == moved


@pytest.mark.parametrize("name", mwr.scenes.names())
def test_scaled_scene_scales_clearance(name):
    scene = mwr.scenes.load(name)
    s = 2.5
    big = scene.scaled(s)
    assert big.robot == Robot(s * scene.robot.b, s * scene.robot.r)
    rng = np.random.default_rng(4)
    x0, y0, x1, y1 = scene.bounds
    pts = rng.uniform([x0, y0], [x1, y1], (200, 2))
    c0, c1 = scene.clearance(pts), big.clearance(s * pts)
    if np.all(np.isfinite(c0)):
        np.testing.assert_allclose(c1, s * c0, atol=1e-9 * s)
    assert big.start == (s * scene.start[0], s * scene.start[1], scene.start[2])
    assert big.bounds == pytest.approx(tuple(s * v for v in scene.bounds))
    back = big.scaled(1 / s)
    np.testing.assert_allclose(back.clearance(pts), c0, atol=1e-9)


def test_scaling_an_unknown_shape_type_is_reported():
    class Blob(Disc):
        kind = "blob"

        def to_dict(self):
            return {"type": "blob", "center": list(self.center), "radius": self.radius}

    scene = Scene(ROBOT, [Disc((0, 0), 1), Blob((5, 0), 1)])
    with pytest.raises(InvalidSceneError, match=r"obstacle 1 \(type 'blob'\) cannot be scaled"):
        scene.scaled(2)


# --- shape_distance -----------------------------------------------------------------------------
def _random_polygon(rng, center, size):
    from scipy.spatial import ConvexHull
    while True:
        pts = center + size * rng.uniform(-1, 1, (rng.integers(3, 9), 2))
        try:
            hull = ConvexHull(pts)
            return Polygon(pts[hull.vertices])
        except Exception:        # degenerate draws (collinear, too thin) are redrawn
            continue


def _random_shape(rng, kind, center):
    size = rng.uniform(0.3, 2.0)
    if kind == "disc":
        return Disc(tuple(center), size)
    if kind == "polygon":
        return _random_polygon(rng, center, size)
    return Ellipse(tuple(center), (size, size * rng.uniform(0.2, 1.0)), rng.uniform(-math.pi, math.pi))


_N_ELLIPSE = 2000


def _shapely(shape):
    """A shapely polygon and its Hausdorff distance to the shape (0 for polygons)."""
    if isinstance(shape, Polygon):
        return shapely.Polygon(shape.vertices), 0.0
    if isinstance(shape, Disc):
        shape = Ellipse(shape.center, (shape.radius, shape.radius), 0.0)
    t = np.linspace(0, 2 * math.pi, _N_ELLIPSE, endpoint=False)
    a, b = shape.axes
    c, s = math.cos(shape.angle), math.sin(shape.angle)
    x, y = a * np.cos(t), b * np.sin(t)
    pts = np.column_stack([c * x - s * y, s * x + c * y]) + shape.center
    # inscribed polygon with vertices on the curve c(t): a chord deviates from its arc by at
    # most max|c''|·Δt²/8, and |c''(t)| = |(a cos t, b sin t)| ≤ max(a, b)
    return shapely.Polygon(pts), max(a, b) * (2 * math.pi / _N_ELLIPSE) ** 2 / 8


def test_shape_distance_against_shapely_on_random_pairs():
    rng = np.random.default_rng(2024)
    kinds = ["disc", "polygon", "ellipse"]
    n_disjoint = n_overlap = 0
    for k in range(600):
        ka, kb = kinds[k % 3], kinds[(k // 3) % 3]
        a = _random_shape(rng, ka, rng.uniform(-1, 1, 2))
        b = _random_shape(rng, kb, rng.uniform(-1, 1, 2) + rng.uniform(0, 5) * np.array([1.0, 0.3]))
        res = shape_distance(a, b)
        (pa, ha), (pb, hb) = _shapely(a), _shapely(b)
        tol = ha + hb + 1e-9
        ref = shapely.distance(pa, pb)
        u = np.array(res.direction)
        # the witness identity and the maximiser property hold for every result
        assert (np.array(res.point_b) - np.array(res.point_a)) @ u == pytest.approx(res.distance, abs=1e-9)
        value = -float(a.support(res.theta)) - float(b.support(res.theta + math.pi))
        assert value == pytest.approx(res.distance, abs=1e-9)
        if res.distance > tol:
            n_disjoint += 1
            assert abs(res.distance - ref) <= tol, (k, a, b, res, ref)
            assert np.hypot(*(np.array(res.point_b) - np.array(res.point_a))) == pytest.approx(res.distance, abs=1e-9)
        elif res.distance < -tol:
            n_overlap += 1
            assert ref == 0.0
            # −distance is the penetration depth: moving b by it along u separates them ...
            t_sep = -res.distance + 2 * tol
            assert shapely.distance(pa, shapely.affinity.translate(pb, *(t_sep * u))) >= 2 * tol - 1e-9 - tol
            # ... and no shorter translation in any direction does
            for phi in rng.uniform(-math.pi, math.pi, 4):
                t_short = 0.5 * -res.distance
                if t_short > 2 * tol:
                    w = t_short * np.array([math.cos(phi), math.sin(phi)])
                    assert shapely.intersects(pa, shapely.affinity.translate(pb, *w))
        else:
            assert ref <= 2 * tol
    assert n_disjoint >= 200 and n_overlap >= 100


@pytest.mark.parametrize("kinds", [("disc", "disc"), ("disc", "polygon"), ("polygon", "disc"), ("polygon", "polygon")])
def test_fast_paths_agree_with_the_support_function_path(kinds):
    rng = np.random.default_rng(zlib.crc32(repr(kinds).encode()))
    for _ in range(150):
        a = _random_shape(rng, kinds[0], rng.uniform(-1, 1, 2))
        b = _random_shape(rng, kinds[1], rng.uniform(-1, 1, 2) + rng.uniform(0, 5) * np.array([0.6, 0.8]))
        fast, slow = shape_distance(a, b), shape_distance(a, b, method="support")
        assert fast.method != "support" and slow.method == "support"
        assert abs(fast.distance - slow.distance) <= 1e-10, (a, b, fast, slow)
        for res in (fast, slow):
            u = np.array(res.direction)
            assert (np.array(res.point_b) - np.array(res.point_a)) @ u == pytest.approx(res.distance, abs=1e-10)
        if fast.distance > 1e-9:
            assert math.cos(fast.theta - slow.theta) == pytest.approx(1.0, abs=1e-10)
            np.testing.assert_allclose(fast.point_a, slow.point_a, atol=1e-6)


def test_shape_distance_closed_form_cases():
    d = shape_distance(Disc((0, 0), 1), Disc((3, 4), 2))
    assert d.distance == pytest.approx(2.0) and d.theta == pytest.approx(math.atan2(4, 3))
    assert d.point_a == pytest.approx((0.6, 0.8)) and d.point_b == pytest.approx((1.8, 2.4))
    sq = Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    d = shape_distance(sq, Polygon([(3, 0.5), (4, 0), (4, 1)]))
    assert d.distance == pytest.approx(2.0) and d.point_a == pytest.approx((1.0, 0.5))
    d = shape_distance(sq, Polygon([(0.8, 0.2), (2, 0.2), (2, 0.9), (0.8, 0.9)]))
    assert d.distance == pytest.approx(-0.2) and d.theta == pytest.approx(0.0)          # penetration depth 0.2
    d = shape_distance(Disc((0.5, 0.4), 0.1), sq)                                    # disc inside the square
    assert d.distance == pytest.approx(-0.5) and not d.disjoint
    e = Ellipse((0, 0), (2, 1), 0.0)
    d = shape_distance(e, Disc((5, 0), 1))
    assert d.distance == pytest.approx(2.0, abs=1e-13) and d.point_a == pytest.approx((2.0, 0.0), abs=1e-12)
    with pytest.raises(InvalidShapeError, match="b: must be a ConvexShape, got tuple"):
        shape_distance(e, (0, 0))
    with pytest.raises(InvalidParameterError, match="method"):
        shape_distance(e, e, method="fast")


@pytest.mark.parametrize("module", ["mwr.scene", "mwr.scenes", "mwr.geometry.distance"])
def test_docstring_examples(module):
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0


def test_scaling_recurses_into_nested_shapes():
    from mwr.geometry import SHAPE_TYPES
    if not {"hull", "minkowski", "capsule"} <= set(SHAPE_TYPES):
        pytest.skip("hull, minkowski or capsule not registered")
    d = {"robot": {"b": 0.5, "r": 0.6},
         "obstacles": [{"type": "hull", "points": [[0, 0], [1, 0], [0.5, 1], [0.4, 0.3]]},
                       {"type": "minkowski", "shapes": [{"type": "polygon", "vertices": [[4, 0], [5, 0], [4, 1]]},
                                                        {"type": "disc", "center": [0, 0], "radius": 0.3}]},
                       {"type": "capsule", "a": [0, 4], "b": [2, 5], "radius": 0.4}]}
    scene = load_scene(d)
    big = scene.scaled(3.0)
    pts = np.random.default_rng(5).uniform(-2, 7, (100, 2))
    np.testing.assert_allclose(big.clearance(3.0 * pts), 3.0 * scene.clearance(pts), atol=1e-9)


def test_top_level_exports():
    assert mwr.Scene is Scene and mwr.load_scene is load_scene
    assert {"Scene", "load_scene", "scenes"} <= set(mwr.__all__)


def test_nearest_boundary_names_the_obstacle_a_point_touches():
    sc = Scene(Robot(b=0.3, r=0.5), [Disc((0.0, 0.0), 1.0), Ellipse((5.0, 0.0), (1.5, 0.7), 0.4)],
               start=(-3.0, 0.0, 0.0), goal=(8.0, 0.0, 0.0))
    for i in range(2):
        g = sc.grown(i)
        for s in np.linspace(0, g.length, 7)[:-1]:
            j, m = sc.nearest_boundary(tuple(g.point(s)) + (0.3,))
            assert j == i and m <= 1e-9
    j, m = sc.nearest_boundary((2.0, 0.0))         # 0.5 outside ∂P_0 (radius 1.5), farther from ∂P_1
    assert j == 0 and m == pytest.approx(0.5, abs=1e-12)
