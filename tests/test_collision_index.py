"""The broad phase of mwr.collision never drops an obstacle that matters.

Two references:

* the all-obstacles loop — the same driver with the broad phase switched off
  (``solve.INDEX_MIN_OBSTACLES`` above the obstacle count), which checks every trace
  against every obstacle. The indexed check must equal it bit for bit in the exact and
  contact modes (minimum, place, obstacle, first contact, its obstacle) and in ``free``
  in the deciding mode;
* an oracle independent of the driver's reductions — one ``batch_clearance`` call per
  obstacle (``[ob]``: a single obstacle, so there is nothing to drop), reduced by the
  minimum over the obstacles. The closed forms (discs, polygons, capsules, rounded
  boxes) run the very same arithmetic on a row in both, so their minima agree exactly;
  the branch and bound of the other shapes is pruned by the other obstacles in the
  combined call, so there the two agree to its certified accuracy.

Obstacles: discs, polygons, convex hulls, ellipses, capsules, rounded boxes and
superellipses, overlapping freely, spread over a square or clustered in a few tight
groups; 1 to 300 of them. Segments: straights, rotations in place and swings (short and
long, up to 2.5 full turns), aimed through obstacles, passing near them, or anywhere.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mwr.geometry as geo
from mwr.collision import MIN_TOL, batch_clearance, index, solve
from mwr.collision.traces import _LINE, _kinds, _trace_points, _trace_to_point, _traces, bounding_circles

SMOOTH = (geo.Ellipse, geo.Superellipse)
TOL = 1e-9


# --------------------------------------------------------------------------------------
# random obstacles and segments
# --------------------------------------------------------------------------------------
def random_shape(rng, kind: str, c, s: float):
    ang = float(rng.uniform(0, math.pi))
    c = tuple(float(x) for x in c)
    if kind == "disc":
        return geo.Disc(c, s * float(rng.uniform(0.2, 1.0)))
    if kind == "polygon":                       # a regular polygon, CCW
        k = int(rng.integers(3, 9))
        t = ang + 2 * math.pi * np.arange(k) / k
        rad = s * float(rng.uniform(0.3, 1.0))
        return geo.Polygon(tuple((c[0] + rad * math.cos(a), c[1] + rad * math.sin(a)) for a in t))
    if kind == "hull":
        pts = np.asarray(c) + s * rng.uniform(-1, 1, size=(int(rng.integers(3, 9)), 2))
        return geo.ConvexHull(tuple(tuple(float(v) for v in p) for p in pts))
    if kind == "ellipse":
        return geo.Ellipse(c, (s * float(rng.uniform(0.3, 1.2)), s * float(rng.uniform(0.1, 0.6))), ang)
    if kind == "capsule":
        d = s * float(rng.uniform(0.0, 0.9)) * np.array([math.cos(ang), math.sin(ang)])
        return geo.Capsule(tuple(np.asarray(c) - d), tuple(np.asarray(c) + d), s * float(rng.uniform(0.1, 0.5)))
    if kind == "rounded_box":
        size = (s * float(rng.uniform(0.4, 1.6)), s * float(rng.uniform(0.3, 1.2)))
        return geo.RoundedBox(c, size, 0.5 * min(size) * float(rng.uniform(0.0, 0.9)), ang)
    if kind == "superellipse":
        return geo.Superellipse(c, (s * float(rng.uniform(0.3, 1.1)), s * float(rng.uniform(0.2, 0.8))),
                                float(rng.uniform(1.2, 4.0)), ang)
    raise ValueError(kind)


KINDS = ("disc", "polygon", "hull", "ellipse", "capsule", "rounded_box", "superellipse")


def random_obstacles(rng, n: int, layout: str, kinds=KINDS):
    """n obstacles, overlaps allowed: ``spread`` uniformly over a square of side ~ 3√n, or ``clustered`` in a few
    groups of standard deviation 1."""
    side = 3.0 * math.sqrt(max(n, 1)) + 4.0
    if layout == "spread":
        centres = rng.uniform(0, side, size=(n, 2))
    else:
        hubs = rng.uniform(0, side, size=(max(1, n // 25 + 1), 2))
        centres = hubs[rng.integers(len(hubs), size=n)] + rng.normal(size=(n, 2))
    return [random_shape(rng, kinds[int(rng.integers(len(kinds)))], c, float(rng.uniform(0.3, 1.5)))
            for c in centres], side


def random_segments(rng, obstacles, side: float, n: int):
    """n segments: a third aimed through or near an obstacle (straights heading at its centre, swings whose circle
    passes by it), a third starting near one in a random direction, a third anywhere; short and long."""
    centres = np.array([o.bounding_box()[:2] for o in obstacles]) * 0.5 + \
        np.array([o.bounding_box()[2:] for o in obstacles]) * 0.5
    kinds = rng.choice(np.array(list("SPLR")), n, p=[0.4, 0.1, 0.25, 0.25])
    b = rng.uniform(0.2, 0.8, n)
    mode = rng.integers(3, size=n)
    target = centres[rng.integers(len(centres), size=n)]
    phi = rng.uniform(-math.pi, math.pi, n)
    rho = np.where(mode == 0, rng.uniform(0.5, 6.0, n), rng.uniform(0.0, 3.0, n))
    start = target + rho[:, None] * np.column_stack([np.cos(phi), np.sin(phi)])
    start[mode == 2] = rng.uniform(-3, side + 3, size=(int(np.sum(mode == 2)), 2))
    heading = np.where(mode == 0, phi + math.pi + rng.normal(scale=0.2, size=n), rng.uniform(-math.pi, math.pi, n))
    long_ = rng.uniform(size=n) < 0.3
    sign = rng.choice([-1.0, 1.0], n)
    amount = sign * np.where(kinds == "S", np.where(long_, rng.uniform(2, side, n), rng.uniform(0.01, 2, n)),
                             np.where(long_, rng.uniform(math.pi, 5 * math.pi, n), rng.uniform(0.01, math.pi, n)))
    amount[rng.uniform(size=n) < 0.02] = 0.0                          # a few zero-length segments
    return np.column_stack([start, heading]), kinds, amount, b


@pytest.fixture(autouse=True, scope="module")
def index_from_two_obstacles():
    """The broad phase from two obstacles on (by default it starts where it pays, at a few tens)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(solve, "INDEX_MIN_OBSTACLES", 2)
        yield


