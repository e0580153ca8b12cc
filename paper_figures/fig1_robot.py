"""Seed Fig. 1: the robot, a disc of radius r whose wheels are 2b apart, at configuration (x, y, θ).

Drawn with :func:`mwr.plot.draw_robot` for an :class:`mwr.Robot`; the wheel positions
come from :meth:`mwr.Robot.wheel_positions` (u1 is the left wheel, u2 the right one,
docs/theory.md, "Model and cost"), and the two swing circles (radius b about either wheel, the L and R
primitives) from :meth:`mwr.Path.sample` of a full L and R swing.
"""

from __future__ import annotations

import math

import numpy as np

if __package__ in (None, ""):
    import _common
else:
    from . import _common

import matplotlib.pyplot as plt
from matplotlib.patches import Arc, FancyArrowPatch

import mwr
from mwr.plot import KIND_COLORS, draw_robot

NAME = "fig1_robot"
Q = (0.0, 0.0, math.radians(35.0))


def _dimension(ax, a, b, text, offset, color="0.15"):
    """A two-headed arrow from a to b, shifted by ``offset``, labelled at its middle."""
    a, b, off = np.asarray(a), np.asarray(b), np.asarray(offset)
    ax.add_patch(FancyArrowPatch(tuple(a + off), tuple(b + off), arrowstyle="<|-|>", mutation_scale=10,
                                 color=color, lw=1.0, shrinkA=0, shrinkB=0))
    m = 0.5 * (a + b) + off + 0.15 * off / np.hypot(*off)
    ax.text(m[0], m[1], text, ha="center", va="center", fontsize=13, color=color)


def make(out_dir=_common.OUT, fast: bool = False):
    robot = mwr.Robot(b=0.5, r=0.8)
    x, y, th = Q
    fig, ax = plt.subplots(figsize=(6.4, 5.6), layout="constrained")
    # the swing circles: the centre's path for a full swing about each wheel
    for kind in "LR":
        pts = mwr.Path(Q, (mwr.Segment(kind, 2 * math.pi),), robot.b).sample(181)
        ax.plot(pts[:, 0], pts[:, 1], color=KIND_COLORS[kind], lw=1.0, ls=":",
                label=f"{kind} swing: centre circles the {'left' if kind == 'L' else 'right'} wheel")
    draw_robot(ax, Q, robot, color="0.15", lw=1.8)
    left, right = robot.wheel_positions(Q)
    h = np.array([math.cos(th), math.sin(th)])
    n = np.array([-math.sin(th), math.cos(th)])
    # labels: wheels, axle midpoint, radius, half axle, heading angle
    ax.text(*(left + 0.42 * h + 0.1 * n), "$u_1$ (left)", fontsize=12, ha="center")
    ax.text(*(right + 0.42 * h - 0.2 * n), "$u_2$ (right)", fontsize=12, ha="center")
    ax.plot([x], [y], "o", color="k", ms=5)
    ax.text(x + 0.06, y - 0.2, "$(x, y)$", fontsize=12)
    rim = np.array([x, y]) + robot.r * np.array([math.cos(th + math.pi + 0.75), math.sin(th + math.pi + 0.75)])
    ax.plot([x, rim[0]], [y, rim[1]], color="#d62728", lw=1.2)
    ax.text(*(0.5 * (np.array([x, y]) + rim) - np.array([0.16, 0.0])), "$r$", color="#d62728", fontsize=14)
    mid = 0.5 * (np.array([x, y]) + left) - 0.14 * h
    ax.text(mid[0], mid[1], "$b$", fontsize=14, ha="center", va="center")
    _dimension(ax, right, left, "$2b$", -(robot.r + 0.12) * h)
    ax.plot([x, x + 1.25], [y, y], color="0.4", lw=0.9, ls="--")
    ax.add_patch(Arc((x, y), 1.6, 1.6, theta1=0.0, theta2=math.degrees(th), color="0.2", lw=1.0))
    ax.text(x + 0.88 * math.cos(0.5 * th), y + 0.88 * math.sin(0.5 * th), r"$\theta$", fontsize=14)
    ax.set_xlim(-1.9, 1.6)
    ax.set_ylim(-1.55, 1.45)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.legend(loc="lower right", fontsize="small", framealpha=0.9)
    ax.set_title(f"The robot: disc of radius r = {robot.r:g}, wheels 2b = {2 * robot.b:g} apart", fontsize="medium")
    return _common.save(fig, NAME, out_dir)


if __name__ == "__main__":
    raise SystemExit(_common.run(make, __doc__.splitlines()[0]))
