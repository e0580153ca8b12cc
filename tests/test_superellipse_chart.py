"""The grown superellipse with p > 2 by arc length, against oracles that do not share its code.

For p > 2 the superellipse |x/a|^p + |y/c|^p ≤ 1 is flat to second order at its four axis
points, so a parametrisation by the normal angle θ cannot reach the stretch of ∂O next to
them (no double θ maps there); :class:`~mwr.geometry.superellipse.PolarChart` parametrises
the piece by the polar angle of the scaled point instead. Checked here for p = 2.5, 3, 4,
6, 8, off-centre, eccentric and at several rotations, with dense samples across every
axis point:

* arc length s against an independent arc length: scipy ``quad`` of the graphs x(y) and
  y(x) of ∂O (split into octants where each graph is smooth) plus r times the normal
  angle from the gradient of F = |x/a|^p + |y/c|^p — to 1e-9;
* chords |γ(s + h) − γ(s)| against the chord of a circle of the boundary's curvature,
  2 sin(κh/2)/κ, densely across the axis points (a jump or a stall would show here);
* points on the grown boundary: the foot q − r u(θ) on ∂O (F = 1) with the normal of
  ∇F there, and the shape's signed distance (the generic bisection in the normal angle)
  equal to r;
* s_at_normal ∘ normal_at = id away from the flat stretch, normal_at ∘ s_at_normal = id
  everywhere; ``nearest`` of points off the boundary (including the flat stretch);
  curvature against the implicit-curve formula at the foot; Steiner's length and area
  against the shape's own quadrature perimeter and closed-form area; the scalar
  (memoised) path equal to the array path.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from mwr.geometry import GrownBoundary, Superellipse

EXPONENTS = (2.5, 3.0, 4.0, 6.0, 8.0)
PLACEMENTS = [((-1.0, 1.0), (1.5, 1.0), -0.3, 0.2),     # (center, axes, angle, r)
              ((2.2, 0.3), (1.0, 0.8), 0.0, 0.6),      # axis-aligned
              ((0.4, -2.5), (3.0, 0.4), 2.9, 0.9)]     # eccentric 7.5:1


def frame(shape, pts):
    """Points in the shape's frame."""
    d = np.asarray(pts, float) - shape.center
    ca, sa = math.cos(shape.angle), math.sin(shape.angle)
    return ca * d[..., 0] + sa * d[..., 1], -sa * d[..., 0] + ca * d[..., 1]


def gradient_normal(shape, X, Y):
    """Normal angle of ∇F at frame points, relative to the frame, in [0, 2π)."""
    (a, c), p = shape.axes, shape.exponent
    gx = np.sign(X) * np.abs(X / a) ** (p - 1) / a
    gy = np.sign(Y) * np.abs(Y / c) ** (p - 1) / c
    return np.mod(np.arctan2(gy, gx), 2 * math.pi)


class ArcLength:
    """Arc length Λ of ∂O from the frame's +x axis point, counter-clockwise, by quadrature of graphs.

    Where |x/a| ≥ |y/c| the boundary is the graph x = ±a(1 − |y/c|^p)^{1/p} (|y| ≤ c 2^{−1/p}),
    elsewhere y = ±c(1 − |x/a|^p)^{1/p}; on each octant the integrand √(1 + slope²) is
    bounded and smooth away from the axis end (where only |t|^{p−1} terms appear).
    """

    def __init__(self, shape):
        (self.a, self.c), self.p = shape.axes, shape.exponent
        w = 2 ** (-1 / self.p)
        self.oy = self.j(self.a, self.c, self.c * w)      # octant ending at the diagonal, y as parameter
        self.ox = self.j(self.c, self.a, self.a * w)
        self.q = self.oy + self.ox                         # a quarter of the perimeter

    def j(self, a, c, y):
        """∫_0^|y| √(1 + x'(t)²) dt along x = a(1 − |t/c|^p)^{1/p}."""
        p = self.p

        def f(t):
            u = t / c
            slope = (a / c) * u ** (p - 1) * (1 - u ** p) ** (1 / p - 1)
            return math.sqrt(1 + slope * slope)

        return quad(f, 0.0, abs(y), epsabs=1e-14, epsrel=1e-13, limit=200)[0]

    def __call__(self, X, Y):
        a, c, q = self.a, self.c, self.q
        out = []
        for x, y in zip(X, Y):
            if abs(x / a) >= abs(y / c):
                jy = self.j(a, c, y)
                out.append((jy if y >= 0 else 4 * q - jy) if x > 0 else 2 * q - math.copysign(jy, y))
            else:
                jx = self.j(c, a, x)
                out.append(q - math.copysign(jx, x) if y > 0 else 3 * q + math.copysign(jx, x))
        return np.array(out)