def all_obstacles(monkeypatch):
    monkeypatch.setattr(solve, "INDEX_MIN_OBSTACLES", 1 << 60)


MODES = {"exact": dict(contact=False), "contact": dict(), "decide": dict(contact=False, exact_min=False)}
FIELDS = ("min_clearance", "at", "fraction", "obstacle", "first_contact", "contact_obstacle", "free")


def per_obstacle(q, kinds, amount, b, obstacles, r, **kw):
    """The independent oracle: one call per obstacle, as (n, N) arrays of min clearance, fraction, first contact
    (inf where none) and free."""
    res = [batch_clearance(q, kinds, amount, b, [ob], r, **kw) for ob in obstacles]
    mc = np.array([x.min_clearance for x in res])
    fc = np.array([np.where(np.isnan(x.first_contact), np.inf, x.first_contact) for x in res])
    return mc, np.array([x.fraction for x in res]), fc, np.array([x.free for x in res])


def check_against_oracle(q, kinds, amount, b, obstacles, r):
    smooth = np.array([isinstance(o, SMOOTH) for o in obstacles])
    n = len(q)
    rows = np.arange(n)
    # rounding: the closed forms run the same formulas on a row in both, but through matrix products whose
    # kernels depend on how many rows go in; the result may then differ in its last bits (of the coordinates)
    ulp = 1e-15 * (1.0 + np.abs(q[:, :2]).max() + max(np.abs(o.bounding_box()).max() for o in obstacles))
    # exact minimum
    got = batch_clearance(q, kinds, amount, b, obstacles, r, contact=False)
    mc, _, _, _ = per_obstacle(q, kinds, amount, b, obstacles, r, contact=False)
    best = mc.min(axis=0)
    arg = mc.argmin(axis=0)
    gap = np.sort(mc, axis=0)[1] - best if len(obstacles) > 1 else np.full(n, np.inf)
    # the combined minimum is that of the oracle to the certified accuracy of the branch and bound ...
    assert np.all(np.abs(got.min_clearance - best) <= 2 * MIN_TOL + ulp)
    clear = gap > 4 * MIN_TOL                                     # a unique minimiser
    assert np.array_equal(got.obstacle[clear], arg[clear])
    exact = clear & ~smooth[arg]                                  # ... and to rounding where it is a closed form
    assert np.all(np.abs(got.min_clearance[exact] - best[exact]) <= ulp)
    # the reported obstacle attains the reported minimum wherever it is not unique
    assert np.all(np.abs(mc[got.obstacle, rows] - got.min_clearance) <= 2 * MIN_TOL + ulp)
    # first contacts
    got_c = batch_clearance(q, kinds, amount, b, obstacles, r)
    _, _, fc, _ = per_obstacle(q, kinds, amount, b, obstacles, r)
    first = fc.min(axis=0)
    has = np.isfinite(first)
    assert np.array_equal(~np.isnan(got_c.first_contact), has)
    carg = fc.argmin(axis=0)
    with np.errstate(invalid="ignore"):                           # inf − inf where no contact
        cgap = np.sort(fc, axis=0)[1] - first if len(obstacles) > 1 else np.full(n, np.inf)
    firm = has & (cgap > 1e-6 * got_c.duration + 1e-12)
    assert np.array_equal(got_c.contact_obstacle[firm], carg[firm])
    closed = firm & ~smooth[carg]
    assert np.all(np.abs(got_c.first_contact[closed] - first[closed]) <= 1e-12 * got_c.duration[closed] + ulp)
    assert np.all(np.abs(got_c.first_contact[has] - first[has]) <= 1e-6 * got_c.duration[has] + 1e-12)
    # deciding: a segment collides exactly when one obstacle makes it collide
    got_d = batch_clearance(q, kinds, amount, b, obstacles, r, contact=False, exact_min=False)
    _, _, _, free = per_obstacle(q, kinds, amount, b, obstacles, r, contact=False, exact_min=False)
    assert np.array_equal(got_d.free, free.all(axis=0))
    assert np.array_equal(got_d.free, got_d.min_clearance >= -TOL)
    assert np.all(got_d.min_clearance >= got.min_clearance - 2 * MIN_TOL)        # an upper bound of the minimum


