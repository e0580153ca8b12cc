"""Touch edges (E9, beyond the paper's graph): a start word and a goal word meeting on ∂P_j without boundary travel.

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
   cheapest first, at most ``max_pairs`` over all obstacles — without words cheaper than the
   shortest distance around P_j to the grid point (:mod:`mwr.graph.geodesic`: such a
   word cuts through P_j) or swinging into P_j at the touch;
2. those whose two pieces are free (the exact collision check, batched);
3. for the best ``max_refine`` of them, golden-section search of T on [s_i − h, s_i + h]
   to 1e-10·(1 + |∂P|); where the minimiser is not free, bisection between s_i (free)
   and the minimiser on the exact check, 32 halvings (to 3e-10 of the grid step);
4. a touch fixed that way has a second contact T2 on the goal word. Keeping that word
   is a restriction (on ``random_scene(1167, 8)`` the OCP found 2.9e-5 less (relative), the same
   at N = 400 and 800), so the cheapest such touch is relaxed into three RS pieces
   q0 → T1 → T2 → q1 with both touches free to move (:func:`_two_touches`, Nelder–Mead in
   (s1, s2)); there the OCP's relative gap falls from 6.8e-7 to 1.7e-7 as N doubles, i.e.
   discretisation error.

Approximate, stated: pairs beyond the caps are not refined, a feasible set narrower than
the grid step can be missed, the words of the three pieces are those at the start of
the relaxation, and the position tolerances are those of the searches above. Every path
returned is free and exact (an upper bound of the optimum); the caller checks collision
of the returned candidates again, like every other family.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize

from ..collision import batch_clearance
from ..path import _PIVOT, _TURN, Path, Segment
from ..reeds_shepp import CANDIDATES, candidate_amounts, candidate_costs, candidate_path, to_local
from .edges import Candidate, Vertex
from .geodesic import geodesic_to_boundary
from .jumps import _N_SEGMENTS, _amounts_of, _costs_of, _golden_min, _grid_poses, boundary_configs, grid_costs

__all__ = ["touch_edges", "split_at_touches"]


def touch_edges(q0, q1, boundaries, b: float, bound: float, free_mask, *, scene=None, max_pairs: int = 64,
                max_refine: int = 12, cache: dict | None = None, free_segments=None) -> list[Candidate]:
    """E9 candidates "I" → vertex → "G" through touches on the given (j, ∂P_j) (module docstring).

    ``free_mask(paths)`` returns, per path, whether it is free by the exact check;
    ``free_segments(starts, kinds, amounts)``, if given, the same per segment, and the
    grid pairs' pieces are then checked from their amounts without building paths. Returns
    pairs of candidates (start → vertex, goal → vertex), the second read from the goal
    like the other goal edges. With ``scene``, a touch fixed by a second contact is also
    relaxed into three pieces through both touches (:func:`_two_touches`). ``cache``: the
    grid costs of :func:`~mwr.graph.jumps.grid_costs` from the same query.
    """
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    rows = []                                   # (cost, j, ∂P_j, c, s_i, w, v, h, i)
    grid_cfg = {}
    for j, g in boundaries:
        s, pose = _grid_poses(g, b)
        h = g.length / len(s)
        geo0, geo1 = geodesic_to_boundary(g, q0, s, pose), geodesic_to_boundary(g, q1, s, pose)
        geo = geo0 + geo1                                  # a lower bound of any path through s_i
        for c in (1, -1):
            cfg = pose if c == 1 else pose + np.array([0.0, 0.0, math.pi])
            grid_cfg[j, c] = cfg
            A, B = (x.copy() for x in grid_costs([(q0, g, c), (q1, g, c)], b, cache))
            # a free piece costs at least its trace, which goes round P: a word cheaper than the shortest
            # curve around P to the grid point cuts through P
            A[~np.isfinite(A) | (A < geo0[:, None] - 1e-9)] = np.inf
            B[~np.isfinite(B) | (B < geo1[:, None] - 1e-9)] = np.inf
            cheap = ((A.min(axis=1) + B.min(axis=1)) <= bound - 1e-9) & (geo <= bound - 1e-9)
            if not np.any(cheap):
                continue
            a_min, b_min = A.min(axis=1), B.min(axis=1)
            A[~_outside(q0, cfg, c, b, A + b_min[:, None] <= bound - 1e-9)] = np.inf
            B[~_outside(q1, cfg, c, b, B + a_min[:, None] <= bound - 1e-9)] = np.inf
            cheap &= (A.min(axis=1) + B.min(axis=1)) <= bound - 1e-9
            for i in np.nonzero(cheap)[0]:
                tot = A[i][:, None] + B[i][None, :]
                w, v = np.nonzero(tot <= bound - 1e-9)
                rows += [(float(tot[wk, vk]), j, g, c, float(s[i]), int(wk), int(vk), h, int(i))
                         for wk, vk in zip(w, v)]
    if not rows:
        return []
    rows.sort(key=lambda r: r[0])
    rows = rows[:max_pairs]

    def pieces(x, subset):
        """The two paths of each row of ``subset`` through the touch at arc length x[k] (None: no such word)."""
        out = []
        for xk, (_, j, g, c, _, w, v, _, _) in zip(x, subset):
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

    # the grid pairs share their pieces: check each distinct piece once
    keys = {}
    for _, j, _, c, _, w, v, _, i in rows:
        keys.setdefault((0, j, c, i, w), None)
        keys.setdefault((1, j, c, i, v), None)
    if free_segments is not None:
        order = list(keys)
        starts = np.array([q0 if end == 0 else q1 for end, *_ in order])
        ends = np.array([grid_cfg[j, c][i] for _, j, c, i, _ in order])
        ok = _words_free(np.array([key[4] for key in order]), starts, ends, b, free_segments)
        for key, f in zip(order, ok):
            keys[key] = bool(f)
    else:
        paths, order = [], []
        for key in keys:
            end, j, c, i, word = key
            try:
                paths.append(candidate_path(word, q0 if end == 0 else q1, tuple(grid_cfg[j, c][i]), b))
                order.append(key)
            except ValueError:
                keys[key] = False
        for key, ok in zip(order, free_mask(paths) if paths else []):
            keys[key] = bool(ok)
    free = [keys[(0, j, c, i, w)] and keys[(1, j, c, i, v)] for _, j, _, c, _, w, v, _, i in rows]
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
    for _ in range(32 if todo.size else 0):
        mid = 0.5 * (lo[todo] + hi[todo])
        f = feasible(mid, [good[k] for k in todo])
        lo[todo] = np.where(f, mid, lo[todo])
        hi[todo] = np.where(f, hi[todo], mid)
    xs[todo] = lo[todo]
    out = []
    bounded = set(todo.tolist())
    relaxed = False                       # the cheapest bounded touch that relaxes is kept (order: by grid cost)
    for k, r in enumerate(good):
        _, j, g, c, _, _, _, _, _ = r
        x = float(xs[k] % g.length)
        pr = pieces([x], [r])[0]
        if pr is None:
            continue
        vert = Vertex(j, round(x, 12), c)
        out.append(Candidate("I", vert, pr[0].simplified(tol=1e-12 * b), "E9"))
        out.append(Candidate("G", vert, pr[1].simplified(tol=1e-12 * b), "E9"))
        if scene is not None and k in bounded and not relaxed:
            more = _two_touches(q0, q1, j, g, c, x, r[5], pr, b, free_mask, scene)
            relaxed = bool(more)
            out += more
    return out


def _words_free(words: np.ndarray, starts: np.ndarray, ends: np.ndarray, b: float, free_segments) -> np.ndarray:
    """Whether RS candidate ``words[k]`` from ``starts[k]`` to ``ends[k]`` is free (False where it does not exist).

    The segment amounts come from :func:`~mwr.reeds_shepp.candidate_amounts` and the
    junctions from the segment end formulas of :class:`mwr.path.Segment`, in numpy:
    the segments of :func:`~mwr.reeds_shepp.candidate_path`, checked by one
    ``free_segments`` call.
    """
    x, y, phi = to_local(starts, ends, b)
    am = candidate_amounts(words, x, y, phi)
    n_seg = _N_SEGMENTS[words]
    exists = np.all(np.isfinite(am) | (np.arange(5)[None, :] >= n_seg[:, None]), axis=1)
    q = starts.astype(float).copy()
    rows, kinds, amounts, seg_starts = [], [], [], []
    for col in range(5):
        live = np.nonzero(exists & (n_seg > col))[0]
        if not live.size:
            break
        kind = [CANDIDATES[w].kinds[col] for w in words[live]]
        a = am[live, col] * np.array([b if k == "S" else 1.0 for k in kind])
        seg_starts.append(q[live].copy())
        rows.append(live)
        kinds += kind
        amounts.append(a)
        turn = np.array([_TURN[k] for k in kind])
        rho = np.array([_PIVOT[k] for k in kind]) * b
        th = q[live, 2]
        straight = turn == 0.0
        d = turn * a
        chord = 2.0 * np.sin(0.5 * d)
        mid = th + 0.5 * d
        q[live, 0] += np.where(straight, a * np.cos(th), rho * chord * np.cos(mid))
        q[live, 1] += np.where(straight, a * np.sin(th), rho * chord * np.sin(mid))
        q[live, 2] = th + d
    free = exists.copy()
    if rows:
        owner = np.concatenate(rows)
        ok = free_segments(np.concatenate(seg_starts), kinds, np.concatenate(amounts))
        bad = owner[~ok]
        free[bad] = False
    return free


def _outside(q, cfg: np.ndarray, c: int, b: float, pairs: np.ndarray) -> np.ndarray:
    """(n, 44) mask: on the (grid row, word) ``pairs``, whether the word from q arrives at the grid
    configuration from outside ∂P (False elsewhere).

    A touch with heading class c has the obstacle on the left of the motion for c = +1 and
    on the right for c = −1. A last moving segment that swings about the wheel on the
    obstacle's side follows a circle of radius b < r, more curved than ∂P (κ ≤ 1/r), so
    just before the touch the centre is inside P: such words cannot touch. Straights and
    swings about the other wheel can.
    """
    out = np.zeros(pairs.shape, dtype=bool)
    i, w = np.nonzero(pairs)
    if not i.size:
        return out
    amounts = _amounts_of(w, q, cfg[i], b)
    moving = (np.abs(amounts) > 1e-12) & (np.arange(5)[None, :] < _N_SEGMENTS[w][:, None])
    last = np.where(moving.any(axis=1), 4 - np.argmax(moving[:, ::-1], axis=1), -1)
    inner = ord("L" if c == 1 else "R")
    kind = np.where(last >= 0, _KIND_TABLE[w, np.maximum(last, 0)], inner)
    out[i, w] = kind != inner
    return out


_KIND_TABLE = np.array([[ord(k) for k in cand.kinds.ljust(5)] for cand in CANDIDATES])    # (44, 5) letter codes


def _two_touches(q0, q1, j, g, c, x, w, pieces, b, free_mask, scene) -> list[Candidate]:
    """Relax a touch fixed by a second contact: three RS pieces q0 → T1 → T2 → q1, both touches moved.

    T1 = (γ_j(s1), τ_j(s1) [+ π]) is the touch at ``x``; T2 the second contact, found on the
    goal piece by :func:`split_at_touches` (obstacle k, arc length s2, class c2 from the
    heading there). With the words fixed (w to T1; u, v the cheapest candidates T1 → T2
    and q1 → T2 at the start), Φ(s1, s2) = F_w + H_u + G_v is minimised by Nelder–Mead
    (scipy, xatol 1e-11, fatol 1e-15; approximate to that tolerance); where the minimiser
    is not free, the best free point on the segment from the start is kept (bisection on
    the exact check, 32 halvings). Returned when cheaper than the two-piece touch.
    """
    tail = pieces[1].reversed()
    full = Path(pieces[0].start, pieces[0].segments + tail.segments, b)
    cut, touch = split_at_touches(full, scene.obstacles, scene.robot.r)
    q = cut.junctions
    later = sorted(t for t in touch if np.hypot(*(q[t][:2] - np.asarray(pieces[0].end[:2]))) > 1e-6)
    if not later:
        return []
    p2 = q[later[0]]
    k, _ = scene.nearest_boundary(p2)
    gk = scene.grown(k)
    s2, _ = gk.nearest(p2[:2])
    s2 = float(s2)
    c2 = 1 if math.cos(p2[2] - float(gk.heading(s2))) > 0 else -1

    def cfg(bd, s, cc):
        return boundary_configs(bd, s, cc)[0]

    T1, T2 = cfg(g, x, c), cfg(gk, s2, c2)
    u = int(np.nanargmin(candidate_costs(T1, T2, b)[0]))
    v = int(np.nanargmin(candidate_costs(q1, T2, b)[0]))
    one = np.array([0])

    def phi(z):
        a, e = cfg(g, z[0], c), cfg(gk, z[1], c2)
        val = (_costs_of(one + w, q0, a[None], b) + _costs_of(one + u, a, e[None], b)
               + _costs_of(one + v, q1, e[None], b))[0]
        return float(val) if np.isfinite(val) else math.inf

    start = np.array([x, s2])
    base = phi(start)
    if not math.isfinite(base):
        return []
    res = minimize(phi, start, method="Nelder-Mead",
                   options={"xatol": 1e-11, "fatol": 1e-15, "maxiter": 600,
                            "initial_simplex": start + np.array([[0.0, 0.0], [1e-3, 0.0], [0.0, 1e-3]])})

    def paths(z):
        a, e = cfg(g, z[0], c), cfg(gk, z[1], c2)
        try:
            return (candidate_path(w, q0, a, b), candidate_path(u, a, e, b), candidate_path(v, q1, e, b))
        except ValueError:
            return None

    def free(z):
        ps = paths(z)
        return ps is not None and bool(np.all(free_mask(list(ps))))

    z = res.x
    if not free(z):
        lo, hi = 0.0, 1.0
        for _ in range(32):
            mid = 0.5 * (lo + hi)
            if free(start + mid * (res.x - start)):
                lo = mid
            else:
                hi = mid
        z = start + lo * (res.x - start)
    if not free(z) or phi(z) >= base - 1e-12:
        return []
    pa, pm, pc = paths(z)
    v1 = Vertex(j, round(float(z[0] % g.length), 12), c)
    v2 = Vertex(k, round(float(z[1] % gk.length), 12), c2)
    tol = 1e-12 * b
    return [Candidate("I", v1, pa.simplified(tol=tol), "E9"), Candidate(v1, v2, pm.simplified(tol=tol), "E9"),
            Candidate("G", v2, pc.simplified(tol=tol), "E9")]


def split_at_touches(path: Path, obstacles, r: float, tol: float = 1e-9) -> tuple[Path, set]:
    """The path with its primitive segments cut where they touch an obstacle inside (E9 touches).

    A touch is a minimum of the clearance to one obstacle that is ≤ ``tol`` at an interior
    point of a segment (away from its ends by more than 1e-9 of its duration); returns
    the cut path and the indices of the junctions that are touches.
    """
    q = path.junctions
    prim = [k for k, seg in enumerate(path.segments) if isinstance(seg, Segment) and seg.kind != "P"]
    cuts: dict = {}
    if prim:
        starts = np.array([q[k] for k in prim])
        kinds = [path.segments[k].kind for k in prim]
        amounts = np.array([path.segments[k].amount for k in prim])
        # only obstacles whose box, grown by r, meets a box around a segment's trace can be touched
        # by it (a swing's trace stays within b of its pivot, which is within b of both ends)
        lo = np.minimum(starts[:, :2], np.array([q[k + 1][:2] for k in prim])) - 2 * path.b
        hi = np.maximum(starts[:, :2], np.array([q[k + 1][:2] for k in prim])) + 2 * path.b
        for ob in obstacles:
            x0, y0, x1, y1 = ob.bounding_box()
            near = ((lo[:, 0] <= x1 + r + tol) & (hi[:, 0] >= x0 - r - tol) &
                    (lo[:, 1] <= y1 + r + tol) & (hi[:, 1] >= y0 - r - tol))
            if not np.any(near):
                continue
            idx = np.nonzero(near)[0]
            res = batch_clearance(starts[idx], [kinds[i] for i in idx], amounts[idx], path.b, [ob], r,
                                  contact=False)
            for k, m, f in zip((prim[i] for i in idx), res.min_clearance, res.fraction):
                if m <= tol and 1e-9 < f < 1 - 1e-9:
                    cuts.setdefault(k, set()).add(float(f))
    if not cuts:
        return path, set()
    segs, touch = [], set()
    for k, seg in enumerate(path.segments):
        if k not in cuts:
            segs.append(seg)
            continue
        prev = 0.0
        for f in sorted(cuts[k]):
            segs.append(Segment(seg.kind, (f - prev) * seg.amount))
            touch.add(len(segs))
            prev = f
        segs.append(Segment(seg.kind, (1.0 - prev) * seg.amount))
    return Path(path.start, tuple(segs), path.b), touch
