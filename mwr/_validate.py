"""Argument checks shared by the public functions; each failure names the argument."""

from __future__ import annotations

import math

import numpy as np

from .errors import InvalidConfigurationError, InvalidParameterError


def configurations(value, name: str) -> np.ndarray:
    """Return ``value`` as a float array of shape (3,) or (N, 3) after checking it.

    Raises InvalidConfigurationError naming ``name`` for a wrong shape, a non-numeric
    entry, or a NaN/inf coordinate.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidConfigurationError(name, f"must be numeric (x, y, theta) data, got {value!r}") from exc
    if arr.ndim not in (1, 2) or arr.shape[-1] != 3:
        raise InvalidConfigurationError(
            name, f"must have shape (3,) or (N, 3) for (x, y, theta), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(np.atleast_2d(arr)))[0]
        where = f"entry {tuple(int(i) for i in bad)}" if arr.ndim == 2 else f"entry {int(bad[1])}"
        raise InvalidConfigurationError(name, f"must be finite, {where} is {np.atleast_2d(arr)[tuple(bad)]}")
    return arr


_PLAIN = (float, int, np.float64)

MAX_MAGNITUDE = 1e100
"""Largest magnitude of a length or coordinate in a scene (squares and products stay finite)."""
MIN_MAGNITUDE = 1e-100
"""Smallest non-zero magnitude of a length or coordinate in a scene (squares stay normal floats)."""


def magnitude_rule(v: float) -> str | None:
    """None if v is 0 or MIN_MAGNITUDE ≤ |v| ≤ MAX_MAGNITUDE (or not finite: other rules name that), else the rule."""
    a = abs(v)
    if a == 0 or not math.isfinite(a) or MIN_MAGNITUDE <= a <= MAX_MAGNITUDE:
        return None
    return f"must be 0 or of magnitude between {MIN_MAGNITUDE:g} and {MAX_MAGNITUDE:g}, got {v:g}"


def heading(theta: float) -> float:
    """θ reduced to [−π, π]: θ itself there, otherwise atan2(sin θ, cos θ).

    The second form is the angle that cos θ and sin θ of the given float describe (their
    argument reduction is exact, also for θ = 1e15), so a wrapped heading means the same
    pose as the raw one; θ mod 2π with the float 2π would differ from it by about
    |θ|·2.4e-16 (4e-8 rad at θ = 1e9).
    """
    theta = float(theta)
    if -math.pi <= theta <= math.pi:
        return theta
    return math.atan2(math.sin(theta), math.cos(theta))


def headings(theta) -> np.ndarray:
    """:func:`heading` elementwise (vectorised)."""
    t = np.asarray(theta, dtype=float)
    big = np.abs(t) > math.pi
    if not np.any(big):
        return t
    return np.where(big, np.arctan2(np.sin(t), np.cos(t)), t)


def wrapped_configuration(value, name: str) -> tuple[float, float, float]:
    """:func:`configuration` with the heading reduced by :func:`heading` (the pose is the same)."""
    x, y, th = configuration(value, name)
    return x, y, heading(th)


def configuration(value, name: str) -> tuple[float, float, float]:
    """One configuration as a tuple of three finite floats."""
    if type(value) is tuple and len(value) == 3 and all(type(v) in _PLAIN for v in value):
        try:
            x, y, th = float(value[0]), float(value[1]), float(value[2])
        except OverflowError:
            x = y = th = math.nan                    # an int without a float value: the full check names it
        if math.isfinite(x) and math.isfinite(y) and math.isfinite(th):      # the common case, without numpy
            return x, y, th
    arr = configurations(value, name)
    if arr.ndim != 1:
        raise InvalidConfigurationError(name, f"must be one configuration of shape (3,), got shape {arr.shape}")
    return float(arr[0]), float(arr[1]), float(arr[2])


def positive(value, name: str, *, allow_array: bool = False):
    """A finite, strictly positive float (or array of them when ``allow_array``)."""
    if type(value) in _PLAIN and not (type(value) is int and abs(value) > 2 ** 1000) and math.isfinite(value) \
            and value > 0:
        return float(value)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidParameterError(name, f"must be a positive number, got {value!r}") from exc
    if arr.ndim > (1 if allow_array else 0):
        raise InvalidParameterError(name, f"must be a scalar{' or 1-d array' if allow_array else ''}, "
                                          f"got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or not np.all(arr > 0):
        shown = value if arr.ndim == 0 else arr[~(np.isfinite(arr) & (arr > 0))][0]
        raise InvalidParameterError(name, f"must be finite and > 0, got {shown}")
    return float(arr) if arr.ndim == 0 else arr


def finite(value, name: str) -> float:
    """A finite float."""
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidParameterError(name, f"must be a finite number, got {value!r}") from exc
    if not np.isfinite(v):
        raise InvalidParameterError(name, f"must be finite, got {v}")
    return v


def point(value, name: str) -> tuple[float, float]:
    """A finite 2-d point as a tuple."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidParameterError(name, f"must be a point (x, y), got {value!r}") from exc
    if arr.shape != (2,):
        raise InvalidParameterError(name, f"must be a point (x, y) of shape (2,), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError(name, f"must be finite, got ({float(arr[0])}, {float(arr[1])})")
    return float(arr[0]), float(arr[1])
