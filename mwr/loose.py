"""Loose optimal paths: one turning direction, cost b·|Δθ|
(docs/theory.md, "The maximum principle inside the free space", seed §IV-E).

A motion that only turns one way with |v| ≤ b|ω| rotates about points on the axle;
with the pivot at signed offset ρ ∈ [−b, b] along the left normal, the centre moves
by dp = ρ (cos θ, sin θ) dθ. So a path of total rotation Δ displaces the centre by

    D = ∫ ρ(θ) e(θ) dθ,   e(θ) = (cos θ, sin θ),

and costs b·|Δ| whatever ρ(θ) is (seed eq. 3: L = b|ω| when |v| ≤ b|ω|). It is
optimal exactly when that equals the free optimum, i.e. when the Reeds–Shepp
distance is b·|Δθ| with Δθ wrapped to (−π, π].

The members returned here are, after an optional rotation in place ``lead`` (a
one-parameter family a planner can search for a collision-free member), the
structures ``C P C'``, ``P C C'``, ``C C' P`` and ``P C P`` with C, C' swings about the two
different wheels (turning CCW: ``L+``, ``R-``, ``P+``; turning CW: ``L-``, ``R+``, ``P-``).
Writing E(θ) = (sin θ, −cos θ), each is a closed form (two unit vectors with a known
sum, or a circle meeting the unit circle) with at most two roots per wheel order; see
``_members``. Together they reach every loose-optimal goal (tested on random goals
built from random pivot profiles ρ(θ)). This is the seed's form
``R_α P_{π−γ} L_γ … L_β`` with one alternation; longer alternations rotate by more
than π and are never optimal without obstacles (the planner's loose edge family E7
handles those).
"""

from __future__ import annotations

import math

import numpy as np

from . import _validate
from .errors import InvalidParameterError
from .path import Path, Segment, wrap_angle
from .reeds_shepp import free_distance

__all__ = ["loose_paths", "is_loose_optimal"]


def _e(theta: float) -> np.ndarray:
    return np.array([math.sin(theta), -math.cos(theta)])


def _angle_of(v: np.ndarray) -> float:
    return math.atan2(v[0], -v[1])


def _swing(rho_sign: float, s: float, angle: float) -> Segment:
    """Swing turning in direction s by |angle| about the left (ρ = +b) or right (ρ = −b) wheel."""
    return Segment("L", s * angle) if rho_sign > 0 else Segment("R", -s * angle)


def is_loose_optimal(q0, q1, b: float, *, tol: float = 1e-9) -> list[float]:
    """Turning directions (+1 CCW, −1 CW) in which a loose path is optimal from q0 to q1.

    Empty when the free optimum exceeds b·|Δθ| by more than ``tol·(1 + cost)``; both
    directions when Δθ = ±π.
    """
    q0 = _validate.configuration(q0, "q0")
    q1 = _validate.configuration(q1, "q1")
    b = _validate.positive(b, "b (half axle length)")
    d = free_distance(q0, q1, b)
    dth = wrap_angle(q1[2] - q0[2])
    if abs(d - b * abs(dth)) > tol * (1.0 + d):
        return []
    if abs(dth) >= math.pi - tol:
        return [1.0, -1.0]
    return [math.copysign(1.0, dth)] if dth != 0.0 else [1.0]


