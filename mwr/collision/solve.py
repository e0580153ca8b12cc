"""The driver: minimum distance and first contact of N traces to a set of obstacles.

Per trace t: the minimum over the obstacles of min_f sd(c_t(f), O_i), where it is
attained and by which obstacle, then (optionally) the first contact. The obstacles are
taken in a fixed order (discs, polygons and the closed-form cores, then the other
shapes, each by index); a value replaces the trace's best only when it is strictly
smaller, so the reported obstacle is the first in that order attaining the minimum.

Every (trace, obstacle) pair starts from its distance dist to the obstacle's bounding
centre c (:func:`~mwr.collision.traces._trace_to_point`), which bounds
dist − outer ≤ min sd ≤ dist − inner. ``cap`` = min_i (dist_i − inner_i) is an upper
bound of the minimum; a polygon or smooth obstacle with dist − outer > cap cannot
attain it and is skipped, and cap (lowered by every exact value found) prunes the branch
and bound of the smooth shapes. Decision mode (``decide`` = r − tol) certifies only
whether the minimum is below ``decide``: rows whose cap is already below it collide, and
rows whose best value is below it are not checked against further polygons.
First contacts are searched only on rows whose minimum is ≤ r, against obstacles with
dist − outer ≤ r.

Broad phase (from ``INDEX_MIN_OBSTACLES`` = 30 obstacles on): each obstacle is checked only
on the traces that :meth:`~mwr.collision.index._ObstacleIndex.pairs` gives it, never as
an n × N array, and every pair left out is one that the all-obstacles loop would not
change anything with:

* exact minimum — pairs within a threshold T_t ≥ cap_t (found by iterative deepening,
  :func:`_pairs_for_minimum`). Those include every obstacle that defines cap_t (its
  dist − inner = cap_t ≤ T_t), so cap_t is the same number; pairs then kept have
  dist − outer ≤ cap_t + margin. A polygon or smooth obstacle left out has
  dist − outer > cap_t and is skipped by the loop too; a disc left out has the value
  dist − radius > cap_t + margin, above the reported minimum, which the loop would not
  take. Rows whose result ends above cap_t + margin (not met: every row with a disc or
  polygon obstacle attains at most cap_t up to rounding) are recomputed against all
  obstacles. So minimum, place and obstacle are those of the all-obstacles loop, bit
  for bit.
* decision — pairs with dist − outer ≤ r − tol + margin: an obstacle left out stays
  farther than r − tol + margin along the whole trace and cannot make it collide. A
  trace with no such obstacle (free) is checked against the obstacle of nearest centre
  instead, so that its ``min_clearance`` is finite. ``free`` is that of the
  all-obstacles loop; ``min_clearance`` is, as there, an upper bound of the minimum
  (below −tol exactly when the segment collides), now over the obstacles checked.
* first contact — pairs with dist − outer ≤ r, the very condition of the loop.
"""

from __future__ import annotations

import time

import numpy as np

from .branch_bound import _bb_contact, _bb_min
from .closed_form import _disc_contact
from .index import obstacle_index
from .traces import _ARC, _LINE, _POINT, Traces, _trace_to_point, _trace_to_points, bounding_circles

INDEX_MIN_OBSTACLES = 30
"""From this many obstacles on the broad phase picks each trace's obstacles. Below, checking every trace against
every obstacle is as fast (measured: the deciding check of 20 000 segments breaks even at about 30 obstacles).
Set it above any count to run the all-obstacles loop, the reference the broad phase is tested against."""


