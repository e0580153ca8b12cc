"""Exact clearance along segments (mwr.collision) against a dense, independent check.

The dense check samples each segment at 10^4 instants with ``Path.state_at`` and
computes the signed distance of every sample to the obstacle by a method that shares
no code with mwr's distances:

* Disc — the closed form |p − c| − R;
* Polygon, ConvexHull — shapely: distance to the boundary ring, negated inside
  (``shapely.contains_xy``);
* MinkowskiSum polygon ⊕ disc — shapely's signed distance to the polygon minus R (exact
  for a sum with a disc);
* Capsule — distance to the core segment minus the radius (written here);
* RoundedBox — the rectangle's signed distance minus the corner radius (written here);
* Ellipse, SupportShape (given an ellipse's support function) — the parametric
  boundary x(t) = (a cos t, c sin t): the two best local minima of |p − x(t)| on 96
  values of t, each refined by Newton's method on (x − p)·x' = 0 within ±1.5 grid
  steps; Superellipse — the polar parametrisation ρ(φ)(cos φ, sin φ), ρ = (|cos φ/a|^p
  + |sin φ/c|^p)^(−1/p) (bounded speed, unlike (a |cos t|^{2/p}, …)), three local
  minima refined by 48 golden-section steps (bracket < 2e-11 rad; the distance is
  stationary there). The sign comes from the implicit equation. These agree with
  mwr's support-function distances to ~1e-15 on random points, from both sides.

Every sample is decided, but the expensive exact distance is computed only where it
can matter: at every 25th sample, and at every sample whose 1-Lipschitz lower bound
(exact value at the nearest of those samples minus the distance to it) does not
already exceed the quantity being computed. So the "dense minimum" is the exact
minimum over all 10^4 samples, not an estimate.

The dense minimum is an upper bound of the true minimum with a gap of up to
½·max|g''|·(spacing/2)² (1e-7 for our 3-unit segments near small shapes), so it is
refined: around every sampled local minimum within 1e-6 of the lowest, a golden
section search of the oracle along the trace (an independent closed form of the
trace, checked against ``Path.state_at``) gives the local minimum to ~1e-14, and
the reported minimum must match the lowest of those to 1e-8.
"""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest
import shapely

import mwr.geometry as geo
from mwr import Path, Segment
from mwr.collision import (FREE_TOL, BatchClearance, batch_clearance, is_free, path_clearance, segment_clearance,
                           segments_clearance)
from mwr.errors import InvalidConfigurationError, InvalidInputError, InvalidParameterError

SAMPLES = 10_000
COARSE = 25
GOLD = (math.sqrt(5) - 1) / 2


def shape_class(name: str, module: str):
    cls = getattr(geo, name, None)
    if cls is None:
        try:
            cls = getattr(importlib.import_module(f"mwr.geometry.{module}"), name)
        except (ImportError, AttributeError):
            return None
    return cls


# ======================================================================================
# oracles (no mwr distance code)
# ======================================================================================
def golden_min(fun, lo, hi, iters):
    """Vectorised golden-section search of a unimodal fun on [lo, hi] (one evaluation per step); (x, f(x))."""
    lo, hi = np.array(lo, float), np.array(hi, float)
    x1, x2 = hi - GOLD * (hi - lo), lo + GOLD * (hi - lo)
    f1, f2 = fun(x1), fun(x2)
    for _ in range(iters):
        left = f1 <= f2                        # the minimum is in [lo, x2]
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        new = np.where(left, hi - GOLD * (hi - lo), lo + GOLD * (hi - lo))
        fn = fun(new)
        x1, x2, f1, f2 = (np.where(left, new, x2), np.where(left, x1, new),
                          np.where(left, fn, f2), np.where(left, f1, fn))
    better = f1 <= f2
    return np.where(better, x1, x2), np.where(better, f1, f2)


class CurveOracle:
    """sd to a convex region bounded by a parametric curve x(t), t ∈ [0, 2π), with an implicit inside test.

    The distance to the curve: the three best local minima of |p − x(t)| over 96 values
    of t, each refined by 48 golden-section steps within ±1.5 grid steps (bracket
    < 2e-11 rad: the distance is stationary there, so its error is ~1e-21).
    """

    def __init__(self, curve, inside, n=96, derivs=None, candidates=3):
        self.curve, self.inside, self.derivs, self.k = curve, inside, derivs, candidates
        self.t = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
        self.dt = self.t[1]
        self.grid = curve(self.t)

    def __call__(self, p):
        p = np.asarray(p, float).reshape(-1, 2)
        out = np.empty(len(p))
        for s in range(0, len(p), 20_000):
            q = p[s:s + 20_000]
            d2 = (q[:, None, 0] - self.grid[None, :, 0]) ** 2 + (q[:, None, 1] - self.grid[None, :, 1]) ** 2
            loc = (d2 <= np.roll(d2, 1, axis=1)) & (d2 <= np.roll(d2, -1, axis=1))
            k = self.k
            top = np.argpartition(np.where(loc, d2, np.inf), k - 1, axis=1)[:, :k]
            t0 = self.t[top].ravel()
            rep = np.repeat(q, k, axis=0)

            def dist2(t, rep=rep):
                c = self.curve(t)
                return (c[:, 0] - rep[:, 0]) ** 2 + (c[:, 1] - rep[:, 1]) ** 2

            lo, hi = t0 - 1.5 * self.dt, t0 + 1.5 * self.dt
            if self.derivs is None:
                _, v = golden_min(dist2, lo, hi, 48)
            else:                 # Newton on (x(t) − p)·x'(t) = 0, kept in the bracket
                t = t0.copy()
                for _ in range(12):
                    c = self.curve(t)
                    d1, d2_ = self.derivs(t)
                    w = c - rep
                    g = np.einsum("ij,ij->i", w, d1)
                    h = np.einsum("ij,ij->i", d1, d1) + np.einsum("ij,ij->i", w, d2_)
                    step = np.where(h > 0, -g / np.where(h > 0, h, 1.0), 0.0)
                    t = np.clip(t + step, lo, hi)
                v = np.minimum(dist2(t), dist2(t0))
            out[s:s + 20_000] = np.sqrt(v.reshape(-1, k).min(axis=1))
        return np.where(self.inside(p), -out, out)


