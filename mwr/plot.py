"""Matplotlib drawings of robots, paths and wheel-speed profiles.

Plain functions that draw on a given :class:`matplotlib.axes.Axes` (or on the current
one when ``ax`` is None) and return it, so that they compose: a later scene or graph
drawing adds its own layer to the same axes. Importing this module does not choose a
matplotlib backend; a headless caller (the ``mwr`` command) selects ``"Agg"`` itself.

Colours follow the primitive kind of MATH.md §1 (``S`` straight, ``P`` rotation in
place, ``L``/``R`` swing about the left/right wheel); backward gear is dashed.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np
import matplotlib.pyplot as plt
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyArrowPatch, Polygon
from matplotlib.path import Path as MplPath

__all__ = ["KIND_COLORS", "KIND_NAMES", "draw_robot", "draw_path", "path_legend_handles", "draw_wheel_speeds",
           "plot_path"]

#: Default colour per primitive kind.
KIND_COLORS: dict[str, str] = {"S": "#1f77b4", "P": "#9467bd", "L": "#2ca02c", "R": "#ff7f0e"}
#: Legend text per primitive kind.
KIND_NAMES: dict[str, str] = {"S": "S straight", "P": "P rotation in place",
                              "L": "L swing about left wheel", "R": "R swing about right wheel"}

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
def _segment_times(t0: float, t1: float, seg) -> np.ndarray:
    if seg.kind == "S":
        return np.array([t0, t1])
    m = max(12, int(math.ceil(abs(seg.delta_theta) / math.radians(2.0))) + 1)
    return np.linspace(t0, t1, m)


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
    handles = [Line2D([], [], color=palette[k], lw=2.2, label=KIND_NAMES[k]) for k in "SPLR" if k in kinds]
    if any(_moves(s) and s.amount < 0 for s in path.segments):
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
    times; backward gear is dashed and cusps (gear reversals) are marked. ``P`` segments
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
        q = path.state_at(_segment_times(ts[i], ts[i + 1], seg))
        ax.plot(q[:, 0], q[:, 1], color=color, lw=2.2, ls="--" if seg.amount < 0 else "-", zorder=5,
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
def draw_wheel_speeds(ax, path, *, legend=True):
    """Step plots of the wheel speeds u1(t) (left) and u2(t) (right) along ``path``.

    Values come from :meth:`mwr.Path.wheel_speeds` on each interval between
    consecutive :meth:`mwr.Path.switch_times`; switch times are marked by thin vertical
    lines and each interval is labelled with its primitive (e.g. ``L+``).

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
    if len(path.segments):
        u1, u2 = path.wheel_speeds(0.5 * (ts[:-1] + ts[1:]))
        # a zero-duration segment's midpoint belongs to the next one; use its own wheels
        for i, seg in enumerate(path.segments):
            if ts[i + 1] <= ts[i]:
                u1[i], u2[i] = seg.wheels
        ax.stairs(u1, ts, baseline=None, color="#1f77b4", lw=2.6, label="u1 (left)")
        ax.stairs(u2, ts, baseline=None, color="#d62728", lw=1.6, ls="--", label="u2 (right)")
        for t in ts:
            ax.axvline(t, color="0.8", lw=0.7, zorder=0)
        for i, seg in enumerate(path.segments):
            if ts[i + 1] > ts[i]:
                ax.text(0.5 * (ts[i] + ts[i + 1]), 1.22, f"{seg.kind}{'+' if seg.amount >= 0 else '-'}",
                        ha="center", va="center", fontsize="small", color=KIND_COLORS[seg.kind])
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
