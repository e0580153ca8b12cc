"""Fuzzing (issue 13): mutated shipped scenes and bad API arguments fail cleanly or plan correctly.

A seeded mutator (``random.Random``, so every failure is reproducible from its seed and
index) changes the shipped scenes' JSON — a field deleted, replaced by a value of another
JSON type, a number pushed to an extreme (huge, tiny, negative, NaN, an integer with no
float value), an unknown field added, a list emptied or repeated, the text truncated,
a byte flipped, invalid UTF-8, deep nesting — and every input must give exactly one of:

* a scene that loads (then, for a fraction of the inputs whose query was mutated, a plan
  with status "optimal" that ends at the goal, or status "infeasible" with a reason);
* an :mod:`mwr.errors` exception whose message and ``problems`` are single lines; through
  the CLI, exit 2 and only ``mwr: error: ...`` lines on stderr;

never another exception, a Python warning (warnings are turned into errors here) or a
hang (a timer bounds every input). The default run covers well over 1000 inputs in a few
seconds; ``-m slow`` runs 20 000 and plans more queries.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import random
import signal
import warnings

import numpy as np
import pytest

import mwr
from mwr import cli
from mwr.errors import IncompatiblePathsError, InvalidInputError, InvalidSceneError, MwrError
from mwr.scene import load_scene

SCENES = {name: mwr.scenes.path(name).read_text() for name in mwr.scenes.names() + mwr.scenes.invalid_names()}
# mixed_shapes validates in ~0.2 s (superellipse distances): rarer in the default run
CHEAP = [n for n in SCENES if n != "mixed_shapes"]
# scenes whose plans take about a second: the planned fraction of the default run uses them
QUICK_PLANS = ["single_disc", "two_discs", "free_space", "fig3_bitangents", "narrow_passage"]

_HUGE_INT = "1" * 400


class _Timeout(Exception):
    pass


@contextlib.contextmanager
def _deadline(seconds: float):
    """Raise _Timeout if the block runs longer than ``seconds`` (a hang is a failure)."""
    def handler(signum, frame):
        raise _Timeout(f"no answer within {seconds} s")

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


# --- the mutator ---------------------------------------------------------------------------------
def _paths(obj, prefix=()):
    """Every (path, value) inside a JSON value; a path is a tuple of keys and indices."""
    yield prefix, obj
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _paths(v, prefix + (i,))


def _get(obj, path):
    for k in path:
        obj = obj[k]
    return obj


def _weird(rng: random.Random):
    return rng.choice([None, True, False, "x", "", "\ud800", [], {}, [[]], {"type": "disc"}, 0, -1, 1, 0.5,
                       1e-300, 1e300, -1e300, float("nan"), float("inf"), -float("inf"), 10 ** 400, [0, 0],
                       [0, 0, 0], [0, 0, 0, 0], [1e9, 1e9, 1e15], ["disc"], {"a": 1}, "disc", 2 ** 63, 1e-12])


def _number(rng: random.Random, v: float):
    return rng.choice([-v, 0.0, v * 1e6, v * 1e-6, v + 1e9, v * (1 + 1e-12), v * (1 - 1e-9), 1e15, -1e15,
                       float("nan"), 10 ** 400, v + rng.uniform(-1, 1), v * 1e12, 1e-12])


def _mutate_tree(rng: random.Random, d):
    """One structural mutation of the parsed JSON (in place where possible); returns the new root."""
    nodes = list(_paths(d))
    path, value = rng.choice(nodes)
    op = rng.random()
    if not path:
        extra = {**d, rng.choice(["obstacle", "Robot", "x"]): 1} if isinstance(d, dict) else d
        return rng.choice([_weird(rng), [d], {"scene": d}, extra])
    parent = _get(d, path[:-1])
    key = path[-1]
    if op < 0.15:                                   # delete
        del parent[key]
    elif op < 0.40:                                 # another value, often of another JSON type
        parent[key] = _weird(rng)
    elif op < 0.70 and isinstance(value, (int, float)) and not isinstance(value, bool) and abs(value) < 1e300:
        parent[key] = _number(rng, float(value))
    elif op < 0.80 and isinstance(value, dict):     # an unknown field (a typo)
        value[rng.choice(["angel", "radious", "centre", "typ", "extra", "\ud800"])] = rng.choice([1.2, "a", None])
    elif op < 0.90 and isinstance(value, list):
        if value and rng.random() < 0.5:
            value.append(json.loads(json.dumps(rng.choice(value), allow_nan=True)))     # a repeated element
        else:
            value.clear()
    else:
        parent[key] = rng.choice([_weird(rng), [value], {"type": "disc", "center": [0, 0], "radius": value}])
    return d


def _serialise(d) -> str:
    return json.dumps(d, allow_nan=True)


def _mutate_text(rng: random.Random, text: str) -> bytes:
    """A text-level mutation: truncation, a flipped byte, bytes that are not UTF-8, deep nesting, a huge integer."""
    data = text.encode("utf-8", "surrogatepass")
    op = rng.randrange(6)
    if op == 0:
        return data[:rng.randrange(len(data) + 1)]
    if op == 1:
        i = rng.randrange(len(data))
        return data[:i] + bytes([rng.randrange(256)]) + data[i + 1:]
    if op == 2:
        i = rng.randrange(len(data))
        return data[:i] + rng.choice([b"\xff", b"\xe9", b"\xc3", b"\x00"]) + data[i:]
    if op == 3:
        depth = rng.choice([40, 1000, 5000])
        return data.replace(b'"robot"', b'"x": ' + b"[" * depth + b"]" * depth + b', "robot"', 1)
    if op == 4:
        return data.replace(b"0.5", _HUGE_INT.encode(), 1)
    return data.replace(b"]", b"]]", 1)


def _inputs(seed: int, n: int):
    """n mutated scene texts (bytes) with the base scene's name and what was mutated."""
    rng = random.Random(seed)
    for k in range(n):
        base = rng.choice(CHEAP) if rng.random() < 0.97 else "mixed_shapes"
        d = json.loads(SCENES[base])
        if rng.random() < 0.2:
            yield k, base, "text", _mutate_text(rng, _serialise(d) if rng.random() < 0.5 else SCENES[base])
            continue
        for _ in range(rng.choice([1, 1, 1, 2, 3])):
            d = _mutate_tree(rng, d)
        yield k, base, "tree", _serialise(d).encode("utf-8", "surrogatepass")


