"""Signed distance to any convex shape from its support function, with a supporting half-plane.

For every :class:`~mwr.geometry.ConvexShape` (ellipse, superellipse, Minkowski sums,
user support functions): sd(p) = max_θ p·u(θ) − h(θ), written against the support
function only. It is evaluated by a bracketed Newton iteration in θ from a nearby
normal; a result that is stationary with a positive value is the global maximum (for a
point outside O the normals with a positive value form an arc on which the function is
unimodal). Points where that does not hold (inside O, or no convergence) get the
shape's own exact ``nearest_normal`` when it has one (ellipse: a monotone Newton root,
see :mod:`mwr.geometry.ellipse`), else a certified branch and bound over θ
(:meth:`_Smooth.global_normal`): with support points X_a, X_b at the ends of a normal
cell, h ≥ X·u on the cell, so h(θ) − p·u(θ) ≥ max_k (X_k − p)·u(θ), minimised in closed
form (:func:`_cell_lb`). Shapes whose own ``nearest_normal`` is a closed form (capsule,
rounded box: decided once per class by timing it against the Newton iteration,
:func:`_direct_normal`) use it, with their own ``signed_distance``.

Every evaluation also gives a supporting half-plane: for any θ,
ℓ_θ(p) = p·u(θ) − h(θ) ≤ sd(p); :mod:`~mwr.collision.branch_bound` builds its bounds
along a trace from these.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..geometry.base import ConvexShape
from .tolerances import _MAX_LIVE
from .traces import _TWO_PI


class _Smooth:
    """Evaluation of sd(p, O) and a normal θ with p·u(θ) − h(θ) ≤ sd(p), for any ConvexShape."""

    def __init__(self, shape: ConvexShape, center):
        self.shape = shape
        self.center = np.asarray(center, dtype=float)
        self.direct = _direct_normal(shape, self)
        self.own_sd = type(shape).signed_distance is not ConvexShape.signed_distance
        self.own_normal = type(shape).nearest_normal is not ConvexShape.nearest_normal
        self._grid = None

    def _ell(self, p, th):
        return p[:, 0] * np.cos(th) + p[:, 1] * np.sin(th) - self.shape.support(th)

    def _newton(self, p, theta):
        """Local maximiser of f(θ) = p·u(θ) − h(θ) from ``theta``: Newton on f' with a bracket.

        Until f' has changed sign the steps go uphill (Newton when f'' < 0, at least
        1e-3 and at most 0.5 rad); then the bracket [lo, hi] (f' > 0 at lo, < 0 at hi)
        is kept and a step that leaves it, or that did not halve |f'|, is replaced by
        bisection. Converged when |f'| ≤ 1e-13·(1 + |p|) or the bracket is < 1e-14 rad.
        """
        sh = self.shape
        m = len(p)
        theta = np.array(theta, dtype=float)
        ok = np.zeros(m, dtype=bool)
        lo = np.full(m, np.nan)
        hi = np.full(m, np.nan)
        prev = np.full(m, np.inf)
        act = np.arange(m)
        scale = 1e-13 * (1.0 + np.abs(p).max(axis=1))
        for _ in range(100):
            th = theta[act]
            px, py = p[act, 0], p[act, 1]
            c, s = np.cos(th), np.sin(th)
            with np.errstate(invalid="ignore", over="ignore"):
                d1, d2 = sh.support_derivatives(th)
                f1 = -px * s + py * c - d1
                f2 = -(px * c + py * s) - d2
            finite = np.isfinite(f1)
            la, ha = lo[act], hi[act]
            la = np.where(f1 > 0, th, la)
            ha = np.where(f1 < 0, th, ha)
            lo[act], hi[act] = la, ha
            bracketed = np.isfinite(la) & np.isfinite(ha)
            width = np.abs(ha - la)
            done = finite & ((np.abs(f1) <= scale[act]) | (bracketed & (width <= 1e-14)))
            ok[act[done & ((f2 < 0) | bracketed)]] = True
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = np.where(f2 < 0, -f1 / f2, np.nan)
            # before a bracket: uphill, between 1e-3 and 0.5 rad
            free_step = np.copysign(np.clip(np.where(np.isfinite(newton), np.abs(newton), 0.5), 1e-3, 0.5), f1)
            cand = th + np.where(np.isfinite(newton), newton, np.nan)
            inside = bracketed & np.isfinite(cand) & (cand > np.minimum(la, ha)) & (cand < np.maximum(la, ha))
            good = inside & (np.abs(f1) <= 0.5 * prev[act])
            nxt = np.where(bracketed, np.where(good, cand, 0.5 * (la + ha)), th + free_step)
            prev[act] = np.abs(f1)
            keep = ~done & finite
            theta[act[keep]] = nxt[keep]
            act = act[keep]
            if act.size == 0:
                break
        return theta, ok

    def evaluate(self, p: np.ndarray, guess: np.ndarray | None = None):
        """(g, θ, ℓ): g = sd(p, O), θ a normal, ℓ = p·u(θ) − h(θ) (≤ g; = g at the maximiser).

        The local Newton result is used when it is a stationary point with a positive
        value (then it is the global maximum, see the module docstring); other points
        (inside O, or where the iteration failed) use the shape's own ``nearest_normal``
        when its class overrides it (the overrides are exact: disc, ellipse, capsule,
        rounded box), else the certified search :meth:`global_normal`.
        """
        p = np.asarray(p, dtype=float)
        if len(p) == 0:
            e = np.empty(0)
            return e, e, e
        if self.direct:
            th = np.asarray(self.shape.nearest_normal(p), dtype=float)
            ell = self._ell(p, th)
            return self._value(p, ell), th, ell
        if guess is None:
            guess = np.arctan2(p[:, 1] - self.center[1], p[:, 0] - self.center[0])
        th, ok = self._newton(p, guess)
        ell = self._ell(p, th)
        bad = ~ok | ~(ell > 0.0)
        if np.any(bad):
            if self.own_normal:
                th[bad] = np.asarray(self.shape.nearest_normal(p[bad]), dtype=float)
            else:
                th[bad] = self.global_normal(p[bad], th[bad], ell[bad])
            ell[bad] = self._ell(p[bad], th[bad])
        g = ell.copy()
        if self.own_normal and np.any(bad):
            g[bad] = self._value(p[bad], ell[bad])
        return g, th, ell

    def global_normal(self, p: np.ndarray, seed=None, seed_value=None, tol: float = 1e-14) -> np.ndarray:
        """Certified global maximiser of f(θ) = p·u(θ) − h(θ), for any point (inside O too).

        Branch and bound over the normal angle: with support points X_a, X_b of O at the
        ends of a cell, h(θ) ≥ X·u(θ) for both, so G(θ) = h(θ) − p·u(θ) ≥ max_k (X_k − p)·u(θ)
        on the cell, minimised in closed form (its candidates are the cell's ends, the two
        sinusoids' minima and their crossings, where u ⟂ X_a − X_b). Cells whose bound is
        not below the best G found minus ``tol`` are dropped, the others halved; 16 initial
        cells. The bound is exact on a vertex (X_a = X_b) and across an edge, and its gap
        shrinks quadratically on curved parts. At most 64 live cells per point are kept
        (a point at the centre of a round part has G nearly constant over many normals).
        """
        sh = self.shape
        if self._grid is None:
            t = np.linspace(-math.pi, math.pi, 17)
            x = np.asarray(sh.support_point(t), dtype=float)
            self._grid = (t, x)
        t, x = self._grid
        m = len(p)
        k = len(t) - 1
        gv = (x[None, :, 0] - p[:, None, 0]) * np.cos(t)[None, :] + (x[None, :, 1] - p[:, None, 1]) * np.sin(t)[None, :]
        best = gv[:, :k].min(axis=1)
        bth = t[np.argmin(gv[:, :k], axis=1)]
        if seed is not None:                       # a local maximum found before (any normal gives a valid value)
            sv = np.where(np.isfinite(seed_value), -seed_value, np.inf)
            better = sv < best
            best[better], bth[better] = sv[better], seed[better]
        row = np.repeat(np.arange(m), k)
        ta = np.tile(t[:-1], m)
        tb = np.tile(t[1:], m)
        xa = np.tile(x[:-1], (m, 1))
        xb = np.tile(x[1:], (m, 1))
        for _ in range(80):
            lbv = _cell_lb(p[row], ta, tb, xa, xb)
            keep = lbv < best[row] - tol
            keep = _cap_live(row, lbv, keep, m, 64)
            if not np.any(keep):
                break
            row, ta, tb, xa, xb = row[keep], ta[keep], tb[keep], xa[keep], xb[keep]
            tm = 0.5 * (ta + tb)
            xm = np.asarray(sh.support_point(tm), dtype=float)
            q = p[row]
            gm = (xm[:, 0] - q[:, 0]) * np.cos(tm) + (xm[:, 1] - q[:, 1]) * np.sin(tm)
            old = best.copy()
            np.minimum.at(best, row, gm)
            better = (gm == best[row]) & (gm < old[row])
            bth[row[better]] = tm[better]
            row = np.concatenate([row, row])
            ta, tb = np.concatenate([ta, tm]), np.concatenate([tm, tb])
            xa, xb = np.concatenate([xa, xm]), np.concatenate([xm, xb])
        return bth

    def _value(self, p, ell):
        """sd at points where the normal came from the shape: its own signed distance if it has one (ℓ is only a
        lower bound when that normal is inexact, e.g. on a capsule's core segment), else ℓ."""
        if not self.own_sd:
            return ell
        return np.maximum(np.asarray(self.shape.signed_distance(p), dtype=float), ell)


_DIRECT: dict[type, bool] = {}


def _direct_normal(shape: ConvexShape, ev: "_Smooth") -> bool:
    """Whether the class's own ``nearest_normal`` is faster than the local Newton iteration (decided once per class).

    Shapes with a closed-form nearest normal (capsules, rounded boxes, ...) are then
    evaluated directly; shapes whose ``nearest_normal`` is a global search over normal
    angles go through the Newton iteration and call it only where that fails.
    """
    cls = type(shape)
    if cls not in _DIRECT:
        if cls.nearest_normal is ConvexShape.nearest_normal:
            _DIRECT[cls] = False
        else:
            rng = np.random.default_rng(1)
            c, outer = ev.center, float(np.max(shape.support(np.linspace(-3, 3, 7)) - 0.0))
            p = c + rng.normal(size=(256, 2)) * (abs(outer) + 1.0)
            t0 = time.perf_counter()
            shape.nearest_normal(p)
            t1 = time.perf_counter()
            ev._newton(p, np.arctan2(p[:, 1] - c[1], p[:, 0] - c[0]))
            t2 = time.perf_counter()
            _DIRECT[cls] = (t1 - t0) < (t2 - t1)
    return _DIRECT[cls]


def _cell_lb(p, ta, tb, xa, xb):
    """min over θ ∈ [ta, tb] of max_k (x_k − p)·u(θ), k ∈ {a, b} (closed form)."""
    ax, ay = xa[:, 0] - p[:, 0], xa[:, 1] - p[:, 1]
    bx, by = xb[:, 0] - p[:, 0], xb[:, 1] - p[:, 1]
    cross = np.arctan2(xa[:, 1] - xb[:, 1], xa[:, 0] - xb[:, 0]) + 0.5 * math.pi
    cand = np.stack([ta, tb, cross, cross + math.pi, np.arctan2(-ay, -ax), np.arctan2(-by, -bx)])
    dl = np.mod(cand - ta, _TWO_PI)
    tt = np.where(dl <= tb - ta, ta + dl, ta)
    c, s = np.cos(tt), np.sin(tt)
    return np.maximum(ax * c + ay * s, bx * c + by * s).min(axis=0)


def _cap_live(row, lbv, keep, m, cap: int = _MAX_LIVE):
    """Keep at most ``cap`` intervals per row (those with the lowest bounds)."""
    counts = np.bincount(row[keep], minlength=m)
    if counts.max(initial=0) <= cap:
        return keep
    idx = np.nonzero(keep)[0]
    order = idx[np.lexsort((lbv[idx], row[idx]))]
    r_sorted = row[order]
    first = np.searchsorted(r_sorted, r_sorted, side="left")
    rank = np.arange(len(order)) - first
    out = np.zeros_like(keep)
    out[order[rank < cap]] = True
    return out
