"""Seed Fig. 3: bitangent edges (v_j¹, v_k¹) and (v_j², v_k²) of the nonholonomic visibility graph.

Computed by the planner: the E1 edges of :func:`mwr.build_graph` on the shipped scene
``fig3_bitangents`` (a disc and a tilted ellipse). Every free common tangent of the
grown boundaries ∂P_j, ∂P_k gives two edges on the same segment, one with vertices
(p_j, θ), (p_k, θ) driven forward and one with (p_j, θ − π), (p_k, θ − π) driven
backward; the arrows at each touching point are the two vertex headings, tangent to ∂P
(Lemma 3). The optimal plan of the scene (:func:`mwr.plan`) is drawn thin.
"""

from __future__ import annotations

import math

import numpy as np

if __package__ in (None, ""):
    import _common
else:
    from . import _common

import matplotlib.pyplot as plt
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch

import mwr
from mwr.plot import FAMILY_COLORS, draw_scene

NAME = "fig3_bitangents"
SCENE = "fig3_bitangents"


def bitangent_edges(scene):
    """The E1 candidates that the planner keeps (free bitangents), grouped by their segment."""
    groups: dict = {}
    for c in mwr.build_graph(scene).candidates:
        if c.family != "E1":
            continue
        q0, q1 = c.path.junctions[0], c.path.junctions[-1]
        key = tuple(np.round(np.r_[np.sort([q0[0], q1[0]]), np.sort([q0[1], q1[1]])], 9))
        groups.setdefault(key, []).append(c)
    return list(groups.values())


def _heading_arrow(ax, q, color, length):
    x, y, th = q
    ax.add_patch(FancyArrowPatch((x, y), (x + length * math.cos(th), y + length * math.sin(th)),
                                 arrowstyle="-|>", mutation_scale=10, color=color, lw=1.3, zorder=6,
                                 shrinkA=0, shrinkB=0))


def make(out_dir=_common.OUT, fast: bool = False):
    scene = mwr.scenes.load(SCENE)
    groups = bitangent_edges(scene)
    plan = mwr.plan(scene)
    fig, ax = plt.subplots(figsize=(10, 5.2), layout="constrained")
    draw_scene(ax, scene)
    colors = plt.get_cmap("tab10")
    for g, edges in enumerate(groups):
        col = colors(g % 10)
        for c in edges:
            q0, q1 = c.path.junctions[0], c.path.junctions[-1]
            ax.plot([q0[0], q1[0]], [q0[1], q1[1]], color=col, lw=2.0, zorder=4)
            for q in (q0, q1):
                _heading_arrow(ax, q, col, 0.8)
                ax.plot([q[0]], [q[1]], "o", color=col, ms=5, zorder=6)
    # name the vertices of the first bitangent as in the seed
    first = groups[0]
    fwd = next(c for c in first if c.path.segments[0].amount > 0)
    pj, pk = fwd.path.junctions[0], fwd.path.junctions[-1]
    for p, name, dy in ((pj, "p_j", 14), (pk, "p_k", -18)):
        ax.annotate(rf"${name}$: $({name}, \theta)$, $({name}, \theta-\pi)$", (p[0], p[1]), xytext=(0, dy),
                    textcoords="offset points", fontsize=10, ha="center",
                    bbox=dict(boxstyle="round,pad=0.2", fc="w", ec="none", alpha=0.8))
    if plan.path is not None:
        pts = plan.path.state_at(np.linspace(0.0, plan.path.duration, 600))
        ax.plot(pts[:, 0], pts[:, 1], color="k", lw=0.9, ls="-", alpha=0.6, zorder=3)
    handles = [Line2D([], [], color=FAMILY_COLORS["E1"], lw=2, label=f"E1 bitangents: {len(groups)} free segments, "
                                                                       f"{sum(len(g) for g in groups)} edges"),
               Line2D([], [], color="0.3", lw=1.3, marker=">", label="vertex headings θ and θ − π (tangent to ∂P)"),
               Line2D([], [], color="k", lw=0.9, alpha=0.6, label=f"optimal plan, cost {plan.cost:.5g}"),
               Line2D([], [], color="0.4", lw=0.9, ls=(0, (4, 2)), label=r"grown $\partial P_i$")]
    ax.legend(handles=handles, loc="upper left", fontsize="small", framealpha=0.9)
    ax.set_title("Bitangent edges of the nonholonomic visibility graph (mwr.build_graph, family E1)",
                 fontsize="medium")
    return _common.save(fig, NAME, out_dir)


if __name__ == "__main__":
    raise SystemExit(_common.run(make, __doc__.splitlines()[0]))
