"""PMP along free optimal paths (MATH.md §3–4; issue acceptance 3) and the seed's E2 shape (MATH.md §6)."""

from __future__ import annotations

import collections
import math

import numpy as np
import pytest

import mwr
from mwr import Path
from mwr.extremal import extremal

from .conftest import heading_error, random_pairs

TOL = 1e-9


def interior_times(path: Path, per_segment: int = 9) -> np.ndarray:
    t = path.switch_times()
    f = np.linspace(0.0, 1.0, per_segment + 2)[1:-1]
    return np.concatenate([t[i] + f * (t[i + 1] - t[i]) for i in range(len(t) - 1)])


def assert_pmp(path: Path, e) -> None:
    """H = 0, |φi| ≤ 1 and the control law (24) at interior times; exact bounds from the extremal."""
    assert e.residual <= TOL, (path.word, e)
    assert e.max_abs_phi <= 1 + TOL, (path.word, e)
    t = interior_times(path)
    u1, u2 = path.wheel_speeds(t)
    p1, p2 = e.along(path, t)
    assert np.abs(e.hamiltonian(path, t)).max() <= TOL
    for u, p in ((u1, p1), (u2, p2)):
        active = u != 0
        assert np.all(np.abs(p[active] - np.sign(u[active])) <= TOL), path.word     # (16), (17)
        assert np.all(np.abs(p) <= e.max_abs_phi + 1e-12)                            # the exact max bounds samples
    # λ1, λ2 constant and λ3 = c1 y − c2 x + c3 (eq. 18): recompute λ3 from the samples' positions
    q = path.state_at(t)
    lam = e.costate(q)
    assert np.allclose(lam[:, :2], e.c[:2]) and np.allclose(lam[:, 2], e.c[0] * q[:, 1] - e.c[1] * q[:, 0] + e.c[2])


@pytest.mark.parametrize("n", [1000, pytest.param(3000, marks=pytest.mark.slow)])   # 3000 pairs: 4 s, under slow
def test_pmp_along_shortest_paths(n):
    rng = np.random.default_rng(2026)
    b = rng.uniform(0.1, 2.0, n)
    q0, q1 = random_pairs(rng, n, b, reach=10.0)
    classes = collections.Counter()
    for a, c, bb in zip(q0, q1, b):
        p = mwr.shortest_free_path(a, c, bb)
        e = extremal(p)
        classes[(e.kind, e.regime)] += 1
        assert_pmp(p, e)
        if e.kind == "tight" and any(s.kind == "S" for s in p.segments):
            assert e.regime == "k=1"
            # λ along a straight points along the motion with norm 2 (MATH.md §7)
            s = next(s for s in p.segments if s.kind == "S")
            i = p.segments.index(s)
            th = p.junctions[i, 2]
            np.testing.assert_allclose(e.c[:2], 2 * s.sign * np.array([math.cos(th), math.sin(th)]), atol=1e-9)
    print("\nclasses seen:", dict(classes))
    assert classes[("tight", "k=1")] and classes[("tight", "k>1")] and classes[("loose", None)]


def test_strip_geometry_at_junctions():
    """MATH.md §3–4: at an inflection the centre is on ℓ (λ3 = 0) crossing at angle α, cos α = 1/k;
    at a cusp the heading is ⟂ ℓ and the centre on the strip edge |δ| = b/k."""
    rng = np.random.default_rng(31)
    b = 0.5
    q0, q1 = random_pairs(rng, 3000, b, reach=8.0)
    inflections = cusps = 0
    for a, c in zip(q0, q1):
        p = mwr.shortest_free_path(a, c, b)
        e = extremal(p)
        if e.kind != "tight":
            continue
        psi = math.atan2(e.c[1], e.c[0])
        rho = 2 * e.k
        for i in range(len(p.segments) - 1):
            s0, s1 = p.segments[i], p.segments[i + 1]
            if "S" in (s0.kind, s1.kind):
                continue
            x, y, th = p.junctions[i + 1]
            lam3 = e.c[0] * y - e.c[1] * x + e.c[2]
            if s0.sign == s1.sign:          # wheels switch in one gear: an inflection on ℓ
                assert abs(lam3) <= 1e-9 and abs(abs(math.cos(th - psi)) - 1 / e.k) <= 1e-9
                if e.regime == "k>1":
                    assert abs(abs(math.remainder(th - psi, math.pi)) - e.alpha) <= 1e-7
                inflections += 1
            else:                            # a cusp on the strip edge
                assert abs(math.cos(th - psi)) <= 1e-9 and abs(abs(lam3) / rho - b / e.k) <= 1e-9
                cusps += 1
    assert inflections > 20 and cusps > 20


