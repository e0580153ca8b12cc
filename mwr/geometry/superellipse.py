"""Superellipse (Lamé curve) obstacle: h through the dual norm, h' and h'' in closed form.

In its own frame (centre ``center``, rotated by ``angle``) the shape is

    O = { (x, y) : |x/a|^p + |y/c|^p ≤ 1 },   (a, c) = ``axes``, p = ``exponent`` > 1.

Its support function is the dual norm: with q = p/(p − 1) (so 1/p + 1/q = 1) and
t = θ − angle,

    h(θ) = center·u(θ) + g(t),   g(t) = ‖(a cos t, c sin t)‖_q = (|a cos t|^q + |c sin t|^q)^{1/q}.

Writing α = |a cos t|/g, β = |c sin t|/g (both in [0, 1]), the support point in the frame
is (a sgn(cos t) α^{q−1}, c sgn(sin t) β^{q−1}), g'(t) = that point · u'(t), and the
radius of curvature of ∂O is the closed form

    R_O(t) = g + g'' = (q − 1) a² c² α^{q−2} β^{q−2} / g³

(the Hessian of ‖·‖_q is rank one along the direction orthogonal to its argument).
At the four axis normals t ∈ {0, π/2, π, 3π/2} h is not analytic unless q is an even
integer; they are declared in :meth:`Superellipse.breakpoints`:

* 1 < p < 2 (q > 2): ∂O has infinite curvature at the axis points, R_O → 0 and
  h'' → −h there — finite, returned as such;
* p > 2 (q < 2): ∂O is flat to second order at the axis points, R_O = +∞ exactly there
  (returned as ``inf``, never NaN) and finite everywhere else;
* p = 2 is the ellipse.

For p > 2 the support point depends on θ only Hölder-continuously (exponent 1/(p − 1)) at the
axis normals: a normal angle within rounding (4 ulp) of an axis normal is taken to be that
axis normal, so that h' agrees at θ and θ + 2π and at the breakpoints, but no
double-precision angle reaches the boundary points within about a·(a·1e-15/c)^{1/(p−1)} of
an axis point (1e-11·a at p = 2.5, 2.5e-8·a at p = 3, 3e-5·a at p = 4, 1e-2·a at p = 8).
Every support point returned is exactly on ∂O, but a boundary parametrised by the normal
angle would jump over that stretch. So for p > 2 the boundary piece carries a
:class:`PolarChart` — the polar angle ψ of the scaled point (x/a, y/c), a regular
parameter with closed-form point, speed, normal angle and curvature — and
:class:`~mwr.geometry.GrownBoundary` parametrises the grown boundary by ψ: arc length is
continuous and exact (to its quadrature and Newton tolerances, ~1e-12) for every p > 2,
including the flat stretches, and ``nearest`` resolves them too (it refines the foot of
the normal in ψ). Only maps that start from a normal angle (the support point,
``s_at_normal``) still cannot resolve points inside the stretch: there the normal angle is
the axis normal to rounding. A Minkowski sum with a superellipse summand is
parametrised by the normal angle (its pieces carry no chart), with the same limitation.

The signed distance max_θ (p·u − h) is found by bracketing and bisection
(the generic method of :class:`ConvexShape`), which is exact where h'' is huge.

The area is closed form, 4ac·Γ(1 + 1/p)²/Γ(1 + 2/p). The perimeter has no closed form:
it is computed by adaptive quadrature (``scipy.integrate.quad``, epsabs 1e-13) of the
arc length of the parametric curve x = a sgn(cos t)|cos t|^{2/p}, y = c sgn(sin t)|sin t|^{2/p}
— independent of the support-function path that :class:`GrownBoundary` takes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..errors import InvalidParameterError
from ._quad import integrate
from .base import ConvexShape, unit, unit_perp
from .pieces import Chart, Curve

__all__ = ["Superellipse", "PolarChart"]

_SNAP = 4 * np.finfo(float).eps   # relative rounding of θ − angle below which θ is an axis normal


@dataclass(frozen=True, repr=False)
class Superellipse(ConvexShape):
    """|x/a|^p + |y/c|^p ≤ 1 in the frame at ``center`` rotated by ``angle``.

    Parameters
    ----------
    center : (x, y)
        Centre of the shape.
    axes : (a, c)
        Semi-axes along the rotated x and y directions, finite and > 0.
    exponent : float
        p, finite and > 1 (p = 2 is an ellipse; large p approaches a rectangle; p = 1 is
        a rhombus, which is a :class:`~mwr.geometry.Polygon`).
    angle : float
        Rotation of the frame (radians).

    Raises
    ------
    InvalidParameterError
        For a non-finite centre, a non-positive semi-axis, p ≤ 1 or non-finite p, or a
        non-finite angle; the message names the field.
    """

    center: tuple[float, float]
    axes: tuple[float, float]
    exponent: float
    angle: float = 0.0
    kind = "superellipse"

    def __post_init__(self):
        object.__setattr__(self, "center", _validate.point(self.center, "superellipse center"))
        a, c = _validate.point(self.axes, "superellipse axes")
        object.__setattr__(self, "axes", (_validate.positive(a, "superellipse semi-axis a"),
                                          _validate.positive(c, "superellipse semi-axis c")))
        p = _validate.finite(self.exponent, "superellipse exponent")
        if p <= 1.0:
            hint = " (p = 1 is a rhombus: use Polygon)" if p == 1.0 else ""
            raise InvalidParameterError("superellipse exponent", f"must be > 1, got {p}{hint}")
        object.__setattr__(self, "exponent", p)
        object.__setattr__(self, "angle", _validate.finite(self.angle, "superellipse angle"))

    @property
    def q(self) -> float:
        """The dual exponent q = p/(p − 1)."""
        p = self.exponent
        return p / (p - 1.0)

    # --- the support function in the shape's frame ----------------------------------------
    def _frame(self, theta):
        """t, g(t), the frame support point (X, Y), and the ratios α, β (see the module docstring)."""
        a, c = self.axes
        q = self.q
        theta = np.asarray(theta, dtype=float)
        t = theta - self.angle
        ct, st = np.cos(t), np.sin(t)
        # Angles within rounding of an axis normal are that axis normal (see the class docstring).
        tol = _SNAP * (np.abs(theta) + abs(self.angle))
        on_y = np.abs(ct) <= tol
        on_x = np.abs(st) <= tol
        ct, st = np.where(on_y, 0.0, np.where(on_x, np.sign(ct), ct)), np.where(on_x, 0.0, np.where(on_y, np.sign(st), st))
        x, y = np.abs(a * ct), np.abs(c * st)
        m = np.maximum(x, y)                       # > 0: cos and sin never vanish together
        g = m * ((x / m) ** q + (y / m) ** q) ** (1.0 / q)
        al, be = np.minimum(x / g, 1.0), np.minimum(y / g, 1.0)
        X = a * np.copysign(al ** (q - 1.0), ct)
        Y = c * np.copysign(be ** (q - 1.0), st)
        return t, ct, st, g, X, Y, al, be

    def support(self, theta):
        _, _, _, g, *_ = self._frame(theta)
        return unit(theta) @ np.asarray(self.center) + g

    def support_d(self, theta):
        _, ct, st, _, X, Y, _, _ = self._frame(theta)
        return unit_perp(theta) @ np.asarray(self.center) + (Y * ct - X * st)

    def radius_of_curvature(self, theta):
        """R_O = h + h'' (closed form; 0 at the axis normals for p < 2, +inf there for p > 2)."""
        a, c = self.axes
        q = self.q
        _, _, _, g, _, _, al, be = self._frame(theta)
        with np.errstate(divide="ignore", over="ignore"):
            return (q - 1.0) * (a * c) ** 2 * (al ** (q - 2.0)) * (be ** (q - 2.0)) / g ** 3

    def support_dd(self, theta):
        return -(unit(theta) @ np.asarray(self.center)) + self.radius_of_curvature(theta) - self._frame(theta)[3]

    def support_derivatives(self, theta):
        """(h', h'') from one frame evaluation (the hot path of the collision evaluator's Newton iteration)."""
        a, c = self.axes
        q = self.q
        theta = np.asarray(theta, dtype=float)
        _, ct, st, g, X, Y, al, be = self._frame(theta)
        cth, sth = np.cos(theta), np.sin(theta)
        cx, cy = self.center
        d1 = -sth * cx + cth * cy + (Y * ct - X * st)
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            rad = (q - 1.0) * (a * c) ** 2 * (al ** (q - 2.0)) * (be ** (q - 2.0)) / g ** 3
        d2 = -(cth * cx + sth * cy) + rad - g
        return d1, d2

    def support_point(self, theta) -> np.ndarray:
        _, _, _, _, X, Y, _, _ = self._frame(theta)
        cs, sn = math.cos(self.angle), math.sin(self.angle)
        return np.stack([self.center[0] + cs * X - sn * Y, self.center[1] + sn * X + cs * Y], axis=-1)

    def breakpoints(self) -> tuple[float, ...]:
        """The four axis normals angle + kπ/2, where h is not analytic (unless q is an even integer)."""
        return tuple(self.angle + k * 0.5 * math.pi for k in range(4))

    # --- boundary and measures --------------------------------------------------------------
    def pieces(self):
        """One :class:`Curve` over a full turn from the frame's +x axis point; for p > 2 with a polar chart.

        For p > 2 the piece carries :class:`PolarChart` (the grown boundary is then
        parametrised by the polar angle of the scaled point, regular at the flat axis
        points); for p ≤ 2 the normal angle is the better parameter (at p < 2 the axis
        points have infinite curvature) and no chart is given.
        """
        n0 = self.angle - 2 * math.pi * math.floor((self.angle + math.pi) / (2 * math.pi))   # in [−π, π)
        chart = PolarChart(self, n0) if self.exponent > 2.0 else None
        return (Curve(self, n0, n0 + 2 * math.pi, chart),)

    @property
    def area(self) -> float:
        """4ac·Γ(1 + 1/p)²/Γ(1 + 2/p) (closed form)."""
        a, c = self.axes
        p = self.exponent
        return 4.0 * a * c * math.exp(2 * math.lgamma(1 + 1 / p) - math.lgamma(1 + 2 / p))

    @property
    def perimeter(self) -> float:
        """Arc length by adaptive quadrature (scipy ``quad``, epsabs 1e-13) of the parametric curve.

        With e = 2/p, the first quadrant is x = a cos^e t, y = c sin^e t, t ∈ [0, π/2]; by
        the symmetry t ↦ π/2 − t (which swaps a and c) its length is J(a, c) + J(c, a) with
        J(a, c) = ∫_0^{π/4} |(x', y')| dt. The substitution t = v^{1/e} removes the end
        singularity (x', y' ~ t^{e−1}) so that QUADPACK sees a bounded integrand. The
        perimeter is 4(J(a, c) + J(c, a)); approximate to the quadrature tolerance.
        """
        a, c = self.axes
        e = 2.0 / self.exponent

        def j(a, c):
            def f(v):
                t = v ** (1.0 / e)
                ct = math.cos(t)
                sinc = math.sin(t) / t if t > 0 else 1.0
                # |(x', y')| dt/dv = sqrt(a² ct^{2e−2} sin² t^{2−2e} + c² sin^{2e−2} t^{2−2e} ct²)
                return math.sqrt(a * a * ct ** (2 * e - 2) * sinc ** 2 * t ** (4 - 2 * e)
                                 + c * c * sinc ** (2 * e - 2) * ct * ct)

            return integrate(f, 0.0, (0.25 * math.pi) ** e, "superellipse perimeter", epsrel=1e-14)

        return 4.0 * (j(a, c) + j(c, a))

    # --- distances ----------------------------------------------------------------------------

    def moved(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "Superellipse":
        cs, sn = math.cos(angle), math.sin(angle)
        x, y = self.center
        return Superellipse((cs * x - sn * y + translation[0], sn * x + cs * y + translation[1]), self.axes,
                            self.exponent, self.angle + angle)

    def to_dict(self) -> dict:
        return {"type": "superellipse", "center": list(self.center), "axes": list(self.axes),
                "exponent": self.exponent, "angle": self.angle}


def _wrap(x):
    """x modulo 2π into [−π, π)."""
    return np.mod(x + math.pi, 2 * math.pi) - math.pi


@dataclass(frozen=True)
class PolarChart(Chart):
    """∂O by the polar angle ψ of the scaled point (x/a, y/c), ψ ∈ [0, 2π] from the +x axis point.

    In the shape's frame the boundary point is

        x = a cos ψ / N,  y = c sin ψ / N,  N(ψ) = (|cos ψ|^p + |sin ψ|^p)^{1/p},

    a regular parametrisation (the scaled point moves along the ray at angle ψ, so its
    velocity has the nonzero component (−sin ψ, cos ψ)/N across the ray). With
    N'/N = cos ψ sin ψ (|sin ψ|^{p−2} − |cos ψ|^{p−2}) / N^p the frame velocity is
    (a X', c Y') with (X', Y') = ((−sin ψ, cos ψ) − (N'/N)(cos ψ, sin ψ)) / N. The outward
    normal is along ∇F = (sgn x |x/a|^{p−1}/a, sgn y |y/c|^{p−1}/c), which lies in the
    quadrant of ψ, so θ(ψ) = n0 + ψ + wrap(atan2(sgn(sin ψ)|sin ψ|^{p−1}/c,
    sgn(cos ψ)|cos ψ|^{p−1}/a) − ψ) is continuous with θ(0) = n0. The implicit-curve
    curvature (F_xx F_y² + F_yy F_x²)/|∇F|³ becomes, with C = |cos ψ|, S = |sin ψ|,

        κ_O = (p − 1) (CS)^{p−2} N^{p+1} / (a² c² (C^{2p−2}/a² + S^{2p−2}/c²)^{3/2}),

    zero at the axis points for p > 2 (every power is evaluated after scaling C, S by
    max(C, S), so nothing underflows). The inverse ψ(θ) is the polar angle of the scaled
    closed-form support point, unwrapped against θ − n0. All of it is closed form; the
    functions are analytic except at the axis points ψ = kπ/2 (unless p is an even
    integer), listed in :meth:`breakpoints`.
    """

    shape: "Superellipse"
    n0: float
    lo: float = 0.0
    hi: float = 2 * math.pi

    def _trig(self, psi):
        """cos ψ, sin ψ, M = max(|cos|, |sin|), the scaled C = |cos|/M, S = |sin|/M, C^{p−2}, S^{p−2},
        (N/M)^p = C^p + S^p ∈ [1, 2] and N/M (three powers in all)."""
        psi = np.asarray(psi, dtype=float)
        p = self.shape.exponent
        cp, sp = np.cos(psi), np.sin(psi)
        C, S = np.abs(cp), np.abs(sp)
        M = np.maximum(C, S)                      # ≥ 1/√2
        Cs, Ss = C / M, S / M
        Cq, Sq = Cs ** (p - 2.0), Ss ** (p - 2.0)
        Np = Cq * Cs * Cs + Sq * Ss * Ss
        return psi, cp, sp, M, Cs, Ss, Cq, Sq, Np, Np ** (1.0 / p)

    def point(self, psi):
        a, c = self.shape.axes
        p = self.shape.exponent
        cp, sp = np.cos(psi), np.sin(psi)
        M = np.maximum(np.abs(cp), np.abs(sp))
        N = M * ((np.abs(cp) / M) ** p + (np.abs(sp) / M) ** p) ** (1.0 / p)
        X, Y = a * cp / N, c * sp / N
        ca, sa = math.cos(self.shape.angle), math.sin(self.shape.angle)
        x0, y0 = self.shape.center
        return np.stack([x0 + ca * X - sa * Y, y0 + sa * X + ca * Y], axis=-1)

    def _velocity(self, cp, sp, M, Cq, Sq, Np, Nr):
        """Frame velocity (a X', c Y'); N'/N = cos sin (S^{p−2} − C^{p−2}) / N^p in the scaled terms."""
        a, c = self.shape.axes
        m = cp * sp * (Sq - Cq) / (M * M * Np)
        N = M * Nr
        return a * (-sp - m * cp) / N, c * (cp - m * sp) / N

    def speed(self, psi):
        _, cp, sp, M, _, _, Cq, Sq, Np, Nr = self._trig(psi)
        return np.hypot(*self._velocity(cp, sp, M, Cq, Sq, Np, Nr))

    def rates(self, psi):
        """(θ, |p'|, κ_O) from one evaluation of the trigonometric terms."""
        a, c = self.shape.axes
        p = self.shape.exponent
        psi, cp, sp, M, Cs, Ss, Cq, Sq, Np, Nr = self._trig(psi)
        speed = np.hypot(*self._velocity(cp, sp, M, Cq, Sq, Np, Nr))
        gx, gy = Cq * Cs / a, Sq * Ss / c                       # |∇F| components (scaled), C^{p−1}/a, S^{p−1}/c
        theta = self.n0 + psi + _wrap(np.arctan2(np.copysign(gy, sp), np.copysign(gx, cp)) - psi)
        g2 = gx * gx + gy * gy
        kappa = (p - 1.0) * Cq * Sq * Np * Nr / (a * a * c * c * g2 * np.sqrt(g2))
        return theta, speed, kappa

    def normal(self, psi):
        return self.rates(psi)[0]

    def curvature(self, psi):
        return self.rates(psi)[2]

    def param(self, theta):
        a, c = self.shape.axes
        theta = np.asarray(theta, dtype=float)
        _, _, _, _, X, Y, _, _ = self.shape._frame(theta)
        t = theta - self.n0
        return np.clip(t + _wrap(np.arctan2(Y / c, X / a) - t), self.lo, self.hi)

    def breakpoints(self) -> tuple[float, ...]:
        return tuple(k * 0.5 * math.pi for k in range(5))
