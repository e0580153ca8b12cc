"""paper_figures: make_all writes every figure, and the figures' constructions hold what they show."""

from __future__ import annotations

import importlib
import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import mwr

ROOT = pathlib.Path(__file__).resolve().parents[1]
FIG_DIR = ROOT / "paper_figures"


@pytest.fixture(scope="module")
def figmod():
    """Import a figure script by name (paper_figures/ on sys.path, as make_all does)."""
    os.environ["MPLBACKEND"] = "Agg"
    sys.path.insert(0, str(FIG_DIR))
    try:
        yield importlib.import_module
    finally:
        sys.path.remove(str(FIG_DIR))


def _check_image(path: pathlib.Path):
    import matplotlib.image as mpimg

    img = mpimg.imread(path)
    assert img.ndim == 3 and min(img.shape[:2]) > 200
    assert float(np.asarray(img[..., :3], dtype=float).var()) > 1e-4, f"{path.name} is blank"


def _check_all_written(out_dir, names, stdout):
    assert len(names) >= 6
    for name in names:
        _check_image(out_dir / f"{name}.png")
        pdf = (out_dir / f"{name}.pdf").read_bytes()
        assert pdf[:5] == b"%PDF-" and len(pdf) > 2000
    assert f"{2 * len(names)} files" in stdout


def test_make_all_fast_writes_every_figure(figmod, tmp_path, capsys):
    """make_all's command line (``main``) in this process: its plans are the suite's cached ones, and no second
    interpreter imports mwr and matplotlib (the script as a subprocess: the slow test below)."""
    make_all = figmod("make_all")
    assert make_all.main(["--fast", "--out", str(tmp_path)]) == 0
    _check_all_written(tmp_path, make_all.FIGURES, capsys.readouterr().out)


@pytest.mark.slow
def test_make_all_script_fast_writes_every_figure(tmp_path):
    """``python paper_figures/make_all.py --fast`` as its own process, from another working directory."""
    env = dict(os.environ, MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, str(FIG_DIR / "make_all.py"), "--fast", "--out", str(tmp_path)],
                         capture_output=True, text=True, env=env, timeout=600, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    sys.path.insert(0, str(FIG_DIR))
    try:
        names = importlib.import_module("make_all").FIGURES
    finally:
        sys.path.remove(str(FIG_DIR))
    _check_all_written(tmp_path, names, res.stdout)


def test_make_all_rejects_unknown_names(figmod, tmp_path):
    with pytest.raises(ValueError, match="unknown figure"):
        figmod("make_all").make_all(tmp_path, only=["fig99"])


def test_fig4_is_the_k_gt_1_extremal_of_math_4(figmod):
    f4 = figmod("fig4_equal_angle")
    path = f4.equal_angle_path()
    ext = mwr.extremal(path, prefer="tight")
    alpha, b = f4.ALPHA, path.b
    assert ext.regime == "k>1" and ext.alpha == pytest.approx(alpha, abs=1e-9)
    assert ext.residual < 1e-9 and ext.max_abs_phi == pytest.approx(1.0, abs=1e-9)
    assert [s.kind for s in path.segments] == list("RLRL")
    assert all(abs(s.amount) == pytest.approx(0.5 * math.pi - alpha) for s in path.segments)
    assert path.cost == pytest.approx(4 * b * (0.5 * math.pi - alpha))            # two arches of 2b(π/2 − α)
    p0, d, half = f4.strip(ext)
    assert 2 * half == pytest.approx(2 * b * math.cos(alpha)) and 2 * half < 2 * b   # strip narrower than 2b
    q = path.junctions
    n = np.array([-d[1], d[0]])
    delta = (q[:, :2] - p0) @ n                                                   # signed distance to ℓ
    # crossings of ℓ at angle α without a cusp, cusps at the strip edges with heading ⟂ ℓ
    np.testing.assert_allclose(delta[[0, 2, 4]], 0.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(delta[[1, 3]]), half, atol=1e-12)
    psi = math.atan2(d[1], d[0])
    np.testing.assert_allclose(np.abs(np.sin(q[[1, 3], 2] - psi)), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(np.sin(q[[0, 2, 4], 2] - psi)), math.sin(alpha), atol=1e-12)
    advance = (q[-1, :2] - q[0, :2]) @ d
    assert advance == pytest.approx(2 * 2 * b * (1 - math.sin(alpha)))
    # the obstacles of the figure touch the path tangentially at its ends and nowhere else
    obs = f4.obstacles(path)
    clear = mwr.path_clearance(path, obs, f4.R)
    assert clear.free
    for shape, qq in zip(obs, (q[0], q[-1])):
        assert float(shape.signed_distance(qq[:2])) == pytest.approx(f4.R, abs=1e-12)


def test_fig3_edges_are_the_planners_bitangents(figmod):
    f3 = figmod("fig3_bitangents")
    scene = mwr.scenes.load(f3.SCENE)
    groups = f3.bitangent_edges(scene)
    e1 = [c for c in mwr.build_graph(scene).candidates if c.family == "E1"]
    assert sum(len(g) for g in groups) == len(e1) > 0
    for g in groups:
        assert len(g) == 2                       # (p_j, θ)–(p_k, θ) and (p_j, θ−π)–(p_k, θ−π)
        a, z = (c.path.junctions for c in g)
        assert abs(math.remainder(a[0, 2] - z[0, 2], 2 * math.pi)) == pytest.approx(math.pi)
        for c in g:
            q = c.path.junctions
            for end, vertex in ((q[0], c.u), (q[-1], c.v)):
                bd = scene.grown(vertex.obstacle)
                assert abs(float(bd.signed_distance(end[:2]))) < 1e-9
                assert abs(math.sin(end[2] - float(bd.heading(vertex.s)))) < 1e-9   # tangent (Lemma 3)


def test_fig2_jump_point_is_where_the_path_joins_the_boundary(figmod):
    f2 = figmod("fig2_jump_point")
    plan = mwr.plan(mwr.scenes.load(f2.SCENE))
    tau, jp = f2.jump(plan)
    assert jp.joins
    q = plan.path.state_at(tau)
    np.testing.assert_allclose(q[:2], jp.point, atol=1e-9)
    k = int(np.searchsorted(plan.path.switch_times(), tau + 1e-9)) - 1   # the segment running just after τ
    assert plan.path.segments[k].kind == "B"                    # on ∂C_free from τ on (Def. 1)
    assert all(s.kind != "B" for s in plan.path.segments[:k])   # free before τ
    assert jp.phi is not None and abs(abs(jp.phi[0]) - 1) < 1e-9 and abs(abs(jp.phi[1]) - 1) < 1e-9  # Lemma 1


def test_cost_to_go_grid_is_the_free_distance(figmod):
    f5 = figmod("fig5_cost_to_go")
    X, Y, D = f5.cost_grid(0.5 * math.pi, 7)
    for i, j in ((0, 0), (3, 3), (6, 2)):
        assert D[i, j] == pytest.approx(mwr.free_distance((0, 0, 0), (X[i, j], Y[i, j], 0.5 * math.pi), f5.B))
