"""The driver: minimum distance and first contact of N traces to a set of obstacles.
"""

from __future__ import annotations

import time

import numpy as np

from .branch_bound import _bb_contact, _bb_min
from .closed_form import _disc_contact
from .index import _prepared
from .traces import _ARC, _LINE, _POINT, Traces, _trace_to_point


def _solve(tr: Traces, obstacles: list, r: float, want_contact: bool, timings: dict | None, decide=None):
    """Per segment: (min distance to the obstacles, its fraction, obstacle, first contact, its obstacle).

    With ``decide`` (a distance), only whether the minimum is below it is certified
    (``exact_min=False`` of :func:`batch_clearance`).
    """
    n = len(tr.kind)
    best = np.full(n, np.inf)
    bf = np.zeros(n)
    bi = np.full(n, -1)
    fc = np.full(n, np.nan)
    ci = np.full(n, -1)
    if n == 0 or not obstacles:
        return best, bf, bi, fc, ci
    kinds = tr.kind
    bounds = [_slice(kinds, k) for k in (_POINT, _LINE, _ARC)]
    sl = {"point": bounds[0], "line": bounds[1], "arc": bounds[2]}

    def clock(ob, t):
        if timings is not None:
            key = getattr(ob, "kind", type(ob).__name__)
            timings[key] = timings.get(key, 0.0) + time.perf_counter() - t

    # bounds from a circle about each obstacle
    info = []
    prepared = [_prepared(ob) for ob in obstacles]
    cores = [core for core, _, _ in prepared]
    cap = np.full(n, np.inf)
    for ob, (core, (c, outer, inner), _) in zip(obstacles, prepared):
        t = time.perf_counter()
        dist, frac = _trace_to_point(tr, sl, c)
        info.append((c, outer, inner, dist, frac))
        np.minimum(cap, dist - inner, out=cap)
        clock(ob, t)

    def update(rows, val, frac, i):              # rows: unique indices, or None for all
        if rows is None:
            better = val < best
            best[better], bf[better], bi[better] = val[better], frac[better], i
            np.minimum(cap, val, out=cap)
            return
        better = val < best[rows]
        rr = rows[better]
        best[rr], bf[rr], bi[rr] = val[better], frac[better], i
        cap[rows] = np.minimum(cap[rows], val)

    order = sorted(range(len(obstacles)), key=lambda i: ("disc", "poly", "smooth").index(cores[i][0]))
    smooth = {}
    for i in order:
        ob = obstacles[i]
        kind, pg, rho = cores[i]
        t = time.perf_counter()
        c, outer, inner, dist, frac = info[i]
        if kind == "disc":
            update(None, dist - pg.radius, frac, i)
        elif kind == "poly":
            need = dist - outer <= cap
            for key, trace in (("point", _POINT), ("line", _LINE), ("arc", _ARC)):
                s = sl[key]
                rows = s.start + np.nonzero(need[s])[0]
                if rows.size == 0:
                    continue
                if trace == _POINT:
                    val, fr = pg.point_sd(tr.p0[rows]), np.zeros(rows.size)
                elif trace == _LINE:
                    val, fr = pg.min_line(tr.p0[rows], tr.d[rows])
                else:
                    val, fr = pg.min_arc(tr.center[rows], tr.rad[rows], tr.a0[rows], tr.da[rows],
                                         tr.p0[rows], tr.p1[rows])
                update(rows, val - rho, fr, i)
        clock(ob, t)
    for i in order:
        ob = obstacles[i]
        if cores[i][0] != "smooth":
            continue
        t = time.perf_counter()
        c, outer, inner, dist, frac = info[i]
        ev = smooth[i] = prepared[i][2]
        rows = np.nonzero(dist - outer <= cap)[0]
        if decide is not None:
            # cap ≥ the minimum over the obstacles so far: rows with cap below the threshold collide
            # already (best takes cap, an upper bound of the minimum), whatever this obstacle gives
            done = rows[cap[rows] < decide]
            low = cap[done] < best[done]
            best[done[low]] = cap[done[low]]
            rows = rows[cap[rows] >= decide]
        if rows.size:
            R = tr.take(rows)
            pt = R.kind == _POINT
            val = np.empty(rows.size)
            fr = np.zeros(rows.size)
            if np.any(pt):
                val[pt] = ev.evaluate(R.p0[pt])[0]
            mv = ~pt
            if np.any(mv):
                if decide is None:
                    val[mv], fr[mv] = _bb_min(ev, R.take(mv), cap[rows[mv]])
                else:
                    val[mv], fr[mv] = _bb_min(ev, R.take(mv), np.minimum(cap[rows[mv]], decide), stop=decide)
            update(rows, val, fr, i)
        clock(ob, t)

    if not want_contact:
        return best, bf, bi, fc, ci
    fcont = np.full(n, np.inf)
    cont_i = np.full(n, -1)
    cand = best <= r
    for i in order:
        ob = obstacles[i]
        t = time.perf_counter()
        c, outer, inner, dist, frac = info[i]
        rows = np.nonzero(cand & (dist - outer <= r) & (fcont > 0))[0]
        if rows.size == 0:
            clock(ob, t)
            continue
        R = tr.take(rows)
        kind, pg, rho = cores[i]
        if kind == "disc":
            f = _disc_contact(R, pg.center, pg.radius + r)
        elif kind == "poly":
            rr = r + rho
            f = np.full(rows.size, np.inf)
            sd0 = pg.point_sd(R.p0)
            f[sd0 <= rr] = 0.0
            lin = (R.kind == _LINE) & (sd0 > rr)
            if np.any(lin):
                f[lin] = pg.contact_line(R.p0[lin], R.d[lin], rr)
            arc = (R.kind == _ARC) & (sd0 > rr)
            if np.any(arc):
                f[arc] = pg.contact_arc(R.center[arc], R.rad[arc], R.a0[arc], R.da[arc], rr)
        else:
            ev = smooth[i]
            f = np.full(rows.size, np.inf)
            g0 = ev.evaluate(R.p0)[0]
            f[g0 <= r] = 0.0
            mv = (R.kind != _POINT) & (g0 > r)
            if np.any(mv):
                f[mv] = _bb_contact(ev, R.take(mv), r, fcont[rows[mv]])
        better = f < fcont[rows]
        fcont[rows[better]] = f[better]
        cont_i[rows[better]] = i
        clock(ob, t)
    # a contact exactly when the minimum is ≤ 0 (see the module docstring)
    miss = cand & ~np.isfinite(fcont)
    fcont[miss] = bf[miss]
    cont_i[miss] = bi[miss]
    fcont[~cand] = np.inf
    cont_i[~cand] = -1
    fc = np.where(np.isfinite(fcont), fcont, np.nan)
    return best, bf, bi, fc, cont_i


def _slice(sorted_kinds: np.ndarray, k: int) -> slice:
    lo = int(np.searchsorted(sorted_kinds, k, side="left"))
    hi = int(np.searchsorted(sorted_kinds, k, side="right"))
    return slice(lo, hi)