# --- the outcome checks --------------------------------------------------------------------------
def _clean_error(exc: MwrError, where: str) -> None:
    text = str(exc)
    assert text and "\n" not in text, (where, text)
    assert exc.problems and all(p and "\n" not in p for p in exc.problems), (where, exc.problems)
    assert not text.startswith("internal"), (where, text)


def _load(data: bytes, where: str):
    """The scene, or None after checking that the error is a clean mwr error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            with _deadline(20.0):
                return load_scene(data, name="fuzz.json")
        except MwrError as exc:
            _clean_error(exc, where)
            return None


def _check_plan(scene, start, goal, where: str) -> str:
    """Plan (warnings are errors, bounded time) and check the outcome; returns the status."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            with _deadline(120.0):
                result = mwr.plan(scene, start, goal, cache=False)
        except (IncompatiblePathsError, _Timeout):
            raise
        except MwrError as exc:                       # only input errors are acceptable, never "internal: ..."
            assert isinstance(exc, (InvalidInputError, InvalidSceneError)), (where, exc)
            _clean_error(exc, where)
            return "error"
    if result.status == "infeasible":
        assert result.path is None and result.reason, where
        return "infeasible"
    assert result.status == "optimal", (where, result.status)
    q1 = mwr._validate.wrapped_configuration(goal, "goal")
    e = result.path.end
    scale = 1.0 + max(abs(q1[0]), abs(q1[1]))
    assert max(abs(e[0] - q1[0]), abs(e[1] - q1[1])) <= 1e-9 * scale, (where, e, q1)
    assert abs(math.remainder(e[2] - q1[2], 2 * math.pi)) <= 1e-9, (where, e, q1)
    assert result.cost == pytest.approx(sum(s.cost(scene.robot.b) for s in result.path.segments), rel=1e-12)
    prim = [(q, g) for q, g in zip(result.path.junctions, result.path.segments) if isinstance(g, mwr.Segment)]
    for q, g in prim:                              # the exact check on every primitive segment
        assert mwr.collision.segment_clearance(tuple(q), g, scene.robot.b, scene.obstacles, scene.robot.r).free, where
    if result.path.duration > 0:                   # and the whole path, boundary pieces included, on samples
        states = result.path.state_at(np.linspace(0.0, result.path.duration, 2001))
        assert np.all(scene.clearance(states) >= -1e-7 * (1.0 + np.abs(states[:, :2]).max())), where
    return "optimal"