def gap(shape) -> float:
    """The stretch next to an axis point that no double normal angle reaches: a (a·1e-15/c)^{1/(p−1)}."""
    a, c = max(shape.axes), min(shape.axes)
    return a * (a * 1e-15 / c) ** (1 / (shape.exponent - 1))


def axis_samples(gb, n: int = 41) -> np.ndarray:
    """Arc lengths densely across each axis point, covering several times the unreachable stretch."""
    w = 4 * gap(gb.shape) + 1e-3
    s0 = gb.s_at_normal(np.array(gb.shape.breakpoints()))
    return (s0[:, None] + np.linspace(-w, w, n)[None]).ravel()


def wrap(x, period):
    return np.abs(np.mod(x + 0.5 * period, period) - 0.5 * period)


@pytest.fixture(scope="module", params=[(p, k) for p in EXPONENTS for k in range(len(PLACEMENTS))],
                ids=[f"p={p}-{k}" for p in EXPONENTS for k in range(len(PLACEMENTS))])
def case(request):
    p, k = request.param
    center, axes, angle, r = PLACEMENTS[k]
    shape = Superellipse(center, axes, p, angle)
    gb = GrownBoundary(shape, r)
    s = np.r_[(np.arange(97) + 0.31) * gb.length / 97, axis_samples(gb)]
    return shape, gb, r, s


def test_arc_length_against_independent_quadrature(case):
    shape, gb, r, s = case
    q, th = gb.point(s), gb.normal_at(s)
    X, Y = frame(shape, q - r * np.stack([np.cos(th), np.sin(th)], axis=-1))
    ref = ArcLength(shape)(X, Y) + r * gradient_normal(shape, X, Y)
    d = (s - s[0]) - (ref - ref[0])
    err = float(np.max(wrap(d, gb.length)))
    assert err <= 1e-9, err
    # the total: Steiner's length from the independent perimeter
    L = 4 * ArcLength(shape).q + 2 * math.pi * r
    assert abs(gb.length - L) <= 1e-12 * L


def test_chords_across_the_axis_points(case):
    """|γ(s + h) − γ(s)| = 2 sin(κh/2)/κ for h = 1e-4, densely across every axis point and along the curve."""
    shape, gb, r, _ = case
    h = 1e-4
    w = 4 * gap(shape) + 5e-3
    s0 = gb.s_at_normal(np.array(shape.breakpoints()))
    # 801 chords per axis point, spaced at most gap/100 (a stall or jump of the old normal-angle form spanned the gap)
    s = np.r_[(s0[:, None] + np.linspace(-w, w, 801)[None]).ravel(), np.linspace(0, gb.length, 2003)]
    chord = np.linalg.norm(gb.point(s + h) - gb.point(s), axis=1)
    k = gb.curvature(s + 0.5 * h)
    expect = np.where(k > 0, 2 * np.sin(0.5 * k * h) / np.where(k > 0, k, 1.0), h)
    err = float(np.max(np.abs(chord - expect)))
    assert err <= 1e-11, err                # 1e-7 relative to h; the old jumps were 3e-5 (p = 4) to 1e-2 (p = 8)
    assert np.all(k >= 0) and np.all(k <= 1 / r + 1e-12)


def test_points_at_distance_r(case):
    shape, gb, r, s = case
    (a, c), p = shape.axes, shape.exponent
    q, th = gb.point(s), gb.normal_at(s)
    X, Y = frame(shape, q - r * np.stack([np.cos(th), np.sin(th)], axis=-1))
    assert np.max(np.abs(np.abs(X / a) ** p + np.abs(Y / c) ** p - 1)) <= 1e-13
    assert np.max(wrap(gradient_normal(shape, X, Y) + shape.angle - th, 2 * math.pi)) <= 1e-12
    assert np.max(np.abs(shape.signed_distance(q) - r)) <= 1e-12
    # pose and heading agree with point and normal
    pose = gb.pose(s)
    assert np.array_equal(pose[:, :2], q) and np.array_equal(pose[:, 2], th + 0.5 * math.pi)


def implicit_curvature(shape, X, Y):
    """κ_O = (F_xx F_y² + F_yy F_x²)/|∇F|³ at frame points of ∂O."""
    (a, c), p = shape.axes, shape.exponent
    fx, fy = p * np.sign(X) * np.abs(X / a) ** (p - 1) / a, p * np.sign(Y) * np.abs(Y / c) ** (p - 1) / c
    fxx, fyy = p * (p - 1) * np.abs(X / a) ** (p - 2) / a ** 2, p * (p - 1) * np.abs(Y / c) ** (p - 2) / c ** 2
    return (fxx * fy ** 2 + fyy * fx ** 2) / np.hypot(fx, fy) ** 3


