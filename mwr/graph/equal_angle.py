"""E3: equal-angle swing edges between two boundaries
(the k > 1 extremals of docs/theory.md, "The maximum principle inside the free space"; seed Fig. 4).

A tight extremal with k > 1 crosses its centreline ℓ at the angle α = arccos(1/k) and
swings between ℓ and the strip edge |δ| = b cos α; an *arch* is two swings of π/2 − α
with a cusp between them, advances the centre D₁ = 2b(1 − sin α) along ℓ and tilts the
heading to the mirror image about the normal of ℓ. Jump points lie on ℓ (Lemma 4) with
the heading tangent to ∂P (Lemma 3). So ``p_j ∈ ∂P_j`` and ``p_k ∈ ∂P_k`` are joined by
n arches iff, with ψ the direction of ``p_k − p_j`` and τ the tangent directions,

    n odd:  sin(τ_j + τ_k − 2ψ) = 0        (mirrored tilt)
    n even: sin(τ_j − τ_k) = 0             (same tilt)
    |p_k − p_j| = 2nb(1 − |sin(τ_j − ψ)|)  (α = the angle between τ_j and ψ)

two equations in the arc lengths (s, t): isolated roots. The path is 2n swings of
π/2 − α about alternating wheels, a cusp after every odd-numbered swing (at the strip
edge) and none after the even ones (the crossings of ℓ): ``C|C`` for n = 1, the seed's
``R L R L`` = ``C|C C|C`` for n = 2. Every wheel order and gear is built and kept only
if it ends at ``p_k`` tangent to ∂P_k (to 1e-9), so a root that is not realised by an
arch is dropped rather than trusted.

Checked numerically: n = 1 is RS-optimal between its ends, n ≥ 2 never is, so n ≥ 2 edges can
only matter where every cheaper free path collides; both are generated (``n_max``),
collision is checked by the caller.

Approximate, stated: roots are seeded from the grid pairs (spacing ≤ b/16 on each
boundary, coarser where :data:`~mwr.graph.jumps.MAX_GRID_POINTS` binds; pairs closer
than 2nb) where the residual norm is locally minimal and within a few grid steps'
change of zero, and solved by damped Newton (finite-difference Jacobian) to
|residual| ≤ 1e-11; two roots closer than the grid spacing can be found as one.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from ..geometry.boundary import GrownBoundary
from ..path import Path, Segment
from .edges import Candidate, Vertex, _junctions, _wrap
from .jumps import boundary_grid

__all__ = ["equal_angle_residuals", "equal_angle_roots", "equal_angle_roots_all", "equal_angle_edges"]


def equal_angle_residuals(bj: GrownBoundary, bk: GrownBoundary, s, t, b: float, n: int) -> np.ndarray:
    """(m, 2) residuals of the E3 equations (module docstring) at arc lengths s on ∂P_j, t on ∂P_k."""
    return _residuals(bj.pose(s), bk.pose(t), b, n)


def _residuals(a: np.ndarray, z: np.ndarray, b: float, n) -> np.ndarray:
    """The residuals from the poses (x, y, τ) of the two points; ``n`` an arch count or an array of them."""
    p, q, tj, tk = a[:, :2], z[:, :2], a[:, 2], z[:, 2]
    d = q - p
    dist = np.hypot(d[:, 0], d[:, 1])
    psi = np.arctan2(d[:, 1], d[:, 0])
    if np.ndim(n):
        tilt = np.where(n % 2 == 1, np.sin(tj + tk - 2.0 * psi), np.sin(tj - tk))
    else:
        tilt = np.sin(tj + tk - 2.0 * psi) if n % 2 else np.sin(tj - tk)
    return np.column_stack([tilt, dist - 2.0 * n * b * (1.0 - np.abs(np.sin(tj - psi)))])


def _grid(bj: GrownBoundary, b: float, per_b: int) -> tuple[np.ndarray, np.ndarray]:
    """The seed grid (:func:`boundary_grid`, spacing ≤ b/per_b) and its poses, kept with the boundary."""
    key = ("equal-angle grid", b, per_b)
    hit = bj._memo.get(key)
    if hit is None:
        s = boundary_grid(bj, b, per_b=per_b)
        hit = bj._memo[key] = (s, bj.pose(s))
    return hit


def equal_angle_roots(bj: GrownBoundary, bk: GrownBoundary, b: float, n: int, *, per_b: int = 16,
                      iterations: int = 40, tol: float = 1e-11) -> list[tuple[float, float]]:
    """Roots (s, t) of :func:`equal_angle_residuals` (module docstring: seeding and tolerance)."""
    return equal_angle_roots_all(bj, bk, b, (n,), per_b=per_b, iterations=iterations, tol=tol)[n]


def _seeds(norm_of, ii, kk, shape, bound):
    """Grid pairs (ii, kk) where the residual norm is ≤ ``bound`` and ≤ its 8 neighbours' (periodic; inf off the pairs).

    The pairs are looked up by their flat index in a sorted array (memory linear in the
    pairs, not in the product of the grids).
    """
    key = ii.astype(np.int64) * shape[1] + kk
    order = np.argsort(key, kind="stable")
    sorted_key, sorted_norm = key[order], norm_of[order]
    ok = norm_of <= bound
    for di in (-1, 0, 1):
        for dk in (-1, 0, 1):
            if di or dk:
                nb = ((ii - di) % shape[0]).astype(np.int64) * shape[1] + (kk - dk) % shape[1]
                at = np.minimum(np.searchsorted(sorted_key, nb), max(len(sorted_key) - 1, 0))
                there = np.where(sorted_key[at] == nb, sorted_norm[at], np.inf) if len(sorted_key) else np.inf
                ok &= norm_of <= there
    return ii[ok], kk[ok]


def _close_pairs(pj: np.ndarray, pk: np.ndarray, reach: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(i, k, |pj[i] − pk[k]|) for the pairs closer than ``reach``, in row-major order (a cKDTree query)."""
    if len(pj) * len(pk) <= _DENSE_PAIRS:
        dist = np.hypot(pj[:, None, 0] - pk[None, :, 0], pj[:, None, 1] - pk[None, :, 1])
        i, k = np.nonzero(dist <= reach)
        return i, k, dist[i, k]
    lists = cKDTree(pj).query_ball_tree(cKDTree(pk), reach * (1 + 1e-12))
    i = np.repeat(np.arange(len(pj)), [len(x) for x in lists])
    k = np.array([c for x in lists for c in sorted(x)], dtype=int)
    d = np.hypot(pj[i, 0] - pk[k, 0], pj[i, 1] - pk[k, 1])
    keep = d <= reach
    return i[keep], k[keep], d[keep]


