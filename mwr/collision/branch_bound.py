"""Certified branch and bound over the trace parameter, for shapes without a closed form.

Along a trace every evaluation of sd (:class:`~mwr.collision.support_distance._Smooth`)
gives a supporting half-plane ℓ_θ(p) = p·u(θ) − h(θ) ≤ sd(p), and along the trace ℓ_θ
is linear (segment) or a sinusoid (arc) in the parameter. On a sub-interval the maximum
of the two end points' half-planes is minimised in closed form; with the 1-Lipschitz
bound (g_a + g_b − length)/2 this is a rigorous lower bound (:func:`_lower_bound`).

:func:`_bb_min` (the minimum): sub-intervals whose bound cannot beat the best value
found (or a given cap, an upper bound of the minimum known beforehand) are discarded;
the others are split — at a Newton step for the minimum where sd' changes sign (sd''
from the curvature h + h''), else at the lowest point of the bound (exact at a kink of
sd), and at the midpoint every third level. The bound's gap shrinks quadratically with
the interval.

:func:`_bb_contact` (the first contact): sub-intervals whose bound cannot reach r are
discarded; contact brackets are narrowed by Newton steps from the left end (sd > r
there), bisection when a step leaves the bracket; open pieces to their left must be
certified contact-free first.

Accuracy: see :mod:`~mwr.collision.tolerances`.
"""

from __future__ import annotations

import math

import numpy as np

from .support_distance import _cap_live, _Smooth
from .tolerances import _MAX_LEVELS, _ROOT_TOL, CONTACT_TOL, MIN_TOL
from .traces import _ARC, _TWO_PI, Traces, _trace_points

_PIECE = 0.25 * math.pi          # initial sub-arc size of the branch and bound


def _wrap(a):
    return a - _TWO_PI * np.round(a / _TWO_PI)


def _lower_bound(R: Traces, row, fa, fb, ga, gb, la, lb, ta, tb, shape, want_arg: bool = False):
    """Rigorous lower bound of sd over the trace pieces [fa, fb] (see the module docstring).

    With ``want_arg`` also returns where the half-plane part of the bound is lowest (a
    good place to split: the kink of a V-shaped sd, e.g. where the trace crosses a
    capsule's core, is exactly there).
    """
    length = R.length[row]
    lip = 0.5 * (ga + gb - length * (fb - fa))
    hp = np.full(len(row), -np.inf)
    arg = 0.5 * (fa + fb)
    arc = R.kind[row] == _ARC
    lin = ~arc
    if np.any(lin):
        d = R.d[row[lin]]
        sa = d[:, 0] * np.cos(ta[lin]) + d[:, 1] * np.sin(ta[lin])
        sb = d[:, 0] * np.cos(tb[lin]) + d[:, 1] * np.sin(tb[lin])
        fa_, fb_, la_, lb_ = fa[lin], fb[lin], la[lin], lb[lin]
        with np.errstate(divide="ignore", invalid="ignore"):
            fx = (lb_ - la_ + fa_ * sa - fb_ * sb) / (sa - sb)
        fx = np.where(np.isfinite(fx), np.clip(fx, fa_, fb_), fa_)
        best = np.full(len(fa_), np.inf)
        where = fa_.copy()
        for f in (fa_, fb_, fx):
            v = np.maximum(la_ + (f - fa_) * sa, lb_ + (f - fb_) * sb)
            where = np.where(v < best, f, where)
            best = np.minimum(best, v)
        hp[lin] = best
        arg = np.where(lin, 0.0, arg)
        arg[lin] = where
    if np.any(arc):
        ra = row[arc]
        b, a0, da = R.rad[ra], R.a0[ra], R.da[ra]
        ta_, tb_, fa_, fb_ = ta[arc], tb[arc], fa[arc], fb[arc]
        aa, ab = a0 + fa_ * da, a0 + fb_ * da
        Ka = la[arc] - b * np.cos(aa - ta_)
        Kb = lb[arc] - b * np.cos(ab - tb_)
        mid = 0.5 * (ta_ + tb_)
        with np.errstate(divide="ignore", invalid="ignore"):
            sv = (Ka - Kb) / (2.0 * b * np.sin(0.5 * (tb_ - ta_)))
        oks = np.abs(sv) <= 1.0
        asn = np.arcsin(np.clip(sv, -1.0, 1.0))
        width = (fb_ - fa_) * np.abs(da)
        sig = np.where(da >= 0, 1.0, -1.0)
        best = np.maximum(Ka + b * np.cos(ab - ta_), Kb + b * np.cos(ab - tb_))      # the end α = ab
        where = fb_.copy()
        for alpha, ok in ((aa, None), (ta_ + math.pi, None), (tb_ + math.pi, None),
                          (mid + asn, oks), (mid + math.pi - asn, oks)):
            dlt = np.mod(sig * (alpha - aa), _TWO_PI)
            good = dlt <= width
            if ok is not None:
                good &= ok
            al = np.where(good, alpha, aa)              # α = aa (the other end) is the fallback candidate
            v = np.maximum(Ka + b * np.cos(al - ta_), Kb + b * np.cos(al - tb_))
            fv = np.where(good, fa_ + dlt / np.abs(da), fa_)
            where = np.where(v < best, fv, where)
            best = np.minimum(best, v)
        hp[arc] = best
        arg[arc] = where
    out = np.maximum(hp, lip)
    return (out, arg) if want_arg else out


