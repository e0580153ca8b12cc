"""Touch edges (E9, beyond MATH.md §6): a start word and a goal word meeting on ∂P_j without boundary travel.

A free path can reach ∂P_j tangentially and leave it at once — a *touch*: the robot's
disc grazes P_j in the middle of a swing or a straight. Through a touch at arc length s
with heading class c the cost is

    T(s) = F_w(s) + G_v(s),

F_w the cost of RS candidate w from the start to (γ(s), τ(s) [+ π]) and G_v that of
candidate v from the goal read backwards (:mod:`mwr.graph.jumps`, which builds the
same configurations). Where the minimiser of T is free it is a touch of the first
variation (T' = 0); where it is not — the words cut into an obstacle, e.g. the second
swing of a reversal through P_j itself — the best feasible touch is on the boundary of
the feasible set, fixed by a second contact. Found by ``random_scene(1167, 8)``, where
the brute-force reference planner beat the graph by 2e-3 with such a path.

Construction, per obstacle and heading class, on the grid of :func:`jump_edges`:

1. the pairs (s_i, w, v) with F_w(s_i) + G_v(s_i) ≤ ``bound`` (the cost of a known path),
   cheapest first, at most ``max_pairs`` over all obstacles;
2. those whose two pieces are free (the exact collision check, batched);
3. for the best ``max_refine`` of them, golden-section search of T on [s_i − h, s_i + h]
   to 1e-10·(1 + |∂P|); where the minimiser is not free, bisection between s_i (free)
   and the minimiser on the exact check, 40 halvings (to below 1e-13 of the grid step).

Approximate, stated: pairs beyond the caps are not refined, a feasible set narrower than
the grid step can be missed, and the refined path is the best of its two-word family —
an upper bound of the optimum (every path returned is free and exact), not a proof
that no other path through two contacts is cheaper. The caller checks collision of the
returned candidates again, like every other family.
"""

from __future__ import annotations

import math

import numpy as np

from ..reeds_shepp import candidate_costs, candidate_path
from .edges import Candidate, Vertex
from .jumps import _costs_of, _golden_min, _grid_poses, boundary_configs

__all__ = ["touch_edges"]


def touch_edges(q0, q1, boundaries, b: float, bound: float, free_mask, *, max_pairs: int = 256,
                max_refine: int = 12) -> list[Candidate]:
    """E9 candidates "I" → vertex → "G" through touches on the given (j, ∂P_j) (module docstring).

    ``free_mask(paths)`` returns, per path, whether it is free by the exact check. Returns
    pairs of candidates (start → vertex, goal → vertex), the second read from the goal
    like the other goal edges.
    """
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    rows = []                                   # (cost, j, ∂P_j, c, s_i, w, v, h)
    for j, g in boundaries:
        s, pose = _grid_poses(g, b)
        h = g.length / len(s)
        for c in (1, -1):
            cfg = pose if c == 1 else pose + np.array([0.0, 0.0, math.pi])
            A = candidate_costs(q0, cfg, b)
            B = candidate_costs(q1, cfg, b)
            A[~np.isfinite(A)] = np.inf
            B[~np.isfinite(B)] = np.inf
            cheap = (A.min(axis=1) + B.min(axis=1)) <= bound - 1e-9
            for i in np.nonzero(cheap)[0]:
                tot = A[i][:, None] + B[i][None, :]
                w, v = np.nonzero(tot <= bound - 1e-9)
                rows += [(float(tot[wk, vk]), j, g, c, float(s[i]), int(wk), int(vk), h) for wk, vk in zip(w, v)]
    if not rows:
        return []
    rows.sort(key=lambda r: r[0])
    rows = rows[:max_pairs]

    def pieces(x, subset):
        """The two paths of each row of ``subset`` through the touch at arc length x[k] (None: no such word)."""
        out = []
        for xk, (_, j, g, c, _, w, v, _) in zip(x, subset):
            cfg = tuple(float(t) for t in boundary_configs(g, xk, c)[0])
            try:
                out.append((candidate_path(w, q0, cfg, b), candidate_path(v, q1, cfg, b)))
            except ValueError:
                out.append(None)
        return out

    def feasible(x, subset):
        pairs = pieces(x, subset)
        flat = [p for pr in pairs if pr is not None for p in pr]
        ok = iter(free_mask(flat)) if flat else iter(())
        return np.array([pr is not None and bool(next(ok)) & bool(next(ok)) for pr in pairs], dtype=bool)

    grid_s = np.array([r[4] for r in rows])
    free = feasible(grid_s, rows)
    good = [r for r, f in zip(rows, free) if f][:max_refine]
    if not good:
        return []
    s0 = np.array([r[4] for r in good])
    h = np.array([r[7] for r in good])
    length = np.array([r[2].length for r in good])
    w = np.array([r[5] for r in good])
    v = np.array([r[6] for r in good])
    cls = [r[3] for r in good]

    def T(x):
        cfg = np.array([boundary_configs(r[2], xk, ck)[0] for r, xk, ck in zip(good, x, cls)])
        return _costs_of(w, q0, cfg, b) + _costs_of(v, q1, cfg, b)

    xu = _golden_min(T, s0 - h, s0 + h, 1e-10 * (1.0 + length))
    ok_u = feasible(xu, good)
    xs = np.where(ok_u, xu, s0)
    lo, hi = s0.copy(), xu.copy()
    todo = np.nonzero(~ok_u)[0]
    for _ in range(40 if todo.size else 0):
        mid = 0.5 * (lo[todo] + hi[todo])
        f = feasible(mid, [good[k] for k in todo])
        lo[todo] = np.where(f, mid, lo[todo])
        hi[todo] = np.where(f, hi[todo], mid)
    xs[todo] = lo[todo]
    out = []
    for k, r in enumerate(good):
        _, j, g, c, _, _, _, _ = r
        x = float(xs[k] % g.length)
        pr = pieces([x], [r])[0]
        if pr is None:
            continue
        vert = Vertex(j, round(x, 12), c)
        out.append(Candidate("I", vert, pr[0].simplified(tol=1e-12 * b), "E9"))
        out.append(Candidate("G", vert, pr[1].simplified(tol=1e-12 * b), "E9"))
    return out
