"""E3: equal-angle swing edges between two boundaries (MATH.md §4 k > 1, §6 E3; seed Fig. 4).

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

MATH.md §6: n = 1 is RS-optimal between its ends, n ≥ 2 never is, so n ≥ 2 edges can
only matter where every cheaper free path collides; both are generated (``n_max``),
collision is checked by the caller.

Approximate, stated: roots are seeded from the grid pairs (spacing ≤ b/16 on each
boundary, pairs closer than 2nb) where the residual norm is locally minimal and within
a few grid steps' change of zero, and solved by damped Newton (finite-difference Jacobian) to |residual| ≤ 1e-11;
two roots closer than the grid spacing can be found as one.
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry.boundary import GrownBoundary
from ..path import Path, Segment
from .edges import Candidate, Vertex
from .jumps import boundary_grid

__all__ = ["equal_angle_residuals", "equal_angle_roots", "equal_angle_edges"]


def equal_angle_residuals(bj: GrownBoundary, bk: GrownBoundary, s, t, b: float, n: int) -> np.ndarray:
    """(m, 2) residuals of the E3 equations (module docstring) at arc lengths s on ∂P_j, t on ∂P_k."""
    a, z = bj.pose(s), bk.pose(t)
    p, q, tj, tk = a[:, :2], z[:, :2], a[:, 2], z[:, 2]
    d = q - p
    dist = np.hypot(d[:, 0], d[:, 1])
    psi = np.arctan2(d[:, 1], d[:, 0])
    tilt = np.sin(tj + tk - 2.0 * psi) if n % 2 else np.sin(tj - tk)
    return np.column_stack([tilt, dist - 2.0 * n * b * (1.0 - np.abs(np.sin(tj - psi)))])


def equal_angle_roots(bj: GrownBoundary, bk: GrownBoundary, b: float, n: int, *, per_b: int = 16,
                      iterations: int = 40, tol: float = 1e-11) -> list[tuple[float, float]]:
    """Roots (s, t) of :func:`equal_angle_residuals` (module docstring: seeding and tolerance)."""
    sj, sk = boundary_grid(bj, b, per_b=per_b), boundary_grid(bk, b, per_b=per_b)
    hj, hk = bj.length / len(sj), bk.length / len(sk)
    pj, pk = bj.point(sj), bk.point(sk)
    dist = np.hypot(pj[:, None, 0] - pk[None, :, 0], pj[:, None, 1] - pk[None, :, 1])
    ii, kk = np.nonzero(dist <= 2 * n * b + 2 * (hj + hk))
    if not len(ii):
        return []
    r = equal_angle_residuals(bj, bk, sj[ii], sk[kk], b, n)
    norm = np.full(dist.shape, np.inf)
    norm[ii, kk] = np.max(np.abs(r), axis=1)
    seed = np.isfinite(norm)                     # grid local minima of the residual norm (periodic)
    for di in (-1, 0, 1):
        for dk in (-1, 0, 1):
            if di or dk:
                seed &= norm <= np.roll(np.roll(norm, di, axis=0), dk, axis=1)
    seed &= norm <= 4.0 * (hj + hk) * (1.0 + n)
    si, ki = np.nonzero(seed)
    s, t = sj[si], sk[ki]
    cap = 0.5 * max(hj, hk)
    eps = 1e-7 * (1.0 + max(bj.length, bk.length))
    s0, t0 = s.copy(), t.copy()
    done_s, done_t = [], []
    for _ in range(iterations):
        if not len(s):
            break
        r = equal_angle_residuals(bj, bk, s, t, b, n)
        conv = np.all(np.abs(r) <= tol, axis=1)
        done_s.append(s[conv])
        done_t.append(t[conv])
        s, t, s0, t0, r = s[~conv], t[~conv], s0[~conv], t0[~conv], r[~conv]
        if not len(s):
            break
        js = (equal_angle_residuals(bj, bk, s + eps, t, b, n) - r) / eps
        jt = (equal_angle_residuals(bj, bk, s, t + eps, b, n) - r) / eps
        det = js[:, 0] * jt[:, 1] - jt[:, 0] * js[:, 1]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            ds = -(jt[:, 1] * r[:, 0] - jt[:, 0] * r[:, 1]) / det
            dt = -(js[:, 0] * r[:, 1] - js[:, 1] * r[:, 0]) / det
            scale = np.minimum(1.0, cap / np.hypot(ds, dt))
            s, t = s + scale * ds, t + scale * dt
        # drop what diverges or leaves the neighbourhood of its seed (it belongs to another seed)
        keep = np.isfinite(s) & np.isfinite(t) & (np.abs(s - s0) <= 4 * hj) & (np.abs(t - t0) <= 4 * hk)
        s, t, s0, t0 = s[keep], t[keep], s0[keep], t0[keep]
    s, t = np.concatenate(done_s) if done_s else np.zeros(0), np.concatenate(done_t) if done_t else np.zeros(0)
    ok = np.ones(len(s), dtype=bool)
    roots: dict = {}
    for a, z in zip(np.mod(s[ok], bj.length), np.mod(t[ok], bk.length)):
        roots.setdefault((round(a / hj), round(z / hk)), (float(a), float(z)))
    return list(roots.values())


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
    for n in range(1, n_max + 1):
        for s, t in equal_angle_roots(bj, bk, b, n):
            p, q = bj.point(s), bk.point(t)
            tau_k = float(bk.heading(t))
            psi = math.atan2(q[1] - p[1], q[0] - p[0])
            for cj in (1, -1):
                th = float(bj.heading(s)) + (0.0 if cj == 1 else math.pi)
                alpha = math.asin(min(1.0, abs(math.sin(th - psi))))
                amount = 0.5 * math.pi - alpha
                if amount <= 1e-12:
                    continue
                for first in ("L", "R"):
                    for gear in (1, -1):
                        path = Path((float(p[0]), float(p[1]), th), _arch_segments(first, gear, amount, n), b)
                        e = path.end
                        if math.hypot(e[0] - q[0], e[1] - q[1]) > 1e-9 or abs(math.sin(e[2] - tau_k)) > 1e-9:
                            continue
                        ck = 1 if math.cos(e[2] - tau_k) > 0 else -1
                        out.append(Candidate(Vertex(j, round(s, 12), cj), Vertex(k, round(t, 12), ck), path, "E3"))
    return out
