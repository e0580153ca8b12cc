"""Centre traces of the segments, and the checks of the input that makes them.

The robot is the disc of radius ``r`` centred at the axle midpoint c(t). ``P`` (rotation
in place) keeps the centre fixed: a point. ``S`` moves it on a line segment,
p(f) = p0 + f·d, f ∈ [0, 1]. ``L``/``R`` swings move it on a circular arc of radius b
about the fixed wheel C (left wheel for L, right wheel for R), at the angle
α(f) = α0 + f·Δ about C, Δ the heading change. The fraction f maps to the time within
the segment as t = f·duration. A swing of more than a full turn repeats itself, so only
its first revolution is searched (``fmax`` = min(1, 2π/|Δ|)).

Distance from a trace to a point c (the exact disc case, and the bounds of the broad
phase): for a segment the clipped projection f = clip((c − p0)·d / |d|², 0, 1); for an
arc | |c − C| − b | when the angle of c about C lies in the arc, else the nearer end.

Bounding circle of a trace (:func:`bounding_circles`), a disc (m, R) that contains
every centre position: a point is its own circle (R = 0); a straight the circle on it
as a diameter (midpoint, |d|/2); an arc of angle φ = min(|Δ|, 2π) ≤ π the circle on
its chord as a diameter — an arc point at angle ψ ∈ [−φ/2, φ/2] from the arc's middle
direction is at distance b·(1 + cos²(φ/2) − 2 cos(φ/2) cos ψ)^½ ≤ b·sin(φ/2) from the
chord's midpoint, since cos ψ ≥ cos(φ/2) ≥ 0 — and a longer arc the swing circle
(C, b).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..errors import InvalidInputError, InvalidParameterError
from ..geometry.base import ConvexShape

_TWO_PI = 2.0 * math.pi
_KIND_CODE = {"S": 0, "P": 1, "L": 2, "R": 3}
_POINT, _LINE, _ARC = 0, 1, 2


class Traces(NamedTuple):
    """Centre traces of N segments, one row each (arrays of length N, points (N, 2)).

    ``kind`` is ``_POINT``, ``_LINE`` or ``_ARC``; ``p0``/``p1`` the centre at the start
    and the end; ``d`` the displacement of a line (0 otherwise); ``center``, ``rad``,
    ``pivot``, ``a0``, ``da`` the arc's wheel C, radius b, signed offset of C along the
    heading's left normal (+b for L, −b for R, 0 otherwise), start angle about C and
    angle change; ``theta0`` the start heading; ``duration`` the segment's duration (the
    time of f = 1); ``length`` the trace's length; ``fmax`` the fraction searched.
    """

    kind: np.ndarray
    p0: np.ndarray
    p1: np.ndarray
    d: np.ndarray
    center: np.ndarray
    rad: np.ndarray
    pivot: np.ndarray
    a0: np.ndarray
    da: np.ndarray
    theta0: np.ndarray
    duration: np.ndarray
    length: np.ndarray
    fmax: np.ndarray

    def take(self, idx) -> "Traces":
        """The rows ``idx`` (an index array or a boolean mask)."""
        return Traces._make(v[idx] for v in self)


# --------------------------------------------------------------------------------------
# input handling
# --------------------------------------------------------------------------------------
def _obstacles(obstacles) -> list[ConvexShape]:
    if isinstance(obstacles, ConvexShape):
        return [obstacles]
    try:
        obs = list(obstacles)
    except TypeError:
        raise InvalidInputError("obstacles",
                                f"must be a sequence of ConvexShape, got {type(obstacles).__name__}") from None
    for i, o in enumerate(obs):
        if not isinstance(o, ConvexShape):
            raise InvalidInputError(f"obstacles[{i}]", f"must be a ConvexShape, got {type(o).__name__}")
    return obs


def _kinds(kinds, n: int) -> np.ndarray:
    if isinstance(kinds, str):
        kinds = list(kinds)
    if isinstance(kinds, np.ndarray) and kinds.dtype.kind == "U" and kinds.shape == (n,):
        out = np.full(n, -1, dtype=int)                 # batched: one comparison per letter
        for letter, code in _KIND_CODE.items():
            out[kinds == letter] = code
        bad = np.nonzero(out < 0)[0]
        if bad.size:
            raise InvalidParameterError(f"kinds[{bad[0]}]", f"must be one of 'S', 'P', 'L', 'R', got {kinds[bad[0]]!r}")
        return out
    try:
        ks = list(kinds)
    except TypeError:
        raise InvalidParameterError("kinds", f"must be a sequence of 'S', 'P', 'L', 'R', got {kinds!r}") from None
    if len(ks) != n:
        raise InvalidParameterError("kinds", f"must have one kind per start ({n}), got {len(ks)}")
    out = np.empty(n, dtype=int)
    for i, k in enumerate(ks):
        code = _KIND_CODE.get(k if isinstance(k, str) else str(k))
        if code is None:
            raise InvalidParameterError(f"kinds[{i}]", f"must be one of 'S', 'P', 'L', 'R', got {k!r}")
        out[i] = code
    return out


def _amounts(amounts, n: int) -> np.ndarray:
    try:
        a = np.asarray(amounts, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidParameterError("amounts", f"must be numbers, got {amounts!r}") from None
    if len(a) != n:
        raise InvalidParameterError("amounts", f"must have one amount per start ({n}), got {len(a)}")
    bad = np.nonzero(~np.isfinite(a))[0]
    if bad.size:
        raise InvalidParameterError(f"amounts[{bad[0]}]", f"must be finite, got {a[bad[0]]}")
    return a


# --------------------------------------------------------------------------------------
# traces
# --------------------------------------------------------------------------------------
def _traces(q: np.ndarray, code: np.ndarray, amount: np.ndarray, b: np.ndarray) -> Traces:
    """Centre traces of the segments (see the module docstring)."""
    x, y, th = q[:, 0], q[:, 1], q[:, 2]
    c, s = np.cos(th), np.sin(th)
    straight = code == 0
    swing = (code == 2) | (code == 3)
    kind = np.where(straight & (amount != 0), _LINE, np.where(swing & (amount != 0), _ARC, _POINT))
    pivot = np.where(code == 2, b, np.where(code == 3, -b, 0.0))          # signed offset of the pivot along n(θ)
    da = np.where(code == 3, -amount, np.where(swing, amount, 0.0))        # heading change = arc angle change
    p0 = np.column_stack([x, y])
    d = np.where(straight[:, None], amount[:, None] * np.column_stack([c, s]), 0.0)
    center = p0 + pivot[:, None] * np.column_stack([-s, c])
    a0 = th - np.sign(pivot) * 0.5 * math.pi
    half = 0.5 * da
    chord = pivot * 2.0 * np.sin(half)
    ends = p0 + chord[:, None] * np.column_stack([np.cos(th + half), np.sin(th + half)])
    p1 = np.where((kind == _ARC)[:, None], ends, p0 + d)
    duration = np.where(straight, np.abs(amount), np.where(swing, 2.0 * b * np.abs(amount), b * np.abs(amount)))
    length = np.where(kind == _LINE, np.abs(amount), np.where(kind == _ARC, b * np.abs(da), 0.0))
    with np.errstate(divide="ignore"):
        fmax = np.where(kind == _ARC, np.minimum(1.0, _TWO_PI / np.where(da != 0, np.abs(da), 1.0)), 1.0)
    return Traces(kind, p0, p1, d, center, np.abs(pivot), pivot, a0, da, th, duration, length, fmax)


def _trace_points(tr: Traces, f: np.ndarray) -> np.ndarray:
    """Centre positions at fractions f (one per row of ``tr``), in the exact form of Path.state_at."""
    out = tr.p0 + f[:, None] * tr.d
    arc = tr.kind == _ARC
    if np.any(arc):
        half = 0.5 * f[arc] * tr.da[arc]
        chord = tr.pivot[arc] * 2.0 * np.sin(half)
        mid = tr.theta0[arc] + half
        out[arc] = tr.p0[arc] + chord[:, None] * np.column_stack([np.cos(mid), np.sin(mid)])
    return out


def _arc_frac(alpha, a0, da, guard: bool = False):
    """Fraction f ≥ 0 at which the arc angle a0 + f·da first equals ``alpha`` modulo 2π."""
    delta = np.mod(np.where(da >= 0, 1.0, -1.0) * (alpha - a0), _TWO_PI)
    if guard:                                 # a root a rounding error before the start is at the start
        delta = np.where(delta > _TWO_PI - 1e-12, 0.0, delta)
    return delta / np.abs(da)


def _norm(v):
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])


def _trace_to_point(tr: Traces, sl: dict, c) -> tuple[np.ndarray, np.ndarray]:
    """(distance from each trace to the point c, fraction of the nearest trace point).

    ``tr`` is sorted by trace kind and ``sl`` holds the slice of each kind (``"point"``,
    ``"line"``, ``"arc"``). The same formulas as :func:`_trace_to_points`, which takes one
    point per row.
    """
    n = len(tr.kind)
    dist = np.empty(n)
    frac = np.zeros(n)
    c = np.asarray(c, dtype=float)
    s = sl["point"]
    if s.stop > s.start:
        dist[s] = _norm(tr.p0[s] - c)
    s = sl["line"]
    if s.stop > s.start:
        dist[s], frac[s] = _line_to_point(tr.p0[s], tr.d[s], c)
    s = sl["arc"]
    if s.stop > s.start:
        dist[s], frac[s] = _arc_to_point(tr.center[s], tr.rad[s], tr.a0[s], tr.da[s], tr.p0[s], tr.p1[s], c)
    return dist, frac


def _line_to_point(p0, d, c) -> tuple[np.ndarray, np.ndarray]:
    """Distance from the segments p0 + f·d, f ∈ [0, 1], to the points c (one, or one per row), and the f of it."""
    w = c - p0
    f = np.clip((w[:, 0] * d[:, 0] + w[:, 1] * d[:, 1]) / (d[:, 0] ** 2 + d[:, 1] ** 2), 0.0, 1.0)
    return _norm(w - f[:, None] * d), f


def _arc_to_point(center, rad, a0, da, p0, p1, c) -> tuple[np.ndarray, np.ndarray]:
    """Distance from the arcs (centre, radius, start angle a0, sweep da, ends p0, p1) to the points c, and the
    fraction of the nearest arc point: the radial projection where its angle lies in the arc, else an end."""
    w = c - center
    rho = _norm(w)
    beta = np.arctan2(w[:, 1], w[:, 0])
    f = _arc_frac(beta, a0, da)
    inside = f <= 1.0
    d0 = _norm(p0 - c)
    d1 = _norm(p1 - c)
    end = np.where(d1 < d0, 1.0, 0.0)
    return np.where(inside, np.abs(rho - rad), np.minimum(d0, d1)), np.where(inside, f, end)


def bounding_circles(tr: Traces) -> tuple[np.ndarray, np.ndarray]:
    """(m, R): for each row a disc of centre m (N, 2) and radius R (N,) holding every centre position of the
    trace (see the module docstring). The radii are exact up to rounding (the broad phase adds its margin)."""
    m = tr.p0.copy()
    rad = np.zeros(len(tr.kind))
    line = tr.kind == _LINE
    m[line] = tr.p0[line] + 0.5 * tr.d[line]
    rad[line] = 0.5 * _norm(tr.d[line])
    arc = tr.kind == _ARC
    if np.any(arc):
        short = arc & (np.abs(tr.da) <= math.pi)
        m[short] = 0.5 * (tr.p0[short] + tr.p1[short])
        rad[short] = tr.rad[short] * np.sin(0.5 * np.abs(tr.da[short]))
        long_ = arc & ~short
        m[long_] = tr.center[long_]
        rad[long_] = tr.rad[long_]
    return m, rad


def _trace_to_points(tr: Traces, rows: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distance from trace ``rows[k]`` to the point ``c[k]``, fraction of the nearest trace point), for pairs.

    The same kernels as :func:`_trace_to_point` (:func:`_line_to_point`, :func:`_arc_to_point`,
    elementwise), so a pair gives the very value that the all-rows version gives for that
    row and point.
    """
    m = len(rows)
    dist = np.empty(m)
    frac = np.zeros(m)
    kind = tr.kind[rows]
    s = kind == _POINT
    if np.any(s):
        dist[s] = _norm(tr.p0[rows[s]] - c[s])
    s = kind == _LINE
    if np.any(s):
        rs = rows[s]
        dist[s], frac[s] = _line_to_point(tr.p0[rs], tr.d[rs], c[s])
    s = kind == _ARC
    if np.any(s):
        rs = rows[s]
        dist[s], frac[s] = _arc_to_point(tr.center[rs], tr.rad[rs], tr.a0[rs], tr.da[rs], tr.p0[rs], tr.p1[rs], c[s])
    return dist, frac
