"""E5 start and goal edges by the first-variation condition
(docs/theory.md, "Jump points and the paper's lemmas"; the paper's §V).

For a terminal configuration q (the start, or the goal read backwards) and a boundary
∂P_j, let ``F_w(s)`` be the cost of RS candidate w (one of the 44 of
:data:`mwr.reeds_shepp.CANDIDATES`) from q to the boundary configuration
``(γ(s), τ(s))`` or ``(γ(s), τ(s) + π)`` (heading class c = ±1). A free piece that
reaches ∂P_j at s and then follows it in the direction σ = ±1 costs
``F_w(s) − σ s + const``; moving the jump point is a feasible variation, so at an
optimal jump point ``g_σ(s) = F_w(s) − σ s`` is stationary — ``F_w'(s) = σ``, the
jump condition of §5 — and, the variation being two-sided, a local minimum. The
jump points are therefore the local minima of g_σ for every (w, c, σ). This one
construction covers every arrival shape of E5 (``C S`` tangents,
``C|C_{π/2} S``, k > 1 swing arrivals, and longer words), generic over the shape:
it needs only ``point(s)`` and ``heading(s)`` of the grown boundary.

Approximate, stated: the minima are *bracketed* on a grid of spacing ≤ b/8 along ∂P
(|∂P|/MAX_GRID_POINTS on a boundary longer than MAX_GRID_POINTS·b/8, :data:`MAX_GRID_POINTS`;
two minima of one g_σ closer than the spacing can merge, and a minimum whose basin is
narrower than the grid is missed) and *refined* by Brent's method (golden section with
parabolic steps, :func:`_brent_min`) to a bracket
of 1e-7·(1 + |∂P|); on a smooth minimum the cost error is then ~1e-14 (quadratic in
the position error) and the jump conditions hold to ~1e-7. A minimum on a kink of F_w
(one of the word's segments passing through zero, e.g. the ``C S`` arrival inside the
``C S C`` word) is then moved onto the kink by false position (Illinois) on that
segment's amount, to rounding (1e-14). Minima at a discontinuity
of F_w (its formula's angle wrapping) are rejected. A touch point (a free piece
through a jump point with no boundary travel) is a one-sided minimum of both g_+ and
g_−, which the grid need not bracket; it is reached through two nearby vertices
joined by E4 when both terminals bracket it.
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry.boundary import GrownBoundary
from ..reeds_shepp import CANDIDATES, candidate_amounts, candidate_costs, candidate_path, free_distance, to_local
from .edges import Candidate, CandidatePool, Vertex
from .geodesic import geodesic_to_boundary

__all__ = ["MAX_GRID_POINTS", "grid_size", "grid_capped", "boundary_grid", "boundary_configs", "terminal_jump_edges", "jump_edges", "jump_pool", "grid_costs",
           "refine_minima"]

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
_EPS = float(np.finfo(float).eps)
_KINK_AFTER = 12          # Brent steps before the rows still running are tried as minima on a kink
_KINK_AFTER_START = 8     # the same from a parabola through three known points (smooth minima converge sooner)


MAX_GRID_POINTS = 50_000
"""Cap on the points of one boundary grid (:func:`boundary_grid`): about 300 MB of candidate costs at the cap.

A boundary longer than MAX_GRID_POINTS·b/per_b (6250 b for the jump grid at b/8, 3125 b
for the equal-angle seeds at b/16) gets exactly MAX_GRID_POINTS points, evenly: the
spacing is then |∂P|/MAX_GRID_POINTS, coarser than b/per_b. The bracketing the grid
exists for is then that coarser (two minima closer than the spacing can merge, a basin
narrower than it can be missed); the planner reports the spacing it had wherever the
cap bound (``Plan.counts["grid_spacing"]``, ``Certificate.grid_spacing``).
"""


def grid_size(length: float, b: float, per_b: int = 8, minimum: int = 64) -> int:
    """Points of the grid of :func:`boundary_grid` on a boundary of this length: ⌈per_b·L/b⌉ (≥ ``minimum``),
    at most :data:`MAX_GRID_POINTS`."""
    ratio = per_b * length / b
    if not (math.isfinite(ratio) and ratio < MAX_GRID_POINTS):
        return max(minimum, MAX_GRID_POINTS)
    return max(minimum, math.ceil(ratio))


def grid_capped(length: float, b: float, per_b: int = 8, minimum: int = 64) -> bool:
    """Whether :data:`MAX_GRID_POINTS` binds: the grid's spacing L/n is then larger than b/per_b."""
    return length / grid_size(length, b, per_b, minimum) > b / per_b


