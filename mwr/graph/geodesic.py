"""Shortest distance around one convex grown obstacle: a lower bound for pruning the graph's searches.

Every feasible path keeps the robot's centre out of the interior of each grown obstacle
P, so the length of its centre trace from a point p to a boundary point γ(s) is at least
the length of the shortest curve from p to γ(s) outside int P — and a path's cost is at
least the length of its centre trace (cost rate max(|v|, b|ω|) ≥ |v|).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["geodesic_to_boundary"]


def geodesic_to_boundary(g, p, s: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Length of the shortest curve from the point p (outside P) to each γ(s_i) that avoids the interior of P.

    For convex P: |p − γ(s)| where γ(s) is visible from p ((p − γ)·ν ≥ 0), else the tangent
    segment from p to the nearer end of the invisible arc plus the arc along ∂P. The two
    tangent points are the roots of F(θ) = p·u(θ) − h(θ) − r in the normal angle, bracketed
    on the grid and refined by Newton's method from the secant point, kept inside the
    bracket (bisection where a step leaves it), to the rounding level. Where p is
    not strictly outside (no sign change of F) the Euclidean distance is returned. Any
    feasible path through γ(s_i) is at least this long; with the grid's 1-Lipschitz
    continuity in s it bounds paths through every s. Kept with the boundary per (point,
    grid): the planner asks for the same terminals several times per query.
    """
    p = np.asarray(p, dtype=float)[:2]
    key = ("geodesic", float(p[0]), float(p[1]), id(s), len(s), float(s[0]), float(s[-1]))
    memo = getattr(g, "_memo", None)
    if memo is not None and key in memo:
        return memo[key]
    out = _geodesic(g, p, s, pose)
    if memo is not None:
        memo[key] = out
    return out


def _geodesic(g, p: np.ndarray, s: np.ndarray, pose: np.ndarray) -> np.ndarray:
    xy = pose[:, :2]
    theta = pose[:, 2] - 0.5 * math.pi
    f = (p[0] - xy[:, 0]) * np.cos(theta) + (p[1] - xy[:, 1]) * np.sin(theta)
    d = np.hypot(p[0] - xy[:, 0], p[1] - xy[:, 1])
    vis = f >= 0
    nxt = np.roll(vis, -1)
    leave, enter = np.nonzero(vis & ~nxt)[0], np.nonzero(~vis & nxt)[0]
    if len(leave) != 1 or len(enter) != 1:
        return d
    shape, r = g.shape, g.r
    k = np.array([leave[0], enter[0]])
    k1 = (k + 1) % len(theta)
    lo, hi = theta[k], theta[k1]
    hi = lo + np.mod(hi - lo, 2 * math.pi)
    F = lambda a: p[0] * np.cos(a) + p[1] * np.sin(a) - shape.support(a) - r              # noqa: E731
    dF = lambda a: -p[0] * np.sin(a) + p[1] * np.cos(a) - shape.support_d(a)              # noqa: E731
    flo = F(lo)
    # start at the secant of the grid values of F (= f there: (p − γ)·ν with the point of normal θ)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = lo - f[k] * (hi - lo) / (f[k1] - f[k])
    a = np.where(np.isfinite(a) & (a > lo) & (a < hi), a, 0.5 * (lo + hi))
    for _ in range(100):                          # Newton inside the bracket, else bisection
        fa = F(a)
        same = (fa >= 0) == (flo >= 0)
        lo, flo, hi = np.where(same, a, lo), np.where(same, fa, flo), np.where(same, hi, a)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = a - fa / dF(a)
        done = (np.abs(step - a) <= 1e-15 * (1 + np.abs(a))) | (hi - lo <= 4e-16 * (1 + np.abs(lo)))
        if np.all(done):
            break
        a = np.where(done, a, np.where((step > lo) & (step < hi), step, 0.5 * (lo + hi)))
    st = g.s_at_normal(a)
    pt = np.asarray(shape.support_point(a), dtype=float) + r * np.column_stack([np.cos(a), np.sin(a)])
    dist = np.hypot(p[0] - pt[:, 0], p[1] - pt[:, 1])
    ends = [(float(st[0]), float(dist[0])), (float(st[1]), float(dist[1]))]
    (sb, db), (sa, da) = ends                # the invisible arc runs counter-clockwise from t_b to t_a
    L = g.length
    around = np.minimum(db + np.mod(s - sb, L), da + np.mod(sa - s, L))
    return np.where(vis, d, np.maximum(d, around))