def _initial_nodes(R: Traces, span: np.ndarray):
    m = len(span)
    arc = R.kind == _ARC
    npc = np.where(arc, np.maximum(1, np.ceil(np.abs(R.da) * span / _PIECE - 1e-9)), 1).astype(int)
    counts = npc + 1
    row = np.repeat(np.arange(m), counts)
    start = np.repeat(np.cumsum(counts) - counts, counts)
    k = np.arange(len(row)) - start
    f = span[row] * k / npc[row]
    f[k == npc[row]] = span[row][k == npc[row]]
    return row, f


def _eval_nodes(ev: _Smooth, R: Traces, row, f, guess=None):
    pts = _trace_points(R.take(row), f)
    return ev.evaluate(pts, guess)


def _derivs(ev: _Smooth, R: Traces, row, f, g, th):
    """g'(f) = p'·u(θ) and g''(f) = p''·u(θ) + (p'·u'(θ))²/(ρ + g), ρ = h + h'' (NaN where not usable)."""
    c, s = np.cos(th), np.sin(th)
    arc = R.kind[row] == _ARC
    d = R.d[row]
    dpx, dpy = d[:, 0].copy(), d[:, 1].copy()
    ddx = np.zeros(len(row))
    ddy = np.zeros(len(row))
    if np.any(arc):
        ra = row[arc]
        al = R.a0[ra] + f[arc] * R.da[ra]
        k = R.rad[ra] * R.da[ra]
        dpx[arc], dpy[arc] = -k * np.sin(al), k * np.cos(al)
        k2 = -k * R.da[ra]
        ddx[arc], ddy[arc] = k2 * np.cos(al), k2 * np.sin(al)
    slope = dpx * c + dpy * s
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        rho = ev.shape.support(th) + ev.shape.support_dd(th)
        tang = -dpx * s + dpy * c
        curv = ddx * c + ddy * s + tang * tang / (rho + g)
    curv = np.where(np.isfinite(curv) & (rho + g > 0), curv, np.nan)
    return slope, curv


def _split_points(fa, fb, sa, sb, ca, cb, farg, level: int):
    """Where to split an interval.

    Where g' changes sign from − to + over it: a Newton step for the minimum of g from the
    end with the smaller |g'| (quadratic convergence where sd is smooth); failing that,
    the lowest point of the lower bound (exact at a kink of sd); else the midpoint. Every
    third level splits at the midpoint, so that the widths shrink geometrically whatever
    the shape.
    """
    mid = 0.5 * (fa + fb)
    if level % 3 == 2:
        return mid
    w = fb - fa
    with np.errstate(invalid="ignore", divide="ignore"):
        xa = fa - sa / ca
        xb = fb - sb / cb
    use_a = np.abs(sa) <= np.abs(sb)
    x = np.where(use_a, xa, xb)
    alt = np.where(use_a, xb, xa)
    inside = lambda y, m=0.0: np.isfinite(y) & (y > fa + m * w) & (y < fb - m * w)      # noqa: E731
    fallback = np.where(inside(farg, 1e-3), farg, mid)
    x = np.where(inside(x), x, np.where(inside(alt), alt, fallback))
    return np.where((sa < 0) & (sb > 0), x, fallback)