def check_against_all_obstacles(q, kinds, amount, b, obstacles, r, monkeypatch):
    indexed = {m: batch_clearance(q, kinds, amount, b, obstacles, r, **kw) for m, kw in MODES.items()}
    with monkeypatch.context() as mp:
        all_obstacles(mp)
        full = {m: batch_clearance(q, kinds, amount, b, obstacles, r, **kw) for m, kw in MODES.items()}
    for m in ("exact", "contact"):
        for f in FIELDS:
            assert np.array_equal(getattr(indexed[m], f), getattr(full[m], f), equal_nan=True), (m, f)
    assert np.array_equal(indexed["decide"].free, full["decide"].free)
    assert np.array_equal(indexed["decide"].free, full["exact"].free)


CASES = [(1, "spread", 0), (2, "clustered", 1), (6, "spread", 2), (25, "clustered", 3), (60, "spread", 4),
         (150, "clustered", 5), (300, "spread", 6)]


@pytest.mark.parametrize("n,layout,seed", CASES)
def test_indexed_check_equals_the_all_obstacles_loop_bit_for_bit(n, layout, seed, monkeypatch):
    rng = np.random.default_rng(seed)
    obstacles, side = random_obstacles(rng, n, layout)
    q, kinds, amount, b = random_segments(rng, obstacles, side, 80)
    check_against_all_obstacles(q, kinds, amount, b, obstacles, float(rng.uniform(0.2, 1.0)), monkeypatch)


@pytest.mark.parametrize("n,layout,seed", CASES[:5])
def test_indexed_check_equals_the_per_obstacle_oracle(n, layout, seed):
    rng = np.random.default_rng(100 + seed)
    obstacles, side = random_obstacles(rng, n, layout)
    q, kinds, amount, b = random_segments(rng, obstacles, side, 80)
    check_against_oracle(q, kinds, amount, b, obstacles, float(rng.uniform(0.2, 1.0)))


def drawn_scene(seed, n, clustered, r, kinds, segments):
    rng = np.random.default_rng(seed)
    obstacles, side = random_obstacles(rng, n, "clustered" if clustered else "spread", tuple(sorted(kinds)))
    q, k, amount, b = random_segments(rng, obstacles, side, segments)
    check_against_oracle(q, k, amount, b, obstacles, r)


SCENES = dict(seed=st.integers(0, 2 ** 32 - 1), clustered=st.booleans(), r=st.floats(0.05, 2.0),
              kinds=st.sets(st.sampled_from(KINDS), min_size=1))


@settings(max_examples=8, deadline=None)
@given(n=st.integers(2, 15), **SCENES)
def test_indexed_check_equals_the_oracle_on_drawn_scenes(seed, n, clustered, r, kinds):
    drawn_scene(seed, n, clustered, r, kinds, 30)


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(n=st.integers(2, 80), **SCENES)
def test_indexed_check_equals_the_oracle_on_many_drawn_scenes(seed, n, clustered, r, kinds):
    drawn_scene(seed, n, clustered, r, kinds, 80)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(2))