def boundary_grid(bj: GrownBoundary, b: float, per_b: int = 8, minimum: int = 64) -> np.ndarray:
    """Uniform arc-length grid on ∂P: n = :func:`grid_size` points, spacing |∂P|/n.

    The spacing is ≤ b/``per_b`` unless the cap :data:`MAX_GRID_POINTS` binds
    (:func:`grid_capped`); then it is |∂P|/MAX_GRID_POINTS.
    """
    n = grid_size(bj.length, b, per_b, minimum)
    return np.arange(n) * (bj.length / n)


def boundary_configs(bj: GrownBoundary, s, c: int) -> np.ndarray:
    """(n, 3) configurations (γ(s), τ(s)) for c = +1 or (γ(s), τ(s) + π) for c = −1."""
    out = bj.pose(np.atleast_1d(np.asarray(s, dtype=float)))
    if c != 1:
        out[:, 2] += math.pi
    return out


def _configs(boundaries: list, which: np.ndarray, s: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Rows (γ_k(s), τ_k(s) [+ π where c = −1]) for boundary ``boundaries[which[i]]``: one pose call per boundary."""
    out = np.empty((len(s), 3))
    for k in np.unique(which):
        m = which == k
        out[m] = boundaries[k].pose(s[m])
    out[c != 1, 2] += math.pi
    return out


def _grid_poses(bj: GrownBoundary, b: float) -> tuple[np.ndarray, np.ndarray]:
    """The grid of :func:`boundary_grid` and its poses, kept with the boundary (it depends on b only)."""
    key = ("jump grid", b)
    hit = bj._memo.get(key)
    if hit is None:
        s = boundary_grid(bj, b)
        hit = bj._memo[key] = (s, bj.pose(s))
    return hit


def _costs_of(index: np.ndarray, q, configs: np.ndarray, b: float) -> np.ndarray:
    """Cost of candidate ``index[i]`` from q (one configuration, or one per row) to ``configs[i]`` (NaN: none)."""
    amounts = _amounts_of(index, q, configs, b)
    n_segments = _N_SEGMENTS[index]
    used = np.arange(amounts.shape[1])[None, :] < n_segments[:, None]     # padding columns count 0
    return b * np.where(used, np.abs(amounts), 0.0).sum(axis=1)


def _amounts_of(index: np.ndarray, q, configs: np.ndarray, b: float) -> np.ndarray:
    """(m, 5) unit-radius segment amounts of candidate ``index[i]`` to ``configs[i]`` (NaN-padded)."""
    q = np.asarray(q, dtype=float)
    x, y, phi = to_local(q if q.ndim == 2 else q[None, :], configs, b)
    return candidate_amounts(index, np.broadcast_to(x, len(index)), np.broadcast_to(y, len(index)),
                             np.broadcast_to(phi, len(index)))


_N_SEGMENTS = np.array([len(cand.kinds) for cand in CANDIDATES], dtype=int)


def _illinois(f, lo: np.ndarray, hi: np.ndarray, flo: np.ndarray, fhi: np.ndarray,
              zero: float = 1e-14) -> tuple[np.ndarray, np.ndarray]:
    """Roots of f in brackets [lo, hi] (lo < hi) with f(lo)·f(hi) < 0: the Illinois variant of false position, vectorised.

    ``f(x, rows)`` evaluates the rows ``rows`` at ``x``. A row stops where |f| ≤ ``zero``
    (f is a segment amount of order one here: that is a zero to rounding, and the path
    drops the segment) or at a bracket of 4 ulp. Returns (root, f(root)); at a jump of
    f instead of a zero the root is the jump and its value is not small.
    """
    lo, hi, flo, fhi = (np.array(v, dtype=float) for v in (lo, hi, flo, fhi))
    root, froot = 0.5 * (lo + hi), np.full(len(lo), np.nan)
    act = np.arange(len(lo))
    side = np.zeros(len(lo))                  # which end was kept last (−1 lo, +1 hi)
    for _ in range(100):
        if act.size == 0:
            break
        a, z, fa, fz = lo[act], hi[act], flo[act], fhi[act]
        x = z - fz * (z - a) / (fz - fa)
        x = np.where((x > a) & (x < z), x, 0.5 * (a + z))
        fx = f(x, act)
        left = np.sign(fx) == np.sign(fa)
        keep_side = side[act]
        # Illinois: halve the value at the end kept twice in a row
        fz = np.where(left & (keep_side == 1), 0.5 * fz, fz)
        fa = np.where(~left & (keep_side == -1), 0.5 * fa, fa)
        lo[act], flo[act] = np.where(left, x, a), np.where(left, fx, fa)
        hi[act], fhi[act] = np.where(left, z, x), np.where(left, fz, fx)
        side[act] = np.where(left, 1, -1)
        root[act], froot[act] = x, fx
        width = hi[act] - lo[act]
        done = (np.abs(fx) <= zero) | (width <= 4 * np.finfo(float).eps * (1.0 + np.abs(x)))
        act = act[~done]
    return root, froot


def _snap_kinks(star, w, q, boundaries, which, c, b: float, h, lengths, skip=None) -> np.ndarray:
    """Move minima that sit on a kink of F_w (a segment passing through zero) onto the kink exactly.

    Golden section can leave such a minimum off the kink with a tiny segment (g is flat
    there to second order when the neighbouring segment takes over the motion); the kink
    is the root of that segment's amount, bracketed by ±100× the sliver (at least
    1e-6·(1 + |∂P|), at most half a grid step) and found by :func:`_illinois`, so the
    path loses the segment instead of keeping a sliver. Rows in ``skip`` are on a kink already.
    """
    amounts = _amounts_of(w, q, _configs(boundaries, which, star, c), b)
    col = np.nanargmin(np.where(np.isnan(amounts), np.inf, np.abs(amounts)), axis=1)
    rows = np.arange(len(star))
    tiny = np.abs(amounts[rows, col]) < 1e-4
    if skip is not None:
        tiny &= ~skip
    if not np.any(tiny):
        return star
    sel = np.nonzero(tiny)[0]
    delta = np.clip(100.0 * b * np.abs(amounts[sel, col[sel]]), 1e-6 * (1.0 + lengths[sel]), 0.5 * h[sel])
    qs = q[sel]

    def f(x, rows):
        cfg = _configs(boundaries, which[sel][rows], x, c[sel][rows])
        return _amounts_of(w[sel][rows], qs[rows], cfg, b)[np.arange(len(rows)), col[sel][rows]]

    every = np.arange(len(sel))
    lo, hi = star[sel] - delta, star[sel] + delta
    flo, fhi = f(lo, every), f(hi, every)
    ok = np.sign(flo) * np.sign(fhi) < 0
    out = star.copy()
    if np.any(ok):
        k = np.nonzero(ok)[0]
        root, _ = _illinois(lambda x, rows: f(x, k[rows]), lo[k], hi[k], flo[k], fhi[k])
        out[sel[k]] = root
    return out


def _kink_minima(g, amounts, rows, a, z, tol):
    """Minima of g on a kink: for brackets [a, z] where a segment amount changes sign, the zero if g is V-shaped there.

    ``g(x, rows)`` and ``amounts(x, rows)`` (the (m, 5) segment amounts) evaluate the rows
    ``rows``. The zero is found by :func:`_illinois`; it is accepted where the amount
    vanishes there (< 1e-9, not an angle wrapping) and passes :func:`_lowest`.
    Returns (accepted mask, zeros).
    """
    both = amounts(np.r_[a, z], np.r_[rows, rows])
    am, zm = both[:len(rows)], both[len(rows):]
    change = np.isfinite(am) & np.isfinite(zm) & (np.sign(am) * np.sign(zm) < 0)
    score = np.where(change, np.abs(am) + np.abs(zm), np.inf)
    col = np.argmin(score, axis=1)
    k = np.nonzero(np.isfinite(score[np.arange(len(rows)), col]))[0]
    accept = np.zeros(len(rows), dtype=bool)
    root = np.full(len(rows), np.nan)
    if k.size == 0:
        return accept, root
    ck = col[k]
    r, fr = _illinois(lambda x, sub: amounts(x, rows[k[sub]])[np.arange(len(sub)), ck[sub]],
                      a[k], z[k], am[k, ck], zm[k, ck])
    good = (np.abs(fr) < 1e-9) & _lowest(g, rows[k], r, a[k], z[k], tol[k])
    accept[k[good]] = True
    root[k] = r
    return accept, root


def refine_minima(g, amounts, lo: np.ndarray, hi: np.ndarray, tol, corners=None,
                  start=None) -> tuple[np.ndarray, np.ndarray]:
    """Local minimisers of g in each bracket [lo, hi], where g is smooth or has V-shaped kinks.

    ``g(x, rows)`` is the objective and ``amounts(x, rows)`` the (m, 5) segment amounts of
    the RS word it is the cost of. Brent's method (:func:`_brent_min`) runs for 12 steps
    (``_KINK_AFTER``; 8 from the parabola of ``start``, ``_KINK_AFTER_START``); the rows
    still running then are mostly minima on a kink, where the parabolic steps do not
    help and golden section would need ~30 more steps: they
    are solved as the zero of a vanishing segment (:func:`_kink_minima`), else at a point
    given by ``corners(g, rows, a, z, tol) -> (accepted, points)`` (other kinks the caller
    knows), and only the rest by Brent to ``tol``. ``start``: three known points per row
    (:func:`_brent_min`). Returns (minimisers, on a kink).
    """
    tol = np.broadcast_to(np.asarray(tol, dtype=float), np.shape(lo))
    steps = _KINK_AFTER if start is None else _KINK_AFTER_START
    star, a, z, running, state = _brent_min(g, lo, hi, tol, iterations=steps, bracket=True, start=start)
    slow = np.nonzero(running)[0]
    on_kink = np.zeros(len(star), dtype=bool)
    if slow.size:
        accept, root = _kink_minima(g, amounts, slow, a[slow], z[slow], tol[slow])
        star[slow[accept]] = root[accept]
        on_kink[slow[accept]] = True
        rest = slow[~accept]
        if rest.size and corners is not None:
            accept, point = corners(g, rest, a[rest], z[rest], tol[rest])
            star[rest[accept]] = point[accept]
            on_kink[rest[accept]] = True
            rest = rest[~accept]
        if rest.size:                              # the others go on from where they were
            star[rest] = _brent_min(lambda x, rows: g(x, rest[rows]), None, None, tol[rest],
                                    state=tuple(t[rest] for t in state))
    return star, on_kink


def _lowest(g, rows, x, a, z, tol) -> np.ndarray:
    """Whether g(x) is no larger than g at ±``tol`` and ±a tenth of the bracket [a, z] from x, to rounding.

    The rounding allowance (1e-12 relative) matters on kinks of F_w, one side of which is
    often flat to second order (where the neighbouring segment takes over the motion).
    """
    t, t2 = tol, np.maximum(tol, 0.1 * (z - a))
    five = g(np.r_[x, x - t, x + t, x - t2, x + t2], np.tile(rows, 5)).reshape(5, -1)
    slack = 1e-12 * (1.0 + np.abs(five[0]))
    return np.isfinite(five[0]) & np.all(five[0] <= five[1:] + slack, axis=0)


def _junction_minima(g, rows, a, z, tol, boundaries, which):
    """Minima of g at a junction of ∂P's pieces inside the bracket [a, z] (where the curvature jumps).

    F_w depends on the heading τ(s), so its derivative jumps with τ' = κ where a flat of
    ∂P meets an arc: g can have a V-shaped minimum exactly there. The junction is taken
    where it lies in the bracket and passes :func:`_lowest`. Returns (accepted mask, points);
    the ``corners`` of :func:`refine_minima` for the jump points.
    """
    point = np.full(len(rows), np.nan)
    for k in np.unique(which[rows]):
        m = np.nonzero(which[rows] == k)[0]
        bj = boundaries[k]
        starts = bj._starts
        # junctions (periodic in s) in each bracket: the first one at or after a
        turn = np.floor(a[m] / bj.length)
        base = a[m] - turn * bj.length
        i = np.searchsorted(starts, base, side="left")
        nxt = np.where(i < len(starts), starts[np.minimum(i, len(starts) - 1)], bj.length + starts[0])
        cand = nxt + turn * bj.length
        point[m] = np.where((cand > a[m]) & (cand < z[m]) & (len(starts) > 1), cand, np.nan)
    k = np.nonzero(np.isfinite(point))[0]
    accept = np.zeros(len(rows), dtype=bool)
    if k.size:
        accept[k[_lowest(g, rows[k], point[k], a[k], z[k], tol[k])]] = True
    return accept, point


def _golden_min(f, lo: np.ndarray, hi: np.ndarray, tol) -> np.ndarray:
    """Vectorised golden-section search: a local minimiser of f in each bracket [lo, hi] (NaN = +∞).

    ``tol``: the final bracket width (a number, or one per bracket; the iteration count
    is set by the largest ratio of width to tolerance).
    """
    def g(x):
        v = f(x)
        return np.where(np.isnan(v), np.inf, v)
    a, z = lo.copy(), hi.copy()
    x1 = z - _GOLDEN * (z - a)
    x2 = a + _GOLDEN * (z - a)
    f1, f2 = g(x1), g(x2)
    tol = np.broadcast_to(np.asarray(tol, dtype=float), a.shape)
    ratio = float(np.max((z - a) / tol)) if len(a) else 1.0
    for _ in range(max(1, math.ceil(math.log(1.0 / max(ratio, 1.0)) / math.log(_GOLDEN)))):
        left = f1 <= f2
        a, z = np.where(left, a, x1), np.where(left, x2, z)
        n1 = np.where(left, z - _GOLDEN * (z - a), x2)
        n2 = np.where(left, x1, a + _GOLDEN * (z - a))
        fe = g(np.where(left, n1, n2))
        f1, f2 = np.where(left, fe, f2), np.where(left, f1, fe)
        x1, x2 = n1, n2
    return 0.5 * (a + z)


def _brent_min(f, lo: np.ndarray, hi: np.ndarray, tol, *, iterations: int = 200, bracket: bool = False,
               start=None, state=None):
    """Vectorised Brent minimisation (golden section with parabolic steps, as in ``fminbound``) in each bracket.

    ``f(x, rows)`` evaluates the rows ``rows`` at the points ``x`` (NaN = +∞). A row stops
    when its bracket is below ``tol`` (a number or one per row); rows still running are
    the only ones evaluated, so late iterations are cheap. A row also stops where its
    three best points are distinct and their values agree to 16 ulp: f is flat there to
    rounding, and the minimum value is known. Returns the best point found
    in each bracket (a local minimiser to ``tol`` where f is unimodal there). With
    ``bracket``, returns ``(x, a, z, running, state)``: also the current brackets, which
    rows had not converged after ``iterations`` steps, and the iteration's state, from
    which ``state=`` (its rows sliced) resumes them exactly (``lo``, ``hi`` unused then).
    ``start`` = (x, f(x), w, f(w), v, f(v)) starts from three known points (x the best,
    inside the bracket): the first step is then the parabola through them.
    """
    gold = 0.5 * (3.0 - math.sqrt(5.0))

    def F(xs, rows):
        val = np.asarray(f(xs, rows), dtype=float)
        return np.where(np.isnan(val), np.inf, val)

    if state is not None:
        a, z, x, w, v, fx, fw, fv, d, e = (np.array(t, dtype=float) for t in state)
    else:
        a, z = np.array(lo, dtype=float), np.array(hi, dtype=float)
        d = np.zeros(len(a))
        if start is None:
            x = a + gold * (z - a)
            w, v = x.copy(), x.copy()
            fx = F(x, np.arange(len(a)))
            fw, fv = fx.copy(), fx.copy()
            e = np.zeros(len(a))
        else:
            x, fx, w, fw, v, fv = (np.array(t, dtype=float) for t in start)
            fx, fw, fv = (np.where(np.isnan(t), np.inf, t) for t in (fx, fw, fv))
            e = z - a                             # a parabolic first step is allowed
    n = len(a)
    tol1 = np.broadcast_to(np.asarray(tol, dtype=float), (n,)) / 4.0
    act = np.arange(n)
    for _ in range(iterations):
        xm = 0.5 * (a[act] + z[act])
        t1 = tol1[act]
        t2 = 2.0 * t1
        run = np.abs(x[act] - xm) > t2 - 0.5 * (z[act] - a[act])
        # flat to rounding: three distinct best points whose values agree to 16 ulp
        fxa = fx[act]
        with np.errstate(invalid="ignore"):
            flat = ((w[act] != x[act]) & (v[act] != x[act]) & (v[act] != w[act]) & np.isfinite(fxa)
                    & (np.abs(fw[act] - fxa) <= 16 * _EPS * (1.0 + np.abs(fxa)))
                    & (np.abs(fv[act] - fxa) <= 16 * _EPS * (1.0 + np.abs(fxa))))
        run &= ~flat
        act, xm, t1, t2 = act[run], xm[run], t1[run], t2[run]
        if act.size == 0:
            break
        xa, wa, va = x[act], w[act], v[act]
        fxa, fwa, fva = fx[act], fw[act], fv[act]
        ea, da = e[act], d[act]
        aa, za = a[act], z[act]
        with np.errstate(invalid="ignore", over="ignore"):
            r = (xa - wa) * (fxa - fva)
            q = (xa - va) * (fxa - fwa)
            p = (xa - va) * q - (xa - wa) * r
            q = 2.0 * (q - r)
        p = np.where(q > 0, -p, p)
        q = np.abs(q)
        finite = np.isfinite(fxa) & np.isfinite(fwa) & np.isfinite(fva) & np.isfinite(p) & np.isfinite(q)
        para = (np.abs(ea) > t1) & finite & (np.abs(p) < np.abs(0.5 * q * ea)) & (p > q * (aa - xa)) & (p < q * (za - xa))
        with np.errstate(divide="ignore", invalid="ignore"):
            step_p = np.where(para, p / np.where(q > 0, q, 1.0), 0.0)
        up = xa + step_p
        near_end = para & (((up - aa) < t2) | ((za - up) < t2))
        step_p = np.where(near_end, np.copysign(t1, xm - xa), step_p)
        e_gold = np.where(xa >= xm, aa - xa, za - xa)
        new_e = np.where(para, da, e_gold)
        new_d = np.where(para, step_p, gold * e_gold)
        u = np.where(np.abs(new_d) >= t1, xa + new_d, xa + np.copysign(t1, new_d))
        fu = F(u, act)
        better = fu <= fxa
        # bracket
        a[act] = np.where(better, np.where(u >= xa, xa, aa), np.where(u < xa, u, aa))
        z[act] = np.where(better, np.where(u >= xa, za, xa), np.where(u < xa, za, u))
        # the three best points
        case_w = ~better & ((fu <= fwa) | (wa == xa))
        case_v = ~better & ~case_w & ((fu <= fva) | (va == xa) | (va == wa))
        v[act] = np.where(better, wa, np.where(case_w, wa, np.where(case_v, u, va)))
        fv[act] = np.where(better, fwa, np.where(case_w, fwa, np.where(case_v, fu, fva)))
        w[act] = np.where(better, xa, np.where(case_w, u, wa))
        fw[act] = np.where(better, fxa, np.where(case_w, fu, fwa))
        x[act] = np.where(better, u, xa)
        fx[act] = np.where(better, fu, fxa)
        d[act], e[act] = new_d, new_e
    else:
        if bracket:
            xm = 0.5 * (a[act] + z[act])
            act = act[np.abs(x[act] - xm) > 2.0 * tol1[act] - 0.5 * (z[act] - a[act])]
    if bracket:
        running = np.zeros(n, dtype=bool)
        running[act] = True
        return x, a, z, running, (a, z, x, w, v, fx, fw, fv, d, e)
    return x


def terminal_jump_edges(name: str, q, j: int, bj: GrownBoundary, b: float, *, other=None,
                        bound: float = math.inf) -> list[Candidate]:
    """E5 candidates from q to jump points on ∂P_j: local minima of F_w(s) ∓ s (module docstring).

    Returns one :class:`Candidate` per (word, heading class, direction, minimum), the
    path running from q to the boundary vertex; collision is checked by the caller.
    With ``other`` (the position of the other terminal) and ``bound`` (the cost of a
    known path), minima that cannot lie on a cheaper path are skipped: a path through
    the jump point costs at least F_w(s) + the length of the shortest curve from γ(s) to
    ``other`` around P_j (:func:`~mwr.graph.geodesic.geodesic_to_boundary`; the rest of the
    path is at least as long as its centre's trace) or, where ``other`` is a configuration
    and ``bound`` finite, F_w(s) + the RS distance from the vertex to it (:func:`_free_rest`),
    whichever is larger; F_w at the minimum is within one grid step h (the slope bound
    of g) of its grid value, and both rests change by at most h. One task of :func:`jump_edges`.
    """
    return jump_edges([(name, q, j, bj, other)], b, bound=bound)


def grid_costs(pairs, b: float, cache: dict | None = None) -> list[np.ndarray]:
    """For (q, ∂P, c) triples: the (n, 44) costs of every RS candidate from q to the jump grid's configurations.

    All triples in one :func:`~mwr.reeds_shepp.candidate_costs` call; ``cache`` (a dict the
    caller keeps for one query) returns triples computed before.
    """
    cache = {} if cache is None else cache
    todo, blocks = [], []
    for q, bj, c in pairs:
        key = (tuple(float(v) for v in q), id(bj), c)
        if key not in cache and key not in todo:
            todo.append(key)
            pose = _grid_poses(bj, b)[1]
            blocks.append((np.asarray(q, dtype=float), pose if c == 1 else pose + np.array([0.0, 0.0, math.pi])))
    if todo:
        Q = np.concatenate([np.broadcast_to(q, (len(cfg), 3)) for q, cfg in blocks])
        C = np.concatenate([cfg for _, cfg in blocks])
        costs = candidate_costs(Q, C, b)
        start = 0
        for key, (_, cfg) in zip(todo, blocks):
            cache[key] = costs[start:start + len(cfg)]
            start += len(cfg)
    return [cache[(tuple(float(v) for v in q), id(bj), c)] for q, bj, c in pairs]


def jump_edges(tasks, b: float, *, bound: float = math.inf, cache: dict | None = None) -> list[Candidate]:
    """:func:`terminal_jump_edges` for many (name, q, j, ∂P_j, other) tasks at once.

    The grids, the Brent refinement and the kink snapping run on all tasks'
    minima together (one pose evaluation per boundary and one RS formula evaluation
    per word per step), which is what makes a query fast with many obstacles.
    ``cache`` keeps the grid costs for :func:`~mwr.graph.touches.touch_edges`.
    """
    pool = jump_pool(tasks, b, bound=bound, cache=cache)
    return pool.build(np.arange(len(pool)))


def jump_pool(tasks, b: float, *, bound: float = math.inf, cache: dict | None = None) -> CandidatePool:
    """:func:`jump_edges` as a :class:`~mwr.graph.edges.CandidatePool`: the paths are built on demand.

    The costs come from the word's amounts at the jump point (the same formulas, in
    numpy), and duplicates — the same motion to the same vertex from the same task —
    are merged on them, as the paths would be.
    """
    boundaries, slot = [], {}
    for _, _, j, bj, _ in tasks:
        if id(bj) not in slot:
            slot[id(bj)] = len(boundaries)
            boundaries.append(bj)
    costs = iter(grid_costs([(q, bj, c) for _, q, _, bj, _ in tasks for c in (1, -1)], b, cache))
    rows = []                   # per minimum: task, boundary slot, c, sigma, base s, word, h, cost + rest there
    for t, (name, q, j, bj, other) in enumerate(tasks):
        s, pose = _grid_poses(bj, b)
        n, h = len(s), bj.length / len(s)
        rest = np.zeros(n) if other is None else geodesic_to_boundary(bj, other, s, pose)
        for c in (1, -1):
            cost = next(costs)                                         # (n, 44)
            nxt = np.roll(cost, -1, axis=0)
            prv = np.roll(cost, 1, axis=0)
            feasible = cost + rest[:, None] - 2 * h <= bound
            for sigma in (1.0, -1.0):
                d_next = nxt - cost - sigma * h          # g(s_{i+1}) − g(s_i)
                d_prev = cost - prv - sigma * h          # g(s_i) − g(s_{i−1})
                i, w = np.nonzero((d_prev < 0) & (d_next >= 0) & feasible)
                if len(i):
                    rows.append((np.full(len(i), t), np.full(len(i), slot[id(bj)]), np.full(len(i), c),
                                 np.full(len(i), sigma), s[i], w, np.full(len(i), h), cost[i, w], rest[i], i,
                                 prv[i, w] + sigma * h, nxt[i, w] - sigma * h))
    if not rows:
        return CandidatePool.of([])
    task, which, c, sigma, base, w, h, f_grid, geo, grid_i, g_prev, g_next = (np.concatenate(col) for col in zip(*rows))
    if math.isfinite(bound):
        keep = _free_rest_keep(tasks, b, task, c, grid_i, f_grid, geo, h, bound)
        if not np.any(keep):
            return CandidatePool.of([])
        task, which, c, sigma, base, w, h, f_grid, g_prev, g_next = (
            x[keep] for x in (task, which, c, sigma, base, w, h, f_grid, g_prev, g_next))
    q = np.array([tasks[t][1] for t in task], dtype=float)
    lengths = np.array([boundaries[k].length for k in which])
    tol = 1e-7 * (1.0 + lengths)

    def g_rows(x, rows):
        return _costs_of(w[rows], q[rows], _configs(boundaries, which[rows], x, c[rows]), b) - sigma[rows] * (x - base[rows])

    def amounts(x, rows):
        return _amounts_of(w[rows], q[rows], _configs(boundaries, which[rows], x, c[rows]), b)

    # g on the grid is known at s_i and its neighbours: Brent starts with the parabola through them
    lower = g_prev <= g_next
    start = (base, f_grid, np.where(lower, base - h, base + h), np.where(lower, g_prev, g_next),
             np.where(lower, base + h, base - h), np.where(lower, g_next, g_prev))
    star, on_kink = refine_minima(g_rows, amounts, base - h, base + h, tol,
                                  lambda g, rows, a, z, t: _junction_minima(g, rows, a, z, t, boundaries, which), start)
    star = _snap_kinks(star, w, q, boundaries, which, c, b, h, lengths, skip=on_kink)
    eps = 1e-7 * (1.0 + lengths)
    three = g_rows(np.r_[star, star + eps, star - eps], np.tile(np.arange(len(star)), 3)).reshape(3, -1)
    g0 = three[0]
    jump = np.maximum(np.abs(three[1] - g0), np.abs(three[2] - g0))
    inside = (np.abs(star - base) < h - 2 * tol) & np.isfinite(g0) & (jump < 1e3 * eps)
    keep = np.nonzero(inside)[0]
    s_end = np.mod(star[keep], lengths[keep])
    ends = _configs(boundaries, which[keep], s_end, c[keep])
    amounts = _amounts_of(w[keep], q[keep], ends, b)
    cost = b * np.where(np.isnan(amounts), 0.0, np.abs(amounts)).sum(axis=1)
    found: dict = {}                 # one candidate per (task, class, position, motion): the cheapest
    for i, k in enumerate(keep):
        key = (int(task[k]), int(c[k]), round(float(s_end[i]) * 1e6 / b),
               _motion_key(CANDIDATES[int(w[k])].kinds, amounts[i], b))
        old = found.get(key)
        if old is None or cost[i] < cost[old]:
            found[key] = i
    chosen = np.array(list(found.values()), dtype=int)

    def build(sel):
        out = []
        for i in chosen[np.asarray(sel, dtype=int)]:
            k = keep[i]
            name, qk, j, _, _ = tasks[task[k]]
            path = candidate_path(int(w[k]), qk, ends[i], b).simplified(tol=1e-12 * b)
            out.append(Candidate(name, Vertex(j, round(float(s_end[i]), 12), int(c[k])), path, "E5"))
        return out
    return CandidatePool(q[keep[chosen]], ends[chosen], cost[chosen], np.full(len(chosen), "E5", dtype=object), build)


def _free_rest_keep(tasks, b: float, task, c, grid_i, f_grid, geo, h, bound: float) -> np.ndarray:
    """Which grid minima survive the RS bound: F_w(s_i) + max(geodesic, d_RS(vertex, other)) − 2h ≤ ``bound``.

    The rest of a path through a jump vertex costs at least the obstacle-free optimum
    from the vertex's configuration to the other terminal (RS distance, symmetric under
    time reversal), and that distance changes by at most |Δs| along ∂P, where the
    boundary motion costs |Δs| (b·κ ≤ b/r < 1): it tightens the geodesic bound ``geo``
    with the same slack. Rows whose ``other`` is only a position are kept. One RS call
    for the rows' distinct grid vertices.
    """
    keep = np.ones(len(task), dtype=bool)
    full = np.array([tasks[t][4] is not None and len(tasks[t][4]) == 3 for t in task])
    if not np.any(full):
        return keep
    at = np.nonzero(full)[0]
    uniq, inv = np.unique(np.stack([task[at], c[at], grid_i[at]], axis=1), axis=0, return_inverse=True)
    cfg = np.array([_grid_poses(tasks[t][3], b)[1][i] + (0.0, 0.0, 0.0 if cc == 1 else math.pi) for t, cc, i in uniq])
    other = np.array([tasks[t][4] for t, _, _ in uniq], dtype=float)
    d = free_distance(cfg, other, b)[inv.ravel()]
    keep[at] = f_grid[at] + np.maximum(geo[at], d) - 2 * h[at] <= bound
    return keep


def _motion_key(kinds: str, amounts: np.ndarray, b: float) -> tuple:
    """The segments of the word's path after ``Path.simplified(tol=1e-12·b)``, rounded (those above 1e-9)."""
    segs: list = []
    for kind, a in zip(kinds, amounts):
        amount = float(a) * (b if kind == "S" else 1.0)
        if abs(amount) <= 1e-12 * b:
            continue
        if segs and segs[-1][0] == kind and (segs[-1][1] >= 0) == (amount >= 0):
            segs[-1][1] += amount
        else:
            segs.append([kind, amount])
    return tuple((kind, round(a * 1e6)) for kind, a in segs if abs(a) > 1e-9)