def _query_mutations(rng: random.Random, scene):
    """A start and goal near the scene's, with one extreme change (heading, distance, a touch of an obstacle)."""
    start, goal = list(scene.start), list(scene.goal)
    q = rng.choice([start, goal])
    op = rng.randrange(5)
    if op == 0:
        q[2] = rng.choice([1e9, -1e9, 1e15, 7.0, -1e8])
    elif op == 1:
        q[0], q[1] = q[0] + rng.choice([1e4, -1e5, 1e3]), q[1] + rng.uniform(-5, 5)
    elif op == 2 and scene.obstacles:             # onto, just inside or just outside a grown obstacle
        g = scene.grown(rng.randrange(len(scene.obstacles)))
        s = rng.uniform(0, g.length)
        nu = float(g.normal_at(s))
        p = np.asarray(g.point(s), dtype=float) + rng.choice([0.0, 1e-9, -1e-9, 1e-3]) * np.array([math.cos(nu),
                                                                                                 math.sin(nu)])
        q[0], q[1] = float(p[0]), float(p[1])
    elif op == 3:
        q[:] = (start if q is goal else goal)[:]    # start equals goal
    else:
        q[2] = q[2] + rng.uniform(-math.pi, math.pi)
    return tuple(start), tuple(goal)


def _run_fuzz(seed: int, n: int):
    counts = {"scene": 0, "error": 0}
    failures = []
    for k, base, how, data in _inputs(seed, n):
        where = f"seed {seed} input {k} ({base}, {how})"
        try:
            scene = _load(data, where)
            counts["scene" if scene is not None else "error"] += 1
        except AssertionError:
            raise
        except BaseException as exc:          # anything else is the failure this test looks for
            if isinstance(exc, KeyboardInterrupt):
                raise
            failures.append(f"{where}: {type(exc).__name__}: {exc}"[:300])
    assert not failures, "\n".join(failures[:20])
    return counts


def _run_cli(seed: int, n: int, tmp_path):
    codes = {0: 0, 2: 0}
    for k, base, how, data in _inputs(seed, n):
        f = tmp_path / f"fuzz{k}.json"
        f.write_bytes(data)
        out, err = io.StringIO(), io.StringIO()
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), _deadline(20.0):
                code = cli.main(["validate", str(f)])
        where = f"seed {seed} input {k} ({base}, {how})"
        assert code in (0, 2), (where, code, err.getvalue())
        lines = err.getvalue().strip().splitlines()
        if code == 0:
            assert out.getvalue().startswith("ok: ") and not lines, where
        else:
            assert lines and all(line.startswith("mwr: error: ") for line in lines), (where, err.getvalue())
        codes[code] += 1
    return codes


def _run_plans(seed: int, n: int, names):
    rng = random.Random(seed)
    statuses = {"optimal": 0, "infeasible": 0, "error": 0}
    for k in range(n):
        name = rng.choice(names)
        scene = mwr.scenes.load(name)
        start, goal = _query_mutations(rng, scene)
        statuses[_check_plan(scene, start, goal, f"seed {seed} plan {k} ({name}, {start} -> {goal})")] += 1
    return statuses