def _solve(tr: Traces, obstacles: list, r: float, want_contact: bool, timings: dict | None, decide=None,
           indexed: bool | None = None):
    """Per segment: (min distance to the obstacles, its fraction, obstacle, first contact, its obstacle).

    With ``decide`` (a distance), only whether the minimum is below it is certified
    (``exact_min=False`` of :func:`batch_clearance`). ``indexed``: use the broad phase
    (default: from ``INDEX_MIN_OBSTACLES`` obstacles on).
    """
    n = len(tr.kind)
    best = np.full(n, np.inf)
    bf = np.zeros(n)
    bi = np.full(n, -1)
    fc = np.full(n, np.nan)
    ci = np.full(n, -1)
    if n == 0 or not obstacles:
        return best, bf, bi, fc, ci
    t0 = time.perf_counter()
    ix = obstacle_index(obstacles)
    if indexed is None:
        indexed = len(obstacles) >= INDEX_MIN_OBSTACLES

    def clock(i, t):
        if timings is not None:
            ob = obstacles[i]
            key = getattr(ob, "kind", type(ob).__name__)
            timings[key] = timings.get(key, 0.0) + time.perf_counter() - t

    cap = np.full(n, np.inf)
    if indexed:
        m, R = bounding_circles(tr)
        slack = ix.margin(m, R)
        lines = (tr.kind == _LINE, tr.p0, tr.d)
        if decide is None:
            rows, obs, dist, frac = _pairs_for_minimum(tr, ix, m, R, lines, cap)
        else:
            rows, obs = ix.pairs(m, R, np.full(n, float(decide)), lines=lines)
            dist, frac = _trace_to_points(tr, rows, ix.centers[obs])
            np.minimum.at(cap, rows, dist - ix.inner[obs])
        gap = dist - ix.outer[obs]
        if decide is None:
            keep = gap <= cap[rows] + slack[rows]
        else:
            keep = gap <= decide + slack[rows]
        rows, obs, dist, frac = rows[keep], obs[keep], dist[keep], frac[keep]
        if decide is not None:
            # rows that no obstacle can bring below the threshold are free; they are checked against the
            # obstacle of nearest centre, so that their min_clearance is finite
            lone = np.nonzero(np.bincount(rows, minlength=n) == 0)[0]
            if lone.size:
                near = ix.nearest(m[lone])
                d2, f2 = _trace_to_points(tr, lone, ix.centers[near])
                np.minimum.at(cap, lone, d2 - ix.inner[near])
                rows, obs = np.concatenate([rows, lone]), np.concatenate([obs, near])
                dist, frac = np.concatenate([dist, d2]), np.concatenate([frac, f2])
        groups = _group(rows, obs, dist, frac, len(obstacles), n)
        if timings is not None:
            timings["index"] = timings.get("index", 0.0) + time.perf_counter() - t0
    else:
        sl = _kind_slices(tr)
        groups = []
        everything = np.arange(n)
        for i, (c, outer, inner) in enumerate(p[1] for p in ix.prepared):
            t = time.perf_counter()
            dist, frac = _trace_to_point(tr, sl, c)
            groups.append((everything, dist, frac))
            np.minimum(cap, dist - inner, out=cap)
            clock(i, t)
    cap0 = cap.copy() if indexed and decide is None else None

    _minimum(tr, ix, groups, cap, best, bf, bi, decide, clock)

    if cap0 is not None:
        redo = np.nonzero(best > cap0 + slack)[0]
        if redo.size:             # see the module docstring: not met in practice, kept so the claim holds
            b2, f2, i2, _, _ = _solve(tr.take(redo), obstacles, r, False, timings, decide, indexed=False)
            best[redo], bf[redo], bi[redo] = b2, f2, i2
    if not want_contact:
        return best, bf, bi, fc, ci

    cand = best <= r
    if indexed:
        t = time.perf_counter()
        crow = np.nonzero(cand)[0]
        rows, obs = ix.pairs(m[crow], R[crow], np.full(crow.size, float(r)), rows=crow,
                             lines=(tr.kind[crow] == _LINE, tr.p0[crow], tr.d[crow]))
        dist, frac = _trace_to_points(tr, rows, ix.centers[obs])
        keep = dist - ix.outer[obs] <= r
        cgroups = _group(rows[keep], obs[keep], dist[keep], frac[keep], len(obstacles), n)
        if timings is not None:
            timings["index"] = timings.get("index", 0.0) + time.perf_counter() - t
    else:
        cgroups = []
        for i, g in enumerate(groups):
            sel = np.nonzero(cand & (g[1] - ix.outer[i] <= r))[0]
            cgroups.append((sel, g[1][sel], g[2][sel]) if sel.size else None)
    fcont, cont_i = _contacts(tr, ix, cgroups, r, n, clock)
    # a contact exactly when the minimum is ≤ 0 (see mwr.collision.tolerances)
    miss = cand & ~np.isfinite(fcont)
    fcont[miss] = bf[miss]
    cont_i[miss] = bi[miss]
    fcont[~cand] = np.inf
    cont_i[~cand] = -1
    fc = np.where(np.isfinite(fcont), fcont, np.nan)
    return best, bf, bi, fc, cont_i


def _pairs_for_minimum(tr: Traces, ix, m, R, lines, cap):
    """(rows, obstacles, dist, frac) of every pair that can hold a trace's minimum; ``cap`` filled in place.

    Iterative deepening of the threshold T (from the largest outer radius, ×4 a round):
    the pairs within T of a trace give cap_T = min (dist − inner) over them; every pair
    left out has dist − outer > T, so dist − inner > T, and when cap_T ≤ T it is the cap
    over all obstacles and the pairs returned hold every pair with dist − outer ≤ cap_T.
    Traces with cap_T > T (no obstacle near) go to the next round with 4T.
    """
    n = len(m)
    todo = np.arange(n)
    T = np.full(n, max(ix.max_outer, 1e-6 * ix.scale))
    out = []
    while todo.size:
        is_line, p0, d = lines
        rows, obs = ix.pairs(m[todo], R[todo], T[todo], rows=todo, lines=(is_line[todo], p0[todo], d[todo]))
        dist, frac = _trace_to_points(tr, rows, ix.centers[obs])
        np.minimum.at(cap, rows, dist - ix.inner[obs])
        open_ = cap > T                                  # meaningful on todo only
        done = ~open_[rows]
        out.append((rows[done], obs[done], dist[done], frac[done]))
        todo = todo[open_[todo]]
        cap[todo] = np.inf
        T[todo] *= 4.0
    return tuple(np.concatenate(x) for x in zip(*out))