def frame(center, angle):
    c, s = math.cos(angle), math.sin(angle)
    cx, cy = center

    def to_local(p):
        x, y = p[:, 0] - cx, p[:, 1] - cy
        return c * x + s * y, -s * x + c * y

    def to_world(x, y):
        return np.column_stack([cx + c * x - s * y, cy + s * x + c * y])

    return to_local, to_world


def ellipse_oracle(center, a, c, angle):
    """x(t) = (a cos t, c sin t) in the ellipse's frame; at most two local minima of the distance, Newton refined."""
    loc, world = frame(center, angle)
    cs, sn = math.cos(angle), math.sin(angle)

    def rot(x, y):
        return np.column_stack([cs * x - sn * y, sn * x + cs * y])

    def derivs(t):
        return rot(-a * np.sin(t), c * np.cos(t)), rot(-a * np.cos(t), -c * np.sin(t))

    return CurveOracle(lambda t: world(a * np.cos(t), c * np.sin(t)),
                       lambda p: (lambda x, y: (x / a) ** 2 + (y / c) ** 2 < 1.0)(*loc(p)), derivs=derivs,
                       candidates=2)


def superellipse_oracle(center, a, c, pexp, angle):
    """Polar parametrisation x(φ) = ρ(φ)(cos φ, sin φ), ρ = (|cos φ/a|^p + |sin φ/c|^p)^(−1/p): bounded speed."""
    loc, world = frame(center, angle)

    def curve(t):
        ct, st = np.cos(t), np.sin(t)
        rho = (np.abs(ct / a) ** pexp + np.abs(st / c) ** pexp) ** (-1.0 / pexp)
        return world(rho * ct, rho * st)

    return CurveOracle(curve, lambda p: (lambda x, y: np.abs(x / a) ** pexp + np.abs(y / c) ** pexp < 1.0)(*loc(p)))


def polygon_oracle(vertices, grow=0.0):
    poly = shapely.Polygon(vertices)
    ring = poly.exterior
    shapely.prepare(poly)
    shapely.prepare(ring)

    def sd(p):
        pts = shapely.points(p)
        d = shapely.distance(pts, ring)
        inside = shapely.contains_xy(poly, p[:, 0], p[:, 1])
        return np.where(inside, -d, d) - grow

    return sd


def capsule_oracle(a, b, radius):
    a, b = np.asarray(a, float), np.asarray(b, float)
    e = b - a

    def sd(p):
        t = np.clip(((p - a) @ e) / (e @ e), 0.0, 1.0)
        q = p - a - t[:, None] * e
        return np.hypot(q[:, 0], q[:, 1]) - radius

    return sd


def rounded_box_oracle(center, size, rho, angle):
    loc, _ = frame(center, angle)
    ex, ey = 0.5 * size[0] - rho, 0.5 * size[1] - rho

    def sd(p):
        x, y = loc(p)
        qx, qy = np.abs(x) - ex, np.abs(y) - ey
        out = np.hypot(np.maximum(qx, 0), np.maximum(qy, 0))
        return out + np.minimum(np.maximum(qx, qy), 0.0) - rho

    return sd


# ======================================================================================
# random shapes with their oracles
# ======================================================================================
def random_convex(rng, center, size, kmin=3, kmax=9):
    k = int(rng.integers(kmin, kmax))
    while True:
        t = np.sort(rng.uniform(0, 2 * math.pi, k))
        if np.max(np.diff(np.r_[t, t[0] + 2 * math.pi])) < 0.95 * math.pi:
            break
    x, y = size * np.cos(t), size * rng.uniform(0.4, 1.0) * np.sin(t)       # an affine image of a circle's polygon
    a = rng.uniform(-math.pi, math.pi)
    c, s = math.cos(a), math.sin(a)
    return np.column_stack([center[0] + c * x - s * y, center[1] + s * x + c * y])