# --- bad API arguments ----------------------------------------------------------------------------
def _api_calls(rng: random.Random):
    from mwr.geometry import Disc, Ellipse, Polygon

    scene = mwr.scenes.load("single_disc")
    w = lambda: _weird(rng)                               # noqa: E731
    calls = [
        lambda: mwr.Robot(w(), w()),
        lambda: mwr.Robot(0.5, w()),
        lambda: Disc(w(), w()),
        lambda: Disc((0, 0), w()),
        lambda: Polygon(w()),
        lambda: Polygon([[0, 0], [1, 0], w()]),
        lambda: Ellipse((0, 0), w(), w()),
        lambda: mwr.free_distance(w(), w(), w()),
        lambda: mwr.free_distance((0, 0, 0), w(), 0.5),
        lambda: mwr.shortest_free_path((0, 0, 0), w(), w()),
        lambda: mwr.shortest_free_path(w(), (1, 0, 0), 0.5),
        lambda: scene.scaled(w()),
        lambda: scene.moved(w(), w()),
        lambda: scene.with_start_goal(w(), scene.goal),
        lambda: scene.clearance(w()),
        lambda: scene.is_free(w()),
        lambda: scene.grown(w()),
        lambda: scene.query(w()),
        lambda: load_scene(w()),
        lambda: mwr.Scene(mwr.Robot(0.5, 0.6), w()),
        lambda: mwr.Scene(w()),
        lambda: mwr.Path.from_word(w(), (0, 0, 0), 0.5),
        lambda: mwr.Path.from_word("S+1", w(), 0.5),
        lambda: mwr.plan(w()),
        lambda: mwr.plan(scene, w(), scene.goal),
        lambda: mwr.plan(scene, scene.start, w()),
    ]
    return calls


def _run_api(seed: int, n: int):
    rng = random.Random(seed)
    calls = _api_calls(rng)
    out = {"ok": 0, "error": 0}
    failures = []
    for k in range(n):
        i = rng.randrange(len(calls))
        where = f"seed {seed} api call {k} (#{i})"
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                with _deadline(60.0):
                    calls[i]()
                out["ok"] += 1
            except MwrError as exc:
                _clean_error(exc, where)
                out["error"] += 1
            except Exception as exc:
                failures.append(f"{where}: {type(exc).__name__}: {exc}"[:300])
    assert not failures, "\n".join(failures[:20])
    return out


# --- the tests ------------------------------------------------------------------------------------
def test_fuzz_scene_files():
    counts = _run_fuzz(seed=13, n=1200)
    assert counts["scene"] + counts["error"] == 1200
    assert counts["scene"] > 50 and counts["error"] > 500          # both outcomes are exercised


def test_fuzz_cli_validate(tmp_path):
    codes = _run_cli(seed=14, n=60, tmp_path=tmp_path)
    assert codes[0] > 0 and codes[2] > 0


def test_fuzz_api_arguments():
    out = _run_api(seed=15, n=400)
    assert out["error"] > 100


def test_fuzz_plans():
    statuses = _run_plans(seed=16, n=15, names=QUICK_PLANS)
    assert sum(statuses.values()) == 15 and statuses["optimal"] > 0


@pytest.mark.slow
def test_fuzz_scene_files_many():
    counts = _run_fuzz(seed=1013, n=20_000)
    assert counts["scene"] + counts["error"] == 20_000


@pytest.mark.slow
def test_fuzz_cli_and_api_many(tmp_path):
    _run_cli(seed=1014, n=1000, tmp_path=tmp_path)
    _run_api(seed=1015, n=5000)


@pytest.mark.slow
def test_fuzz_plans_many():
    _run_plans(seed=1016, n=60, names=mwr.scenes.names())