def _minimum(tr: Traces, ix, groups, cap, best, bf, bi, decide, clock) -> None:
    """The minimum over the obstacles, in place: ``groups[i]`` = (rows, dist, frac) of obstacle i or None."""

    def update(rows, val, frac, i):              # rows: unique indices
        better = val < best[rows]
        rr = rows[better]
        best[rr], bf[rr], bi[rr] = val[better], frac[better], i
        cap[rows] = np.minimum(cap[rows], val)

    for i in ix.order:
        kind, pg, rho = ix.cores[i]
        if groups[i] is None or kind == "smooth":
            continue
        t = time.perf_counter()
        rows, dist, frac = groups[i]
        if kind == "disc":
            update(rows, dist - pg.radius, frac, i)
        else:
            sel = rows[dist - ix.outer[i] <= cap[rows]]
            if decide is not None:               # rows already below the threshold collide, whatever comes
                sel = sel[best[sel] >= decide]
            tk = tr.kind[sel]
            for trace in (_POINT, _LINE, _ARC):
                rs = sel[tk == trace]
                if rs.size == 0:
                    continue
                if trace == _POINT:
                    val, fr = pg.point_sd(tr.p0[rs]), np.zeros(rs.size)
                elif trace == _LINE:
                    val, fr = pg.min_line(tr.p0[rs], tr.d[rs])
                else:
                    val, fr = pg.min_arc(tr.center[rs], tr.rad[rs], tr.a0[rs], tr.da[rs], tr.p0[rs], tr.p1[rs])
                update(rs, val - rho, fr, i)
        clock(i, t)
    for i in ix.order:
        if groups[i] is None or ix.cores[i][0] != "smooth":
            continue
        t = time.perf_counter()
        rows, dist, frac = groups[i]
        ev = ix.prepared[i][2]
        rows = rows[dist - ix.outer[i] <= cap[rows]]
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
        clock(i, t)


def _contacts(tr: Traces, ix, groups, r: float, n: int, clock):
    """(first contact fraction, obstacle) per row (inf, −1 where none), from the pairs ``groups``."""
    fcont = np.full(n, np.inf)
    cont_i = np.full(n, -1)
    for i in ix.order:
        if groups[i] is None:
            continue
        t = time.perf_counter()
        rows = groups[i][0]
        rows = rows[fcont[rows] > 0]
        if rows.size == 0:
            clock(i, t)
            continue
        R = tr.take(rows)
        kind, pg, rho = ix.cores[i]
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
            ev = ix.prepared[i][2]
            f = np.full(rows.size, np.inf)
            g0 = ev.evaluate(R.p0)[0]
            f[g0 <= r] = 0.0
            mv = (R.kind != _POINT) & (g0 > r)
            if np.any(mv):
                f[mv] = _bb_contact(ev, R.take(mv), r, fcont[rows[mv]])
        better = f < fcont[rows]
        fcont[rows[better]] = f[better]
        cont_i[rows[better]] = i
        clock(i, t)
    return fcont, cont_i


def _group(rows, obs, dist, frac, n_obs: int, n_rows: int) -> list:
    """Pairs grouped by obstacle: entry i is (rows, dist, frac) of obstacle i (rows increasing, unique) or None."""
    order = np.argsort(obs * n_rows + rows)
    rows, obs, dist, frac = rows[order], obs[order], dist[order], frac[order]
    bounds = np.searchsorted(obs, np.arange(n_obs + 1))
    out = []
    for i in range(n_obs):
        a, b = bounds[i], bounds[i + 1]
        out.append((rows[a:b], dist[a:b], frac[a:b]) if b > a else None)
    return out


def _kind_slices(tr: Traces) -> dict:
    """The slice of each trace kind in traces sorted by kind."""
    out = {}
    for key, k in (("point", _POINT), ("line", _LINE), ("arc", _ARC)):
        lo = int(np.searchsorted(tr.kind, k, side="left"))
        hi = int(np.searchsorted(tr.kind, k, side="right"))
        out[key] = slice(lo, hi)
    return out
