"""Cost-to-go level sets of the obstacle-free problem for several headings.

The minimum wheel rotation from q0 = (0, 0, 0) to every goal (x, y, θ) of a grid is
:func:`mwr.free_distance` (the Reeds–Shepp length at turning radius b, docs/theory.md, "Model and cost"),
evaluated in one vectorised call per goal heading θ; each panel shows its contours.
The level sets are not round: sideways moves cost much more than moves along the
heading, and the cost is continuous but not smooth (Hölder-½ near q0).
"""

from __future__ import annotations

import math

import numpy as np
from tqdm import tqdm

if __package__ in (None, ""):
    import _common
else:
    from . import _common

import matplotlib.pyplot as plt

import mwr
from mwr.plot import draw_robot

NAME = "fig5_cost_to_go"
B = 0.5
HEADINGS = (0.0, 0.25 * math.pi, 0.5 * math.pi, math.pi)
EXTENT = 3.0


def cost_grid(theta: float, n: int, b: float = B, extent: float = EXTENT):
    """(X, Y, D): goal positions on an n × n grid with heading θ and their free distance from (0, 0, 0)."""
    xs = np.linspace(-extent, extent, n)
    X, Y = np.meshgrid(xs, xs)
    goals = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, theta)])
    D = np.asarray(mwr.free_distance((0.0, 0.0, 0.0), goals, b)).reshape(X.shape)
    return X, Y, D


def make(out_dir=_common.OUT, fast: bool = False):
    n = 61 if fast else 301
    robot = mwr.Robot(B, 0.6)
    fig, axes = plt.subplots(1, len(HEADINGS), figsize=(4.0 * len(HEADINGS), 4.4), layout="constrained",
                             sharey=True)
    levels = np.arange(0.25, 6.01, 0.25)
    cs = None
    for ax, theta in zip(axes, tqdm(HEADINGS, desc="cost-to-go headings", leave=False)):
        X, Y, D = cost_grid(theta, n)
        cs = ax.contourf(X, Y, D, levels=levels, cmap="viridis", extend="max")
        ax.contour(X, Y, D, levels=levels[3::4], colors="w", linewidths=0.6)
        draw_robot(ax, (0.0, 0.0, 0.0), robot, color="w", lw=1.0)
        for x, y in ((-2.0, 2.0), (2.0, -2.0)):
            ax.annotate("", (x + 0.6 * math.cos(theta), y + 0.6 * math.sin(theta)), (x, y),
                        arrowprops=dict(arrowstyle="-|>", color="#d62728", lw=1.5))
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlim(-EXTENT, EXTENT)
        ax.set_ylim(-EXTENT, EXTENT)
        ax.set_title(f"goal heading θ = {theta / math.pi:g}π", fontsize="medium")
        ax.set_xlabel("x")
    axes[0].set_ylabel("y")
    fig.colorbar(cs, ax=axes, shrink=0.85, label=f"minimum wheel rotation from (0, 0, 0), b = {B:g}")
    fig.suptitle(f"Obstacle-free cost-to-go (mwr.free_distance on {n}×{n} goals per heading)", fontsize="medium")
    return _common.save(fig, NAME, out_dir)


if __name__ == "__main__":
    raise SystemExit(_common.run(make, __doc__.splitlines()[0]))
