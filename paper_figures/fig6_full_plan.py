"""One full plan among mixed obstacles, with its nonholonomic visibility graph by edge family.

:func:`mwr.plan` on the shipped scene ``mixed_shapes`` (a disc, a polygon, an ellipse,
a superellipse, a capsule and a rounded box). Left: the graph ``Plan.graph`` with every
edge drawn as its own stored path, coloured by family (E1 … E7 of the paper's graph; the
families are read from the graph, so new ones appear on their own). Right: the
optimal path coloured by primitive (boundary pieces B too), footprints with wheels,
and its jump points. Below: the wheel-speed commands u1(t), u2(t) and the switching
functions of each free piece with the ±1 band (:func:`mwr.extremal`).
"""

from __future__ import annotations

if __package__ in (None, ""):
    import _common
else:
    from . import _common

import matplotlib.pyplot as plt
from matplotlib.lines import Line2D

import mwr
from mwr.plot import (draw_graph, draw_jump_points, draw_path, draw_scene, draw_switching, draw_wheel_speeds,
                      graph_legend_handles, path_legend_handles)

NAME = "fig6_full_plan"
SCENE = "mixed_shapes"


def make(out_dir=_common.OUT, fast: bool = False):
    scene = mwr.scenes.load(SCENE)
    plan = mwr.plan(scene)
    if plan.path is None:
        raise RuntimeError(f"{SCENE}: {plan.status} ({plan.reason})")
    fig = plt.figure(figsize=(15, 9.5), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=(1.75, 1))
    ax_g, ax_p = top.subplots(1, 2)
    draw_scene(ax_g, scene)
    draw_graph(ax_g, plan.graph, lw=0.6, alpha=0.55)
    ax_g.legend(handles=graph_legend_handles(plan.graph), loc="upper left", fontsize="x-small", framealpha=0.9)
    ax_g.set_title(f"graph: {plan.graph.number_of_nodes()} nodes, {plan.graph.number_of_edges()} edges by family",
                   fontsize="medium")
    draw_scene(ax_p, scene)
    draw_path(ax_p, plan.path, robot=scene.robot, n_robots=8, legend=False)
    draw_jump_points(ax_p, plan.jump_points, length=0.5)
    for ax in (ax_g, ax_p):
        x0, y0, x1, y1 = scene.bounds
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
    handles = path_legend_handles(plan.path, robot=scene.robot, n_robots=8)
    handles.append(Line2D([], [], ls="", marker="*", ms=10, color="#d62728",
                          label=f"jump points ({len(plan.jump_points)})"))
    ax_p.legend(handles=handles, loc="upper left", fontsize="x-small", framealpha=0.9)
    ax_p.set_title(f"optimal path, cost {plan.cost:.6g}: {plan.word}", fontsize="small")
    ax_u, ax_phi = bottom.subplots(2, 1, sharex=True)
    draw_wheel_speeds(ax_u, plan.path)
    ax_u.set_xlabel("")
    draw_switching(ax_phi, plan.path)
    return _common.save(fig, NAME, out_dir)


if __name__ == "__main__":
    raise SystemExit(_common.run(make, __doc__.splitlines()[0]))
