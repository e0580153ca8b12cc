"""The ``mwr`` command (mwr.cli) and the drawings it makes (mwr.plot)."""

from __future__ import annotations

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