@pytest.mark.parametrize("layout", ["spread", "clustered"])
def test_indexed_check_at_scale(seed, layout, monkeypatch):
    rng = np.random.default_rng(1000 + seed)
    obstacles, side = random_obstacles(rng, int(rng.integers(200, 400)), layout)
    q, kinds, amount, b = random_segments(rng, obstacles, side, 3000)
    r = float(rng.uniform(0.2, 1.0))
    check_against_all_obstacles(q, kinds, amount, b, obstacles, r, monkeypatch)
    check_against_oracle(q[:200], kinds[:200], amount[:200], b[:200], obstacles, r)


# --------------------------------------------------------------------------------------
# the pieces of the broad phase
# --------------------------------------------------------------------------------------
def traces_of(q, kinds, amount, b):
    tr = _traces(q, _kinds(kinds, len(q)), np.asarray(amount, float), np.asarray(b, float))
    return tr.take(np.argsort(tr.kind, kind="stable"))


def test_trace_circles_hold_every_centre_position():
    rng = np.random.default_rng(7)
    obstacles, side = random_obstacles(rng, 20, "spread")
    tr = traces_of(*random_segments(rng, obstacles, side, 3000))
    m, R = bounding_circles(tr)
    for f in np.linspace(0.0, 1.0, 101):
        p = _trace_points(tr, np.minimum(f, tr.fmax))
        assert np.all(np.hypot(*(p - m).T) <= R * (1 + 1e-12) + 1e-12)
    short = (tr.kind == 2) & (np.abs(tr.da) <= math.pi)            # chord circles: the ends are on the circle
    np.testing.assert_allclose(np.hypot(*(tr.p0 - m)[short].T), R[short], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n,layout,seed", [(40, "spread", 0), (120, "clustered", 1), (250, "spread", 2)])
def test_pairs_hold_every_pair_within_the_threshold(n, layout, seed):
    """Brute force over all (trace, obstacle) pairs: every pair whose exact trace-to-centre distance minus the outer
    radius is within the threshold is returned (straights cut in pieces included)."""
    rng = np.random.default_rng(seed)
    obstacles, side = random_obstacles(rng, n, layout)
    tr = traces_of(*random_segments(rng, obstacles, side, 2000))
    ix = index._ObstacleIndex(obstacles)
    m, R = bounding_circles(tr)
    thr = rng.uniform(-0.5, 3.0, len(m))
    rows, obs = ix.pairs(m, R, thr, lines=(tr.kind == _LINE, tr.p0, tr.d))
    got = set(zip(rows.tolist(), obs.tolist()))
    assert len(got) == len(rows)                                   # no pair twice
    sl = {"point": slice(0, int(np.sum(tr.kind == 0))),
          "line": slice(int(np.sum(tr.kind == 0)), int(np.sum(tr.kind <= 1))),
          "arc": slice(int(np.sum(tr.kind <= 1)), len(tr.kind))}
    want = set()
    for i, c in enumerate(ix.centers):
        dist, _ = _trace_to_point(tr, sl, c)
        want.update((int(t), i) for t in np.nonzero(dist - ix.outer[i] <= thr)[0])
    assert want <= got
    assert len(want) > 50                                          # the test sees pairs to keep ...
    assert len(got) < 0.2 * len(m) * n                             # ... and the index drops most of the others


def test_obstacle_bounds_hold():
    """|p − c| − outer ≤ sd(p) ≤ |p − c| − inner for every shape type, on random points inside and outside."""
    rng = np.random.default_rng(3)
    obstacles, side = random_obstacles(rng, 70, "spread")
    for ob in obstacles:
        c, outer, inner = index._bounding(ob)
        p = np.asarray(c) + rng.normal(scale=2.0, size=(400, 2))
        sd = np.asarray(ob.signed_distance(p), dtype=float)
        d = np.hypot(*(p - c).T)
        assert np.all(d - outer <= sd + 1e-12) and np.all(sd <= d - inner + 1e-12)


def test_index_is_built_once_per_obstacle_sequence():
    rng = np.random.default_rng(5)
    obstacles, _ = random_obstacles(rng, 30, "spread")
    a = index.obstacle_index(obstacles)
    assert index.obstacle_index(tuple(obstacles)) is a             # the same shapes, another container
    assert index.obstacle_index(obstacles[:-1]) is not a
    assert index.obstacle_index(list(obstacles)) is a
