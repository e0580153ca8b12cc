"""The free-space optimum against OMPL's Reeds–Shepp, and its own consistency (issue acceptance 1, 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr
from mwr import reeds_shepp as rs
from mwr.errors import InvalidConfigurationError, InvalidParameterError, MwrError

from .conftest import heading_error, random_pairs

N_OMPL = 20_000


@pytest.fixture(scope="module")
def batch():
    rng = np.random.default_rng(20261212)
    n = N_OMPL + 200
    b = rng.uniform(0.05, 2.0, n)
    q0, q1 = random_pairs(rng, n, b)
    # OMPL's own tolerance trips on moves shorter than ~0.05 b (ORACLES.md): compare beyond 0.1 b
    far = np.hypot(*(q1[:, :2] - q0[:, :2]).T) >= 0.1 * b
    idx = np.flatnonzero(far)[:N_OMPL]
    assert idx.size == N_OMPL
    return q0[idx], q1[idx], b[idx]


def test_distance_agrees_with_ompl(batch, ompl_distance):
    q0, q1, b = batch
    ours = mwr.free_distance(q0, q1, b)
    theirs = np.array([ompl_distance(a, c, bb) for a, c, bb in zip(q0, q1, b)])
    err = np.abs(ours - theirs) / (1.0 + theirs)
    print(f"\n{len(b)} pairs: max |ours - OMPL|/(1 + cost) = {err.max():.3e}")
    assert err.max() <= 1e-9


# issue 17, item 9: the per-pair loops below check 5 000 pairs (and 500 candidate sets) by default, all 20 000
# (and 1 500) under -m slow; the OMPL comparison above keeps all 20 000 in the default run (it is vectorised)
@pytest.mark.parametrize("n", [5_000, pytest.param(N_OMPL, marks=pytest.mark.slow)])
def test_shortest_path_reaches_goal_exactly(batch, n):
    q0, q1, b = (a[:n] for a in batch)
    worst_pos = worst_th = worst_cost = 0.0
    for a, c, bb in zip(q0, q1, b):
        p = mwr.shortest_free_path(a, c, bb)
        e = np.array(p.end)
        worst_pos = max(worst_pos, np.abs(e[:2] - c[:2]).max())
        worst_th = max(worst_th, float(heading_error(e[2], c[2])))
        worst_cost = max(worst_cost, abs(p.cost - mwr.free_distance(a, c, bb)) / (1 + p.cost))
    print(f"\nendpoint error: position {worst_pos:.2e}, heading {worst_th:.2e}; cost mismatch {worst_cost:.2e}")
    assert worst_pos <= 1e-9 and worst_th <= 1e-9 and worst_cost <= 1e-12


def test_short_moves_never_worse_than_ompl(ompl_distance):
    """Below 0.1 b OMPL may return too-long paths; ours must never be longer, and still reach the goal."""
    rng = np.random.default_rng(7)
    worse = 0
    for _ in range(2000):
        b = rng.uniform(0.05, 2.0)
        q0 = np.r_[rng.uniform(-5, 5, 2), rng.uniform(-math.pi, math.pi)]
        step = rng.uniform(0, 0.1 * b) * np.r_[np.cos(a := rng.uniform(0, 2 * math.pi)), np.sin(a)]
        q1 = np.r_[q0[:2] + step, q0[2] + rng.normal(0, 0.05)]
        d = mwr.free_distance(q0, q1, b)
        worse += d > ompl_distance(q0, q1, b) + 1e-9 * (1 + d)
        p = mwr.shortest_free_path(q0, q1, b)
        assert np.abs(np.array(p.end[:2]) - q1[:2]).max() <= 1e-9
        assert heading_error(p.end[2], q1[2]) <= 1e-9
        assert d >= max(np.hypot(*step), b * float(heading_error(q0[2], q1[2]))) - 1e-12
    assert worse == 0


def test_scalar_and_batch_backends_agree():
    rng = np.random.default_rng(11)
    q0, q1 = random_pairs(rng, 3000, 0.7)
    batch = mwr.free_distance(q0, q1, 0.7)
    scalar = np.array([mwr.free_distance(tuple(a), tuple(c), 0.7) for a, c in zip(q0, q1)])
    assert np.max(np.abs(batch - scalar) / (1 + scalar)) <= 1e-13


@pytest.mark.parametrize("n", [500, pytest.param(1500, marks=pytest.mark.slow)])
def test_every_candidate_is_a_genuine_path(n):
    """The sign filter of the RS formulas is dropped (module docstring): every candidate must reach q1."""
    rng = np.random.default_rng(12)
    q0, q1 = random_pairs(rng, 1500, 1.0)
    q0, q1 = q0[:n], q1[:n]
    counts = []
    for a, c in zip(q0, q1):
        cands = mwr.free_paths(a, c, 1.0)
        counts.append(len(cands))
        costs = [fp.cost for fp in cands]
        assert costs == sorted(costs)
        assert math.isclose(costs[0], mwr.free_distance(a, c, 1.0), rel_tol=1e-12)
        for fp in cands:
            e = np.array(fp.path.end)
            assert np.abs(e[:2] - c[:2]).max() <= 1e-9, fp.word
            assert heading_error(e[2], c[2]) <= 1e-9, fp.word
    assert min(counts) >= 10       # E6 needs the non-shortest words


def test_batched_candidate_amounts_equal_the_per_candidate_formulas():
    """candidate_amounts (rows grouped by base formula) reproduces each candidate's own evaluation exactly."""
    rng = np.random.default_rng(14)
    n = 4000
    x, y = rng.uniform(-6, 6, n), rng.uniform(-6, 6, n)
    phi = rng.uniform(-2 * math.pi, 2 * math.pi, n)
    index = rng.integers(0, len(rs.CANDIDATES), n)
    got = rs.candidate_amounts(index, x, y, phi)
    with np.errstate(invalid="ignore", divide="ignore"):
        for w in range(len(rs.CANDIDATES)):
            m = index == w
            want = np.column_stack(rs._evaluate(rs._NumpyOps, rs.CANDIDATES[w], x[m], y[m], phi[m]))
            k = len(rs.CANDIDATES[w].kinds)
            np.testing.assert_array_equal(got[m, :k], want)
            assert np.all(np.isnan(got[m, k:]))
    assert np.isfinite(got[:, 0]).mean() > 0.5          # most candidates exist somewhere: the test compares numbers