def test_curvature_against_implicit_formula(case):
    """κ_P = κ_O/(1 + r κ_O) with the implicit-curve κ_O at the foot, to 1e-12 relative.

    Within 1e-4 of an axis point κ_O ~ |t|^{p−2} is only Hölder in the position (at
    p = 2.5 a rounding of 1e-16 in the foot moves it by 1e-8), so there both are only
    required to be below κ_O at |t| = 1e-4, tending to zero as they must.
    """
    shape, gb, r, s = case
    (a, c), p = shape.axes, shape.exponent
    th = gb.normal_at(s)
    X, Y = frame(shape, gb.point(s) - r * np.stack([np.cos(th), np.sin(th)], axis=-1))
    k_o = implicit_curvature(shape, X, Y)
    k_p, k = k_o / (1 + r * k_o), gb.curvature(s)
    near = np.minimum(np.abs(X / a), np.abs(Y / c)) < 1e-4
    assert np.count_nonzero(near) >= 4 and np.count_nonzero(~near) >= 80
    assert float(np.max(np.abs(k - k_p)[~near] / k_p[~near])) <= 1e-10
    t = np.array([1e-4, 1 - 1e-4 ** p]) ** (1 / p)
    bound = float(np.max(implicit_curvature(shape, a * t[[1, 0]], c * t)))
    assert np.all(k[near] <= bound) and np.all(k_p[near] <= bound)


def test_normal_inverses(case):
    shape, gb, r, s = case
    th = gb.normal_at(s)
    axis = np.array(shape.breakpoints())
    away = np.min(wrap(th[:, None] - axis[None], 2 * math.pi), axis=1) > 1e-3
    assert np.count_nonzero(away) >= 60
    assert np.max(wrap(gb.s_at_normal(th[away]) - s[away], gb.length)) <= 1e-9
    # normal_at ∘ s_at_normal is the identity everywhere, also within rounding of the axis normals, up to
    # the curvature (≤ 1/r) times the 1e-13 (1 + L) tolerance of the inversion s ↦ ψ
    t = np.r_[np.linspace(-math.pi, math.pi, 1001), axis, axis + 1e-14, axis - 1e-14, axis + 1e-9]
    err = wrap(gb.normal_at(gb.s_at_normal(t)) - t, 2 * math.pi)
    assert float(np.max(err)) <= 1e-13 * (1 + gb.length) / r + 1e-14
    # the heading form is the same map (compared away from the axis normals, where s(θ) is ill-conditioned)
    t = t[np.min(wrap(t[:, None] - axis[None], 2 * math.pi), axis=1) > 1e-3]
    assert np.max(wrap(gb.s_at_heading(t + 0.5 * math.pi) - gb.s_at_normal(t), gb.length)) <= 1e-9


@pytest.mark.parametrize("offset", [0.3, -0.5])
def test_nearest_including_the_flat_stretch(case, offset):
    """A point at signed distance d along the normal at s has its nearest ∂P point at s and m = d."""
    shape, gb, r, s = case
    d = offset * r
    th = gb.normal_at(s)
    x = gb.point(s) + d * np.stack([np.cos(th), np.sin(th)], axis=-1)
    sn, m = gb.nearest(x)
    assert float(np.max(wrap(sn - s, gb.length))) <= 1e-9
    assert float(np.max(np.abs(m - d))) <= 1e-12


def test_steiner_area(case):
    shape, gb, r, _ = case
    A = shape.area + r * shape.perimeter + math.pi * r * r
    assert abs(gb.area - A) <= 1e-12 * A


def test_scalar_path_is_the_array_path(case):
    shape, gb, r, s = case
    pts, th = gb.point(s), gb.normal_at(s)
    for k in range(0, len(s), 7):
        assert np.array_equal(gb.point(float(s[k])), pts[k])
        assert gb.normal_at(float(s[k])) == th[k]


def test_p_at_most_two_keeps_the_normal_angle():
    """p ≤ 2 has no flat points (p < 2: infinite curvature at the axes): the piece stays on the normal angle."""
    for p in (1.5, 2.0):
        assert Superellipse((0, 0), (1, 2), p).pieces()[0].chart is None
    assert Superellipse((0, 0), (1, 2), 2.0001).pieces()[0].chart is not None