def make_shape(name, rng):
    """(shape, oracle, size) for class ``name``, or None when the class is absent."""
    center = tuple(rng.uniform(-0.5, 0.5, 2))
    size = rng.uniform(0.3, 1.4)
    ang = rng.uniform(-math.pi, math.pi)
    if name == "Disc":
        s = geo.Disc(center, size)
        return s, (lambda p: np.hypot(p[:, 0] - center[0], p[:, 1] - center[1]) - size), size
    if name == "Polygon":
        s = geo.Polygon(random_convex(rng, center, size))
        return s, polygon_oracle(s.vertices), size
    if name == "ConvexHull":
        cls = shape_class("ConvexHull", "hull")
        if cls is None:
            return None
        s = cls(tuple(map(tuple, np.asarray(center) + rng.normal(size=(12, 2)) * 0.6 * size)))
        return s, polygon_oracle(s.vertices), size
    if name == "Ellipse":
        a, c = size, size * rng.uniform(0.25, 1.0)
        return geo.Ellipse(center, (a, c), ang), ellipse_oracle(center, a, c, ang), size
    if name == "Superellipse":
        cls = shape_class("Superellipse", "superellipse")
        if cls is None:
            return None
        a, c = size, size * rng.uniform(0.3, 1.0)
        pexp = float(rng.choice([1.5, 3.0, 5.0]))
        return cls(center, (a, c), pexp, ang), superellipse_oracle(center, a, c, pexp, ang), size
    if name == "Capsule":
        cls = shape_class("Capsule", "capsule")
        if cls is None:
            return None
        d = 0.5 * size * np.array([math.cos(ang), math.sin(ang)])
        a, b = np.asarray(center) - d, np.asarray(center) + d
        rad = size * rng.uniform(0.2, 0.6)
        return cls(tuple(a), tuple(b), rad), capsule_oracle(a, b, rad), size
    if name == "RoundedBox":
        cls = shape_class("RoundedBox", "rounded_box")
        if cls is None:
            return None
        w, h = 2 * size, 2 * size * rng.uniform(0.3, 1.0)
        rho = float(rng.choice([0.0, rng.uniform(0.05, 0.45) * min(w, h)]))
        return cls(center, (w, h), rho, ang), rounded_box_oracle(center, (w, h), rho, ang), size
    if name == "MinkowskiSum":
        cls = shape_class("MinkowskiSum", "minkowski")
        if cls is None:
            return None
        v = random_convex(rng, center, 0.7 * size)
        rad = 0.3 * size
        s = cls((geo.Polygon(v), geo.Disc((0.0, 0.0), rad)))
        return s, polygon_oracle(geo.Polygon(v).vertices, grow=rad), size
    if name == "SupportShape":
        cls = shape_class("SupportShape", "support_shape")
        if cls is None:
            return None
        a, c = size, size * rng.uniform(0.3, 1.0)
        cx, cy = center

        def h(t, a=a, c=c, ang=ang):
            q = np.sqrt(a * a * np.cos(t - ang) ** 2 + c * c * np.sin(t - ang) ** 2)
            return cx * np.cos(t) + cy * np.sin(t) + q

        def dh(t, a=a, c=c, ang=ang):
            q = np.sqrt(a * a * np.cos(t - ang) ** 2 + c * c * np.sin(t - ang) ** 2)
            return -cx * np.sin(t) + cy * np.cos(t) + 0.5 * (c * c - a * a) * np.sin(2 * (t - ang)) / q

        return cls(h, dh), ellipse_oracle(center, a, c, ang), size
    raise AssertionError(name)


SHAPES = ["Disc", "Polygon", "ConvexHull", "Ellipse", "Superellipse", "Capsule", "RoundedBox", "MinkowskiSum",
          "SupportShape"]
PRESENT = [n for n in SHAPES if n in ("Disc", "Polygon", "Ellipse") or
           shape_class(n, {"ConvexHull": "hull", "Superellipse": "superellipse", "Capsule": "capsule",
                           "RoundedBox": "rounded_box", "MinkowskiSum": "minkowski",
                           "SupportShape": "support_shape"}[n]) is not None]


# ======================================================================================
# traces (independent closed form: rotation about the wheel)
# ======================================================================================
def trace(q0, kind, amount, b, t):
    """Centre positions at times t of a segment, by rotating about the pivot wheel (not path.py's form)."""
    t = np.asarray(t, float)
    m = len(t)
    return trace_many(np.tile(np.asarray(q0, float), (m, 1)), np.full(m, kind), np.full(m, amount), np.full(m, b), t)


def trace_many(q, kinds, amount, b, t):
    """Vectorised ``trace``: row i of each array is one segment, t[i] a time within it."""
    x, y, th = q[:, 0], q[:, 1], q[:, 2]
    out = np.column_stack([x, y]).astype(float)
    st = kinds == "S"
    s = np.sign(amount[st]) * t[st]
    out[st] = np.column_stack([x[st] + s * np.cos(th[st]), y[st] + s * np.sin(th[st])])
    sw = (kinds == "L") | (kinds == "R")
    side = np.where(kinds[sw] == "L", 1.0, -1.0)
    bb, xx, yy, tt = b[sw], x[sw], y[sw], th[sw]
    wx, wy = xx - side * bb * np.sin(tt), yy + side * bb * np.cos(tt)
    phi = side * amount[sw] * t[sw] / (2 * bb * np.abs(amount[sw]))
    c, sn = np.cos(phi), np.sin(phi)
    out[sw] = np.column_stack([wx + c * (xx - wx) - sn * (yy - wy), wy + sn * (xx - wx) + c * (yy - wy)])
    return out