def _unit_pair(w: np.ndarray, tol: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """The unit vectors (p, q) with p + q = w: none, one or two pairs."""
    m = 0.5 * w
    nm = float(np.hypot(*m))
    if nm > 1.0 + tol or nm == 0.0:
        return []
    h = math.sqrt(max(0.0, 1.0 - nm * nm))
    perp = np.array([-m[1], m[0]]) / nm
    return [(m + h * perp, m - h * perp), (m - h * perp, m + h * perp)]


def _turn(s: float, frm: float, to: float, tol: float) -> float:
    """Rotation in direction s from heading ``frm`` to heading ``to``, in [0, 2π)."""
    a = (s * (to - frm)) % (2 * math.pi)
    return 0.0 if a > 2 * math.pi - tol else a


def _members(qa, q1, total: float, s: float, b: float, tol: float) -> list[tuple[Segment, ...]]:
    """Closed-form loose members from qa (heading θa) rotating by s·total to q1.

    Structures, for either wheel first (σ = ±1):
    ``C P C'``  E(θa + s·a) + E(θ1 − s·c) = D/(σb) + E(θa) + E(θ1);
    ``P C C'``  2E(u) − E(θx) = D/(σb) + E(θ1)  (u the heading at the swing switch);
    ``P C P``   E(θx + s·a) + E(θx + π) = D/(σb)  (one wheel only).
    """
    d = np.array([q1[0] - qa[0], q1[1] - qa[1]]) / b
    th_a, th_1 = qa[2], qa[2] + s * total
    out = []
    for sigma in (1.0, -1.0):
        w = d / sigma
        for p, q in _unit_pair(w + _e(th_a) + _e(th_1), tol):                      # C P C'
            a, c = _turn(s, th_a, _angle_of(p), tol), _turn(s, _angle_of(q), th_1, tol)
            out.append((_swing(sigma, s, a), Segment("P", s * (total - a - c)), _swing(-sigma, s, c)))
        for p, q in _unit_pair(w, tol):                                             # P C P
            x = _turn(s, th_a, _angle_of(q) + math.pi, tol)
            a = _turn(s, th_a + s * x, _angle_of(p), tol)
            out.append((Segment("P", s * x), _swing(sigma, s, a), Segment("P", s * (total - x - a))))
        v = w + _e(th_1)                                                            # P C C'
        nv = float(np.hypot(*v))
        kappa = (3.0 + nv * nv) / (4.0 * nv) if nv > 0 else math.inf
        if kappa <= 1.0 + tol:
            vh = v / nv
            for sign in (1.0, -1.0):
                p = kappa * vh + sign * math.sqrt(max(0.0, 1.0 - kappa * kappa)) * np.array([-vh[1], vh[0]])
                u = _angle_of(p)
                x = _turn(s, th_a, _angle_of(2.0 * p - v), tol)
                a = _turn(s, th_a + s * x, u, tol)
                out.append((Segment("P", s * x), _swing(sigma, s, a), _swing(-sigma, s, total - x - a)))
    return [segs for segs in out if all(g.amount * s * _TURN_SIGN[g.kind] >= -tol for g in segs)]


_TURN_SIGN = {"P": 1.0, "L": 1.0, "R": -1.0}


def loose_paths(q0, q1, b: float, *, lead: float = 0.0, tol: float = 1e-9) -> list[Path]:
    """Loose optimal paths from q0 to q1, or [] when no loose path is optimal.

    Parameters
    ----------
    q0, q1 : (x, y, θ)
    b : half axle length.
    lead : rotation in place (radians, ≥ 0) made before the first swing; members exist
        for lead ∈ [0, |Δθ|] only where the target stays reachable, so some leads give [].
    tol : tolerance on the optimality test and on the angle bounds.

    Returns
    -------
    list of Path, cheapest first (all cost b·|Δθ|), each ending at q1 to 1e-9 and
    turning one way only, with zero-length segments dropped; duplicates removed.
    """
    q0 = _validate.configuration(q0, "q0")
    q1 = _validate.configuration(q1, "q1")
    b = _validate.positive(b, "b (half axle length)")
    lead = _validate.finite(lead, "lead")
    if lead < 0:
        raise InvalidParameterError("lead", f"must be ≥ 0, got {lead}")
    found: dict[str, Path] = {}
    for s in is_loose_optimal(q0, q1, b, tol=tol):
        dth = wrap_angle(q1[2] - q0[2])
        total = abs(dth) if math.copysign(1.0, dth) == s or dth == 0.0 else 2 * math.pi - abs(dth)
        if lead > total + tol:
            continue
        pre = Segment("P", s * min(lead, total))
        qa = pre.end(q0, b)
        rest = total - abs(pre.amount)
        candidates = [Path(q0, (pre,) + segs, b) for segs in _members(qa, q1, rest, s, b, tol)]
        # C C' P: the reversal of a P C C' member from q1 back to qa
        back = [Path(q1, segs, b).reversed() for segs in _members(q1, qa, rest, -s, b, tol)]
        candidates += [Path(q0, (pre,) + p.segments, b) for p in back]
        for path in candidates:
            path = path.simplified(tol=1e-12)      # rounding leaves ±1e-16 pieces
            e = np.array(path.end) - np.array(q1)
            e[2] = wrap_angle(e[2])
            if np.max(np.abs(e)) <= 1e-9 * (1.0 + np.max(np.abs(q1[:2]))):
                found.setdefault(" ".join(f"{g.kind}{g.amount:.9f}" for g in path.segments), path)
    return sorted(found.values(), key=lambda p: (p.cost, len(p.segments)))
