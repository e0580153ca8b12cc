"""Matplotlib drawings of robots, paths and wheel-speed profiles.

Plain functions that draw on a given :class:`matplotlib.axes.Axes` (or on the current
one when ``ax`` is None) and return it, so that they compose: a later scene or graph
drawing adds its own layer to the same axes. Importing this module does not choose a
matplotlib backend; a headless caller (the ``mwr`` command) selects ``"Agg"`` itself.

Colours follow the primitive kind (``docs/theory.md``, "Model and cost": ``S`` straight,
``P`` rotation in place, ``L``/``R`` swing about the left/right wheel, ``B`` motion along an
obstacle boundary); backward gear is dashed. Graph edges are coloured by edge family
(``E1`` … ``E7`` of the paper's graph, ``E8`` contacts and ``E9`` touches; see ``mwr.graph``), in
colours that no primitive kind uses; a family not listed in :data:`FAMILY_COLORS` gets a
colour of its own. A graph legend counts the edges of ``Plan.graph`` per family: one edge per
pair of vertices (the cheapest), so it can be less than the free candidates that
``Plan.counts`` and the ``mwr plan`` summary report.

Layers: :func:`draw_scene` (physical obstacles O_i and grown boundaries ∂P_i),
:func:`draw_graph` (a plan's graph by family), :func:`draw_path`, :func:`draw_robot`,
:func:`draw_jump_points`; profiles: :func:`draw_wheel_speeds`, :func:`draw_switching`;
composites: :func:`plot_path`, :func:`plot_plan`; :func:`animate_path` (GIF by pillow).
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np
import matplotlib.pyplot as plt
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyArrowPatch, Polygon
from matplotlib.path import Path as MplPath

__all__ = ["KIND_COLORS", "KIND_NAMES", "FAMILY_COLORS", "FAMILY_NAMES", "family_color", "draw_robot", "draw_path",
           "path_legend_handles", "draw_wheel_speeds", "draw_scene", "draw_graph", "graph_legend_handles",
           "draw_jump_points", "free_pieces", "piece_extremals", "draw_switching", "plot_path", "plot_plan",
           "animate_path", "save_animation"]

#: Default colour per primitive kind.
KIND_COLORS: dict[str, str] = {"S": "#1f77b4", "P": "#9467bd", "L": "#2ca02c", "R": "#ff7f0e", "B": "#8c564b"}
#: Legend text per primitive kind.
KIND_NAMES: dict[str, str] = {"S": "S straight", "P": "P rotation in place",
                              "L": "L swing about left wheel", "R": "R swing about right wheel",
                              "B": "B along an obstacle boundary"}
#: Default colour per graph edge family (the edge families of ``mwr.graph``), none of them a
#: colour of :data:`KIND_COLORS`, so that the graph's edges and the path's segments stay apart.
FAMILY_COLORS: dict[str, str] = {"E1": "#17becf", "E2": "#e377c2", "E3": "#bcbd22", "E4": "#9e9e9e",
                                 "E5": "#e6ab02", "E6": "#66c2a5", "E7": "#000080", "E8": "#d62728",
                                 "E9": "#a6761d"}
#: Legend text per graph edge family.
FAMILY_NAMES: dict[str, str] = {"E1": "E1 bitangent", "E2": "E2 bitangent with reversal",
                                "E3": "E3 equal-angle swings", "E4": "E4 along a boundary",
                                "E5": "E5 start/goal to boundary", "E6": "E6 direct (RS word)",
                                "E7": "E7 loose", "E8": "E8 contact and rotation", "E9": "E9 touch"}
_EXTRA_FAMILY_COLORS = ("#7f7f7f", "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173")

_START_COLOR = "0.1"
_GOAL_COLOR = "#d62728"
_ROBOT_COLOR = "0.55"


def _axes(ax):
    return plt.gca() if ax is None else ax


# --------------------------------------------------------------------------------------
# robot footprint
def draw_robot(ax, q, robot, **style):
    """Draw the robot at configuration ``q``: disc, axle, both wheels and a heading arrow.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or None
        Target axes (the current axes when None).
    q : array_like, shape (3,)
        Configuration (x, y, θ) of the axle midpoint.
    robot : mwr.Robot
        Supplies the half axle ``b`` and the radius ``r``.
    **style
        ``color`` (default ``"0.3"``), ``alpha`` (1), ``lw`` or ``linewidth`` (1.2),
        ``zorder`` (3), ``label`` (legend text, given to the disc outline) and
        ``arrow`` (True: draw the heading arrow).

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    x, y, th = (float(v) for v in np.asarray(q, dtype=float).reshape(3))
    b, r = float(robot.b), float(robot.r)
    color = style.get("color", "0.3")
    alpha = style.get("alpha", 1.0)
    lw = style.get("lw", style.get("linewidth", 1.2))
    z = style.get("zorder", 3)
    label = style.get("label")

    h = np.array([math.cos(th), math.sin(th)])        # heading
    n = np.array([-math.sin(th), math.cos(th)])       # left normal, along the axle
    c = np.array([x, y])

    ax.add_patch(Circle((x, y), r, fill=False, edgecolor=color, lw=lw, alpha=alpha, zorder=z, label=label))
    left, right = c + b * n, c - b * n
    ax.add_line(Line2D([left[0], right[0]], [left[1], right[1]], color=color, lw=lw, alpha=alpha, zorder=z))
    # wheels: rectangles aligned with the heading, kept inside the disc
    half_len = 0.3 * r
    half_w = max(0.06 * r, min(0.12 * r, 0.45 * (r - b)))
    for w in (left, right):
        corners = [w + sh * half_len * h + sn * half_w * n for sh, sn in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
        ax.add_patch(Polygon(corners, closed=True, facecolor=color, edgecolor=color, lw=0.5 * lw,
                             alpha=alpha, zorder=z + 0.1))
    if style.get("arrow", True):
        tip = c + 0.85 * r * h
        ax.add_patch(FancyArrowPatch(tuple(c), tuple(tip), arrowstyle="-|>", mutation_scale=10,
                                     color=color, lw=lw, alpha=alpha, zorder=z + 0.2, shrinkA=0, shrinkB=0))
    ax.set_aspect("equal", adjustable="datalim")
    return ax


# --------------------------------------------------------------------------------------
# trajectory
SEGMENT_MAX_SAMPLES = 20001
"""Cap on the points drawn per segment (a boundary arc 1e6 b long is drawn coarser than every 0.05 b)."""


def _capped_count(want: float, floor: int) -> int:
    """⌈want⌉ + 1 points, at least ``floor``, at most :data:`SEGMENT_MAX_SAMPLES` (``want`` may be huge or inf)."""
    return max(floor, min(SEGMENT_MAX_SAMPLES, math.ceil(min(want, 1e9)) + 1))


def _segment_times(t0: float, t1: float, seg, b: float = 1.0) -> np.ndarray:
    """Sample times of one segment: its ends for a straight, every 2° of turning otherwise
    (and, along a boundary, at least every 0.05·b of arc length), at most
    :data:`SEGMENT_MAX_SAMPLES`."""
    if seg.kind == "S":
        return np.array([t0, t1])
    want = abs(seg.delta_theta) / math.radians(2.0)
    if seg.kind == "B":
        want = max(want, seg.cost(b) / (0.05 * b))
    return np.linspace(t0, t1, _capped_count(want, 12))


def _rotation_marker(ax, p, radius: float, ccw: bool, color, z):
    """A circular arrow of ``radius`` around the point ``p``, turning CCW or CW."""
    a = np.linspace(0.25 * math.pi, 1.9 * math.pi, 40)
    if not ccw:
        a = a[::-1]
    pts = np.column_stack([p[0] + radius * np.cos(a), p[1] + radius * np.sin(a)])
    codes = [MplPath.MOVETO] + [MplPath.LINETO] * (len(pts) - 1)
    ax.add_patch(FancyArrowPatch(path=MplPath(pts, codes), arrowstyle="-|>", mutation_scale=9,
                                 color=color, lw=1.6, zorder=z))
    ax.plot([p[0]], [p[1]], "o", color=color, ms=4, zorder=z)


def _cusp_points(path) -> np.ndarray:
    """Centre positions where the gear reverses (rotations in place in between are skipped)."""
    pts = []
    last = 0.0
    q = path.junctions
    for i, seg in enumerate(path.segments):
        if seg.kind == "P" or seg.amount == 0.0:
            continue
        if last and seg.sign != last:
            pts.append(q[i, :2])
        last = seg.sign
    return np.array(pts).reshape(-1, 2)


def _palette(colors) -> dict[str, str]:
    palette = dict(KIND_COLORS)
    if colors:
        palette.update(colors)
    return palette


def _moves(seg) -> bool:
    return seg.kind != "P" and seg.amount != 0.0


def path_legend_handles(path, *, robot=None, n_robots=6, colors: Mapping[str, str] | None = None):
    """Legend entries for what :func:`draw_path` draws with the same arguments.

    Returns
    -------
    list of matplotlib.lines.Line2D
        One entry per primitive kind present, then backward gear and cusps (if any),
        start, goal and the intermediate footprints (if drawn).
    """
    palette = _palette(colors)
    kinds = {s.kind for s in path.segments if s.amount != 0.0}
    handles = [Line2D([], [], color=palette[k], lw=2.2, label=KIND_NAMES[k]) for k in "SPLRB" if k in kinds]
    if any(_moves(s) and s.sign < 0 for s in path.segments):
        handles.append(Line2D([], [], color="0.3", lw=1.6, ls="--", label="backward gear"))
    if len(_cusp_points(path)):
        handles.append(Line2D([], [], ls="", marker="D", color="k", mfc="w", ms=5, mew=1.3, label="cusp"))
    handles.append(Line2D([], [], color=_START_COLOR, lw=1.8, label="start"))
    handles.append(Line2D([], [], color=_GOAL_COLOR, lw=1.8, label="goal"))
    if robot is not None and n_robots and n_robots > 0 and path.duration > 0:
        handles.append(Line2D([], [], color=_ROBOT_COLOR, lw=0.9, label="robot, evenly in time"))
    return handles


def draw_path(ax, path, *, robot=None, n_robots=6, colors: Mapping[str, str] | None = None, legend=True):
    """Draw the centre trajectory of ``path``, coloured by primitive kind.

    Each segment is sampled densely with :meth:`mwr.Path.state_at` between its switch
    times (boundary pieces ``B`` too, through their own exact states); backward gear is
    dashed and cusps (gear reversals) are marked. ``P`` segments
    do not move the centre and are shown as a circular arrow (counter-clockwise or
    clockwise) around the point.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or None
        Target axes (the current axes when None).
    path : mwr.Path
    robot : mwr.Robot, optional
        If given, the footprint is drawn at ``n_robots`` instants evenly spaced in time
        strictly inside the path, and at the start (dark) and goal (red).
    n_robots : int, default 6
        Number of intermediate footprints (0 for none).
    colors : mapping, optional
        Colours per kind overriding :data:`KIND_COLORS`.
    legend : bool, default True
        Add a legend with one entry per kind present (see :func:`path_legend_handles`).

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    palette = _palette(colors)
    ts = path.switch_times()
    marker_radius = 0.3 * path.b
    for i, seg in enumerate(path.segments):
        color = palette[seg.kind]
        if seg.kind == "P":
            if seg.amount != 0.0:
                p = path.state_at(ts[i])
                _rotation_marker(ax, p, marker_radius, seg.amount > 0, color, z=6)
            continue
        if ts[i + 1] <= ts[i]:
            continue
        q = path.state_at(_segment_times(ts[i], ts[i + 1], seg, path.b))
        ax.plot(q[:, 0], q[:, 1], color=color, lw=2.2, ls="--" if seg.sign < 0 else "-", zorder=5,
                solid_capstyle="round")

    cusps = _cusp_points(path)
    if len(cusps):
        ax.plot(cusps[:, 0], cusps[:, 1], "D", color="k", mfc="w", ms=5, mew=1.3, zorder=6)

    start = np.asarray(path.start, dtype=float)
    goal = np.asarray(path.junctions[-1], dtype=float)
    if robot is not None:
        if n_robots and n_robots > 0 and path.duration > 0:
            for q in path.sample(int(n_robots) + 2)[1:-1]:
                draw_robot(ax, q, robot, color=_ROBOT_COLOR, alpha=0.6, lw=0.9, zorder=1)
        draw_robot(ax, start, robot, color=_START_COLOR, lw=1.8, zorder=3)
        draw_robot(ax, goal, robot, color=_GOAL_COLOR, lw=1.8, zorder=3)
    else:
        arrow_len = 1.5 * path.b
        for q, color in ((start, _START_COLOR), (goal, _GOAL_COLOR)):
            tip = q[:2] + arrow_len * np.array([math.cos(q[2]), math.sin(q[2])])
            ax.add_patch(FancyArrowPatch(tuple(q[:2]), tuple(tip), arrowstyle="-|>", mutation_scale=12,
                                         color=color, lw=1.6, zorder=3, shrinkA=0, shrinkB=0))
            ax.plot([q[0]], [q[1]], "o", color=color, ms=5, zorder=3)

    if legend:
        ax.legend(handles=path_legend_handles(path, robot=robot, n_robots=n_robots, colors=colors),
                  loc="best", fontsize="small", framealpha=0.85)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    return ax


# --------------------------------------------------------------------------------------
# controls
def _segment_label(seg) -> str:
    return f"{seg.kind}{'+' if seg.sign >= 0 else '-'}"


def draw_wheel_speeds(ax, path, *, legend=True):
    """Plots of the wheel speeds u1(t) (left) and u2(t) (right) along ``path``.

    Values come from :meth:`mwr.Path.wheel_speeds`: on primitives they are constant and
    drawn as steps between consecutive :meth:`mwr.Path.switch_times` (the step patches
    hold the exact per-segment values); along an obstacle boundary (``B``) they vary
    with the boundary's curvature and are drawn as sampled curves. Switch times are
    marked by thin vertical lines and each interval is labelled with its primitive.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or None
        Target axes (the current axes when None).
    path : mwr.Path
    legend : bool, default True
        Add a legend for u1 and u2.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    ts = path.switch_times()
    c1, c2 = "#1f77b4", "#d62728"
    if len(path.segments):
        u1 = np.full(len(path.segments), np.nan)
        u2 = np.full(len(path.segments), np.nan)
        for i, seg in enumerate(path.segments):
            if seg.kind != "B":
                u1[i], u2[i] = seg.wheels
        ax.stairs(u1, ts, baseline=None, color=c1, lw=2.6, label="u1 (left)")
        ax.stairs(u2, ts, baseline=None, color=c2, lw=1.6, ls="--", label="u2 (right)")
        for i, seg in enumerate(path.segments):
            if seg.kind == "B" and ts[i + 1] > ts[i]:
                t = np.linspace(ts[i], ts[i + 1], _capped_count(60 * (ts[i + 1] - ts[i]), 24))[1:-1]
                w1, w2 = path.wheel_speeds(t)
                ax.plot(t, w1, color=c1, lw=2.6)
                ax.plot(t, w2, color=c2, lw=1.6, ls="--")
        for t in ts:
            ax.axvline(t, color="0.8", lw=0.7, zorder=0)
        for i, seg in enumerate(path.segments):
            if ts[i + 1] > ts[i]:
                ax.text(0.5 * (ts[i] + ts[i + 1]), 1.22, _segment_label(seg),
                        ha="center", va="center", fontsize="small", color=KIND_COLORS.get(seg.kind, "k"))
        if legend:
            ax.legend(loc="lower right", fontsize="small", framealpha=0.85)
    ax.set_ylim(-1.4, 1.45)
    ax.set_yticks([-1, 0, 1])
    ax.set_xlim(0.0, float(ts[-1]) if ts[-1] > 0 else 1.0)
    ax.set_xlabel("t (time at full wheel speed)")
    ax.set_ylabel("wheel speed")
    return ax


# --------------------------------------------------------------------------------------
# composite figure
def plot_path(path, robot=None, filename=None):
    """A figure with the path (top) and its wheel speeds (bottom).

    Parameters
    ----------
    path : mwr.Path
    robot : mwr.Robot, optional
        Draw footprints along the path (see :func:`draw_path`).
    filename : str or os.PathLike, optional
        Save the figure there (format from the extension, 150 dpi).

    Returns
    -------
    matplotlib.figure.Figure
        The caller owns it (``plt.close(fig)`` when done in a loop).
    """
    fig, (ax_path, ax_u) = plt.subplots(2, 1, figsize=(9.5, 8.5), height_ratios=(3, 1), layout="constrained")
    draw_path(ax_path, path, robot=robot, legend=False)
    title = path.word or "(empty path)"
    ax_path.set_title(f"{title}\ncost {path.cost:.6g}, duration {path.duration:.6g}, b = {path.b:g}"
                      + (f", r = {robot.r:g}" if robot is not None else ""), fontsize="medium")
    ax_path.grid(True, color="0.92", zorder=0)
    draw_wheel_speeds(ax_u, path, legend=False)
    # legends outside the panels, so that they never hide a footprint or a step
    fig.legend(handles=path_legend_handles(path, robot=robot), loc="outside right upper",
               fontsize="small", frameon=False)
    if len(path.segments):
        fig.legend(handles=ax_u.get_legend_handles_labels()[0], loc="outside right lower",
                   fontsize="small", frameon=False)
    if filename is not None:
        fig.savefig(filename, dpi=150)
    return fig


# --------------------------------------------------------------------------------------
# scene, graph, jump points
def family_color(family: str) -> str:
    """Colour of an edge family: :data:`FAMILY_COLORS`, else a fixed colour derived from the name."""
    if family in FAMILY_COLORS:
        return FAMILY_COLORS[family]
    return _EXTRA_FAMILY_COLORS[sum(map(ord, str(family))) % len(_EXTRA_FAMILY_COLORS)]


def draw_scene(ax, scene, *, grown=True, labels=True, bounds=True, n=400):
    """Draw the physical obstacles O_i (filled, from ``shape.outline``) and the grown boundaries ∂P_i.

    ∂P_i is drawn from the planner's own :meth:`mwr.Scene.grown` boundary
    (:class:`mwr.geometry.GrownBoundary` points sampled evenly in arc length), dashed.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or None
    scene : mwr.Scene
    grown : bool, default True
        Draw ∂P_i (the boundary of C_free for the centre).
    labels : bool, default True
        Write the obstacle index inside each O_i.
    bounds : bool, default True
        Set the axis limits to ``scene.bounds``.
    n : int
        Points per outline.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    for i, shape in enumerate(scene.obstacles):
        outline = shape.outline(n)
        ax.add_patch(Polygon(outline, closed=True, facecolor="0.78", edgecolor="0.35", lw=1.0, zorder=1,
                             label="obstacle $O_i$" if i == 0 else None))
        if grown:
            g = scene.grown(i)
            p = g.point(np.linspace(0.0, g.length, n + 1))
            ax.plot(p[:, 0], p[:, 1], color="0.4", lw=0.9, ls=(0, (4, 2)), zorder=1.5,
                    label=r"grown $\partial P_i$" if i == 0 else None)
        if labels:
            c = outline.mean(axis=0)
            ax.text(c[0], c[1], str(i), ha="center", va="center", fontsize="small", color="0.2", zorder=1.6)
    if bounds and scene.bounds is not None:
        x0, y0, x1, y1 = scene.bounds
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box" if bounds else "datalim")
    return ax


def _path_xy(path) -> np.ndarray:
    """(m, 2) centre positions along ``path``, every segment sampled as in :func:`draw_path`."""
    ts = path.switch_times()
    if not path.segments:
        return np.array([path.start[:2]])
    t = np.concatenate([_segment_times(ts[i], ts[i + 1], seg, path.b) for i, seg in enumerate(path.segments)])
    return path.state_at(t)[:, :2]


def _edge_endpoints(graph) -> dict:
    """Configuration of every node that an edge touches, read from the edges' own paths."""
    where = {}
    for u, v, data in graph.edges(data=True):
        path = data["path"]
        tail = data.get("tail", u)
        head = v if tail == u else u
        where.setdefault(tail, tuple(path.start))
        where.setdefault(head, tuple(path.junctions[-1]))
    return where


def draw_graph(ax, graph, *, families=None, lw=0.8, alpha=0.6, nodes=True, legend=False):
    """Draw a plan's graph (``Plan.graph``, networkx): every edge's own path, coloured by family.

    Each edge stores the path that realises it (``data["path"]``) and its family
    (``data["family"]``, E1 … E9 of ``mwr.graph``); the edge is drawn as that path's centre
    trajectory. Nodes (start ``I``, goal ``G`` and boundary vertices) are dots.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or None
    graph : networkx.Graph
    families : iterable of str, optional
        Draw only these families (default: all present).
    lw, alpha : float
        Line style of the edges.
    nodes : bool
        Draw the nodes.
    legend : bool
        Add a legend (see :func:`graph_legend_handles`).

    Returns
    -------
    matplotlib.axes.Axes
    """
    from matplotlib.collections import LineCollection

    ax = _axes(ax)
    keep = None if families is None else set(families)
    lines: dict[str, list] = {}
    for _, _, data in graph.edges(data=True):
        fam = data.get("family", "?")
        if keep is not None and fam not in keep:
            continue
        lines.setdefault(fam, []).append(_path_xy(data["path"]))
    for fam in sorted(lines):
        ax.add_collection(LineCollection(lines[fam], colors=family_color(fam), linewidths=lw, alpha=alpha,
                                         zorder=2, label=FAMILY_NAMES.get(fam, fam)))
    if nodes:
        where = _edge_endpoints(graph)
        pts = np.array([q[:2] for k, q in where.items() if k not in ("I", "G")]).reshape(-1, 2)
        if len(pts):
            ax.plot(pts[:, 0], pts[:, 1], ".", color="0.15", ms=3, zorder=2.5)
    if legend:
        ax.legend(handles=graph_legend_handles(graph, families=families), loc="best", fontsize="small",
                  framealpha=0.85)
    ax.autoscale_view()
    return ax


def graph_legend_handles(graph, *, families=None):
    """One legend entry per edge family present in ``graph``, with its number of edges in ``graph``.

    The graph keeps one edge per pair of vertices, the cheapest, so a family's count here can be
    below its free-candidate count in ``Plan.counts`` (e.g. both placements of an E2 arch free, or
    several free E6 words from start to goal, give one edge each).
    """
    counts: dict[str, int] = {}
    for _, _, data in graph.edges(data=True):
        fam = data.get("family", "?")
        counts[fam] = counts.get(fam, 0) + 1
    keep = None if families is None else set(families)
    return [Line2D([], [], color=family_color(f), lw=2.0, label=f"{FAMILY_NAMES.get(f, f)} ({counts[f]})")
            for f in sorted(counts) if keep is None or f in keep]


def draw_jump_points(ax, jump_points, *, length=0.6, annotate=False):
    """Mark the jump points of a plan (``Plan.jump_points``, seed Def. 1) with their headings.

    Each point where the path joins (filled star) or leaves (open star) ∂P_j gets an
    arrow along the robot's heading there, which Lemma 3 says is tangent to ∂P_j.
    With ``annotate`` the label gives the obstacle and λ3 (Lemma 4: λ3 = 0).
    """
    ax = _axes(ax)
    for k, jp in enumerate(jump_points):
        x, y = jp.point
        ax.plot([x], [y], "*", ms=11, color="#d62728", mfc="#d62728" if jp.joins else "w", mew=1.2, zorder=7,
                label=None)
        tip = (x + length * math.cos(jp.heading), y + length * math.sin(jp.heading))
        ax.add_patch(FancyArrowPatch((x, y), tip, arrowstyle="-|>", mutation_scale=9, color="#d62728", lw=1.2,
                                     zorder=7, shrinkA=0, shrinkB=0))
        if annotate:
            lam = "" if jp.lambda3 is None else f", λ3 = {jp.lambda3:.1e}"
            ax.annotate(f"{'join' if jp.joins else 'leave'} ∂P{jp.obstacle}{lam}", (x, y), xytext=(6, 6),
                        textcoords="offset points", fontsize="x-small", color="#d62728", zorder=8)
    return ax


def _jump_point_handles():
    return [Line2D([], [], ls="", marker="*", ms=10, color="#d62728", label="jump point (joins ∂P)"),
            Line2D([], [], ls="", marker="*", ms=10, color="#d62728", mfc="w", label="jump point (leaves ∂P)")]


# --------------------------------------------------------------------------------------
# switching functions
def free_pieces(path) -> list[tuple[int, int]]:
    """Maximal runs ``(first, last)`` of primitive (S, P, L, R) segments of ``path``."""
    runs, k, segs = [], 0, path.segments
    while k < len(segs):
        if segs[k].kind == "B":
            k += 1
            continue
        j = k
        while j + 1 < len(segs) and segs[j + 1].kind != "B":
            j += 1
        runs.append((k, j))
        k = j + 1
    return runs


def piece_extremals(path) -> list:
    """:func:`mwr.extremal` of every maximal free piece of ``path`` (see :func:`free_pieces`)."""
    from .extremal import extremal
    from .path import Path

    q = path.junctions
    return [extremal(Path(tuple(q[a]), path.segments[a:z + 1], path.b)) for a, z in free_pieces(path)]


def draw_switching(ax, path, extremals=None, *, n=400, legend=True):
    """φ1(t) and φ2(t) (seed eq. 12) along ``path`` with the admissible band |φ| ≤ 1 (eq. 14).

    For every maximal free piece (primitive segments) the PMP constants (c1, c2, c3)
    come from :func:`mwr.extremal` (:func:`piece_extremals`), or from ``extremals``
    (one :class:`mwr.Extremal` per free piece) when given; φ1, φ2 are evaluated from
    them along the piece. Boundary pieces (``B``) are shaded: there λ is no longer given
    by the constants, and Lemma 2 gives φ1 = φ2 = ±1.

    Returns
    -------
    matplotlib.axes.Axes
    """
    from .path import Path

    ax = _axes(ax)
    ts = path.switch_times()
    runs = free_pieces(path)
    exts = piece_extremals(path) if extremals is None else list(extremals)
    if len(exts) != len(runs):
        raise ValueError(f"extremals: need one per free piece ({len(runs)}), got {len(exts)}")
    ax.axhspan(-1.0, 1.0, color="#2ca02c", alpha=0.08, lw=0, zorder=0)
    for level in (-1.0, 1.0):
        ax.axhline(level, color="#2ca02c", lw=1.0, ls="--", zorder=1)
    q = path.junctions
    first = True
    for (a, z), ext in zip(runs, exts):
        if ts[z + 1] <= ts[a]:
            continue
        piece = Path(tuple(q[a]), path.segments[a:z + 1], path.b)
        t = np.linspace(ts[a], ts[z + 1], max(20, int(n * (ts[z + 1] - ts[a]) / max(ts[-1], 1e-12))))
        p1, p2 = ext.along(piece, t - ts[a])
        ax.plot(t, p1, color="#1f77b4", lw=2.2, label="φ1" if first else None, zorder=3)
        ax.plot(t, p2, color="#d62728", lw=1.4, ls="--", label="φ2" if first else None, zorder=3)
        first = False
    shaded = False
    for i, seg in enumerate(path.segments):
        if seg.kind == "B":
            ax.axvspan(ts[i], ts[i + 1], color=KIND_COLORS["B"], alpha=0.15, lw=0,
                       label=None if shaded else "on ∂P (φ1 = φ2 = ±1)")
            shaded = True
    for t in ts:
        ax.axvline(t, color="0.85", lw=0.6, zorder=0)
    ax.set_xlim(0.0, float(ts[-1]) if ts[-1] > 0 else 1.0)
    ax.set_ylim(min(-1.3, ax.get_ylim()[0]), max(1.3, ax.get_ylim()[1]))
    ax.set_xlabel("t (time at full wheel speed)")
    ax.set_ylabel("switching function")
    if legend:
        ax.legend(loc="lower right", fontsize="small", framealpha=0.85)
    return ax


# --------------------------------------------------------------------------------------
# plans and animation
def plot_plan(plan, scene, filename=None, *, graph=True, n_robots=6):
    """A figure of a :class:`mwr.Plan`: scene, graph by family, path by primitive, jump points; wheel speeds.

    Everything drawn comes from the plan: ``plan.graph`` (edges with their own paths and
    families; the legend gives the number of graph edges per family, see
    :func:`graph_legend_handles`), ``plan.path`` (segments incl. boundary pieces), ``plan.jump_points``; the
    obstacles from ``scene`` (the one that was planned in). An infeasible plan gives
    the scene alone with the reason in the title.

    Returns
    -------
    matplotlib.figure.Figure
        The caller owns it (``plt.close(fig)``).
    """
    feasible = plan.path is not None
    fig, axes = plt.subplots(2 if feasible else 1, 1, figsize=(10.5, 9.0 if feasible else 6.5),
                             height_ratios=(3, 1) if feasible else None, layout="constrained", squeeze=False)
    ax = axes[0, 0]
    draw_scene(ax, scene)
    handles = [Line2D([], [], color="0.35", lw=4, alpha=0.5, label="obstacle $O_i$"),
               Line2D([], [], color="0.4", lw=0.9, ls=(0, (4, 2)), label=r"grown $\partial P_i$")]
    if graph and plan.graph.number_of_edges():
        draw_graph(ax, plan.graph, lw=0.6, alpha=0.45)
        # the counts are the graph's edges (one per vertex pair, the cheapest), not the free candidates of
        # plan.counts that `mwr plan` prints; a heading entry says which
        handles += [Line2D([], [], lw=0, label="graph edges per family:")] + graph_legend_handles(plan.graph)
    if feasible:
        robot = scene.robot
        draw_path(ax, plan.path, robot=robot, n_robots=n_robots, legend=False)
        draw_jump_points(ax, plan.jump_points, length=0.8 * robot.r)
        handles += [Line2D([], [], lw=0, label="path, by primitive:")]
        handles += path_legend_handles(plan.path, robot=robot, n_robots=n_robots)
        if plan.jump_points:
            handles += _jump_point_handles()
        ax.set_title(f"{scene.name or 'scene'}: {plan.status}, cost {plan.cost:.6g}, "
                     f"{len(plan.path.segments)} segments, {len(plan.jump_points)} jump points", fontsize="medium")
        draw_wheel_speeds(axes[1, 0], plan.path, legend=True)
    else:
        ax.set_title(f"{scene.name or 'scene'}: {plan.status} — {plan.reason}", fontsize="medium")
    x0, y0, x1, y1 = scene.bounds
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    fig.legend(handles=handles, loc="outside right upper", fontsize="small", frameon=False)
    if filename is not None:
        fig.savefig(filename, dpi=150)
    return fig


def animate_path(path, robot, *, scene=None, filename=None, frames=60, fps=15, dpi=80, trail=True, progress=False):
    """Animate the robot footprint (disc, wheels, heading) along ``path`` (matplotlib FuncAnimation).

    Frames are evenly spaced in time over the path's duration, states from
    :meth:`mwr.Path.state_at`; the scene (if given) and the whole path are drawn
    underneath, and the part already travelled is overdrawn when ``trail``.
    ``filename`` ending in ``.gif`` is written with the pillow writer; ``progress`` shows a
    tqdm bar over the frames while writing (only on a terminal).

    Returns
    -------
    matplotlib.animation.FuncAnimation
        Its figure is ``anim._fig``; close it with ``plt.close(anim._fig)`` when done.
    """
    from matplotlib.animation import FuncAnimation

    frames = int(frames)
    if frames < 2:
        raise ValueError(f"frames: must be an integer ≥ 2, got {frames!r}")
    fig, ax = plt.subplots(figsize=(7.5, 5.5), layout="constrained")
    if scene is not None:
        draw_scene(ax, scene)
    draw_path(ax, path, robot=None, legend=False)
    if scene is not None:
        x0, y0, x1, y1 = scene.bounds
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
    times = np.linspace(0.0, path.duration, frames)
    states = path.state_at(times)
    travelled, = ax.plot([], [], color="k", lw=3.0, alpha=0.35, zorder=4)
    title = ax.set_title("")
    drawn: list = []

    def update(k):
        for artist in drawn:
            artist.remove()
        drawn.clear()
        before = set(ax.patches) | set(ax.lines)
        draw_robot(ax, states[k], robot, color="#d62728", lw=1.6, zorder=8)
        if scene is not None:
            ax.set_aspect("equal", adjustable="box")        # keep the scene's limits fixed
        drawn.extend(a for a in list(ax.patches) + list(ax.lines) if a not in before)
        if trail:
            sofar = path.state_at(np.linspace(0.0, times[k], max(2, 4 * k + 2)))[:, :2]
            travelled.set_data(sofar[:, 0], sofar[:, 1])
        title.set_text(f"t = {times[k]:.2f} of {path.duration:.2f} (time at full wheel speed)")
        return drawn + [travelled, title]

    anim = FuncAnimation(fig, update, frames=frames, interval=1000.0 / fps, blit=False)
    if filename is not None:
        save_animation(anim, filename, fps=fps, dpi=dpi, progress=progress)
    return anim


def save_animation(anim, filename, *, fps=15, dpi=80, progress=False) -> None:
    """Write an animation as a GIF (pillow writer), with a tqdm bar over the frames if ``progress``."""
    from matplotlib.animation import PillowWriter

    if not progress:
        anim.save(str(filename), writer=PillowWriter(fps=fps), dpi=dpi)
        return
    from tqdm import tqdm

    with tqdm(desc="animation frames", unit="frame", disable=None, leave=False) as bar:
        def tick(i, n):
            bar.total = n
            bar.update(1)

        anim.save(str(filename), writer=PillowWriter(fps=fps), dpi=dpi, progress_callback=tick)