def random_segments(rng, n, center, reach, r):
    """n segments starting within ``reach`` of ``center``; b per segment with r ∈ (b, 2b), b ∈ [0.2, 1]."""
    rho = reach * np.sqrt(rng.uniform(0, 1, n))
    phi = rng.uniform(-math.pi, math.pi, n)
    q = np.column_stack([center[0] + rho * np.cos(phi), center[1] + rho * np.sin(phi),
                         rng.uniform(-math.pi, math.pi, n)])
    kinds = rng.choice(np.array(list("SLRP")), n, p=[0.44, 0.26, 0.26, 0.04])
    sign = rng.choice([-1.0, 1.0], n)
    long_swing = rng.uniform(0, 1, n) < 0.05
    amount = sign * np.where(kinds == "S", rng.uniform(0.05, 3.0, n),
                             np.where(long_swing, rng.uniform(3.5, 7.0, n), rng.uniform(0.05, 3.5, n)))
    lo, hi = max(0.2, r / 2), min(1.0, r)
    b = rng.uniform(lo + 1e-3 * (hi - lo), hi - 1e-3 * (hi - lo), n)
    return q, kinds, amount, b


# ======================================================================================
# the dense check
# ======================================================================================
def dense_check(oracle, q, kinds, amount, b, r, res: BatchClearance):
    """Per segment: dense min, refined min, oracle clearance at ``at`` and at the first contact, and the min over
    the samples before the first contact — each exact over all 10^4 samples (see the module docstring)."""
    n = len(q)
    rows = np.arange(n)
    ts = np.empty((n, SAMPLES))
    pts = np.empty((n, SAMPLES, 2))
    for i in range(n):
        p = Path(tuple(q[i]), (Segment(str(kinds[i]), float(amount[i])),), float(b[i]))
        ts[i] = np.linspace(0.0, p.duration, SAMPLES)
        pts[i] = p.state_at(ts[i])[:, :2]
    probe = np.arange(0, SAMPLES, 997)
    tr = trace_many(np.repeat(q, len(probe), axis=0), np.repeat(kinds, len(probe)), np.repeat(amount, len(probe)),
                    np.repeat(b, len(probe)), ts[:, probe].ravel())
    np.testing.assert_allclose(tr, pts[:, probe].reshape(-1, 2), atol=1e-12, rtol=0)

    val = np.full((n, SAMPLES), np.nan)
    coarse = np.r_[np.arange(0, SAMPLES, COARSE), SAMPLES - 1]
    val[:, coarse] = (oracle(pts[:, coarse].reshape(-1, 2)) - r).reshape(n, -1)
    j = np.searchsorted(coarse, np.arange(SAMPLES))
    jl, jr = coarse[np.clip(j - 1, 0, len(coarse) - 1)], coarse[np.clip(j, 0, len(coarse) - 1)]
    px, py = pts[..., 0].copy(), pts[..., 1].copy()     # contiguous coordinates: the same values, faster gathers
    lb = np.maximum(val[:, jl] - np.hypot(px - px[:, jl], py - py[:, jl]),
                    val[:, jr] - np.hypot(px - px[:, jr], py - py[:, jr]))

    def resolve(mask):
        need = mask & np.isnan(val)
        if np.any(need):
            val[need] = oracle(pts[need]) - r

    resolve(lb <= np.nanmin(val, axis=1)[:, None] + 1e-6)
    k = np.nanargmin(val, axis=1)
    dense = val[rows, k]
    # refine the sampled local minima within 1e-6 of the lowest (their neighbours are decided: lb there is
    # either resolved or above the lowest + 1e-6), at most 8 per segment
    v = np.where(np.isnan(val), np.inf, val)
    left = np.concatenate([np.full((n, 1), np.inf), v[:, :-1]], axis=1)
    right = np.concatenate([v[:, 1:], np.full((n, 1), np.inf)], axis=1)
    cand = (v <= dense[:, None] + 1e-6) & (v <= left) & (v <= right)
    score = np.where(cand, v, np.inf)
    top = np.argsort(score, axis=1)[:, :8]
    ci = np.repeat(rows, 8)
    cj = top.ravel()
    keep = np.isfinite(score[ci, cj])
    ci, cj = ci[keep], cj[keep]
    lo, hi = ts[ci, np.maximum(cj - 1, 0)], ts[ci, np.minimum(cj + 1, SAMPLES - 1)]

    def along(t, idx=ci):
        return oracle(trace_many(q[idx], kinds[idx], amount[idx], b[idx], t)) - r

    _, fv = golden_min(along, lo, hi, 32)
    refined = dense.copy()
    np.minimum.at(refined, ci, fv)
    out = {"dense": dense, "refined": refined,
           "at": along(res.at, rows), "contact": np.full(n, np.nan), "before": np.full(n, np.nan)}
    has = ~np.isnan(res.first_contact)
    if np.any(has):
        hi_ = np.nonzero(has)[0]
        out["contact"][hi_] = along(res.first_contact[hi_], hi_)
        before = has[:, None] & (ts < np.where(has, res.first_contact, -1.0)[:, None])
        resolve(before & (lb < -1e-9))
        bm = np.where(before & ~np.isnan(val), val, np.inf).min(axis=1)
        out["before"][has] = np.where(np.isfinite(bm[has]), bm[has], np.nan)
    return out


# Issue 17, item 9: the dense fixture of 10^4 segments (each sampled at 10^4 instants) took 94 s of CPU, a quarter
# of the default suite. The default run checks DEFAULT_SEGMENTS of them, drawn the same way (every shape type,
# both outcomes, contacts); the full 10^4 run under `pytest -m slow` (test_against_dense_check_full_size).
# 800 puts every type at its floor of 160 segments (8 shapes each): 1440 segments in all.
DEFAULT_SEGMENTS = 800
FULL_SEGMENTS = 10_000