def _bb_min(ev: _Smooth, R: Traces, cap: np.ndarray, tol: float = MIN_TOL, stop: float | None = None):
    """Certified minimum of sd along each trace of R (to ``tol``), or a value ≥ cap − tol when it cannot beat cap.

    With ``stop``, a trace is finished as soon as a value below ``stop`` is found (the
    value returned is then that one, not the minimum).
    """
    m = len(cap)
    row, f = _initial_nodes(R, R.fmax)
    g, th, ell = _eval_nodes(ev, R, row, f)
    sl, cv = _derivs(ev, R, row, f, g, th)
    ub = np.full(m, np.inf)
    np.minimum.at(ub, row, g)
    fbest = np.zeros(m)
    sel = g == ub[row]
    fbest[row[sel]] = f[sel]
    same = row[1:] == row[:-1]
    i0 = np.nonzero(same)[0]
    i1 = i0 + 1
    iv = [row[i0], f[i0], f[i1], g[i0], g[i1], ell[i0], ell[i1], th[i0], th[i1], sl[i0], sl[i1], cv[i0], cv[i1]]
    for level in range(_MAX_LEVELS):
        r_, fa, fb, ga, gb, la, lb, ta, tb = iv[:9]
        if r_.size == 0:
            break
        lbv, farg = _lower_bound(R, r_, fa, fb, ga, gb, la, lb, ta, tb, ev.shape, want_arg=True)
        keep = lbv < np.minimum(ub, cap)[r_] - tol
        if stop is not None:
            keep &= ub[r_] >= stop
        keep = _cap_live(r_, lbv, keep, m)
        if not np.any(keep):
            break
        farg = farg[keep]
        r_, fa, fb, ga, gb, la, lb, ta, tb, sa, sb, ca, cb = (x[keep] for x in iv)
        fm = _split_points(fa, fb, sa, sb, ca, cb, farg, level)
        near_a = (fm - fa) <= (fb - fm)
        guess = np.where(near_a, ta, tb)
        gm, tm, lm = _eval_nodes(ev, R, r_, fm, guess)
        sm, cm = _derivs(ev, R, r_, fm, gm, tm)
        old = ub.copy()
        np.minimum.at(ub, r_, gm)
        better = (gm == ub[r_]) & (gm < old[r_])
        fbest[r_[better]] = fm[better]
        cat = np.concatenate
        iv = [cat([r_, r_]), cat([fa, fm]), cat([fm, fb]), cat([ga, gm]), cat([gm, gb]), cat([la, lm]), cat([lm, lb]),
              cat([ta, tm]), cat([tm, tb]), cat([sa, sm]), cat([sm, sb]), cat([ca, cm]), cat([cm, cb])]
    return ub, fbest