_DENSE_PAIRS = 4_000_000
"""Above this many grid pairs the close pairs come from a k-d tree instead of the dense distance matrix."""


def equal_angle_roots_all(bj: GrownBoundary, bk: GrownBoundary, b: float, ns=(1, 2), *, per_b: int = 16,
                          iterations: int = 40, tol: float = 1e-11) -> dict:
    """:func:`equal_angle_roots` for several arch counts at once: {n: roots}.

    Every seed is iterated on its own (the Newton steps of different seeds and arch counts
    share only the pose evaluations), so the roots are those of one count at a time.
    """
    sj, aj = _grid(bj, b, per_b)
    sk, ak = _grid(bk, b, per_b)
    hj, hk = bj.length / len(sj), bk.length / len(sk)
    out = {n: [] for n in ns}
    if not ns:
        return out
    reach = (2 * max(ns) * b + 2 * (hj + hk)) * (1 + 1e-9) + 1e-9    # a margin: the filter only drops far pairs
    pj, pk = aj[:, :2], ak[:, :2]
    lo, hi = pk.min(axis=0) - reach, pk.max(axis=0) + reach      # only grid points within reach of the other set
    rows = np.flatnonzero(np.all((pj >= lo) & (pj <= hi), axis=1))
    lo, hi = pj[rows].min(axis=0, initial=np.inf) - reach, pj[rows].max(axis=0, initial=-np.inf) + reach
    cols = np.flatnonzero(np.all((pk >= lo) & (pk <= hi), axis=1))
    if not len(rows) or not len(cols):
        return out
    pri, pci, pdist = _close_pairs(pj[rows], pk[cols], 2 * max(ns) * b + 2 * (hj + hk))
    seeds_s, seeds_t, seeds_n = [], [], []
    for n in ns:
        near = pdist <= 2 * n * b + 2 * (hj + hk)
        ri, ci = pri[near], pci[near]
        if not len(ri):
            continue
        ii, kk = rows[ri], cols[ci]
        r = _residuals(aj[ii], ak[kk], b, n)
        si, ki = _seeds(np.max(np.abs(r), axis=1), ii, kk, (len(sj), len(sk)), 4.0 * (hj + hk) * (1.0 + n))
        seeds_s.append(sj[si])
        seeds_t.append(sk[ki])
        seeds_n.append(np.full(len(si), float(n)))
    if not seeds_s:
        return out
    s, t, nn = np.concatenate(seeds_s), np.concatenate(seeds_t), np.concatenate(seeds_n)
    cap = 0.5 * max(hj, hk)
    eps = 1e-7 * (1.0 + max(bj.length, bk.length))
    s0, t0 = s.copy(), t.copy()
    done = []
    for _ in range(iterations):
        m = len(s)
        if not m:
            break
        a = bj.pose(np.concatenate([s, s + eps]))            # at s, and at s + eps for the Jacobian
        z = bk.pose(np.concatenate([t, t + eps]))
        r = _residuals(a[:m], z[:m], b, nn)
        conv = np.all(np.abs(r) <= tol, axis=1)
        done.append((s[conv], t[conv], nn[conv]))
        live = ~conv
        s, t, s0, t0, nn, r = s[live], t[live], s0[live], t0[live], nn[live], r[live]
        if not len(s):
            break
        js = (_residuals(a[m:][live], z[:m][live], b, nn) - r) / eps
        jt = (_residuals(a[:m][live], z[m:][live], b, nn) - r) / eps
        det = js[:, 0] * jt[:, 1] - jt[:, 0] * js[:, 1]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            ds = -(jt[:, 1] * r[:, 0] - jt[:, 0] * r[:, 1]) / det
            dt = -(js[:, 0] * r[:, 1] - js[:, 1] * r[:, 0]) / det
            scale = np.minimum(1.0, cap / np.hypot(ds, dt))
            s, t = s + scale * ds, t + scale * dt
        # drop what diverges or leaves the neighbourhood of its seed (it belongs to another seed)
        keep = np.isfinite(s) & np.isfinite(t) & (np.abs(s - s0) <= 4 * hj) & (np.abs(t - t0) <= 4 * hk)
        s, t, s0, t0, nn = s[keep], t[keep], s0[keep], t0[keep], nn[keep]
    if not done:
        return out
    s, t, nn = (np.concatenate(v) for v in zip(*done))
    for n in ns:
        m = nn == n
        roots: dict = {}
        for a, z in zip(np.mod(s[m], bj.length), np.mod(t[m], bk.length)):
            roots.setdefault((round(a / hj), round(z / hk)), (float(a), float(z)))
        out[n] = list(roots.values())
    return out


