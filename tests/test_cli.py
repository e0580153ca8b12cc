"""The ``mwr`` command (mwr.cli) and the drawings it makes (mwr.plot)."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path as FsPath

import numpy as np
import pytest

import mwr
from mwr import cli

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(autouse=True)
def _agg(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")


def _check_png(path: FsPath):
    import matplotlib.image as mpimg

    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert len(data) > 10_000
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100
    # distinct colours, each pixel packed into one integer (np.unique over rows is slow)
    levels = np.round(np.asarray(img, dtype=float) * 255).astype(np.int64).reshape(-1, img.shape[-1])
    packed = levels @ (256 ** np.arange(img.shape[-1], dtype=np.int64))
    assert len(np.unique(packed)) > 1, "the figure is blank"


def _subprocess_env():
    env = dict(os.environ)
    env["MPLBACKEND"] = "Agg"
    return env


# --- demo ----------------------------------------------------------------------------
def test_demo_prints_result_and_writes_png(tmp_path, capsys):
    out = tmp_path / "d.png"
    assert cli.main(["demo", "--out", str(out)]) == 0
    stdout, stderr = capsys.readouterr()
    expected = mwr.shortest_free_path(cli.DEFAULT_START, cli.DEFAULT_GOAL, cli.DEFAULT_B)
    assert expected.word in stdout
    assert re.search(r"^cost:\s+(\S+)$", stdout, re.M) is not None
    cost = float(re.search(r"^cost:\s+(\S+)$", stdout, re.M).group(1))
    assert cost == pytest.approx(expected.cost, rel=1e-9)
    assert cost == pytest.approx(mwr.free_distance(cli.DEFAULT_START, cli.DEFAULT_GOAL, cli.DEFAULT_B), rel=1e-9)
    error = float(re.search(r"^endpoint error: (\S+)$", stdout, re.M).group(1))
    assert error < 1e-9
    assert str(out) in stdout
    assert stderr == ""
    _check_png(out)


def test_default_demo_has_a_cusp():
    path = mwr.shortest_free_path(cli.DEFAULT_START, cli.DEFAULT_GOAL, cli.DEFAULT_B)
    gears = [s.sign for s in path.segments if s.kind != "P"]
    assert any(a != b for a, b in zip(gears, gears[1:]))


def test_demo_accepts_negative_triples_and_options(tmp_path, capsys):
    out = tmp_path / "n.png"
    argv = ["demo", "--start", "-1,0.5,0.3", "--goal=0.4,-0.2,-2", "--b", "0.3", "--r", "0.45", "--out", str(out)]
    assert cli.main(argv) == 0
    stdout = capsys.readouterr().out
    expected = mwr.shortest_free_path((-1, 0.5, 0.3), (0.4, -0.2, -2), 0.3)
    assert expected.word in stdout
    assert out.exists()


@pytest.mark.parametrize("args", [
    ["--start", "1,2"],
    ["--start", "1,nan,0"],
    ["--goal", "a,b,c"],
    ["--b", "-1"],
    ["--b", "nan"],
    ["--b", "0.7"],          # b must stay below r = 0.6
    ["--r", "abc"],
    ["--out", "figure.unknownformat"],
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args):
    argv = ["demo", *args]
    if "--out" not in args:
        argv += ["--out", str(tmp_path / "never.png")]
    assert cli.main(argv) == 2
    stdout, stderr = capsys.readouterr()
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("mwr: error:")
    assert "Traceback" not in stderr
    assert stdout == ""
    assert not (tmp_path / "never.png").exists()


def test_missing_command_and_help(capsys):
    assert cli.main([]) == 2
    assert capsys.readouterr().err.startswith("mwr: error:")
    assert cli.main(["demo", "--help"]) == 0
    assert "--start" in capsys.readouterr().out


def test_python_dash_m_mwr(tmp_path):
    out = tmp_path / "sub.png"
    res = subprocess.run([sys.executable, "-m", "mwr", "demo", "--out", str(out)],
                         capture_output=True, text=True, env=_subprocess_env(), timeout=120)
    assert res.returncode == 0, res.stderr
    assert "endpoint error:" in res.stdout
    _check_png(out)


def test_python_dash_m_mwr_bad_input(tmp_path):
    res = subprocess.run([sys.executable, "-m", "mwr", "demo", "--start", "1,2", "--out", str(tmp_path / "x.png")],
                         capture_output=True, text=True, env=_subprocess_env(), timeout=120)
    assert res.returncode == 2
    assert res.stderr.strip().startswith("mwr: error:")
    assert len(res.stderr.strip().splitlines()) == 1
    assert "Traceback" not in res.stderr


def test_console_script(tmp_path):
    script = FsPath(sys.executable).with_name("mwr")
    if not script.exists():
        pytest.skip("the mwr console script is not installed next to this interpreter")
    out = tmp_path / "script.png"
    res = subprocess.run([str(script), "demo", "--out", str(out)],
                         capture_output=True, text=True, env=_subprocess_env(), timeout=120)
    assert res.returncode == 0, res.stderr
    assert out.exists()


# --- the drawings behind it ------------------------------------------------------------
@pytest.mark.parametrize("word", ["", "P+3.0", "S+1.0 P+1.2 L-0.8 P-2.0 R+1.0 S-0.5", "S+0 L+1 P+0 R-0.5"])
@pytest.mark.parametrize("with_robot", [True, False])
def test_plot_path_any_word(tmp_path, word, with_robot):
    import matplotlib.pyplot as plt
    from mwr.plot import plot_path

    path = mwr.Path.from_word(word, (0.2, -0.1, 0.4), 0.5)
    out = tmp_path / "p.png"
    fig = plot_path(path, robot=mwr.Robot(0.5, 0.6) if with_robot else None, filename=out)
    try:
        assert len(fig.axes) == 2
        _check_png(out)
    finally:
        plt.close(fig)


def test_draw_robot_puts_wheels_on_the_axle():
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon
    from mwr.plot import draw_robot

    robot = mwr.Robot(0.5, 0.6)
    q = (1.0, 2.0, 0.7)
    fig, ax = plt.subplots()
    try:
        draw_robot(ax, q, robot)
        discs = [p for p in ax.patches if isinstance(p, Circle)]
        assert len(discs) == 1 and discs[0].radius == pytest.approx(0.6)
        wheels = [p for p in ax.patches if isinstance(p, Polygon)]
        assert len(wheels) == 2
        centres = sorted((tuple(np.mean(w.get_xy()[:4], axis=0)) for w in wheels), key=lambda c: c[1])
        left, right = robot.wheel_positions(q)
        expected = sorted([tuple(left), tuple(right)], key=lambda c: c[1])
        np.testing.assert_allclose(centres, expected, atol=1e-12)
        # each wheel is longer along the heading than across it
        w = wheels[0].get_xy()[:4]
        along = np.array([math.cos(q[2]), math.sin(q[2])])
        assert np.ptp(w @ along) > np.ptp(w @ np.array([-along[1], along[0]]))
    finally:
        plt.close(fig)


def test_draw_wheel_speeds_matches_path():
    import matplotlib.pyplot as plt
    from mwr.plot import draw_wheel_speeds

    path = mwr.Path.from_word("L+0.5 S-1 P+1 R+0.3", (0, 0, 0), 0.5)
    fig, ax = plt.subplots()
    try:
        draw_wheel_speeds(ax, path)
        steps = [p for p in ax.patches if type(p).__name__ == "StepPatch"]
        assert len(steps) == 2
        (u1, t1), (u2, t2) = (s.get_data()[:2] for s in steps)
        np.testing.assert_allclose(t1, path.switch_times())
        np.testing.assert_allclose(u1, [s.wheels[0] for s in path.segments])
        np.testing.assert_allclose(u2, [s.wheels[1] for s in path.segments])
    finally:
        plt.close(fig)


# --- plan, validate, scenes, figures ---------------------------------------------------
def _one_line_error(stderr: str, prefix: str = "mwr: error:") -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith(prefix), stderr
    assert "Traceback" not in stderr
    return lines[0]


def _summary_value(stdout: str, key: str) -> str:
    m = re.search(rf"^{key}:\s+(.+)$", stdout, re.M)
    assert m is not None, stdout
    return m.group(1).strip()


def test_plan_summary_matches_the_library(capsys):
    assert cli.main(["plan", "single_disc"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    expected = mwr.plan(mwr.scenes.load("single_disc"))
    assert float(_summary_value(out, "cost")) == pytest.approx(expected.cost, rel=1e-9)
    assert _summary_value(out, "word") == expected.word
    assert _summary_value(out, "status") == expected.status
    assert int(_summary_value(out, "jump points")) == len(expected.jump_points)
    assert "timings:" in out and "graph:" in out


def test_plan_accepts_a_scene_file_and_start_goal(tmp_path, capsys):
    scene = mwr.scenes.load("two_discs")
    f = tmp_path / "s.json"
    scene.to_json(f)
    start, goal = (scene.start[0], scene.start[1] + 0.3, 0.2), (scene.goal[0], scene.goal[1], -0.4)
    argv = ["plan", str(f), "--start", ",".join(map(str, start)), "--goal", ",".join(map(str, goal))]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    expected = mwr.plan(scene, start, goal)
    assert float(_summary_value(out, "cost")) == pytest.approx(expected.cost, rel=1e-9)


def _exact_constant_step(q, u1, u2, duration, b):
    """Closed-form solution of ẋ = v cosθ, ẏ = v sinθ, θ̇ = ω with constant wheels (v = (u1+u2)/2, ω = (u2−u1)/(2b))."""
    x, y, th = q
    v, w = 0.5 * (u1 + u2), (u2 - u1) / (2.0 * b)
    if abs(w) < 1e-14:
        return x + v * duration * math.cos(th), y + v * duration * math.sin(th), th
    th1 = th + w * duration
    return x + v / w * (math.sin(th1) - math.sin(th)), y - v / w * (math.cos(th1) - math.cos(th)), th1


def _rk4_sampled(q, t, u1, u2, b):
    """RK4 with steps of two sample spacings, the wheel speeds taken at the samples (t, t + h/2, t + h)."""
    def f(s, a, c):
        v = 0.5 * (a + c)
        return np.array([v * math.cos(s[2]), v * math.sin(s[2]), (c - a) / (2.0 * b)])

    q = np.array(q, dtype=float)
    assert len(t) % 2 == 1 and np.allclose(np.diff(t), t[1] - t[0], rtol=1e-9, atol=1e-12)
    for k in range(0, len(t) - 1, 2):
        h = t[k + 2] - t[k]
        k1 = f(q, u1[k], u2[k])
        k2 = f(q + 0.5 * h * k1, u1[k + 1], u2[k + 1])
        k3 = f(q + 0.5 * h * k2, u1[k + 1], u2[k + 1])
        k4 = f(q + h * k3, u1[k + 2], u2[k + 2])
        q = q + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return tuple(q)


def _reintegrate(doc):
    """States at the end of every wheel-speed piece, integrated from the exported commands only."""
    b = doc["robot"]["b"]
    q = tuple(doc["start"])
    states = [(0.0, q)]
    for piece in doc["wheel_speeds"]:
        if piece["law"] == "constant":
            q = _exact_constant_step(q, piece["u1"], piece["u2"], piece["duration"], b)
        else:
            assert piece["law"] == "sampled"
            q = _rk4_sampled(q, piece["t"], piece["u1"], piece["u2"], b)
        states.append((piece["t1"], q))
    return states


@pytest.mark.parametrize("scene_name", ["fig3_bitangents", "mixed_shapes"])
def test_json_wheel_speeds_reintegrate_to_the_goal(tmp_path, capsys, scene_name):
    out = tmp_path / "plan.json"
    assert cli.main(["plan", scene_name, "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    scene = mwr.scenes.load(scene_name)
    b = scene.robot.b
    assert doc["robot"]["b"] == b
    # the pieces tile [0, duration] in order
    t0 = [p["t0"] for p in doc["wheel_speeds"]]
    t1 = [p["t1"] for p in doc["wheel_speeds"]]
    assert t0[0] == 0.0 and t1[-1] == pytest.approx(doc["duration"], abs=1e-12)
    np.testing.assert_allclose(t0[1:], t1[:-1], atol=1e-12)
    for p in doc["wheel_speeds"]:
        speeds = np.abs(np.r_[p["u1"], p["u2"]]).reshape(2, -1)
        assert np.all(speeds <= 1 + 1e-12) and np.all(speeds.max(axis=0) >= 1 - 1e-9)   # full wheel speed
    states = _reintegrate(doc)
    end = states[-1][1]
    goal = doc["goal"]
    assert goal == pytest.approx(list(scene.goal))
    err = max(abs(end[0] - goal[0]), abs(end[1] - goal[1]), abs(math.remainder(end[2] - goal[2], 2 * math.pi)))
    assert err < 1e-6
    # and it passes through the exported trajectory samples at the piece ends
    tr = doc["trajectory"]
    traj = np.column_stack([tr["x"], tr["y"], tr["theta"]])
    for t, q in states:
        k = int(np.argmin(np.abs(np.asarray(tr["t"]) - t)))
        if abs(tr["t"][k] - t) < 1e-12:
            np.testing.assert_allclose(q, traj[k], atol=1e-6)
    # cost of the commands: ∫ (|u1|+|u2|)/2 dt, piece by piece (Simpson on sampled pieces)
    cost = 0.0
    for p in doc["wheel_speeds"]:
        if p["law"] == "constant":
            cost += 0.5 * (abs(p["u1"]) + abs(p["u2"])) * p["duration"]
        else:
            from scipy.integrate import simpson
            cost += simpson(0.5 * (np.abs(p["u1"]) + np.abs(p["u2"])), x=p["t"])
    assert cost == pytest.approx(doc["cost"], rel=1e-6)
    assert capsys.readouterr().err == ""


def test_json_to_stdout_and_segments(capsys):
    assert cli.main(["plan", "single_disc", "--json", "-"]) == 0
    out, err = capsys.readouterr()
    doc = json.loads(out)                   # nothing but the document on stdout
    expected = mwr.plan(mwr.scenes.load("single_disc"))
    assert doc["cost"] == pytest.approx(expected.cost, rel=1e-12)
    assert [s["kind"] for s in doc["segments"]] == [s.kind for s in expected.path.segments]
    assert sum(s["cost"] for s in doc["segments"]) == pytest.approx(expected.cost, rel=1e-12)
    for a, z in zip(doc["segments"], doc["segments"][1:]):
        np.testing.assert_allclose(a["end"], z["start"], atol=1e-9)
    assert len(doc["jump_points"]) == len(expected.jump_points)


def test_plan_plot_and_animation(tmp_path, capsys):
    png, gif = tmp_path / "p.png", tmp_path / "a.gif"
    assert cli.main(["plan", "single_disc", "--plot", str(png), "--animate", str(gif), "--frames", "6"]) == 0
    _check_png(png)
    from PIL import Image

    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 6
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("option", ["--plot", "--animate", "--json"])
def test_unwritable_output_is_one_line_and_exit_1(tmp_path, capsys, option):
    target = tmp_path / "missing_dir" / ("x.gif" if option == "--animate" else "x.png" if option == "--plot" else "x.json")
    assert cli.main(["plan", "single_disc", option, str(target)]) == cli.EXIT_OUTPUT
    out, err = capsys.readouterr()
    assert str(target) in _one_line_error(err)
    assert out == "" and not target.parent.exists()


def test_start_in_collision_is_one_line_and_exit_3(tmp_path, capsys):
    scene = mwr.scenes.load("single_disc")
    centre = scene.obstacles[0].bounding_box()
    x, y = 0.5 * (centre[0] + centre[2]), 0.5 * (centre[1] + centre[3])
    assert cli.main(["plan", "single_disc", "--start", f"{x},{y},0", "--json", str(tmp_path / "x.json")]) == \
        cli.EXIT_INFEASIBLE
    out, err = capsys.readouterr()
    line = _one_line_error(err, "mwr: infeasible:")
    assert "start" in line and "collision" in line
    assert out == ""
    assert not (tmp_path / "x.json").exists()
    assert mwr.plan(scene, (x, y, 0.0)).status == "infeasible"      # the planner agrees


@pytest.mark.parametrize("content, words", [
    ('{"robot": {"b": 0.5, "r": 0.6}, "obstacles": [{"type": "blob"}]}', "unknown type"),
    ('{"robot": {"b": 0.5, "r": 0.6}, "obstacles": [', "json"),
    ('{"robot": {"b": 0.7, "r": 0.6}}', "r"),
])
@pytest.mark.parametrize("command", ["plan", "validate"])
def test_bad_scene_file_is_one_line_and_exit_2(tmp_path, capsys, content, words, command):
    f = tmp_path / "bad.json"
    f.write_text(content)
    assert cli.main([command, str(f)]) == cli.EXIT_INPUT
    out, err = capsys.readouterr()
    line = _one_line_error(err)
    assert str(f) in line and words.lower() in line.lower()
    assert out == ""


@pytest.mark.parametrize("argv", [["plan", "no_such_scene"], ["plan", "missing.json"], ["validate", "nope/x.json"],
                                  ["plan", "single_disc", "--animate", "a.png"],
                                  ["plan", "single_disc", "--plot", "a.unknownformat"],
                                  ["plan", "single_disc", "--frames", "1"], ["plan", "single_disc", "--goal", "1,2"]])
def test_plan_bad_arguments(capsys, argv):
    assert cli.main(argv) == cli.EXIT_INPUT
    _one_line_error(capsys.readouterr().err)


def test_validate_shipped_and_invalid_scenes(capsys):
    for name in mwr.scenes.names():
        assert cli.main(["validate", name]) == 0
        out = capsys.readouterr().out
        n = len(mwr.scenes.load(name).obstacles)
        assert out.startswith("ok:") and f"{n} obstacle{'' if n == 1 else 's'}," in out     # "1 obstacle"
    for name in mwr.scenes.invalid_names():      # one line per rule broken (issue 13): every overlapping pair
        assert cli.main(["validate", name]) == cli.EXIT_INPUT
        err = capsys.readouterr().err
        assert "Traceback" not in err
        with pytest.raises(mwr.MwrError) as exc:
            mwr.scenes.load(name)
        assert err.strip().splitlines() == ["mwr: error: " + " ".join(p.split()) for p in exc.value.problems]
        assert err.strip().splitlines()[0].startswith("mwr: error: " + " ".join(str(exc.value).split()).split(" (")[0])


def test_scenes_lists_every_shipped_scene(capsys):
    assert cli.main(["scenes"]) == 0
    out = capsys.readouterr().out
    listed = [line.split()[0] for line in out.strip().splitlines()]
    assert listed == mwr.scenes.names() + mwr.scenes.invalid_names()
    for name in mwr.scenes.names():
        n = len(mwr.scenes.load(name).obstacles)
        assert re.search(rf"^{name}\s+{n} obstacle{'' if n == 1 else 's'}\s", out, re.M)


def _ocp_crosscheck_available() -> bool:
    try:
        import ocp
    except ImportError:
        return False
    return callable(getattr(ocp, "crosscheck", None))


def test_check_ocp(capsys):
    code = cli.main(["plan", "single_disc", "--check-ocp"])
    out, err = capsys.readouterr()
    if not _ocp_crosscheck_available():
        assert code == cli.EXIT_OCP
        assert "ocp" in _one_line_error(err)
        assert out == ""
        return
    # single_disc's optimum is the tangent construction of MATH.md §7 (OCP-confirmed there):
    # the cross-check must not find anything cheaper
    assert code == cli.EXIT_OK, err
    assert "ocp:" in out and float(_summary_value(out, "cost")) > 0


def test_figures_command_writes_the_named_figures(tmp_path, capsys):
    assert cli.main(["figures", "--fast", "--out", str(tmp_path), "--only", "fig1_robot", "fig4_equal_angle"]) == 0
    for name in ("fig1_robot", "fig4_equal_angle"):
        _check_png(tmp_path / f"{name}.png")
        assert (tmp_path / f"{name}.pdf").read_bytes()[:4] == b"%PDF"


def test_python_dash_m_mwr_plan(tmp_path):
    res = subprocess.run([sys.executable, "-m", "mwr", "plan", "two_discs", "--json", str(tmp_path / "p.json")],
                         capture_output=True, text=True, env=_subprocess_env(), timeout=300)
    assert res.returncode == 0, res.stderr
    doc = json.loads((tmp_path / "p.json").read_text())
    assert float(_summary_value(res.stdout, "cost")) == pytest.approx(doc["cost"], rel=1e-9)


def test_plan_prints_and_writes_the_certificate(tmp_path, capsys):
    """The certificate of the completion stage (mwr.certificate) reaches the summary and the JSON."""
    out = tmp_path / "p.json"
    assert cli.main(["plan", "single_disc", "--json", str(out), "--chain-search", "1,8"]) == 0
    text, _ = capsys.readouterr()
    assert "certificate:" in text and "exhaustive below" in text and "1 samples per b, 8 headings" in text
    cert = json.loads(out.read_text())["certificate"]
    expected = mwr.plan(mwr.scenes.load("single_disc"), resolution=mwr.Resolution(1, 8)).certificate
    assert cert["resolution"] == {"samples_per_b": 1, "headings": 8}
    assert cert["exhaustive"] is True and cert["configurations"] == expected.configurations
    assert cert["final_cost"] == pytest.approx(expected.final_cost, rel=1e-12)
    assert [e["kind"] for e in cert["chain"]] == [ev.kind for ev in expected.chain.events]


def test_chain_search_off_and_bad_values(capsys):
    assert cli.main(["plan", "single_disc", "--chain-search", "off"]) == 0
    text, _ = capsys.readouterr()
    assert "chain search off" in text
    assert cli.main(["plan", "single_disc", "--chain-search", "2"]) == 2
    _, err = capsys.readouterr()
    assert "--chain-search" in err and "SAMPLES,HEADINGS" in err and "Traceback" not in err


def test_plan_summary_counts_graph_edges_like_the_plot_legend(capsys):
    """Issue 16: the summary's ``graph:`` line gives the graph's edges per family (the --plot legend's counts), the
    ``edges:`` line the free candidates per family, which can be more (one graph edge per vertex pair)."""
    from mwr import plot

    assert cli.main(["plan", "mixed_shapes"]) == 0
    out = capsys.readouterr().out
    graph_line = next(line for line in out.splitlines() if line.startswith("graph:"))
    printed = dict((k, int(v)) for k, v in re.findall(r"(E\d+) (\d+)(?:,|$)", graph_line.split("cheapest):")[1]))
    plan = mwr.plan(mwr.scenes.load("mixed_shapes"))
    legend = {h.get_label().split()[0]: int(h.get_label().rsplit("(", 1)[1].rstrip(")"))
              for h in plot.graph_legend_handles(plan.graph)}
    assert printed == legend and sum(printed.values()) == plan.graph.number_of_edges()
    edges_line = next(line for line in out.splitlines() if line.startswith("edges:"))
    for fam, n in printed.items():
        free = int(re.search(rf"\b{fam} (\d+)/\d+", edges_line).group(1))
        assert n <= free
