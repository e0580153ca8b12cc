"""The reference planner against closed forms on one and two discs (issue 17, item 2).

The closed forms here are computed by this file alone (tangent lines and arcs, no mwr
geometry): the minimum wheel rotation of a path is at least the length of the path of its
axle midpoint (L = max(|v|, b|ω|) ≥ |v|), so the shortest point path around the grown
discs is a lower bound; where the start and goal headings are the directions of that
taut string and the grown radii exceed b (so its arcs are gentle), the robot can follow it
at cost equal to its length, and the bound is the optimum.  The reference (an independent
sampled search) must be finite, above this optimum, never dearer at a finer resolution,
and within its sampling error of it; the exact planner must equal it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr
from mwr.geometry import Disc
from mwr.reference import plan_reference


def _perp(u):
    return np.array([-u[1], u[0]])


def _unit(t):
    return np.array([math.cos(t), math.sin(t)])


def _taut_string(a, b, circles):
    """Length and end headings of the string from point a around ``circles`` to point b.

    ``circles`` is a sequence of (centre, radius, σ) with σ = +1 for a counter-clockwise
    pass, −1 clockwise.  On a circle passed with orientation σ the tangent point of a line of
    direction u is T = C − σR·perp(u); each tangent direction solves perp(u)·D = Δρ for the
    gap D between the two things joined (ρ = σR, Δρ as in the code).  Returns (length, θ_a,
    θ_b, pieces) with the straight pieces as point pairs (for the caller's freedom check).
    """
    cs = [(np.asarray(c, float), float(r), int(s)) for c, r, s in circles]
    dirs, straight, pieces = [], 0.0, []

    def join(p, q, drho):                    # direction and length of the tangent from p-side to q-side
        d = q - p
        dist = float(np.hypot(*d))
        th = math.atan2(d[1], d[0]) - math.asin(drho / dist)
        return th, math.sqrt(dist * dist - drho * drho)

    ends = [np.asarray(a, float)] + [c for c, _, _ in cs] + [np.asarray(b, float)]
    rhos = [0.0] + [s * r for _, r, s in cs] + [0.0]
    for k in range(len(ends) - 1):
        th, ln = join(ends[k], ends[k + 1], rhos[k + 1] - rhos[k])
        u = _unit(th)
        p0 = ends[k] - rhos[k] * _perp(u)
        pieces.append((p0, p0 + ln * u))
        dirs.append(th)
        straight += ln
    arcs = sum(r * ((s * (dirs[k + 1] - dirs[k])) % (2 * math.pi)) for k, (_, r, s) in enumerate(cs))
    return straight + arcs, dirs[0], dirs[-1], pieces


def _free(pieces, discs):
    """Every straight piece keeps its distance to every grown disc centre ≥ R (up to 1e-9)."""
    for p, q in pieces:
        d = q - p
        for c, rr in discs:
            t = np.clip((c - p) @ d / (d @ d), 0.0, 1.0)
            if np.hypot(*(p + t * d - c)) < rr - 1e-9:
                return False
    return True


def _optimum(a, b, discs):
    """The shortest point path from a to b around ``discs`` [(centre, grown radius)], both blocking the line a–b.

    With the line a–b crossing every disc, a shortest path passes each disc on one side:
    the candidates are the 2^n side choices (in the discs' order along the line); those
    whose straight pieces cross a disc are not paths.  Returns (length, θ_a, θ_b).
    """
    best = None
    n = len(discs)
    for mask in range(1 << n):
        circ = [(c, rr, 1 if (mask >> k) & 1 else -1) for k, (c, rr) in enumerate(discs)]
        length, ta, tb, pieces = _taut_string(a, b, circ)
        if _free(pieces, discs) and (best is None or length < best[0] - 1e-12):
            best = (length, ta, tb)
    return best


def _scene(robot, centres, radii, a, b, discs):
    length, ta, tb = _optimum(a, b, discs)
    sc = mwr.Scene(robot, [Disc(c, r) for c, r in zip(centres, radii)], start=(*a, ta), goal=(*b, tb))
    return sc, length


ROBOT = mwr.Robot(0.5, 0.6)
CASES = {
    # one disc across the line, off-centre endpoints (tangent–arc–tangent)
    "one_disc": ([(0.0, 0.0)], [1.0], (-3.7, -0.4), (3.1, 0.9)),
    # the shipped two-disc layout: a bitangent between two discs of different radii
    "two_discs": ([(0.0, 0.0), (4.0, 0.6)], [1.0, 1.2], (-3.5, -0.3), (8.0, 0.3)),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    centres, radii, a, b = CASES[request.param]
    discs = [(np.array(c), r + ROBOT.r) for c, r in zip(centres, radii)]
    sc, length = _scene(ROBOT, centres, radii, a, b, discs)
    return request.param, sc, length


def test_the_closed_form_is_a_real_detour():
    """The closed form itself: above the straight distance (the discs bind), and the one-disc formula
    √(d_a² − R²) + √(d_b² − R²) + R·(∠ab − acos(R/d_a) − acos(R/d_b)) on a symmetric case."""
    R, a, b = 1.6, np.array([-4.0, 0.0]), np.array([4.0, 0.0])
    length, ta, tb = _optimum(a, b, [(np.zeros(2), R)])
    want = 2 * math.sqrt(16 - R * R) + R * (math.pi - 2 * math.acos(R / 4))
    assert length == pytest.approx(want, abs=1e-12)
    assert ta == pytest.approx(math.asin(R / 4), abs=1e-12) or ta == pytest.approx(-math.asin(R / 4), abs=1e-12)
    for centres, radii, a, b in CASES.values():
        discs = [(np.array(c), r + ROBOT.r) for c, r in zip(centres, radii)]
        assert _optimum(a, b, discs)[0] > math.dist(a, b) + 0.1


def test_the_exact_planner_is_the_closed_form(case):
    """The planner's cost equals the taut-string length to 1e-9 (a planner off by more fails here)."""
    name, sc, length = case
    p = mwr.plan(sc)
    assert p.status == "optimal"
    assert p.cost == pytest.approx(length, abs=1e-9), name


# measured when this test was written (tests/test_reference.py closed forms): the reference is above the optimum by
# 1.06e-2 / 1.51e-2 (one / two discs) at resolution 1, 1.66e-3 / 1.94e-3 at 2 and 2.6e-4 / 2.8e-4 at 3 (a factor
# 6-8 per level).  The bounds are about twice the measured gaps: a reference that stops converging fails here.
REFERENCE_GAP = {1: 3e-2, 2: 4e-3, 3: 6e-4}


def test_the_reference_is_finite_above_the_optimum_and_converges_from_above(case):
    """Finite, never below the closed-form optimum (it is a path), never dearer at resolution 2 than at 1 (nested
    graphs), strictly closer at 2, and within its sampling error of the optimum."""
    name, sc, length = case
    r1, r2 = plan_reference(sc, resolution=1), plan_reference(sc, resolution=2)
    assert r1.status == r2.status == "optimal" and math.isfinite(r1.cost) and math.isfinite(r2.cost)
    assert length - 1e-9 <= r2.cost <= r1.cost + 1e-12, (name, r1.cost - length, r2.cost - length)
    assert r2.cost - length < r1.cost - length
    assert r1.cost - length <= REFERENCE_GAP[1], (name, r1.cost - length)
    assert r2.cost - length <= REFERENCE_GAP[2], (name, r2.cost - length)


@pytest.mark.slow
def test_the_reference_keeps_converging_at_resolution_3(case):
    """Resolutions 2 and 3 are not nested (only k and 2k are): the check is the gap to the closed form alone."""
    name, sc, length = case
    r3 = plan_reference(sc, resolution=3)
    assert r3.status == "optimal" and length - 1e-9 <= r3.cost
    assert r3.cost - length <= REFERENCE_GAP[3], (name, r3.cost - length)
