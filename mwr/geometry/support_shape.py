"""A user's convex shape given only by its support function h(θ) and derivative h'(θ).

``SupportShape(h, dh, ddh=None, name="custom")`` takes vectorised callables (arrays of
angles in, arrays of the same shape out). The boundary is the support-point curve
p(θ) = h u + h' u', one :class:`Curve` piece over a full turn, so h must be continuously
differentiable (a strictly convex or smooth boundary; shapes with straight edges are
better described exactly by :class:`Polygon`, :class:`Capsule`, :class:`RoundedBox`
or a :class:`MinkowskiSum`).

Validation at construction is a **sampled check** on 4096 normal angles (and their
shifts by π and 2π), not a proof: h, h' (and h'') are finite; h and h' are 2π-periodic;
h' is the derivative of h and h'' that of h' (Simpson's rule on each grid cell);
the radius of curvature h + h'' is ≥ 0 (convexity; h'' from ``ddh`` or else a central
difference of ``dh``); and the width h(θ) + h(θ + π) is > 0 (non-degenerate). Area
½∫(h² − h'²) dθ and perimeter ∫h dθ are computed by adaptive quadrature
(``scipy.integrate.quad``, epsabs 1e-13) — approximate to that tolerance. Without
``ddh``, h'' is the base class's central difference (approximate, about 1e-7).

Such a shape holds Python callables, so it cannot be written to JSON: ``to_dict`` raises
:class:`~mwr.errors.InvalidShapeError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import InvalidShapeError
from ._quad import integrate
from .base import ConvexShape, unit, unit_perp
from .pieces import Curve

__all__ = ["SupportShape"]

_N_CHECK = 4096
_GRID = np.linspace(0.0, 2 * math.pi, _N_CHECK, endpoint=False) + 0.1234567   # off the special angles
_FD_STEP = 1e-5


@dataclass(frozen=True, repr=False)
class SupportShape(ConvexShape):
    """The convex set with support function ``h`` (derivative ``dh``, optional second derivative ``ddh``).

    Parameters
    ----------
    h, dh : callable
        Vectorised h(θ) and h'(θ).
    ddh : callable, optional
        Vectorised h''(θ); when omitted a central difference of ``dh`` (step 1e-6) is used.
    name : str
        Used in error messages.

    Raises
    ------
    InvalidShapeError
        When a callable fails or returns non-finite values or the wrong shape, or a sampled
        check fails: h or h' not 2π-periodic, h' not the derivative of h (or h'' of h'),
        h + h'' < 0 somewhere (not convex), or h(θ) + h(θ + π) ≤ 0 (zero width). The
        message names the shape and the rule.
    """

    h: Callable
    dh: Callable
    ddh: Callable | None = None
    name: str = "custom"
    kind = "support"
    _measures: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        label = f"support shape {self.name!r}"
        for fname in ("h", "dh") + (("ddh",) if self.ddh is not None else ()):
            if not callable(getattr(self, fname)):
                raise InvalidShapeError(label, f"{fname} must be a callable of θ, got {type(getattr(self, fname)).__name__}")
        g = _GRID
        h, hd = self._eval("h", g), self._eval("dh", g)
        scale = max(float(np.max(np.abs(h))), float(np.max(np.abs(hd))), 1e-300)
        # periodicity
        for fname, vals in (("h", h), ("dh", hd)):
            gap = float(np.max(np.abs(self._eval(fname, g + 2 * math.pi) - vals)))
            if gap > 1e-9 * scale:
                raise InvalidShapeError(label, f"{fname} is not 2π-periodic (|{fname}(θ + 2π) − {fname}(θ)| up to {gap:.3g}; "
                                               "sampled check)")
        # derivatives: Simpson on each grid cell, h(θ_{k+1}) − h(θ_k) = ∫ h'
        step = g[1] - g[0]
        mid = g + 0.5 * step
        for fname, gname, f, fd in (("h", "dh", h, hd),) + ((("dh", "ddh", hd, None),) if self.ddh is not None else ()):
            df = self._eval(gname, g) if fd is None else fd
            simpson = step / 6 * (df + 4 * self._eval(gname, mid) + np.roll(df, -1))
            rise = np.roll(f, -1) - f
            rise[-1] = self._eval(fname, g[-1:] + step)[0] - f[-1]
            bad = float(np.max(np.abs(rise - simpson)))
            if bad > 1e-7 * max(scale, float(np.max(np.abs(df)))):
                raise InvalidShapeError(label, f"{gname} is not the derivative of {fname} (sampled check: the increments of "
                                               f"{fname} differ from the integral of {gname} by up to {bad:.3g})")
        # convexity: radius of curvature h + h'' ≥ 0
        if self.ddh is not None:
            hdd = self._eval("ddh", g)
            tol = 1e-9 * scale
        else:
            hdd = (self._eval("dh", g + _FD_STEP) - self._eval("dh", g - _FD_STEP)) / (2 * _FD_STEP)
            tol = 1e-6 * scale
        rad = h + hdd
        k = int(np.argmin(rad))
        if rad[k] < -tol:
            raise InvalidShapeError(label, f"is not convex: the radius of curvature h + h'' is {rad[k]:.3g} < 0 at "
                                           f"θ = {g[k]:.6g} (sampled check)")
        # width
        width = h + self._eval("h", g + math.pi)
        k = int(np.argmin(width))
        if width[k] <= 1e-9 * scale:
            raise InvalidShapeError(label, f"is degenerate: its width h(θ) + h(θ + π) is {width[k]:.3g} at θ = {g[k]:.6g} "
                                           "(sampled check)")
        object.__setattr__(self, "_measures", self._quadrature())

    def _eval(self, fname: str, theta: np.ndarray) -> np.ndarray:
        label = f"support shape {self.name!r}"
        try:
            out = np.asarray(getattr(self, fname)(theta), dtype=float)
        except Exception as exc:        # a user's callable may fail in any way
            raise InvalidShapeError(label, f"{fname} failed on an array of angles: {exc!r} (it must be vectorised)") from exc
        if out.shape != np.shape(theta):
            raise InvalidShapeError(label, f"{fname} must return an array of the shape of its input {np.shape(theta)}, "
                                           f"got {out.shape} (it must be vectorised)")
        if not np.all(np.isfinite(out)):
            raise InvalidShapeError(label, f"{fname} returned non-finite values")
        return out

    def _quadrature(self) -> tuple[float, float]:
        """(area, perimeter) = (½∫(h² − h'²), ∫h) over [0, 2π] by adaptive quadrature."""
        label = f"support shape {self.name!r}"

        def f_area(t):
            tt = np.array([t])
            return float(self.h(tt)[0] ** 2 - self.dh(tt)[0] ** 2)

        def f_perim(t):
            return float(self.h(np.array([t]))[0])

        area = perim = 0.0
        for k in range(4):                                      # four quarters help quad's error estimate
            a, b = k * 0.5 * math.pi, (k + 1) * 0.5 * math.pi
            area += 0.5 * integrate(f_area, a, b, f"{label} area")
            perim += integrate(f_perim, a, b, f"{label} perimeter")
        return area, perim

    # --- the support function ---------------------------------------------------------------------
    def support(self, theta):
        return np.asarray(self.h(np.asarray(theta, dtype=float)), dtype=float)

    def support_d(self, theta):
        return np.asarray(self.dh(np.asarray(theta, dtype=float)), dtype=float)

    def support_dd(self, theta):
        if self.ddh is None:
            return super().support_dd(theta)
        return np.asarray(self.ddh(np.asarray(theta, dtype=float)), dtype=float)

    def pieces(self):
        return (Curve(self, -math.pi, math.pi),)

    @property
    def area(self) -> float:
        """½∫(h² − h'²) dθ by adaptive quadrature (approximate to about 1e-13)."""
        return self._measures[0]

    @property
    def perimeter(self) -> float:
        """∫h dθ by adaptive quadrature (approximate to about 1e-13)."""
        return self._measures[1]

    # --- distances ----------------------------------------------------------------------------

    def moved(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "SupportShape":
        """h_moved(θ) = h(θ − angle) + t·u(θ) (and the derivatives likewise)."""
        h, dh, ddh = self.h, self.dh, self.ddh
        a = float(angle)
        t = np.array([float(translation[0]), float(translation[1])])

        def h_m(theta):
            theta = np.asarray(theta, dtype=float)
            return h(theta - a) + unit(theta) @ t

        def dh_m(theta):
            theta = np.asarray(theta, dtype=float)
            return dh(theta - a) + unit_perp(theta) @ t

        ddh_m = None
        if ddh is not None:
            def ddh_m(theta):
                theta = np.asarray(theta, dtype=float)
                return ddh(theta - a) - unit(theta) @ t

        return SupportShape(h_m, dh_m, ddh_m, self.name)

    def to_dict(self) -> dict:
        raise InvalidShapeError(f"support shape {self.name!r}",
                                "is given by Python callables and cannot be written to JSON; "
                                "describe it with a JSON shape type (disc, polygon, ellipse, superellipse, capsule, "
                                "rounded_box, hull, minkowski) to save it in a scene")

    def __repr__(self) -> str:
        return f"SupportShape(name={self.name!r})"
