"""The exact obstacle-free optimum: Reeds–Shepp paths with turning radius b (docs/theory.md, "Model and cost").

Minimum wheel rotation without obstacles equals the Reeds–Shepp (RS) length at
turning radius b, and an RS-optimal word read as swings (``L±``, ``R±``, the RS arcs)
and straights (``S±``) is an optimal path.

The candidates are the closed-form solutions of Reeds & Shepp (1990), formulas
8.1–8.11 (with the known typo fixes of 8.3–8.4 and 8.11), each taken with the
symmetries *timeflip* ``(x, y, φ) → (-x, y, -φ)``, *reflect* ``(x, y, φ) → (x, -y, -φ)``
and, for the CCC and CCSC families, *backwards* (the path read in reverse). These
44 evaluations cover the 48 RS words (``C|C|C`` and ``C|CC`` share one formula, as do
``CC|C`` and its reverse).

Robustness choice (documented, tested): the sign conditions that the RS formulas use
to *name* a word are not used to *reject* a candidate. Every candidate that the
formula produces is a genuine path to the goal (the test suite integrates every one
and checks its endpoint to 1e-9), so dropping the sign filter can never give a value
below the true optimum, and RS theory guarantees the optimum is among the
sign-respecting ones. What it buys: no candidate is lost when a sign test trips on
rounding (which is what makes OMPL's RS return too-long paths for very short moves,
see ORACLES.md). Only existence conditions (square roots and inverse cosines of
admissible arguments) remove candidates.

Near the diagonal q0 ≈ q1 the RS distance is Hölder-½, not Lipschitz: a lateral offset δ
costs about 2·sqrt(bδ)·… (a few swings), so a perturbation of a configuration at the
rounding level ε (for instance from rotating the whole query) changes the distance by
up to ~8·sqrt(b·ε) ≈ 1e-8 for ε ≈ 1e-16. That is the metric, not the implementation;
the tests state their tolerances accordingly.

The same formulas run on two backends: numpy arrays (batches, no Python loop over
pairs) and plain floats through :mod:`math` (single queries, low latency).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _validate
from .path import Path, Segment

__all__ = ["free_distance", "shortest_free_path", "shortest_free_paths", "free_paths", "FreePath", "to_local", "candidate_costs",
           "candidate_path"]

_PI = math.pi
_HALF_PI = 0.5 * math.pi
_TWO_PI = 2.0 * math.pi
_NAN = float("nan")


# --------------------------------------------------------------------------------------
# Backends: the formulas below call only these functions, so one text serves both.
class _MathOps:
    sin = staticmethod(math.sin)
    cos = staticmethod(math.cos)
    atan2 = staticmethod(math.atan2)
    hypot = staticmethod(math.hypot)

    @staticmethod
    def sqrt(v):
        return math.sqrt(v) if v >= 0.0 else _NAN

    @staticmethod
    def acos(v):
        return math.acos(v) if -1.0 <= v <= 1.0 else _NAN

    @staticmethod
    def asin(v):
        return math.asin(v) if -1.0 <= v <= 1.0 else _NAN

    remainder = staticmethod(math.remainder)   # IEEE remainder: the result lies in [-π, π]

    @staticmethod
    def where(cond, a, b):
        return a if cond else b


class _NumpyOps:
    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)
    atan2 = staticmethod(np.arctan2)
    sqrt = staticmethod(np.sqrt)      # NaN outside the domain (warnings silenced by the caller)
    acos = staticmethod(np.arccos)
    asin = staticmethod(np.arcsin)
    where = staticmethod(np.where)

    @staticmethod
    def hypot(a, b):                  # numpy's hypot is several times slower; no overflow risk here
        return np.sqrt(a * a + b * b)

    @staticmethod
    def remainder(v, period):
        return v - period * np.rint(v * (1.0 / period))


# --------------------------------------------------------------------------------------
# Base formulas at unit turning radius. Each takes the goal (x, y, φ) in the start frame
# with s = sin φ, c = cos φ, and returns the signed amounts of its word (angles for arcs,
# lengths for straights), NaN where the word does not exist.

def _lsl(o, x, y, phi, s, c):
    """RS 8.1, L S L."""
    xi, eta = x - s, y - 1.0 + c
    t = o.atan2(eta, xi)
    return t, o.hypot(xi, eta), o.remainder(phi - t, _TWO_PI)


def _lsr(o, x, y, phi, s, c):
    """RS 8.2, L S R."""
    xi, eta = x + s, y - 1.0 - c
    u = o.sqrt(xi * xi + eta * eta - 4.0)
    t = o.remainder(o.atan2(eta, xi) + o.atan2(2.0, u), _TWO_PI)
    return t, u, o.remainder(t - phi, _TWO_PI)


def _lrl(o, x, y, phi, s, c):
    """RS 8.3/8.4 (corrected), L R L with a cusp or two."""
    xi, eta = x - s, y - 1.0 + c
    u = -2.0 * o.asin(0.25 * o.hypot(xi, eta))
    t = o.remainder(o.atan2(eta, xi) + 0.5 * u + _PI, _TWO_PI)
    return t, u, o.remainder(phi - t + u, _TWO_PI)


def _tau(o, xi, eta, su, cu, sd, cd):
    """First arc of the CCCC words (RS's τ), given sin/cos of u and of δ = u − v."""
    a = su - sd
    b = cu - cd - 1.0
    return o.atan2(eta * a - xi * b, xi * a + eta * b)


def _lrlr_a(o, x, y, phi, s, c):
    """RS 8.7, L R_u L_u R, the equal middle arcs in opposite gears (v = −u, δ = 2u ≤ 2π/3).

    sin/cos of u and δ follow from cos u = ρ exactly, so no trigonometric call is needed.
    """
    xi, eta = x + s, y - 1.0 - c
    rho = 0.25 * (2.0 + o.hypot(xi, eta))
    u = o.acos(rho)
    su = o.sqrt(1.0 - rho * rho)
    cd = 2.0 * rho * rho - 1.0
    t1 = _tau(o, xi, eta, su, rho, 2.0 * su * rho, cd)
    t = o.remainder(o.where(2.0 * cd - 4.0 * rho + 3.0 < 0.0, t1 + _PI, t1), _TWO_PI)
    return t, u, -u, o.remainder(t - 2.0 * u - phi, _TWO_PI)


def _lrlr_b(o, x, y, phi, s, c):
    """RS 8.8, L R_u L_u R, the equal middle arcs in one gear (v = u, δ = 0, so τ needs no flip)."""
    xi, eta = x + s, y - 1.0 - c
    rho = (20.0 - xi * xi - eta * eta) * (1.0 / 16.0)
    u = -o.acos(rho)
    t = o.remainder(_tau(o, xi, eta, -o.sqrt(1.0 - rho * rho), rho, 0.0, 1.0), _TWO_PI)
    return t, u, u, o.remainder(t - phi, _TWO_PI)


def _lrsl(o, x, y, phi, s, c):
    """RS 8.9, L R_{π/2} S L."""
    xi, eta = x - s, y - 1.0 + c
    rho = o.hypot(xi, eta)
    r = o.sqrt(rho * rho - 4.0)
    t = o.remainder(o.atan2(eta, xi) + o.atan2(r, -2.0), _TWO_PI)
    return t, -_HALF_PI + 0.0 * t, 2.0 - r, o.remainder(phi - _HALF_PI - t, _TWO_PI)


def _lrsr(o, x, y, phi, s, c):
    """RS 8.10, L R_{π/2} S R."""
    xi, eta = x + s, y - 1.0 - c
    rho = o.hypot(-eta, xi)
    t = o.where(rho >= 2.0, o.atan2(xi, -eta), _NAN)
    return t, -_HALF_PI + 0.0 * t, 2.0 - rho, o.remainder(t + _HALF_PI - phi, _TWO_PI)


def _lrslr(o, x, y, phi, s, c):
    """RS 8.11 (corrected), L R_{π/2} S L_{π/2} R."""
    xi, eta = x + s, y - 1.0 - c
    u = 4.0 - o.sqrt(xi * xi + eta * eta - 4.0)
    t = o.remainder(o.atan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta), _TWO_PI)
    return t, -_HALF_PI + 0.0 * t, u, -_HALF_PI + 0.0 * t, o.remainder(t - phi, _TWO_PI)