def _bb_contact(ev: _Smooth, R: Traces, r: float, fend: np.ndarray, tol: float = CONTACT_TOL):
    """First fraction with sd ≤ r along each trace of R (precondition: sd > r at f = 0); inf when none before fend."""
    m = len(fend)
    span = np.minimum(R.fmax, fend)
    row, f = _initial_nodes(R, span)
    g, th, ell = _eval_nodes(ev, R, row, f)
    hit = np.full(m, np.inf)
    touch = g <= r
    np.minimum.at(hit, row[touch], f[touch])
    same = row[1:] == row[:-1]
    i0 = np.nonzero(same)[0]
    iv = [row[i0], f[i0], f[i0 + 1], g[i0], g[i0 + 1], ell[i0], ell[i0 + 1], th[i0], th[i0 + 1]]
    result = np.full(m, np.inf)
    done = np.zeros(m, dtype=bool)
    for _ in range(4 * _MAX_LEVELS):
        r_, fa, fb, ga, gb, la, lb, ta, tb = iv
        keep = (fa < hit[r_]) & ~done[r_]
        r_, fa, fb, ga, gb, la, lb, ta, tb = (x[keep] for x in iv)
        bracket = gb <= r
        lbv = np.full(len(r_), -np.inf)
        op = ~bracket
        if np.any(op):
            lbv[op] = _lower_bound(R, r_[op], fa[op], fb[op], ga[op], gb[op], la[op], lb[op], ta[op], tb[op],
                                   ev.shape)
        keep = bracket | (lbv <= r - tol)
        keep = _cap_live(r_, np.where(bracket, -np.inf, lbv), keep, m)
        r_, fa, fb, ga, gb, la, lb, ta, tb, bracket = (x[keep] for x in (r_, fa, fb, ga, gb, la, lb, ta, tb, bracket))
        width = (fb - fa) * R.length[r_]
        tight = bracket & ((ga - r <= _ROOT_TOL) | (width <= _ROOT_TOL))
        n_open = np.bincount(r_[~bracket], minlength=m)
        n_all = np.bincount(r_, minlength=m)
        # rows without intervals: the contact (if any) is the known hit; rows with only a tight bracket: done
        empty = (n_all == 0) & ~done
        result[empty] = hit[empty]
        done |= empty
        fin = tight & (n_open[r_] == 0)
        if np.any(fin):
            result[r_[fin]] = np.where(ga[fin] - r <= _ROOT_TOL, fa[fin], fb[fin])
            done[r_[fin]] = True
        split = ~tight & ~done[r_]
        carry = tight & ~done[r_]
        if not np.any(split):
            if np.any(carry):
                result[r_[carry]] = np.where(ga[carry] - r <= _ROOT_TOL, fa[carry], fb[carry])
                done[r_[carry]] = True
            break
        s_r, s_fa, s_fb, s_ga, s_gb, s_la, s_lb, s_ta, s_tb, s_br = (
            x[split] for x in (r_, fa, fb, ga, gb, la, lb, ta, tb, bracket))
        x = 0.5 * (s_fa + s_fb)
        if np.any(s_br):        # Newton step from the left end of a bracket (where sd > r)
            rb = s_r[s_br]
            arc = R.kind[rb] == _ARC
            slope = np.empty(len(rb))
            d = R.d[rb]
            slope[~arc] = (d[~arc, 0] * np.cos(s_ta[s_br][~arc]) + d[~arc, 1] * np.sin(s_ta[s_br][~arc]))
            aa = R.a0[rb][arc] + s_fa[s_br][arc] * R.da[rb][arc]
            slope[arc] = R.rad[rb][arc] * R.da[rb][arc] * np.sin(s_ta[s_br][arc] - aa)
            with np.errstate(divide="ignore", invalid="ignore"):
                xn = s_fa[s_br] + (s_ga[s_br] - r) / -slope
            lo, hi = s_fa[s_br], s_fb[s_br]
            okn = (slope < 0) & (xn > lo) & (xn < hi)
            x[s_br] = np.where(okn, xn, x[s_br])
        gx, tx, lx = _eval_nodes(ev, R, s_r, x, s_ta + 0.5 * _wrap(s_tb - s_ta))
        t2 = gx <= r
        np.minimum.at(hit, s_r[t2], x[t2])
        c_r, c_fa, c_fb, c_ga, c_gb, c_la, c_lb, c_ta, c_tb = (
            y[carry] for y in (r_, fa, fb, ga, gb, la, lb, ta, tb))
        iv = [np.concatenate([s_r, s_r, c_r]), np.concatenate([s_fa, x, c_fa]), np.concatenate([x, s_fb, c_fb]),
              np.concatenate([s_ga, gx, c_ga]), np.concatenate([gx, s_gb, c_gb]),
              np.concatenate([s_la, lx, c_la]), np.concatenate([lx, s_lb, c_lb]),
              np.concatenate([s_ta, tx, c_ta]), np.concatenate([tx, s_tb, c_tb])]
    left = ~done
    result[left] = hit[left]
    return result
