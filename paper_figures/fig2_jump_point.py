"""Seed Fig. 2: a trajectory q(t) from q(0) to q(T), its jump time τ and jump point q(τ) on ∂C_free.

Drawn from a real plan: :func:`mwr.plan` on the shipped scene ``single_disc``. The jump
point is the first of ``Plan.jump_points`` where the path joins ∂P (seed Def. 1: the
free piece before it ends there, the boundary piece after it starts there); τ is the
switch time of that junction. ∂C_free is the grown boundary ∂P of
:meth:`mwr.Scene.grown`. The right panel shows φ1, φ2 along the path
(:func:`mwr.plot.draw_switching`, from :func:`mwr.extremal` of each free piece):
Lemma 1, |φ_i(τ)| = 1, can be read off at t = τ.
"""

from __future__ import annotations

import numpy as np

if __package__ in (None, ""):
    import _common
else:
    from . import _common

import matplotlib.pyplot as plt

import mwr
from mwr.plot import draw_path, draw_robot, draw_scene, draw_switching

NAME = "fig2_jump_point"
SCENE = "single_disc"


def jump(plan):
    """The first jump point where the path joins ∂P, and its time τ (a switch time of the path)."""
    path = plan.path
    q, ts = path.junctions, path.switch_times()
    joins = []
    for jp in plan.jump_points:
        if jp.joins:
            k = int(np.argmin(np.hypot(q[:, 0] - jp.point[0], q[:, 1] - jp.point[1])))
            joins.append((float(ts[k]), jp))
    return min(joins, key=lambda x: x[0])


def make(out_dir=_common.OUT, fast: bool = False):
    scene = mwr.scenes.load(SCENE)
    plan = mwr.plan(scene)
    path = plan.path
    tau, jp = jump(plan)
    fig, (ax, ax_phi) = plt.subplots(1, 2, figsize=(12.5, 4.6), width_ratios=(1.5, 1), layout="constrained")
    draw_scene(ax, scene, labels=False)
    draw_path(ax, path, legend=False)
    draw_robot(ax, path.state_at(tau), scene.robot, color="#d62728", lw=1.3, arrow=True)
    ax.set_aspect("equal", adjustable="box")             # keep the scene bounds
    x, y = jp.point
    g = scene.grown(jp.obstacle)
    centre = g.point(np.linspace(0.0, g.length, 73)).mean(axis=0)
    side = 1.0 if y >= centre[1] else -1.0              # label q(τ) on the path's side of the obstacle
    ax.plot([x], [y], "*", ms=14, color="#d62728", zorder=8)
    ax.annotate(rf"$q(\tau)$, $\tau$ = {tau:.3f}", (x, y), xytext=(-150, 30 * side), textcoords="offset points",
                fontsize=12, color="#d62728", arrowprops=dict(arrowstyle="->", color="#d62728"))
    for q, label, dx in ((path.start, "$q(0)$", -10), (path.junctions[-1], "$q(T)$", 10)):
        ax.annotate(label, (q[0], q[1]), xytext=(dx, -22 * side), textcoords="offset points", fontsize=12,
                    ha="center", va="center")
    ring = g.point(np.linspace(0.0, g.length, 73))
    track = path.state_at(np.linspace(0.0, path.duration, 400))[:, :2]
    far = np.array([np.min(np.hypot(*(track - p).T)) for p in ring])
    p = ring[int(np.argmax(far))]                        # the point of ∂P farthest from the path
    ax.annotate(r"$\partial C_{free}$", (p[0], p[1]), xytext=(40, -25 * side), textcoords="offset points",
                fontsize=12, arrowprops=dict(arrowstyle="->", color="0.3"))
    ax.text(centre[0], centre[1], r"$C_{obs}$", ha="center", va="center", fontsize=12)
    ax.set_title(f"{SCENE}: {path.word}\ncost {plan.cost:.6g}; jump point on ∂P{jp.obstacle}, heading tangent "
                 f"(error {jp.tangent_error:.1e})", fontsize="medium")
    draw_switching(ax_phi, path, legend=True)
    ax_phi.axvline(tau, color="#d62728", lw=1.2)
    ax_phi.text(tau, 1.18, r" $\tau$", color="#d62728", fontsize=12, va="center")
    ax_phi.set_title(r"switching functions: $|\varphi_i| = 1$ from $\tau$ on (Lemma 1)", fontsize="medium")
    return _common.save(fig, NAME, out_dir)


if __name__ == "__main__":
    raise SystemExit(_common.run(make, __doc__.splitlines()[0]))