# formula, its word at unit radius, and whether its backwards reading is a new word
_BASE = (
    (_lsl, "LSL", False), (_lsr, "LSR", False), (_lrl, "LRL", True),
    (_lrlr_a, "LRLR", False), (_lrlr_b, "LRLR", False),
    (_lrsl, "LRSL", True), (_lrsr, "LRSR", True), (_lrslr, "LRSLR", False),
)
_SWAP = str.maketrans("LR", "RL")


@dataclass(frozen=True)
class _Candidate:
    formula: object
    backwards: bool
    variant: int        # index into _variant_inputs: 0 plain, 1 timeflip, 2 reflect, 3 both
    kinds: str          # the word's primitives in path order, e.g. "RSL"

    @property
    def timeflip(self) -> bool:
        return self.variant in (1, 3)


def _candidates() -> tuple[_Candidate, ...]:
    out = []
    for f, kinds, has_back in _BASE:
        for back in (False, True) if has_back else (False,):
            for variant in range(4):
                k = kinds[::-1] if back else kinds
                out.append(_Candidate(f, back, variant, k.translate(_SWAP) if variant >= 2 else k))
    return tuple(out)


CANDIDATES = _candidates()
"""The 44 formula evaluations (8 base formulas × symmetries) covering the 48 RS words."""


