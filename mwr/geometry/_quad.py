"""Adaptive quadrature for shape measures: ``scipy.integrate.quad`` at epsabs 1e-13.

QUADPACK warns (``IntegrationWarning``) when roundoff keeps it from certifying a
tolerance this close to machine precision, although the value is then accurate to a few
ulps; those warnings are silenced here and only a large error estimate (above 1e-9
relative) is reported, as a ``RuntimeWarning`` naming the quantity.
"""

from __future__ import annotations

import warnings

from scipy.integrate import IntegrationWarning, quad

__all__ = ["integrate"]


def integrate(f, a: float, b: float, what: str, epsrel: float = 1e-13) -> float:
    """∫_a^b f by QUADPACK (epsabs 1e-13); warns if the error estimate exceeds 1e-9 relative."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IntegrationWarning)
        val, err = quad(f, a, b, epsabs=1e-13, epsrel=epsrel, limit=500)
    if err > 1e-9 * max(1.0, abs(val)):
        warnings.warn(f"{what}: adaptive quadrature error estimate {err:.2g} on [{a:.6g}, {b:.6g}]",
                      RuntimeWarning, stacklevel=3)
    return float(val)
