"""Pontryagin data of free paths: the constants (c1, c2, c3), the class, φ1 and φ2
(docs/theory.md, "The maximum principle inside the free space").

With λ0 = −2 the costate is λ = (c1, c2, λ3), λ3 = c1 y − c2 x + c3 (seed eq. 18), and

    φ1 = (c1 cos θ + c2 sin θ)/2 − λ3/(2b),   φ2 = (c1 cos θ + c2 sin θ)/2 + λ3/(2b)

(seed eq. 12 with f1, f2 of eq. 2). Both are *linear* in c = (c1, c2, c3), and along a
segment the φ of an active wheel is constant (φ̇1 ∝ u2, φ̇2 ∝ u1). So the conditions
"φ_i = sign(u_i) for every active wheel" at both ends of every segment (control law,
seed eq. 24, which also gives H = 0, eq. 13) form a linear system A c = s, solved by
least squares here. Its residual is reported, and every inequality |φ_i| ≤ 1
(eq. 14) is checked in closed form: on a turning segment φ_i = κ_i (c1 cos θ +
c2 sin θ) + C_i is a sinusoid in the heading, on a straight one it is affine in the
position, so its extrema over a segment are found exactly.

A path that turns one way only, with |v| ≤ b|ω| throughout (swings and rotations in
place, no straight), is *loose*: c = (0, 0, ±2b), φ1 = −φ2 = ∓1 (seed Def. 2). All
others are *tight* (|c1| + |c2| ≠ 0); k = |(c1, c2)|/2 sets the regime: k < 1 (no
straight, strip half-width b/k > b), k = 1 (straights on the centreline ℓ), k > 1
(α = arccos(1/k)). Observed on random RS-optimal paths (tests/test_extremal.py): k = 1
for every word with a straight, k > 1 for some CCC/CCCC words, and never k < 1 — the
only multiplier of a one-way ``C|C|C`` is the loose one.

When the system is rank deficient (degenerate words such as a lone ``CC``) the
multipliers are not unique; then a small linear programme over the null space picks
the member that minimises the largest |φ_i| on 64 headings per segment. That
selection is sampled (approximate); the final |φ_i| check is still exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInputError
from .path import Path, _PIVOT

__all__ = ["Extremal", "extremal", "switching_functions", "costate"]

K_TOL = 1e-9
"""Tolerance on k for the regime k = 1 (relative)."""


def costate(c, q) -> np.ndarray:
    """λ = (c1, c2, c1 y − c2 x + c3) at configurations q of shape (..., 3) (seed eq. 18)."""
    q = np.asarray(q, dtype=float)
    c1, c2, c3 = c
    lam3 = c1 * q[..., 1] - c2 * q[..., 0] + c3
    return np.stack([np.full_like(lam3, c1), np.full_like(lam3, c2), lam3], axis=-1)


def switching_functions(c, q, b: float) -> tuple[np.ndarray, np.ndarray]:
    """φ1 = ⟨λ, f1⟩ and φ2 = ⟨λ, f2⟩ (seed eq. 12) at configurations q (..., 3)."""
    q = np.asarray(q, dtype=float)
    c1, c2, c3 = c
    h = 0.5 * (c1 * np.cos(q[..., 2]) + c2 * np.sin(q[..., 2]))
    lam3 = c1 * q[..., 1] - c2 * q[..., 0] + c3
    return h - lam3 / (2.0 * b), h + lam3 / (2.0 * b)


def _rows(q, b: float) -> np.ndarray:
    """Coefficient rows of φ1 and φ2 in c at one configuration."""
    x, y, th = q
    ct, st = 0.5 * math.cos(th), 0.5 * math.sin(th)
    return np.array([[ct - y / (2 * b), st + x / (2 * b), -1.0 / (2 * b)],
                     [ct + y / (2 * b), st - x / (2 * b), 1.0 / (2 * b)]])


@dataclass(frozen=True)
class Extremal:
    """PMP data of a free path.

    Attributes
    ----------
    c : (c1, c2, c3) of seed eq. (18), in the world frame, with λ0 = −2.
    kind : "loose", "tight", or "trivial" (the empty path, u ≡ 0).
    k : |(c1, c2)|/2; ``regime`` is "k<1", "k=1" or "k>1" for tight paths.
    alpha : arccos(1/k) for k > 1, 0 for k = 1, None otherwise.
    residual : largest |φ_i − sign(u_i)| over active wheels at segment ends.
    max_abs_phi : the exact max over the path of max(|φ1|, |φ2|).
    """

    c: tuple[float, float, float]
    kind: str
    k: float
    regime: str | None
    alpha: float | None
    b: float
    residual: float
    max_abs_phi: float

    def switching(self, q) -> tuple[np.ndarray, np.ndarray]:
        """φ1, φ2 at configurations q (..., 3)."""
        return switching_functions(self.c, q, self.b)

    def along(self, path: Path, t) -> tuple[np.ndarray, np.ndarray]:
        """φ1(t), φ2(t) along ``path`` at times t."""
        return self.switching(path.state_at(t))

    def costate(self, q) -> np.ndarray:
        """λ at configurations q."""
        return costate(self.c, q)

    def hamiltonian(self, path: Path, t) -> np.ndarray:
        """H = u1 φ1 + u2 φ2 − (|u1| + |u2|) (seed eq. 13) at times t (use interior times of segments)."""
        u1, u2 = path.wheel_speeds(t)
        p1, p2 = self.along(path, t)
        return u1 * p1 + u2 * p2 - (np.abs(u1) + np.abs(u2))


def _segment_phi_range(c, q0, seg, b: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """Exact [min, max] of φ1 and of φ2 over one segment starting at q0."""
    c1, c2, c3 = c
    x0, y0, th0 = q0
    if seg.kind == "S":
        q1 = seg.end(q0, b)
        p = switching_functions(c, np.array([q0, q1]), b)
        return (float(p[0].min()), float(p[0].max())), (float(p[1].min()), float(p[1].max()))
    rho = _PIVOT[seg.kind] * b
    px, py = x0 - rho * math.sin(th0), y0 + rho * math.cos(th0)   # pivot = centre + ρ n(θ0)
    base = (c1 * py - c2 * px + c3) / (2.0 * b)
    # φ1 = (1 + ρ/b) h/2 − base, φ2 = (1 − ρ/b) h/2 + base with h = c1 cos θ + c2 sin θ
    th1 = th0 + seg.delta_theta
    lo_th, hi_th = min(th0, th1), max(th0, th1)
    hs = [c1 * math.cos(t) + c2 * math.sin(t) for t in (lo_th, hi_th)]
    psi, amp = math.atan2(c2, c1), math.hypot(c1, c2)
    for target, value in ((psi, amp), (psi + math.pi, -amp)):
        n = math.ceil((lo_th - target) / (2 * math.pi))
        if target + 2 * math.pi * n <= hi_th:
            hs.append(value)
    h_lo, h_hi = min(hs), max(hs)
    out = []
    for kappa, off in ((0.5 * (1 + rho / b), -base), (0.5 * (1 - rho / b), base)):
        a, bb = kappa * h_lo + off, kappa * h_hi + off
        out.append((min(a, bb), max(a, bb)))
    return out[0], out[1]


def _max_abs_phi(c, path: Path) -> float:
    worst = 0.0
    for q0, seg in zip(path.junctions[:-1], path.segments):
        for lo, hi in _segment_phi_range(c, tuple(q0), seg, path.b):
            worst = max(worst, abs(lo), abs(hi))
    return worst


def _active_equations(path: Path, origin) -> tuple[np.ndarray, np.ndarray]:
    rows, rhs = [], []
    ox, oy = origin
    for q0, q1, seg in zip(path.junctions[:-1], path.junctions[1:], path.segments):
        for q in (q0, q1):
            r = _rows((q[0] - ox, q[1] - oy, q[2]), path.b)
            for i, u in enumerate(seg.wheels):
                if u != 0.0:
                    rows.append(r[i])
                    rhs.append(math.copysign(1.0, u))
    return np.array(rows), np.array(rhs)


def _null_space_choice(path: Path, origin, c_p, null) -> np.ndarray:
    """Member of c_p + null·z minimising the largest |φ_i| on sampled headings (approximate)."""
    from scipy.optimize import linprog

    pts = []
    for q0, seg in zip(path.junctions[:-1], path.segments):
        f = np.linspace(0.0, 1.0, 64)
        sub = Path(tuple(q0), (seg,), path.b)
        pts.append(sub.state_at(f * sub.duration))
    q = np.concatenate(pts)
    q = q - np.array([origin[0], origin[1], 0.0])
    rows = np.concatenate([np.array([_rows(qq, path.b)[i] for qq in q]) for i in (0, 1)])
    base = rows @ c_p
    m = rows @ null
    nz = null.shape[1]
    # variables (z, t): minimise t subject to −t ≤ base + m z ≤ t
    a_ub = np.block([[m, -np.ones((len(base), 1))], [-m, -np.ones((len(base), 1))]])
    b_ub = np.concatenate([-base, base])
    res = linprog(np.r_[np.zeros(nz), 1.0], A_ub=a_ub, b_ub=b_ub,
                  bounds=[(-1e3, 1e3)] * nz + [(0, None)], method="highs")
    return c_p + null @ res.x[:nz] if res.success else c_p


def extremal(path: Path, *, prefer: str = "loose") -> Extremal:
    """The PMP constants and class of a free path (docs/theory.md, "The maximum principle inside the free space").

    The path is assumed to be an extremal (e.g. from :func:`mwr.shortest_free_path` or
    :func:`mwr.loose_paths`); ``residual`` and ``max_abs_phi`` say how well it is one:
    for a normal extremal ``residual ≈ 0`` and ``max_abs_phi ≤ 1``.

    A one-way swing path admits the loose multiplier and may admit tight ones too
    (for instance ``C|C|C`` with k < 1); ``prefer="tight"`` solves for the tight one.

    Raises
    ------
    mwr.errors.InvalidInputError
        If ``path`` is not a :class:`mwr.Path`.
    """
    if not isinstance(path, Path):
        raise InvalidInputError("path", f"must be an mwr.Path, got {type(path).__name__}")
    path = path.simplified(tol=0.0)
    b = path.b
    if not path.segments:
        return Extremal((0.0, 0.0, 0.0), "trivial", 0.0, None, None, b, 0.0, 0.0)
    turns = {math.copysign(1.0, s.delta_theta) for s in path.segments if s.kind != "S"}
    if prefer not in ("loose", "tight"):
        raise InvalidInputError("prefer", f"must be 'loose' or 'tight', got {prefer!r}")
    if prefer == "loose" and all(s.kind != "S" for s in path.segments) and len(turns) == 1:
        c = (0.0, 0.0, 2.0 * b * turns.pop())
        return _finish(path, c, "loose")
    origin = path.start[:2]
    a, rhs = _active_equations(path, origin)
    sol, _, rank, sv = np.linalg.lstsq(a, rhs, rcond=None)
    if rank < 3:
        _, s, vt = np.linalg.svd(a)
        null = vt[rank:].T
        sol = _null_space_choice(path, origin, sol, null)
    c1, c2, c3 = (float(v) for v in sol)
    c3 = c3 - c1 * origin[1] + c2 * origin[0]     # back to world coordinates
    return _finish(path, (c1, c2, c3), "tight")


def _finish(path: Path, c, kind: str) -> Extremal:
    a, rhs = _active_equations(path, (0.0, 0.0))
    residual = float(np.max(np.abs(a @ np.array(c) - rhs))) if len(rhs) else 0.0
    k = 0.5 * math.hypot(c[0], c[1])
    regime = alpha = None
    if kind == "tight":
        if abs(k - 1.0) <= K_TOL:
            regime, alpha = "k=1", 0.0
        elif k < 1.0:
            regime = "k<1"
        else:
            regime, alpha = "k>1", math.acos(1.0 / k)
    return Extremal(tuple(float(v) for v in c), kind, k, regime, alpha, path.b, residual,
                    float(_max_abs_phi(c, path)))
