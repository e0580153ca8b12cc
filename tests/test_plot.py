"""mwr.plot: what each drawing puts on the axes comes from the library's own results."""

from __future__ import annotations


import numpy as np
import pytest

import mwr
from mwr import plot


@pytest.fixture(autouse=True)
def _agg(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    import matplotlib

    matplotlib.use("Agg")


@pytest.fixture
def fig_ax():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    yield fig, ax
    plt.close(fig)


@pytest.fixture(scope="module")
def planned():
    scene = mwr.scenes.load("fig3_bitangents")        # a disc and an ellipse: boundary pieces on both
    return scene, mwr.plan(scene)


def test_draw_scene_outlines_and_grown_boundaries(fig_ax):
    from matplotlib.patches import Polygon

    _, ax = fig_ax
    scene = mwr.scenes.load("mixed_shapes")
    plot.draw_scene(ax, scene)
    outlines = [p for p in ax.patches if isinstance(p, Polygon)]
    assert len(outlines) == len(scene.obstacles)
    for shape, patch in zip(scene.obstacles, outlines):
        xy = patch.get_xy()
        assert np.max(np.abs(shape.signed_distance(xy))) < 1e-9          # on ∂O_i
    grown = [line for line in ax.lines if line.get_label().startswith("grown") or line.get_linestyle() != "-"]
    assert len(grown) == len(scene.obstacles)
    for i, line in enumerate(grown):
        xy = np.column_stack(line.get_data())
        np.testing.assert_allclose(scene.grown(i).signed_distance(xy), 0.0, atol=1e-9)   # on ∂P_i
    assert ax.get_xlim() == pytest.approx(scene.bounds[0::2])


def test_draw_graph_one_collection_per_family(fig_ax, planned):
    from matplotlib.collections import LineCollection

    _, ax = fig_ax
    _, plan = planned
    plot.draw_graph(ax, plan.graph)
    per_family = {}
    for _, _, data in plan.graph.edges(data=True):
        per_family[data["family"]] = per_family.get(data["family"], 0) + 1
    cols = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(cols) == len(per_family)
    by_label = {c.get_label(): c for c in cols}
    for fam, n in per_family.items():
        col = by_label[plot.FAMILY_NAMES.get(fam, fam)]
        assert len(col.get_segments()) == n
        assert np.allclose(col.get_colors()[0][:3], __import__("matplotlib").colors.to_rgb(plot.family_color(fam)))
    handles = plot.graph_legend_handles(plan.graph)
    assert [h.get_label().rsplit(" (", 1)[1] for h in handles] == [f"{per_family[f]})" for f in sorted(per_family)]


def test_every_edge_is_drawn_along_its_own_path(fig_ax, planned):
    from matplotlib.collections import LineCollection

    _, ax = fig_ax
    _, plan = planned
    plot.draw_graph(ax, plan.graph, families=["E1"])
    (col,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    e1 = [d["path"] for _, _, d in plan.graph.edges(data=True) if d["family"] == "E1"]
    ends = sorted(tuple(np.round(np.r_[p.start[:2], p.junctions[-1][:2]], 9)) for p in e1)
    drawn = sorted(tuple(np.round(np.r_[s[0], s[-1]], 9)) for s in col.get_segments())
    assert drawn == ends


def test_unknown_family_gets_a_stable_colour():
    """Stable means the same in another interpreter with another string-hash seed (a colour from ``hash(name)``
    would differ there; comparing a colour with itself, as this test once did, could not fail)."""
    import subprocess
    import sys

    import matplotlib.colors

    names = ["E10", "E42", "X", "contact-2"]            # not in FAMILY_COLORS (E1–E9 are)
    assert not set(names) & set(plot.FAMILY_COLORS)
    here = [plot.family_color(n) for n in names]
    code = f"from mwr import plot; print(' '.join(plot.family_color(n) for n in {names!r}))"
    for seed in ("1",):              # this process has a random hash seed: one other fixed seed suffices
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                             env={**__import__("os").environ, "PYTHONHASHSEED": seed, "MPLBACKEND": "Agg"})
        assert out.stdout.split() == here
    assert all(matplotlib.colors.is_color_like(c) for c in here)
    assert not set(here) & set(plot.FAMILY_COLORS.values())          # never mistaken for a known family
    assert plot.family_color("E1") == plot.FAMILY_COLORS["E1"]


def test_draw_path_with_boundary_pieces(fig_ax, planned):
    _, ax = fig_ax
    scene, plan = planned
    path = plan.path
    assert any(s.kind == "B" for s in path.segments)
    plot.draw_path(ax, path, legend=True)
    brown = [ln for ln in ax.lines if ln.get_color() == plot.KIND_COLORS["B"]]
    assert len(brown) == sum(s.kind == "B" for s in path.segments)
    for ln, seg in zip(brown, [s for s in path.segments if s.kind == "B"]):
        xy = np.column_stack(ln.get_data())
        assert np.max(np.abs(seg.boundary.signed_distance(xy))) < 1e-9      # drawn on ∂P
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert plot.KIND_NAMES["B"] in labels


def test_wheel_speeds_of_boundary_pieces_are_sampled_from_the_path(fig_ax, planned):
    _, ax = fig_ax
    _, plan = planned
    path = plan.path
    plot.draw_wheel_speeds(ax, path)
    curves = [ln for ln in ax.lines if len(ln.get_xdata()) > 2]
    assert curves
    for ln in curves:
        t = np.asarray(ln.get_xdata())
        u1, u2 = path.wheel_speeds(t)
        y = np.asarray(ln.get_ydata())
        assert np.allclose(y, u1) or np.allclose(y, u2)


def test_switching_functions_stay_in_the_band(fig_ax, planned):
    _, ax = fig_ax
    _, plan = planned
    plot.draw_switching(ax, plan.path)
    phis = [np.asarray(ln.get_ydata()) for ln in ax.lines if ln.get_label() in ("φ1", "φ2") or
            (len(ln.get_xdata()) > 2)]
    assert phis
    for y in phis:
        assert np.max(np.abs(y)) <= 1 + 1e-9                          # eq. (14)
    exts = plot.piece_extremals(plan.path)
    assert len(exts) == len(plot.free_pieces(plan.path))
    assert all(e.max_abs_phi <= 1 + 1e-9 for e in exts)
    with pytest.raises(ValueError):
        plot.draw_switching(ax, plan.path, extremals=exts[:1])


def test_jump_points_are_marked_where_the_plan_says(fig_ax, planned):
    _, ax = fig_ax
    _, plan = planned
    plot.draw_jump_points(ax, plan.jump_points, annotate=True)
    stars = [ln for ln in ax.lines if ln.get_marker() == "*"]
    assert sorted(tuple(np.round(np.r_[ln.get_data()].ravel(), 12)) for ln in stars) == \
        sorted(tuple(np.round(jp.point, 12)) for jp in plan.jump_points)


def test_plot_plan_feasible_and_infeasible(tmp_path, planned):
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt

    scene, plan = planned
    fig = plot.plot_plan(plan, scene, tmp_path / "plan.png")
    plt.close(fig)
    img = mpimg.imread(tmp_path / "plan.png")
    assert img.std() > 0
    x0, y0, _, _ = scene.bounds
    bad = mwr.plan(scene, (0.0, 0.0, 0.0))                           # inside the disc
    assert bad.status == "infeasible"
    fig = plot.plot_plan(bad, scene)
    try:
        assert bad.reason in fig.axes[0].get_title()
    finally:
        plt.close(fig)


def test_animation_frames_follow_the_path(tmp_path):
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle
    from PIL import Image

    scene = mwr.scenes.load("single_disc")
    plan = mwr.plan(scene)
    anim = plot.animate_path(plan.path, scene.robot, scene=scene, filename=tmp_path / "a.gif", frames=5)
    try:
        with Image.open(tmp_path / "a.gif") as im:
            assert im.n_frames == 5
        ax = anim._fig.axes[0]
        anim._func(3)                                                   # draw frame 3 again and read it back
        discs = [p for p in ax.patches if isinstance(p, Circle) and p.get_edgecolor()[:3] != (0, 0, 0)]
        t = np.linspace(0.0, plan.path.duration, 5)[3]
        q = plan.path.state_at(t)
        assert any(np.allclose(d.center, q[:2]) and d.radius == pytest.approx(scene.robot.r) for d in discs)
    finally:
        plt.close(anim._fig)
    with pytest.raises(ValueError):
        plot.animate_path(plan.path, scene.robot, frames=1)


def test_edge_families_and_primitive_kinds_never_share_a_colour():
    """Issue 16: E1 edges and S segments were both #1f77b4; the two palettes (and the goal's red) are disjoint."""
    import matplotlib.colors

    kinds = {matplotlib.colors.to_hex(c) for c in plot.KIND_COLORS.values()}
    families = [matplotlib.colors.to_hex(c) for c in plot.FAMILY_COLORS.values()]
    assert len(set(families)) == len(families) and len(kinds) == len(plot.KIND_COLORS)
    assert not kinds & set(families)


def test_plot_plan_legend_says_what_it_counts(planned):
    scene, plan = planned
    fig = plot.plot_plan(plan, scene)
    labels = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert "graph edges per family:" in labels and "path, by primitive:" in labels
    __import__("matplotlib.pyplot").pyplot.close(fig)