def _evaluate(o, cand: _Candidate, x, y, phi):
    """Signed amounts (unit radius) of one candidate, in path order."""
    s, c = o.sin(phi), o.cos(phi)
    if cand.backwards:
        x, y = x * c + y * s, x * s - y * c
    vals = cand.formula(o, *_variant_inputs(x, y, phi, s, c)[cand.variant])
    if cand.timeflip:
        vals = tuple(-v for v in vals)
    return vals[::-1] if cand.backwards else vals


# --------------------------------------------------------------------------------------
# Public functions

def to_local(q0, q1, b):
    """Goal in the start frame scaled by 1/b: ``(x, y, φ)`` with φ = θ1 − θ0 (unwrapped)."""
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    dx, dy = q1[..., 0] - q0[..., 0], q1[..., 1] - q0[..., 1]
    c, s = np.cos(q0[..., 2]), np.sin(q0[..., 2])
    return (c * dx + s * dy) / b, (-s * dx + c * dy) / b, q1[..., 2] - q0[..., 2]


def _variant_inputs(x, y, phi, s, c):
    """The goal as seen by the four symmetric variants: plain, timeflip, reflect, both."""
    return ((x, y, phi, s, c), (-x, y, -phi, -s, c), (x, -y, -phi, -s, c), (-x, -y, phi, s, c))


_FORMULA = np.array([[f for f, _, _ in _BASE].index(cand.formula) for cand in CANDIDATES])
_BACKWARDS = np.array([cand.backwards for cand in CANDIDATES])
_VARIANT = np.array([cand.variant for cand in CANDIDATES])
_SIGN_X = np.where((_VARIANT == 1) | (_VARIANT == 3), -1.0, 1.0)      # the signs of _variant_inputs
_SIGN_Y = np.where(_VARIANT >= 2, -1.0, 1.0)
_SIGN_PHI = np.where((_VARIANT == 1) | (_VARIANT == 2), -1.0, 1.0)
_SIGN_OUT = _SIGN_X                                                    # timeflip negates the amounts


def candidate_amounts(index, x, y, phi) -> np.ndarray:
    """(m, 5) signed unit-radius amounts of candidate ``index[i]`` for the local goal (x, y, φ)[i], NaN-padded.

    Row i equals :func:`_evaluate` of ``CANDIDATES[index[i]]`` in path order; the rows are
    grouped by base formula, so one numpy pass per formula (at most 8) covers any mix
    of candidates. No validation (internal batch use).
    """
    index = np.asarray(index, dtype=int)
    out = np.full((len(index), 5), np.nan)
    if not len(index):
        return out
    with np.errstate(invalid="ignore", divide="ignore"):
        s, c = np.sin(phi), np.cos(phi)
        back = _BACKWARDS[index]
        xb = np.where(back, x * c + y * s, x)
        yb = np.where(back, x * s - y * c, y)
        sx, sy, sp = _SIGN_X[index], _SIGN_Y[index], _SIGN_PHI[index]
        args = (sx * xb, sy * yb, sp * phi, sp * s, c)
        form = _FORMULA[index]
        sign = _SIGN_OUT[index]
        for k in np.unique(form):
            m = np.nonzero(form == k)[0]
            vals = _BASE[k][0](_NumpyOps, *(a[m] for a in args))
            rev = back[m]
            fwd, bwd, n = m[~rev], m[rev], len(vals)
            sg = sign[m]
            for col, u in enumerate(vals):
                v = u * sg
                out[fwd, col] = v[~rev]
                out[bwd, n - 1 - col] = v[rev]
    return out


