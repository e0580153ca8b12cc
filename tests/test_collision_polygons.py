"""Many-edge polygons (issue 13): the minimum inside a polygon along straights and swings without pairwise candidates.

Polygons of more than ``_PAIRWISE_MAX`` edges find min_f max_i (n_i·c(f) − off_i) by a
bisection on the convex piecewise-linear function (straights) and a certified branch and
bound (swings), linear in the edge count per step; the pairwise closed forms (exact, cubic
in the edge count for swings) are the oracle here, forced on by raising the threshold.
"""

from __future__ import annotations

import numpy as np
import pytest

from mwr.collision import closed_form as cf
from mwr.geometry import Polygon


def _polygon(n: int, rng) -> cf._Poly:
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    return cf._Poly(Polygon(np.c_[2.0 * np.cos(t), 1.3 * np.sin(t)]))


def _rows(rng, m: int):
    c = rng.uniform(-2.0, 2.0, (m, 2))
    b = rng.uniform(0.05, 1.2, m)
    a0 = rng.uniform(-np.pi, np.pi, m)
    da = rng.uniform(-2 * np.pi, 2 * np.pi, m)
    return c, b, a0, da


def _pairwise(P, fn, *args):
    saved = cf._PAIRWISE_MAX
    cf._PAIRWISE_MAX = 10 ** 9
    try:
        return fn(*args)
    finally:
        cf._PAIRWISE_MAX = saved


@pytest.mark.parametrize("n", [17, 23, 40, 64])
def test_swing_minimum_inside_a_many_edge_polygon_matches_the_pairwise_closed_form(n):
    rng = np.random.default_rng(n)
    P = _polygon(n, rng)
    assert P.n > cf._PAIRWISE_MAX
    c, b, a0, da = _rows(rng, 200 if n < 60 else 40)
    k = c @ P.nrm.T - P.off
    v, f = P._min_inside_arc(c, b, a0, da, k)
    ref, _ = _pairwise(P, P._min_inside_arc, c, b, a0, da, k)
    # certified to 1e-13 above the exact minimum, never below it (beyond rounding)
    assert np.all(v >= ref - 1e-15) and np.all(v <= ref + 1e-13)
    # the value is attained at the returned fraction
    alpha = a0 + f * da
    at = np.max(k + b[:, None] * np.cos(alpha[:, None] - P.nu[None, :]), axis=1)
    assert np.allclose(at, v, rtol=0, atol=1e-15)


@pytest.mark.parametrize("n", [17, 40, 200])
def test_straight_minimum_inside_a_many_edge_polygon_matches_the_pairwise_lp(n):
    rng = np.random.default_rng(100 + n)
    P = _polygon(n, rng)
    p0 = rng.uniform(-3.0, 3.0, (300, 2))
    d = rng.uniform(-5.0, 5.0, (300, 2))
    v, f = P.min_line(p0, d)
    ref, _ = _pairwise(P, P.min_line, p0, d)
    assert np.allclose(v, ref, rtol=0, atol=1e-14)
    inside = v < 0                                            # rows whose minimum is inside: attained there
    pts = p0[inside] + f[inside, None] * d[inside]
    assert inside.sum() > 50
    assert np.allclose(np.max(pts @ P.nrm.T - P.off, axis=1), v[inside], rtol=0, atol=1e-14)


def test_a_1000_gon_minimum_is_linear_in_memory():
    """The rows a 1000-gon's swings reach are solved in blocks: no (rows × pairs) array (15 GB before)."""
    rng = np.random.default_rng(7)
    P = _polygon(1000, rng)
    c, b, a0, da = _rows(rng, 12)
    c *= 0.5
    k = c @ P.nrm.T - P.off
    v, f = P._min_inside_arc(c, b, a0, da, k)
    dense = a0[:, None] + np.linspace(0.0, 1.0, 1001)[None, :] * da[:, None]
    sampled = np.array([np.max(k[i] + b[i] * np.cos(dense[i][:, None] - P.nu[None, :]), axis=1).min()
                        for i in range(len(c))])
    # never above the dense sample's minimum (beyond 1e-13), which is above the true minimum
    assert np.all(v <= sampled + 1e-13)
