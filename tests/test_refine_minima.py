"""The vectorised 1-D minimisers of mwr.graph.jumps: Brent (with a parabolic start, resumed from its state)
and refine_minima (Brent, then minima on kinks solved directly), against a brute-force search."""

from __future__ import annotations

import numpy as np

from mwr.graph.jumps import _brent_min, refine_minima


def _problem(rng, n):
    """Rows g_k(x) = a_k |x − c_k| + q_k (x − m_k)² + 1 (a V-shaped kink where a_k > 0), amounts x − c_k."""
    c = rng.uniform(-0.5, 0.5, n)
    m = rng.uniform(-0.5, 0.5, n)
    a = np.where(rng.random(n) < 0.5, rng.uniform(0.05, 2.0, n), 0.0)
    q = rng.uniform(0.1, 3.0, n)

    def g(x, rows):
        return a[rows] * np.abs(x - c[rows]) + q[rows] * (x - m[rows]) ** 2 + 1.0

    def amounts(x, rows):
        out = np.full((len(rows), 5), np.nan)
        out[:, 0] = x - c[rows]
        out[:, 1] = 1.0
        return out
    # the minimiser: the kink where the smooth part's slope there is within ±a, else the smooth vertex
    slope = 2 * q * (c - m)
    at_kink = (a > 0) & (np.abs(slope) <= a)
    star = np.where(at_kink, c, m - np.sign(m - c) * a / (2 * q))
    return g, amounts, star, at_kink


def test_refine_minima_finds_smooth_minima_and_kinks():
    rng = np.random.default_rng(8)
    n = 400
    g, amounts, star, at_kink = _problem(rng, n)
    got, on_kink = refine_minima(g, amounts, np.full(n, -1.0), np.full(n, 1.0), np.full(n, 1e-9))
    assert np.all(np.abs(got - star) <= 1e-6), np.max(np.abs(got - star))
    rows = np.arange(n)
    assert np.all(g(got, rows) <= g(star, rows) + 1e-12)
    # minima on a kink are solved as the amount's zero: exact, and reported (others are not)
    assert at_kink.sum() > n // 10
    assert np.all(np.abs(got[on_kink] - star[on_kink]) <= 1e-14)
    assert not np.any(on_kink & ~at_kink)
    assert on_kink[at_kink].mean() > 0.9


def test_brent_resumed_from_its_state_equals_one_run():
    rng = np.random.default_rng(9)
    n = 200
    g, _, star, _ = _problem(rng, n)
    lo, hi, tol = np.full(n, -1.0), np.full(n, 1.0), 1e-10
    whole = _brent_min(g, lo, hi, tol)
    x, a, z, running, state = _brent_min(g, lo, hi, tol, iterations=6, bracket=True)
    rest = np.nonzero(running)[0]
    assert rest.size > n // 4
    x[rest] = _brent_min(lambda t, rows: g(t, rest[rows]), None, None, tol, state=tuple(s[rest] for s in state))
    np.testing.assert_array_equal(x, whole)


def test_brent_from_a_parabola_through_known_points():
    """Started from three known points of a parabola, Brent lands on its vertex at the first step."""
    rng = np.random.default_rng(10)
    n = 100
    m, q = rng.uniform(-0.3, 0.3, n), rng.uniform(0.5, 2.0, n)
    calls = []

    def g(x, rows):
        calls.append(len(rows))
        return q[rows] * (x - m[rows]) ** 2

    base, h = np.zeros(n), np.full(n, 0.5)
    gx, gl, gr = g(base, np.arange(n)), g(base - h, np.arange(n)), g(base + h, np.arange(n))
    calls.clear()
    lower = gl <= gr
    start = (base, gx, np.where(lower, base - h, base + h), np.where(lower, gl, gr),
             np.where(lower, base + h, base - h), np.where(lower, gr, gl))
    x = _brent_min(g, base - h, base + h, 1e-10, start=start)
    np.testing.assert_allclose(x, m, atol=1e-9)
    assert calls[0] == n and len(calls) < 12