def _length_terms(o, x, y, phi):
    """Yield (candidate index, unit-radius length) for every candidate; lengths are NaN where absent.

    Timeflip and reversal change signs and order, not lengths, so only the formula's
    input depends on the symmetry here.
    """
    s, c = o.sin(phi), o.cos(phi)
    forward = _variant_inputs(x, y, phi, s, c)
    backward = _variant_inputs(x * c + y * s, x * s - y * c, phi, s, c)
    i = 0
    for f, _, has_back in _BASE:
        for inputs in (forward, backward) if has_back else (forward,):
            for args in inputs:
                total = 0.0
                for v in f(o, *args):
                    total = total + abs(v)
                yield i, total
                i += 1


def _scalar_length(x: float, y: float, phi: float) -> tuple[float, int]:
    """Shortest unit-radius length and the index of its candidate (plain floats)."""
    best, best_i = math.inf, -1
    for i, total in _length_terms(_MathOps, x, y, phi):
        if total < best:            # NaN compares False: absent words drop out
            best, best_i = total, i
    return best, best_i


_CHUNK = 4096   # pairs per numpy pass: temporaries stay in cache


def _batch_length(x, y, phi) -> np.ndarray:
    """(N,) shortest unit-radius lengths for arrays of shape (N,)."""
    out = np.empty(x.shape)
    with np.errstate(invalid="ignore", divide="ignore"):
        for lo in range(0, x.size, _CHUNK):
            sl = slice(lo, lo + _CHUNK)
            best = np.full(out[sl].shape, np.inf)
            for _, total in _length_terms(_NumpyOps, x[sl], y[sl], phi[sl]):
                np.fmin(best, total, out=best)
            out[sl] = best
    return out


def _single_query(q0, q1, b):
    """Fast path for one pair of plain configurations: local (x, y, φ) and b, or None.

    Anything unusual (arrays of pairs, non-finite values, b ≤ 0) returns None and goes
    through the full validation, which raises the documented errors.
    """
    try:
        x0, y0, t0 = (float(v) for v in q0)
        x1, y1, t1 = (float(v) for v in q1)
        b = float(b)
    except (TypeError, ValueError):
        return None
    if not (b > 0.0 and math.isfinite(b + x0 + y0 + t0 + x1 + y1 + t1)):
        return None
    c, s = math.cos(t0), math.sin(t0)
    dx, dy = x1 - x0, y1 - y0
    x, y = (c * dx + s * dy) / b, (-s * dx + c * dy) / b
    if not (math.isfinite(x) and math.isfinite(y)):
        return None                        # too far apart in units of b: the full path raises
    return x, y, _validate.heading(t1) - _validate.heading(t0), b


def _one_pair(q0, q1, b):
    """Validated single pair: (q0 tuple with its heading wrapped to [−π, π], local x, y, φ, b)."""
    q0 = _validate.wrapped_configuration(q0, "q0")
    q1 = _validate.wrapped_configuration(q1, "q1")
    b = _validate.positive(b, "b (half axle length)")
    single = _single_query(q0, q1, b)
    if single is None:
        _too_far()
    x, y, phi, b = single
    return q0, x, y, phi, b


def _too_far():
    from .errors import InvalidConfigurationError
    raise InvalidConfigurationError("q0, q1", "are too far apart: |q1 − q0|/b, the distance in units of the half "
                                              "axle, exceeds the float range")


