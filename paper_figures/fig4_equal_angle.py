"""Seed Fig. 4: the equal-angle edge R L R L and its strip S± of width 2b·cos α < 2b.

Computed, not drawn by hand: the k > 1 extremal of docs/theory.md, "The maximum principle inside the free
space" with α = arccos(1/k) is
built as an :class:`mwr.Path` of four swings of π/2 − α (two arches, ``R+ L- R- L+``:
a cusp at each strip edge, none at the centreline crossing); :func:`mwr.extremal`
returns its constants (c1, c2, c3), from which the centreline ℓ = {λ3 = c1 y − c2 x +
c3 = 0} and the strip |δ| ≤ b/k are drawn. The figure checks what it shows: regime
k > 1 with the same α, control-law residual ≈ 0, max |φ_i| = 1. The two boundaries
∂P_j, ∂P_k are grown capsules placed tangent to the path's end headings on the side it
turns away from (the geometry of an E3 edge); :func:`mwr.path_clearance`
confirms the path is free among them. Right: φ1, φ2 along the path with the ±1 band.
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
from matplotlib.patches import Polygon as PolygonPatch

import mwr
from mwr.geometry import Capsule
from mwr.plot import draw_path, draw_scene, draw_switching

NAME = "fig4_equal_angle"
ALPHA = 0.35            # the angle between the swings and the centreline at each crossing
B, R = 0.5, 0.6
OBSTACLE_RADIUS = 0.06  # physical capsules: end radius and axis length
OBSTACLE_LENGTH = 1.6


def equal_angle_path(alpha: float = ALPHA, b: float = B) -> mwr.Path:
    """R L R L with four swings of π/2 − α, turned so that its centreline ℓ is the x-axis direction."""
    a = 0.5 * math.pi - alpha
    segs = tuple(mwr.Segment(kind, sign * a) for kind, sign in zip("RLRL", (1, -1, -1, 1)))
    path = mwr.Path((0.0, 0.0, 0.0), segs, b)
    c1, c2, _ = mwr.extremal(path, prefer="tight").c
    return path.transformed(-math.atan2(c2, c1))


def strip(ext) -> tuple[np.ndarray, np.ndarray, float]:
    """Centreline ℓ of an extremal: a point on it, its unit direction, and the strip half-width b/k."""
    c1, c2, c3 = ext.c
    rho = math.hypot(c1, c2)
    n = np.array([-c2, c1]) / rho                 # λ3 = ρ (n·p + c3/ρ): signed distance δ along n
    return -(c3 / rho) * n, np.array([c1, c2]) / rho, ext.b / ext.k


def obstacles(path: mwr.Path, radius: float = OBSTACLE_RADIUS, length: float = OBSTACLE_LENGTH, r: float = R):
    """Capsules whose grown boundaries touch the path's ends tangentially, on the side it turns away from.

    Each capsule's near end is a disc of ``radius`` at distance ``radius + r`` from the
    end point along the normal (so ∂P is tangent to the heading there); its axis runs
    ``length`` away from the path (backwards at p_j, forwards at p_k).
    """
    q = path.junctions
    grown = radius + r
    out = []
    for qq, seg, away in ((q[0], path.segments[0], -1.0), (q[-1], path.segments[-1], 1.0)):
        h = np.array([math.cos(qq[2]), math.sin(qq[2])])
        left = np.array([-h[1], h[0]])
        turn = math.copysign(1.0, seg.delta_theta)        # +1: the path curves to the left there
        near = qq[:2] - turn * grown * left              # on the other side: curvature 1/b > 1/(grown radius)
        far = near + away * length * h
        out.append(Capsule((float(near[0]), float(near[1])), (float(far[0]), float(far[1])), radius))
    return out


def make(out_dir=_common.OUT, fast: bool = False):
    path = equal_angle_path()
    ext = mwr.extremal(path, prefer="tight")
    if ext.regime != "k>1" or abs(ext.alpha - ALPHA) > 1e-9 or ext.residual > 1e-9 or ext.max_abs_phi > 1 + 1e-9:
        raise RuntimeError(f"not the k > 1 extremal (alpha = arccos(1/k)): {ext}")
    obs = obstacles(path)
    clear = mwr.path_clearance(path, obs, R)
    if not clear.free:
        raise RuntimeError(f"the equal-angle path collides with the tangent discs: {clear}")
    scene = mwr.Scene(mwr.Robot(B, R), obs)
    p0, d, half = strip(ext)
    fig, (ax, ax_phi) = plt.subplots(1, 2, figsize=(12.5, 5.2), width_ratios=(1.35, 1), layout="constrained")
    draw_scene(ax, scene, bounds=False, labels=False)
    n = np.array([-d[1], d[0]])
    t = np.array([-2.2, 3.6])
    band = np.array([p0 + t[0] * d + half * n, p0 + t[1] * d + half * n, p0 + t[1] * d - half * n,
                     p0 + t[0] * d - half * n])
    ax.add_patch(PolygonPatch(band, closed=True, facecolor="#e377c2", alpha=0.12, edgecolor="none", zorder=0))
    for off, style in ((0.0, "-"), (half, "--"), (-half, "--")):
        a, z = p0 + t[0] * d + off * n, p0 + t[1] * d + off * n
        ax.plot([a[0], z[0]], [a[1], z[1]], color="#e377c2", lw=1.2 if off else 1.6, ls=style, zorder=1)
    draw_path(ax, path, robot=None, legend=False)
    q = path.junctions
    for i, qq in enumerate(q):
        ax.plot([qq[0]], [qq[1]], "o", color="k", ms=3, zorder=7)
    ax.text(*(q[0][:2] + np.array([-0.15, -0.25])), "$p_j$", fontsize=12)
    ax.text(*(q[-1][:2] + np.array([0.05, 0.15])), "$p_k$", fontsize=12)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(-1.9, 3.3)
    ax.set_ylim(-1.9, 1.9)
    handles = [Line2D([], [], color="#e377c2", lw=1.6, label=r"centreline $\ell$: $\lambda_3 = 0$"),
               Line2D([], [], color="#e377c2", lw=1.2, ls="--",
                      label=f"strip $S_\\pm$: width 2b/k = {2 * half:.3f} < 2b = {2 * B:g}"),
               Line2D([], [], color="#ff7f0e", lw=2.2, label="R swing"), Line2D([], [], color="#2ca02c", lw=2.2,
                                                                                label="L swing"),
               Line2D([], [], color="0.3", lw=1.6, ls="--", label="backward gear"),
               Line2D([], [], color="0.4", lw=0.9, ls=(0, (4, 2)), label=r"$\partial P_j$, $\partial P_k$ (grown capsules)")]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3, fontsize="small",
              frameon=False)
    ax.set_title(f"{path.word}: k = {ext.k:.4f}, α = arccos(1/k) = {ext.alpha:.4f}\n"
                 f"cost {path.cost:.4f} = 4b(π/2 − α); free among ∂P_j, ∂P_k "
                 f"(min clearance {max(clear.min_clearance, 0.0):.2g})", fontsize="medium")
    draw_switching(ax_phi, path, [ext])
    ax_phi.set_title(f"φ1, φ2 from mwr.extremal: c = ({ext.c[0]:.4f}, {ext.c[1]:.1g}, {ext.c[2]:.1g}),\n"
                     f"residual {ext.residual:.1e}, max |φ| = {ext.max_abs_phi:.12g}", fontsize="medium")
    return _common.save(fig, NAME, out_dir)


if __name__ == "__main__":
    raise SystemExit(_common.run(make, __doc__.splitlines()[0]))