def test_free_paths_with_a_cost_cap_are_the_cheap_ones():
    rng = np.random.default_rng(15)
    q0, q1 = random_pairs(rng, 200, 0.6)
    for a, c in zip(q0, q1):
        every = mwr.free_paths(a, c, 0.6)
        cap = every[len(every) // 2].cost
        cheap = mwr.free_paths(a, c, 0.6, max_cost=cap)
        # all the words within the cap, and only those (to rounding: the cap is tested on the amounts' sum)
        assert {fp.word for fp in every if fp.cost <= cap} <= {fp.word for fp in cheap}
        assert all(fp.cost <= cap * (1 + 1e-11) for fp in cheap)
        assert len(cheap) < len(every)


def test_broadcasting_and_shapes():
    rng = np.random.default_rng(13)
    q0, q1 = random_pairs(rng, 50, 0.5)
    d = mwr.free_distance(q0, q1, 0.5)
    assert d.shape == (50,)
    one_to_many = mwr.free_distance(q0[0], q1, 0.5)
    assert one_to_many.shape == (50,)
    assert math.isclose(one_to_many[3], mwr.free_distance(q0[0], q1[3], 0.5), rel_tol=1e-13)
    per_b = mwr.free_distance(q0, q1, np.full(50, 0.5))
    np.testing.assert_allclose(per_b, d, rtol=1e-14)
    assert isinstance(mwr.free_distance(q0[0], q1[0], 0.5), float)


@pytest.mark.parametrize("q0, q1, b, argument", [
    ((0, 0, math.nan), (1, 0, 0), 0.5, "q0"),
    ((0, 0, 0), (math.inf, 0, 0), 0.5, "q1"),
    ((0, 0, 0), (1, 0, 0), 0.0, "b"),
    ((0, 0, 0), (1, 0, 0), -1.0, "b"),
    ((0, 0, 0), (1, 0, 0), math.nan, "b"),
    ((0, 0), (1, 0, 0), 0.5, "q0"),
    ((0, 0, 0), [[1, 0, 0, 4]], 0.5, "q1"),
    ((0, 0, 0), "goal", 0.5, "q1"),
])
@pytest.mark.parametrize("fn", [mwr.free_distance, mwr.shortest_free_path, mwr.free_paths, mwr.loose_paths])
def test_bad_input_names_the_argument(fn, q0, q1, b, argument):
    with pytest.raises(MwrError) as info:
        fn(q0, q1, b)
    assert isinstance(info.value, (InvalidConfigurationError, InvalidParameterError))
    assert str(info.value).startswith(argument)


def test_batches_must_broadcast_and_single_pair_functions_want_one_pair():
    with pytest.raises(InvalidConfigurationError, match="^q0, q1, b: .*broadcast"):
        mwr.free_distance(np.zeros((4, 3)), np.zeros((5, 3)), 0.5)
    with pytest.raises(InvalidConfigurationError, match="^q0: .*one configuration"):
        mwr.shortest_free_path(np.zeros((4, 3)), np.zeros(3), 0.5)


def test_candidate_table_covers_the_48_words():
    words = {c.kinds for c in rs.CANDIDATES}
    assert len(rs.CANDIDATES) == 44
    # every CSC, CCC, CCCC, CCSC, CSCC and CCSCC pattern of RS appears in both reflections
    for w in ("LSL", "LSR", "RSL", "RSR", "LRL", "RLR", "LRLR", "RLRL", "LRSL", "LRSR", "RLSR", "RLSL",
              "LSRL", "RSLR", "LSLR", "RSRL", "LRSLR", "RLSRL"):
        assert w in words, w