def _check(q0, q1, b):
    a0 = _validate.configurations(q0, "q0")
    a1 = _validate.configurations(q1, "q1")
    bb = _validate.positive(b, "b (half axle length)", allow_array=True)
    try:
        shape = np.broadcast_shapes(a0.shape, a1.shape)
        if np.ndim(bb):
            np.broadcast_shapes(shape[:-1], np.shape(bb))
    except ValueError:
        from .errors import InvalidConfigurationError
        raise InvalidConfigurationError(
            "q0, q1, b", f"shapes {a0.shape}, {a1.shape} and {np.shape(bb)} do not broadcast together") from None
    return a0, a1, bb


def free_distance(q0, q1, b):
    """Minimum wheel rotation between two configurations without obstacles.

    Equals the Reeds–Shepp length at turning radius ``b`` (docs/theory.md, "Model and cost").

    Parameters
    ----------
    q0, q1 : array_like, shape (3,) or (N, 3)
        Start and goal configurations (x, y, θ); they broadcast against each other.
    b : float or array_like of shape (N,)
        Half axle length (the turning radius of the swings), > 0.

    Returns
    -------
    float for one pair; ndarray of shape (N,) for a batch (vectorised, no Python loop).

    Raises
    ------
    mwr.errors.InvalidConfigurationError, mwr.errors.InvalidParameterError

    Examples
    --------
    >>> round(free_distance((0, 0, 0), (1, 0, 0), 0.5), 12)
    1.0
    """
    single = _single_query(q0, q1, b)
    if single is not None:
        return single[3] * _scalar_length(*single[:3])[0]
    a0, a1, bb = _check(q0, q1, b)
    a0, a1 = a0.copy(), a1.copy()
    a0[..., 2], a1[..., 2] = _validate.headings(a0[..., 2]), _validate.headings(a1[..., 2])
    with np.errstate(over="ignore", invalid="ignore"):
        x, y, phi = to_local(a0, a1, bb)
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        _too_far()
    x, y, phi = (np.ascontiguousarray(v, dtype=float).ravel()
                 for v in np.broadcast_arrays(np.atleast_1d(x), np.atleast_1d(y), np.atleast_1d(phi)))
    return np.asarray(bb) * _batch_length(x, y, phi)


@dataclass(frozen=True)
class FreePath:
    """One candidate word between two configurations: the path, its cost and its RS family."""

    path: Path
    cost: float
    family: str        # the base word at unit radius after symmetries, e.g. "LRSL"

    @property
    def word(self) -> str:
        return self.path.word


def _path_of(cand: _Candidate, amounts, q0, b: float) -> Path:
    segs = tuple(Segment(k, float(a) * (b if k == "S" else 1.0)) for k, a in zip(cand.kinds, amounts))
    return Path(tuple(float(v) for v in q0), segs, b)


def shortest_free_path(q0, q1, b: float) -> Path:
    """The minimum wheel-rotation path between two configurations without obstacles.

    The shortest RS word at turning radius ``b``, as swings and straights; zero-length
    segments are dropped. Its ``cost`` equals :func:`free_distance` and its ``end``
    equals ``q1`` (heading modulo 2π) to rounding. Headings are wrapped to [−π, π] on
    input (``mwr._validate.heading``), so the path starts at ``q0`` with that heading.
    """
    q0, x, y, phi, b = _one_pair(q0, q1, b)
    _, i = _scalar_length(x, y, phi)
    cand = CANDIDATES[i]
    amounts = _evaluate(_MathOps, cand, x, y, phi)
    return _path_of(cand, amounts, q0, b).simplified(tol=0.0)


def free_paths(q0, q1, b: float, *, tol: float = 1e-9, max_cost: float = math.inf) -> list[FreePath]:
    """Every candidate RS word from ``q0`` to ``q1`` that exists, with its cost, cheapest first.

    All of them reach ``q1`` exactly; only the first is guaranteed optimal. Words that
    coincide after dropping zero-length segments (amounts within ``tol``) are listed once.
    The graph's edge family E6 (:mod:`mwr.graph.edges`) uses the non-shortest ones. With ``max_cost``,
    only the words costing at most that are built (their cost is known from the amounts).
    """
    q0, x, y, phi, b = _one_pair(q0, q1, b)
    found: dict[tuple, FreePath] = {}
    for cand in CANDIDATES:
        amounts = _evaluate(_MathOps, cand, x, y, phi)
        if any(math.isnan(a) for a in amounts):
            continue
        if b * sum(abs(a) for a in amounts) > max_cost * (1.0 + 1e-12):
            continue
        path = _path_of(cand, amounts, q0, b).simplified(tol=tol * b)
        key = tuple((g.kind, round(g.amount / tol)) for g in path.segments)
        if key not in found:
            found[key] = FreePath(path, path.cost, cand.kinds)
    return sorted(found.values(), key=lambda fp: fp.cost)