def _dense_results(total):
    """Random segments near every shape type present, checked densely; ≥ ``total`` segments in all."""
    rng = np.random.default_rng(20240611)
    # segments per type: more where the oracle is cheap; at least ``total`` in all (the budget goes to the types
    # present)
    weight = {"Disc": 2.0, "Polygon": 2.0, "ConvexHull": 0.8, "Capsule": 1.2, "RoundedBox": 1.2, "Ellipse": 1.0,
              "Superellipse": 0.8, "MinkowskiSum": 0.6, "SupportShape": 0.4}
    total_w = sum(weight[n] for n in PRESENT)
    results = {}
    for name in PRESENT:
        rows = []
        # at least 160 per type so that each type's contact and collision counts mean something (the full size
        # gives every type ≥ 400, so its draws are those of the 10^4 run this fixture always was)
        count = max(160, int(math.ceil(total * weight[name] / total_w)))
        groups = max(8, count // 40)
        for g in range(groups):
            made = make_shape(name, rng)
            shape, oracle, size = made
            r = rng.uniform(0.25, 1.9)
            n = -(-count // groups)
            center = np.asarray(shape.bounding_box()).reshape(2, 2).mean(axis=0)
            q, kinds, amount, b = random_segments(rng, n, center, size + r + 2.0, r)
            res = batch_clearance(q, kinds, amount, b, [shape], r)
            chk = dense_check(oracle, q, kinds, amount, b, r, res)
            rows.append((shape, r, q, kinds, amount, b, res, chk, oracle))
        results[name] = rows
    return results


@pytest.fixture(scope="module")
def dense_results():
    return _dense_results(DEFAULT_SEGMENTS)


def test_enough_segments(dense_results):
    total = sum(len(row[2]) for rows in dense_results.values() for row in rows)
    assert total >= DEFAULT_SEGMENTS
    for name in ("Disc", "Polygon", "Ellipse"):
        assert name in dense_results
    for name, rows in dense_results.items():              # every type present gets ≥ 8 shapes and ≥ 160 segments
        assert len(rows) >= 8 and sum(len(row[2]) for row in rows) >= 160, name


def _check_dense(rows):
    n_contact = n_collide = 0
    for shape, r, q, kinds, amount, b, res, chk, _ in rows:
        ours = res.min_clearance
        # ours is a true minimum: never above a sample (beyond rounding)
        assert np.all(ours <= chk["dense"] + 1e-12), (shape, np.max(ours - chk["dense"]))
        # no false "free"
        assert not np.any(res.free & (chk["dense"] < -1e-9)), shape
        # the minimum matches the refined dense minimum, and the oracle at our location
        np.testing.assert_allclose(ours, chk["refined"], atol=1e-8, rtol=0, err_msg=repr(shape))
        np.testing.assert_allclose(chk["at"], ours, atol=1e-9, rtol=0, err_msg=repr(shape))
        # first contact: exactly where clearance reaches 0, nothing earlier below −1e-9
        has = ~np.isnan(res.first_contact)
        assert np.array_equal(has, ours <= 0), shape
        start = has & (res.first_contact == 0)
        inner = has & ~start
        assert np.all(np.abs(chk["contact"][inner]) <= 1e-9), (shape, np.nanmax(np.abs(chk["contact"][inner])))
        assert np.all(chk["contact"][start] <= 1e-9), shape
        bef = chk["before"][inner]
        assert np.all(np.isnan(bef) | (bef >= -1e-9)), (shape, np.nanmin(bef))
        assert np.all(res.contact_obstacle[has] == 0) and np.all(res.contact_obstacle[~has] == -1)
        n_contact += int(inner.sum())
        n_collide += int(has.sum())
    # the random segments exercise both outcomes
    total = sum(len(row[2]) for row in rows)
    assert 0.1 * total < n_collide < 0.9 * total
    assert n_contact > 0.05 * total


@pytest.mark.parametrize("name", PRESENT)
def test_against_dense_check(dense_results, name):
    _check_dense(dense_results[name])


@pytest.mark.slow
def test_against_dense_check_full_size():
    """The full 10^4 segments of the dense check (the default run checks DEFAULT_SEGMENTS)."""
    results = _dense_results(FULL_SEGMENTS)
    assert sum(len(row[2]) for rows in results.values() for row in rows) >= FULL_SEGMENTS
    for rows in results.values():
        _check_dense(rows)


def test_vectorised_equals_per_segment(dense_results):
    rng = np.random.default_rng(5)
    for name, rows in dense_results.items():
        for shape, r, q, kinds, amount, b, res, chk, oracle in rows[:4]:
            for i in rng.choice(len(q), 6, replace=False):
                one = segment_clearance(q[i], Segment(str(kinds[i]), float(amount[i])), float(b[i]), [shape], r)
                assert one.min_clearance == pytest.approx(res.min_clearance[i], abs=1e-12)
                # the location of a smooth minimum is defined only to ~sqrt(tolerance): check the value there
                at = trace(q[i], kinds[i], amount[i], b[i], np.array([one.at]))
                assert oracle(at)[0] - r == pytest.approx(one.min_clearance, abs=1e-9)
                assert (one.first_contact is None) == np.isnan(res.first_contact[i])
                if one.first_contact is not None:
                    assert one.first_contact == pytest.approx(res.first_contact[i], abs=1e-9)
                assert one.free == res.free[i]
            arr = segments_clearance(q, kinds, amount, b, [shape], r)
            np.testing.assert_array_equal(arr, res.min_clearance)


def mixed_scene(rng, names):
    obs, oracles = [], []
    for k, name in enumerate(names):
        shape, oracle, size = make_shape(name, rng)
        shift = np.array([3.2 * (k % 4), 3.2 * (k // 4)])
        obs.append(shape.moved(0.0, tuple(shift)))
        oracles.append(lambda p, o=oracle, s=shift: o(p - s))
    return obs, oracles


# The batch checks below are identities per segment: the default run draws fewer segments, the original counts run
# under ``pytest -m slow``.
def _sizes(default, full):
    return pytest.mark.parametrize("n", [default, pytest.param(full, marks=pytest.mark.slow)])


@_sizes(500, 1500)
def test_many_obstacles_is_min_over_single(n):
    rng = np.random.default_rng(11)
    obs, _ = mixed_scene(rng, PRESENT)
    q, kinds, amount, b = random_segments(rng, n, (4.8, 1.6), 6.0, 0.9)
    res = batch_clearance(q, kinds, amount, b, obs, 0.9)
    single = [batch_clearance(q, kinds, amount, b, [o], 0.9) for o in obs]
    mins = np.stack([s.min_clearance for s in single])
    np.testing.assert_allclose(res.min_clearance, mins.min(axis=0), atol=1e-12, rtol=0)
    pick = mins[res.obstacle, np.arange(len(q))]
    np.testing.assert_allclose(pick, res.min_clearance, atol=1e-12, rtol=0)
    fc = np.stack([np.where(np.isnan(s.first_contact), np.inf, s.first_contact) for s in single]).min(axis=0)
    has = ~np.isnan(res.first_contact)
    assert np.array_equal(has, np.isfinite(fc))
    np.testing.assert_allclose(res.first_contact[has], fc[has], atol=1e-9, rtol=0)
    assert np.all(res.free == (res.min_clearance >= -1e-9))


@pytest.mark.parametrize("shape", [geo.Capsule((0.3, -0.2), (2.1, 0.9), 0.35),
                                   geo.Capsule((0.0, 0.0), (0.0, 1.5), 0.6),
                                   geo.RoundedBox((0.5, 0.4), (2.4, 1.1), 0.3, 0.7),
                                   geo.RoundedBox((0.0, 0.0), (1.0, 1.0), 0.0, -0.4)])
def test_closed_form_cores_agree_with_the_generic_branch_and_bound(shape, monkeypatch):
    """Capsules and rounded boxes are checked as core ⊕ disc(ρ) in closed form; the certified branch and bound over
    the support function (the route of every other shape) must give the same minima and first contacts. The
    segments include straights along the core segment's line (where a two-edge polygon's half-planes degenerate)."""
    rng = np.random.default_rng(17)
    q, kinds, amount, b = random_segments(rng, 3000, shape.bounding_box()[:2], 3.5, 0.8)
    if isinstance(shape, geo.Capsule):                     # traces on the core's line, beyond and across it
        a, e = np.array(shape.a), np.subtract(shape.b, shape.a)
        t = rng.uniform(-2.0, 3.0, 200)
        along = np.column_stack([a + t[:, None] * e, np.full(200, math.atan2(e[1], e[0]))])
        q = np.r_[q, along]
        kinds = np.r_[kinds, np.full(200, "S")]
        amount = np.r_[amount, rng.uniform(-2.0, 2.0, 200) * float(np.hypot(*e))]
        b = np.r_[b, np.full(200, 0.5)]
    import mwr.collision.index as index

    exact = batch_clearance(q, kinds, amount, b, [shape], 0.8)
    # the driver reads the core through mwr.collision.index (cached per shape): patch it there, empty the caches
    monkeypatch.setattr(index, "_core", lambda s: ("smooth", None, 0.0))
    monkeypatch.setattr(index, "_PREPARED", {})
    monkeypatch.setattr(index, "_INDEXES", {})
    generic = batch_clearance(q, kinds, amount, b, [shape], 0.8)
    assert index._prepared(shape)[0][0] == "smooth"        # the generic route really ran
    np.testing.assert_allclose(exact.min_clearance, generic.min_clearance, atol=1e-12, rtol=0)
    has = ~np.isnan(exact.first_contact)
    assert np.array_equal(has, ~np.isnan(generic.first_contact))
    np.testing.assert_allclose(exact.first_contact[has], generic.first_contact[has], atol=1e-9, rtol=0)


def test_rotation_in_place_is_a_point_check():
    rng = np.random.default_rng(3)
    obs, oracles = mixed_scene(rng, PRESENT)
    r = 0.7
    for _ in range(200):
        q0 = (rng.uniform(-1, 10), rng.uniform(-1, 4), rng.uniform(-math.pi, math.pi))
        c = segment_clearance(q0, Segment("P", rng.uniform(-7, 7)), 0.5, obs, r)
        point = min(float(o(np.array([q0[:2]]))[0]) for o in oracles) - r
        assert c.min_clearance == pytest.approx(point, abs=1e-9)
        assert c.at == 0.0
        assert (c.first_contact == 0.0) if point < -1e-9 else (c.first_contact is None or point <= 1e-9)
    # a zero-length straight segment is a point too
    c0 = segment_clearance((1.0, 1.0, 0.3), Segment("S", 0.0), 0.5, obs, r)
    assert c0.min_clearance == pytest.approx(min(float(o(np.array([[1.0, 1.0]]))[0]) for o in oracles) - r, abs=1e-9)


@_sizes(600, 1200)
def test_rigid_motion_invariance(n):
    rng = np.random.default_rng(8)
    obs, _ = mixed_scene(rng, PRESENT)
    q, kinds, amount, b = random_segments(rng, n, (4.8, 1.6), 6.0, 0.8)
    res = batch_clearance(q, kinds, amount, b, obs, 0.8)
    ang, tx, ty = 1.234, -7.5, 3.25
    moved = [o.moved(ang, (tx, ty)) for o in obs]
    c, s = math.cos(ang), math.sin(ang)
    q2 = np.column_stack([c * q[:, 0] - s * q[:, 1] + tx, s * q[:, 0] + c * q[:, 1] + ty, q[:, 2] + ang])
    res2 = batch_clearance(q2, kinds, amount, b, moved, 0.8)
    np.testing.assert_allclose(res2.min_clearance, res.min_clearance, atol=1e-9, rtol=0)
    clear = np.abs(res.min_clearance) > 1e-7           # away from grazing, contacts are well defined
    has = ~np.isnan(res.first_contact)
    assert np.array_equal(has[clear], ~np.isnan(res2.first_contact[clear]))
    both = clear & has & ~np.isnan(res2.first_contact)
    # compare contact times where the contact is not preceded by a near-graze (clearance > 1e-9 until 1e-6 before)
    dur = res.duration
    frac = np.where(dur > 0, np.maximum(res.first_contact - 1e-6, 0.0) / np.where(dur > 0, dur, 1.0), 0.0)
    early = batch_clearance(q, kinds, np.where(both, amount * frac, amount), b, obs, 0.8, contact=False)
    ok = both & (kinds != "P") & (early.min_clearance > 1e-9)
    assert ok.sum() > n // 12
    np.testing.assert_allclose(res2.first_contact[ok], res.first_contact[ok], atol=1e-6, rtol=0)


@_sizes(30, 60)
def test_path_clearance_and_is_free(n):
    rng = np.random.default_rng(4)
    obs, oracles = mixed_scene(rng, PRESENT)
    r = 0.6
    for _ in range(n):
        q0 = (rng.uniform(-1, 10), rng.uniform(-1, 4), rng.uniform(-math.pi, math.pi))
        segs = tuple(Segment(str(k), float(a)) for k, a in
                     zip(rng.choice(list("SLRP"), 4), rng.uniform(-2, 2, 4)))
        p = Path(q0, segs, 0.45)
        pc = path_clearance(p, obs, r)
        per = [segment_clearance(tuple(p.junctions[i]), s, 0.45, obs, r) for i, s in enumerate(segs)]
        assert pc.min_clearance == pytest.approx(min(c.min_clearance for c in per), abs=1e-12)
        k = pc.segment
        assert p.switch_times()[k] <= pc.at <= p.switch_times()[k + 1]
        x = p.state_at(np.array([pc.at]))[:, :2]
        assert min(float(o(x)[0]) for o in oracles) - r == pytest.approx(pc.min_clearance, abs=1e-9)
        assert is_free(p, obs, r) == pc.free == all(c.free for c in per)
        contacts = [i for i, c in enumerate(per) if c.first_contact is not None]
        if contacts:
            j = contacts[0]
            assert pc.contact_segment == j
            assert pc.first_contact == pytest.approx(p.switch_times()[j] + per[j].first_contact, abs=1e-7)
            # the clearance at the first contact along the path is 0 (or the path starts in contact)
            x = p.state_at(np.array([pc.first_contact]))[:, :2]
            val = min(float(o(x)[0]) for o in oracles) - r
            assert val <= 1e-9 and (pc.first_contact == p.switch_times()[j] or abs(val) <= 1e-9)
        else:
            assert pc.first_contact is None and pc.free
    empty = path_clearance(Path((0, 0, 0), (), 0.5), obs, r)
    assert empty.free and empty.min_clearance == math.inf
    assert path_clearance(Path.from_word("S+1", (20, 20, 0), 0.5), [], r).min_clearance == math.inf


def test_bad_inputs_name_the_argument():
    d = [geo.Disc((0, 0), 1.0)]
    with pytest.raises(InvalidParameterError, match=r"kinds\[1\]"):
        segments_clearance([[0, 0, 0], [1, 1, 0]], ["S", "X"], [1.0, 1.0], 0.5, d, 0.6)
    with pytest.raises(InvalidParameterError, match="kind"):
        Segment("Q", 1.0)
    for bad_r in (0.0, -1.0, math.nan):
        with pytest.raises(InvalidParameterError, match="r \\(robot radius\\)"):
            segments_clearance([[0, 0, 0]], ["S"], [1.0], 0.5, d, bad_r)
        with pytest.raises(InvalidParameterError, match="r \\(robot radius\\)"):
            path_clearance(Path.from_word("S+1", (3, 3, 0), 0.5), d, bad_r)
    with pytest.raises(InvalidConfigurationError, match="starts"):
        segments_clearance([[0, math.nan, 0]], ["S"], [1.0], 0.5, d, 0.6)
    with pytest.raises(InvalidConfigurationError, match="q0"):
        segment_clearance((math.nan, 0, 0), Segment("S", 1.0), 0.5, d, 0.6)
    with pytest.raises(InvalidParameterError, match="b \\(half axle length\\)"):
        segment_clearance((0, 0, 0), Segment("S", 1.0), -0.5, d, 0.6)
    with pytest.raises(InvalidParameterError, match=r"amounts\[0\]"):
        segments_clearance([[0, 0, 0]], ["L"], [math.inf], 0.5, d, 0.6)
    with pytest.raises(InvalidInputError, match=r"obstacles\[1\]"):
        segments_clearance([[0, 0, 0]], ["S"], [1.0], 0.5, [d[0], "disc"], 0.6)
    with pytest.raises(InvalidInputError, match="segment"):
        segment_clearance((0, 0, 0), "S+1", 0.5, d, 0.6)
    with pytest.raises(InvalidParameterError, match="kinds"):
        segments_clearance([[0, 0, 0], [1, 1, 0]], ["S"], [1.0, 2.0], 0.5, d, 0.6)


def test_closed_form_examples():
    # straight past a disc: nearest at the middle
    c = segment_clearance((0, 0, 0), Segment("S", 4.0), 0.5, [geo.Disc((2, 1.5), 0.5)], 0.6)
    assert c.min_clearance == pytest.approx(0.4, abs=1e-15) and c.at == pytest.approx(2.0, abs=1e-15)
    assert c.first_contact is None and c.free
    # through a square: penetration r + depth 1 at the middle, entry where the grown square begins
    sq = geo.Polygon([(1, -1), (3, -1), (3, 1), (1, 1)])
    c = segment_clearance((0, 0, 0), Segment("S", 4.0), 0.5, [sq], 0.3)
    assert c.min_clearance == pytest.approx(-1.3, abs=1e-15)
    assert c.first_contact == pytest.approx(0.7, abs=1e-15) and not c.free
    # backwards
    c = segment_clearance((4, 0, 0), Segment("S", -4.0), 0.5, [sq], 0.3)
    assert c.first_contact == pytest.approx(0.7, abs=1e-15)
    # a left swing around a disc at its pivot keeps a constant clearance b − R − r
    c = segment_clearance((0, 0, 0), Segment("L", 2.0), 1.0, [geo.Disc((0, 1), 0.1)], 0.5)
    assert c.min_clearance == pytest.approx(0.4, abs=1e-15)
    # a right swing (centre on the circle of radius b about (0, −b)) past a triangle's corner: the first
    # contact is where the corner circle of radius r is reached, the minimum is at the radial projection
    tri = geo.Polygon([(0.75, -0.6), (1.8, -1.5), (1.8, 0.3)])
    c = segment_clearance((0, 0, 0), Segment("R", math.pi), 0.5, [tri], 0.3)
    arc = trace((0, 0, 0), "R", math.pi, 0.5, np.array([c.first_contact, c.at]))
    assert np.hypot(*(arc[0] - (0.75, -0.6))) == pytest.approx(0.3, abs=1e-12)
    assert c.min_clearance == pytest.approx(math.hypot(0.75, -0.1) - 0.5 - 0.3, abs=1e-12)
    assert math.atan2(arc[1][1] + 0.5, arc[1][0]) == pytest.approx(math.atan2(-0.1, 0.75), abs=1e-9)


def test_free_only_mode_decides_like_the_exact_minimum(dense_results):
    """exact_min=False certifies only ``free``: the same decisions as the exact minimum (outside a 1e-12 band),
    on the random segments and on the planner's own candidates, which end tangent to ∂P (clearance 0 there)."""
    from mwr.graph.edges import terminal_pool
    from mwr.graph.jumps import jump_pool
    from mwr.scenes.generate import random_scene

    checked = grazing = 0
    for rows in dense_results.values():
        for shape, r, q, kinds, amount, b, res, chk, _ in rows:
            fast = batch_clearance(q, kinds, amount, b, [shape], r, contact=False, exact_min=False)
            clear = np.abs(res.min_clearance + FREE_TOL) > 1e-12
            np.testing.assert_array_equal(fast.free[clear], res.free[clear], err_msg=repr(shape))
            assert np.all(fast.min_clearance >= res.min_clearance - 1e-12)      # an upper bound of the minimum
            checked += int(clear.sum())
    for seed in (0, 9):
        sc = random_scene(seed, 10)
        b, obs = sc.robot.b, [(j, sc.grown(j)) for j in range(len(sc.obstacles))]
        pools = [terminal_pool("I", sc.start, obs, b), terminal_pool("G", sc.goal, obs, b),
                 jump_pool([("I", sc.start, j, g, sc.goal) for j, g in obs], b)]
        segs = [(q, s) for pool in pools for c in pool.build(np.arange(len(pool)))
                for q, s in zip(c.path.junctions, c.path.segments)]
        q = np.array([a for a, _ in segs])
        kinds, amount = [s.kind for _, s in segs], np.array([s.amount for _, s in segs])
        exact = batch_clearance(q, kinds, amount, b, sc.obstacles, sc.robot.r, contact=False)
        fast = batch_clearance(q, kinds, amount, b, sc.obstacles, sc.robot.r, contact=False, exact_min=False)
        clear = np.abs(exact.min_clearance + FREE_TOL) > 1e-12
        np.testing.assert_array_equal(fast.free[clear], exact.free[clear])
        grazing += int(np.sum(np.abs(exact.min_clearance) < 1e-9))
    total = sum(len(row[2]) for rows in dense_results.values() for row in rows)
    assert checked > 0.5 * total and grazing > 50
    with pytest.raises(InvalidParameterError, match="exact_min"):
        batch_clearance(q[:1], kinds[:1], amount[:1], b, sc.obstacles, sc.robot.r, exact_min=False)