def test_pmp_along_loose_paths():
    rng = np.random.default_rng(99)
    seen = 0
    for _ in range(300):
        b = rng.uniform(0.2, 1.5)
        q0 = (0.0, 0.0, rng.uniform(-math.pi, math.pi))
        # a goal reached by a one-way swing pair is loose-optimal when the RS word is a C|C
        p = Path.from_word(f"L+{rng.uniform(0, 1.5):.6f} R-{rng.uniform(0, 1.5):.6f}", q0, b)
        for lp in mwr.loose_paths(q0, p.end, b):
            e = extremal(lp)
            assert e.kind == "loose" and e.c[:2] == (0.0, 0.0) and abs(e.c[2]) == 2 * b
            assert_pmp(lp, e)
            seen += 1
    assert seen > 300


def e2_shape(d1, d2, d3, b, turn="L"):
    """The seed's S_{d1} L_{π/2} S_{d2} R_{π/2} S_{d3} (or its mirror) from the origin: the heading reverses.

    Gears: forward, forward swing, forward, backward swing about the other wheel, backward;
    it ends at (d1 + 2b + d3, ±d2, π) with cost d1 + d2 + d3 + πb.
    """
    other = "R" if turn == "L" else "L"
    q = math.pi / 2
    return Path.from_word(f"S+{d1:.15f} {turn}+{q:.15f} S+{d2:.15f} {other}-{q:.15f} S-{d3:.15f}", (0, 0, 0), b)


@pytest.mark.parametrize("turn", ["L", "R"])
def test_seed_e2_shape_with_straight_middle_is_not_optimal(turn):
    """MATH.md §6, E2: with d2 > 0 the seed's edge is strictly longer than the RS distance."""
    b = 0.5
    rng = np.random.default_rng(4)
    for _ in range(200):
        d1, d3 = rng.uniform(0, 3, 2)
        d2 = rng.uniform(1e-3, 3)
        p = e2_shape(d1, d2, d3, b, turn)
        end = np.array(p.end)
        assert np.allclose(end[:2], (d1 + 2 * b + d3, d2 if turn == "L" else -d2), atol=1e-12)
        assert abs(abs(end[2]) - math.pi) < 1e-12
        rs = mwr.free_distance(p.start, p.end, b)
        assert p.cost > rs + 1e-6, (p.word, p.cost, rs)


def test_seed_e2_example_numbers():
    """MATH.md §6: from (0,0,0) to (1.5, 1, π), b = 0.5, the shape costs X − 2b + Y + πb = 3.0708; RS 2.3736."""
    b = 0.5
    p = e2_shape(0.25, 1.0, 0.25, b)
    assert np.allclose(p.end[:2], (1.5, 1.0), atol=1e-12) and heading_error(p.end[2], math.pi) < 1e-12
    assert p.cost == pytest.approx(3.0708, abs=1e-4)
    assert mwr.free_distance(p.start, p.end, b) == pytest.approx(2.3736, abs=1e-4)


def test_seed_e2_shape_without_middle_straight_is_the_rs_arch():
    """d2 = 0: S L_{π/2} R_{π/2} S with the arch costs d + (π − 2)b = the RS distance (MATH.md §6, E2)."""
    b = 0.5
    for d1, d3 in ((0.0, 0.0), (1.0, 0.5), (2.0, 3.0)):
        p = Path.from_word(f"S+{d1:.15f} L+{math.pi / 2:.15f} R-{math.pi / 2:.15f} S-{d3:.15f}", (0, 0, 0), b)
        assert p.cost == pytest.approx(mwr.free_distance(p.start, p.end, b), rel=1e-12)
