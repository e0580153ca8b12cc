"""E5 start and goal edges by the first-variation condition (MATH.md §5–6).

For a terminal configuration q (the start, or the goal read backwards) and a boundary
∂P_j, let ``F_w(s)`` be the cost of RS candidate w (one of the 44 of
:data:`mwr.reeds_shepp.CANDIDATES`) from q to the boundary configuration
``(γ(s), τ(s))`` or ``(γ(s), τ(s) + π)`` (heading class c = ±1). A free piece that
reaches ∂P_j at s and then follows it in the direction σ = ±1 costs
``F_w(s) − σ s + const``; moving the jump point is a feasible variation, so at an
optimal jump point ``g_σ(s) = F_w(s) − σ s`` is stationary — ``F_w'(s) = σ``, the
jump condition of §5 — and, the variation being two-sided, a local minimum. The
jump points are therefore the local minima of g_σ for every (w, c, σ). This one
construction covers every arrival shape of MATH.md §6 E5 (``C S`` tangents,
``C|C_{π/2} S``, k > 1 swing arrivals, and longer words), generic over the shape:
it needs only ``point(s)`` and ``heading(s)`` of the grown boundary.

Approximate, stated: the minima are *bracketed* on a grid of spacing ≤ b/8 along ∂P
(two minima of one g_σ closer than that can merge, and a minimum whose basin is
narrower than the grid is missed) and *refined* by golden-section search to a bracket
of 1e-7·(1 + |∂P|); on a smooth minimum the cost error is then ~1e-14 (quadratic in
the position error) and the jump conditions hold to ~1e-7. A minimum on a kink of F_w
(one of the word's segments passing through zero, e.g. the ``C S`` arrival inside the
``C S C`` word) is then moved onto the kink by bisection on that segment's amount, to
rounding. Minima at a discontinuity
of F_w (its formula's angle wrapping) are rejected. A touch point (a free piece
through a jump point with no boundary travel) is a one-sided minimum of both g_+ and
g_−, which the grid need not bracket; it is reached through two nearby vertices
joined by E4 when both terminals bracket it.
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry.boundary import GrownBoundary
from ..reeds_shepp import CANDIDATES, _NumpyOps, _evaluate, candidate_costs, candidate_path, to_local
from .edges import Candidate, Vertex

__all__ = ["boundary_grid", "boundary_configs", "terminal_jump_edges"]

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def boundary_grid(bj: GrownBoundary, b: float, per_b: int = 8, minimum: int = 64) -> np.ndarray:
    """Uniform arc-length grid on ∂P with spacing ≤ b/``per_b`` (at least ``minimum`` points)."""
    n = max(minimum, math.ceil(per_b * bj.length / b))
    return np.arange(n) * (bj.length / n)


def boundary_configs(bj: GrownBoundary, s, c: int) -> np.ndarray:
    """(n, 3) configurations (γ(s), τ(s)) for c = +1 or (γ(s), τ(s) + π) for c = −1."""
    out = bj.pose(np.atleast_1d(np.asarray(s, dtype=float)))
    if c != 1:
        out[:, 2] += math.pi
    return out


def _costs_of(index: np.ndarray, q, configs: np.ndarray, b: float) -> np.ndarray:
    """Cost of candidate ``index[i]`` from q to ``configs[i]`` (NaN where it does not exist)."""
    amounts = _amounts_of(index, q, configs, b)
    n_segments = np.array([len(CANDIDATES[w].kinds) for w in index], dtype=int)
    used = np.arange(amounts.shape[1])[None, :] < n_segments[:, None]     # padding columns count 0
    return b * np.where(used, np.abs(amounts), 0.0).sum(axis=1)


def _amounts_of(index: np.ndarray, q, configs: np.ndarray, b: float) -> np.ndarray:
    """(m, 5) unit-radius segment amounts of candidate ``index[i]`` to ``configs[i]`` (NaN-padded)."""
    x, y, phi = to_local(np.asarray(q, dtype=float)[None, :], configs, b)
    out = np.full((len(index), 5), np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        for w in np.unique(index):
            m = index == w
            for col, a in enumerate(_evaluate(_NumpyOps, CANDIDATES[w], x[m], y[m], phi[m])):
                out[m, col] = a
    return out


def _snap_kinks(star: np.ndarray, w: np.ndarray, q, bj: GrownBoundary, c: int, b: float, h: float) -> np.ndarray:
    """Move minima that sit on a kink of F_w (a segment passing through zero) onto the kink exactly.

    Golden section can leave such a minimum off the kink with a tiny segment (g is flat
    there to second order when the neighbouring segment takes over the motion); the kink
    is the root of that segment's amount, found by bisection on a bracket of ±100× the
    sliver (at least 1e-6·(1 + |∂P|), at most half a grid step) to the rounding level,
    so the path loses the segment instead of keeping a sliver.
    """
    amounts = _amounts_of(w, q, boundary_configs(bj, star, c), b)
    col = np.nanargmin(np.where(np.isnan(amounts), np.inf, np.abs(amounts)), axis=1)
    rows = np.arange(len(star))
    tiny = np.abs(amounts[rows, col]) < 1e-4
    if not np.any(tiny):
        return star
    sel = np.nonzero(tiny)[0]
    delta = np.clip(100.0 * b * np.abs(amounts[sel, col[sel]]), 1e-6 * (1.0 + bj.length), 0.5 * h)

    def f(x):
        return _amounts_of(w[sel], q, boundary_configs(bj, x, c), b)[np.arange(len(sel)), col[sel]]

    lo, hi = star[sel] - delta, star[sel] + delta
    flo, fhi = f(lo), f(hi)
    ok = np.sign(flo) * np.sign(fhi) < 0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        left = np.sign(fm) == np.sign(flo)
        lo, flo = np.where(left, mid, lo), np.where(left, fm, flo)
        hi = np.where(left, hi, mid)
    out = star.copy()
    out[sel[ok]] = 0.5 * (lo + hi)[ok]
    return out


def _golden_min(f, lo: np.ndarray, hi: np.ndarray, tol: float) -> np.ndarray:
    """Vectorised golden-section search: a local minimiser of f in each bracket [lo, hi] (NaN = +∞)."""
    def g(x):
        v = f(x)
        return np.where(np.isnan(v), np.inf, v)
    a, z = lo.copy(), hi.copy()
    x1 = z - _GOLDEN * (z - a)
    x2 = a + _GOLDEN * (z - a)
    f1, f2 = g(x1), g(x2)
    width = float(np.max(z - a)) if len(a) else tol
    for _ in range(max(1, math.ceil(math.log(tol / max(width, tol)) / math.log(_GOLDEN)))):
        left = f1 <= f2
        a, z = np.where(left, a, x1), np.where(left, x2, z)
        n1 = np.where(left, z - _GOLDEN * (z - a), x2)
        n2 = np.where(left, x1, a + _GOLDEN * (z - a))
        fe = g(np.where(left, n1, n2))
        f1, f2 = np.where(left, fe, f2), np.where(left, f1, fe)
        x1, x2 = n1, n2
    return 0.5 * (a + z)


def terminal_jump_edges(name: str, q, j: int, bj: GrownBoundary, b: float, *, other=None,
                        bound: float = math.inf) -> list[Candidate]:
    """E5 candidates from q to jump points on ∂P_j: local minima of F_w(s) ∓ s (module docstring).

    Returns one :class:`Candidate` per (word, heading class, direction, minimum), the
    path running from q to the boundary vertex; collision is checked by the caller.
    With ``other`` (the position of the other terminal) and ``bound`` (the cost of a
    known path), minima that cannot lie on a cheaper path are skipped: a path through
    the jump point costs at least F_w(s) + |γ(s) − other| (the rest is at least as long
    as its centre's straight distance), and F_w at the minimum is within one grid step
    h (the slope bound of g) of its grid value.
    """
    s = boundary_grid(bj, b)
    n, h = len(s), bj.length / len(s)
    tol = 1e-7 * (1.0 + bj.length)
    rest = np.zeros(n) if other is None else np.hypot(*(bj.point(s) - np.asarray(other, dtype=float)[:2]).T)
    found: dict = {}
    for c in (1, -1):
        cost = candidate_costs(np.asarray(q, dtype=float), boundary_configs(bj, s, c), b)   # (n, 44)
        nxt = np.roll(cost, -1, axis=0)
        prv = np.roll(cost, 1, axis=0)
        idx, words, sig = [], [], []
        for sigma in (1.0, -1.0):
            d_next = nxt - cost - sigma * h          # g(s_{i+1}) − g(s_i)
            d_prev = cost - prv - sigma * h          # g(s_i) − g(s_{i−1})
            i, w = np.nonzero((d_prev < 0) & (d_next >= 0) & (cost + rest[:, None] - 2 * h <= bound))
            idx.append(i)
            words.append(w)
            sig.append(np.full(len(i), sigma))
        i, w, sigma = np.concatenate(idx), np.concatenate(words), np.concatenate(sig)
        if not len(i):
            continue
        base = s[i]

        def g(x, w=w, sigma=sigma, base=base, c=c):
            return _costs_of(w, q, boundary_configs(bj, x, c), b) - sigma * (x - base)

        star = _snap_kinks(_golden_min(g, base - h, base + h, tol), w, q, bj, c, b, h)
        g0 = g(star)
        eps = 1e-7 * (1.0 + bj.length)
        jump = np.maximum(np.abs(g(star + eps) - g0), np.abs(g(star - eps) - g0))
        inside = (np.abs(star - base) < h - 2 * tol) & np.isfinite(g0) & (jump < 1e3 * eps)
        for sk, wk in zip(star[inside], w[inside]):
            sk = float(sk % bj.length)
            cfg = boundary_configs(bj, sk, c)[0]
            path = candidate_path(int(wk), q, cfg, b).simplified(tol=1e-12 * b)
            key = (c, round(sk * 1e6 / b), tuple((g.kind, round(g.amount * 1e6)) for g in path.segments
                                                 if abs(g.amount) > 1e-9))
            old = found.get(key)
            if old is None or path.cost < old.cost:
                found[key] = Candidate(name, Vertex(j, round(sk, 12), c), path, "E5")
    return list(found.values())