def _arch_segments(first: str, gear: int, amount: float, n: int) -> tuple[Segment, ...]:
    """2n swings of ``amount`` about alternating wheels; a cusp after swings 1, 3, 5, …"""
    other = "R" if first == "L" else "L"
    segs, g = [], gear
    for i in range(2 * n):
        segs.append(Segment(first if i % 2 == 0 else other, g * amount))
        if i % 2 == 0:
            g = -g
    return tuple(segs)


def equal_angle_edges(j: int, bj: GrownBoundary, k: int, bk: GrownBoundary, b: float,
                      n_max: int = 2) -> list[Candidate]:
    """E3 candidates between ∂P_j and ∂P_k for arch counts 1..n_max (module docstring)."""
    out = []
    for n, roots in equal_angle_roots_all(bj, bk, b, tuple(range(1, n_max + 1))).items():
        if not roots:
            continue
        st = np.array(roots)
        for (s, t), (px, py, tau_j), (qx, qy, tau_k) in zip(roots, bj.pose(st[:, 0]).tolist(),
                                                            bk.pose(st[:, 1]).tolist()):
            psi = math.atan2(qy - py, qx - px)
            for cj in (1, -1):
                th = tau_j + (0.0 if cj == 1 else math.pi)
                alpha = math.asin(min(1.0, abs(math.sin(th - psi))))
                amount = 0.5 * math.pi - alpha
                if amount <= 1e-12:
                    continue
                for first in ("L", "R"):
                    for gear in (1, -1):
                        segs = _arch_segments(first, gear, amount, n)
                        ex, ey, eth = _junctions((px, py, th), segs, b)[-1]
                        eth = _wrap(eth)
                        if math.hypot(ex - qx, ey - qy) > 1e-9 or abs(math.sin(eth - tau_k)) > 1e-9:
                            continue
                        ck = 1 if math.cos(eth - tau_k) > 0 else -1
                        path = Path((px, py, th), segs, b)
                        out.append(Candidate(Vertex(j, round(s, 12), cj), Vertex(k, round(t, 12), ck), path, "E3"))
    return out