def candidate_costs(q0, q1, b: float) -> np.ndarray:
    """Cost of every one of the 44 candidates (:data:`CANDIDATES`) for a batch of pairs.

    ``q0`` and ``q1`` broadcast to shape (N, 3) (no validation: internal batch use by the
    graph construction). Returns an (N, 44) array, NaN where a candidate does not exist.
    Column i is the cost of :func:`candidate_path` ``(i, ...)``; the row minimum is
    :func:`free_distance`.
    """
    q0, q1 = np.broadcast_arrays(np.atleast_2d(np.asarray(q0, dtype=float)), np.atleast_2d(np.asarray(q1, dtype=float)))
    x, y, phi = (np.ascontiguousarray(v, dtype=float) for v in to_local(q0, q1, b))
    out = np.empty((x.size, len(CANDIDATES)))
    with np.errstate(invalid="ignore", divide="ignore"):
        for i, total in _length_terms(_NumpyOps, x, y, phi):
            out[:, i] = total
    return b * out


def shortest_free_paths(q0, q1, b: float) -> list[Path]:
    """:func:`shortest_free_path` for a batch of pairs (q0, q1 broadcast to (N, 3)), vectorised over the pairs.

    The shortest candidate of every pair is found by :func:`candidate_costs` and its
    amounts by one :func:`candidate_amounts` call; zero-length segments are dropped. No
    validation (internal batch use); the cost and the end equal :func:`shortest_free_path`'s
    pair by pair (tested; where two words tie, either may be returned).
    """
    return candidate_paths(q0, q1, b)


def candidate_paths(q0, q1, b: float, index=None) -> list:
    """The paths of candidate ``index[i]`` (:data:`CANDIDATES`; −1 or ``None``: the shortest) for a batch of pairs.

    One word per pair, built from one :func:`candidate_amounts` call; zero-length segments
    are dropped; ``None`` where the candidate does not exist for that pair. A chain whose
    free piece keeps a non-shortest word (:class:`mwr.chain.Chain` ``words``) is built
    this way. No validation (internal batch use).
    """
    q0, q1 = np.broadcast_arrays(np.atleast_2d(np.asarray(q0, dtype=float)), np.atleast_2d(np.asarray(q1, dtype=float)))
    if not len(q0):
        return []
    costs = candidate_costs(q0, q1, b)
    best = np.argmin(np.where(np.isnan(costs), np.inf, costs), axis=1)
    if index is not None:
        index = np.broadcast_to(np.asarray(index, dtype=int), best.shape)
        best = np.where(index >= 0, index, best)
    x, y, phi = (np.ascontiguousarray(v, dtype=float) for v in to_local(q0, q1, b))
    amounts = candidate_amounts(best, x, y, phi)
    out = []
    for i, k in enumerate(best.tolist()):
        if np.isnan(costs[i, k]):
            out.append(None)
            continue
        kinds = CANDIDATES[k].kinds
        segs = tuple(Segment(kd, float(a) * (b if kd == "S" else 1.0)) for kd, a in zip(kinds, amounts[i])
                     if a != 0.0)
        out.append(Path(tuple(float(v) for v in q0[i]), segs, b))
    return out


def candidate_path(index: int, q0, q1, b: float) -> Path:
    """The path of candidate ``index`` of :data:`CANDIDATES` from ``q0`` to ``q1`` (zero segments kept).

    Raises InvalidParameterError (a NaN amount) where the candidate does not exist for this pair.
    """
    q0 = tuple(float(v) for v in q0)
    x, y, phi = (float(v) for v in to_local(np.array(q0), np.asarray(q1, dtype=float), b))
    cand = CANDIDATES[index]
    return _path_of(cand, _evaluate(_MathOps, cand, x, y, phi), q0, b)
