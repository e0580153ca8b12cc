"""Clearance of the robot disc along S, P, L, R segments and paths among convex obstacles, without sampling.

The robot is the disc of radius ``r`` centred at the axle midpoint c(t), so along a
motion its clearance to the physical obstacles O_i is (docs/theory.md, "Model and cost")

    clearance(t) = min_i sd(c(t), O_i) − r,

sd the signed distance (distance outside, minus the depth inside). A motion is *free*
when clearance(t) ≥ 0 throughout (touching allowed), i.e. the centre stays out of the
interiors of the grown obstacles P_i = O_i ⊕ disc(r).

Centre traces
-------------
``P`` (rotation in place) keeps the centre fixed: a point. ``S`` moves it on a line
segment, p(f) = p0 + f·d, f ∈ [0, 1]. ``L``/``R`` swings move it on a circular arc of
radius b about the fixed wheel C (left wheel for L, right wheel for R), at the angle
α(f) = α0 + f·Δ about C, Δ the heading change. The fraction f maps to the time within
the segment as t = f·duration. A swing of more than a full turn repeats itself, so
only its first revolution is searched.

What is computed, and how
-------------------------
For every (segment, obstacle) pair: the minimum of sd − r over the trace and where it
is attained, and the first contact: the smallest t with clearance(t) ≤ 0 (0 when the
segment starts in contact, ``None`` when it never happens).

*Discs* — closed form: the nearest point of a segment to the disc centre is the
clipped projection; the nearest point of an arc is the radial projection when its
angle lies in the arc, else an end point. First contact: the smaller root of the
line/circle or circle/circle intersection with the grown disc of radius R + r.

*Polygons* — closed form. Outside, the minimum of sd along the trace is attained at an
end point, at the trace point nearest to a vertex (segment: clipped projection; arc:
radial projection), or (arcs) at the arc point whose outward direction is the inward
normal of an edge when its foot lies on that edge; the minimum over these candidate
point-pair distances is the exact distance. When the trace meets the polygon (found by
Cyrus–Beck clipping for segments and circle–edge intersections for arcs), sd equals
max_i (n_i·p − c_i) there, and its minimum over the trace is found exactly: for a
segment as a one-variable linear programme (its optimum is the crossing of a pair of
edge lines with slopes of opposite signs, so it is the best of those pairs); for an
arc among the arc's ends, the minima of the individual sinusoids b·cos(α − ν_i) + k_i
and their pairwise crossings. A negative minimum clearance is therefore exactly
−(largest penetration of the robot disc), where the penetration at a point is
r − sd(c, O): r minus the distance when the centre is outside O, r plus the depth
when it is inside. First contact: the first intersection of the trace with the grown
polygon's boundary, i.e. with the edges offset by r (line/line, circle/line) and the
radius-r circles about the vertices (line/circle, circle/circle).

*Capsules and rounded boxes* — closed form, as a core ⊕ disc(ρ): sd(p, K ⊕ disc(ρ)) =
sd(p, K) − ρ for every convex K, so a rounded box is its inner rectangle (a polygon, as
above) and a capsule its core segment, whose distance along a trace is 0 where the trace
crosses it (orientation tests beyond their rounding error for straights, the arc–line
intersections within the segment for arcs) and otherwise the least of the same
end-point, vertex-projection and parallel-tangent candidates; first contacts are those
of the polygon with the robot radius r + ρ.

*Every other shape* (ellipse, superellipse, Minkowski sums, user support functions — anything implementing
:class:`~mwr.geometry.ConvexShape`): certified branch and bound over the trace
parameter, written against the support function only. sd(p) = max_θ p·u(θ) − h(θ) is
evaluated by a bracketed Newton iteration in θ from a nearby normal; a result that is
stationary with a positive value is the global maximum (for a point outside O the
normals with a positive value form an arc on which the function is unimodal). Points
where that does not hold (inside O, or no convergence) get the shape's own exact
``nearest_normal`` when it has one (ellipse: a monotone Newton root, see
:mod:`mwr.geometry.ellipse`), else a certified branch and bound over θ: with support points X_a, X_b at the ends of a normal cell, h ≥ X·u on the cell,
so h(θ) − p·u(θ) ≥ max_k (X_k − p)·u(θ), minimised in closed form. Shapes whose own
``nearest_normal`` is a closed form (capsule, rounded box: decided once per class by
timing it against the Newton iteration) use it, with their own ``signed_distance``.
Every evaluation also gives a supporting half-plane: for any θ,
ℓ_θ(p) = p·u(θ) − h(θ) ≤ sd(p), and along the trace ℓ_θ is linear (segment) or a
sinusoid (arc) in the parameter. On a sub-interval the maximum of the two end points'
half-planes is minimised in closed form; with the 1-Lipschitz bound
(g_a + g_b − length)/2 this is a rigorous lower bound. Sub-intervals whose bound cannot
beat the best value found (minimum) or cannot reach r (contact) are discarded; the
others are split — at a Newton step for the minimum where sd' changes sign (sd'' from
the curvature h + h''), else at the lowest point of the bound (exact at a kink of sd),
and at the midpoint every third level. The bound's gap shrinks quadratically with the
interval. Contact brackets are narrowed by Newton steps from the left end (sd > r
there), bisection when a step leaves the bracket; open pieces to their left must be
certified contact-free first.

Tolerances
----------
Discs, polygons, capsules and rounded boxes: exact up to rounding (about 1e-15 relative
to the coordinates; a straight crossing a capsule's core at an angle so small that the
orientation tests cannot decide it reports the end-point distance, below 1e-15/angle).
Other shapes: the reported minimum is an attained value of sd − r at the reported point
and the true minimum is at most ``MIN_TOL`` = 1e-13 below it (the θ search for points
inside O adds at most 1e-14). The reported first contact t_c has
clearance(t_c) ∈ [−1e-13, +1e-13] (absolute, length units) and clearance ≥
−``CONTACT_TOL`` = −1e-12 on [0, t_c]: grazes shallower than 1e-12 are not reported as
contacts. A contact is reported exactly when the minimum clearance is ≤ 0: when the
minimum is ≤ 0 but the contact search skipped it as such a graze, the first contact is
the location of the minimum. The searches keep at most 256 live sub-intervals per
trace (64 cells per point for θ); beyond that — only when the clearance is constant to
~1e-12 along a long piece of arc, e.g. an arc concentric with a round part of the
boundary — the lowest bounds are kept and the certificate is lost for that trace.
``free`` means min clearance ≥ −tol, with ``tol`` = ``FREE_TOL`` = 1e-9 by default so
that paths running along ∂P (optimal paths do) count as free.

Boundary-following segments (:class:`mwr.boundary_motion.BoundarySegment`, kind
``"B"``) are not primitives and are not handled here; :func:`path_clearance` raises
for them.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from . import _validate
from .errors import InvalidInputError, InvalidParameterError
from .geometry.base import ConvexShape
from .geometry.capsule import Capsule
from .geometry.disc import Disc
from .geometry.polygon import Polygon
from .geometry.rounded_box import RoundedBox
from .path import Path, Segment

__all__ = ["Clearance", "PathClearance", "BatchClearance", "segment_clearance", "path_clearance",
           "is_free", "segments_clearance", "batch_clearance", "FREE_TOL", "MIN_TOL", "CONTACT_TOL"]

FREE_TOL = 1e-9
"""Default tolerance of ``free``: min clearance ≥ −FREE_TOL."""
MIN_TOL = 1e-13
"""Certified accuracy of the minimum clearance for shapes other than discs and polygons (absolute)."""
CONTACT_TOL = 1e-12
"""Grazes shallower than this are not reported as first contacts (smooth shapes)."""
_ROOT_TOL = 1e-13
_MAX_LIVE = 256
_MAX_LEVELS = 150
_TWO_PI = 2.0 * math.pi
_PIECE = 0.25 * math.pi          # initial sub-arc size of the branch and bound
_KIND_CODE = {"S": 0, "P": 1, "L": 2, "R": 3}
_POINT, _LINE, _ARC = 0, 1, 2


# ======================================================================================
# results
# ======================================================================================
@dataclass(frozen=True)
class Clearance:
    """Clearance of the robot along one segment.

    Attributes
    ----------
    min_clearance : float
        min over the segment of min_i sd(c(t), O_i) − r; ``inf`` without obstacles.
        Negative: minus the largest penetration r − sd of the robot disc.
    at : float
        Time within the segment (0 ≤ at ≤ duration) where the minimum is attained.
    fraction : float
        The same place as a fraction of the segment's duration.
    obstacle : int or None
        Index of the obstacle attaining the minimum.
    first_contact : float or None
        Smallest time within the segment with clearance ≤ 0 (0 if it starts in contact);
        None when the clearance stays > 0.
    contact_obstacle : int or None
        The obstacle touched first.
    free : bool
        ``min_clearance >= -tol``.
    """

    min_clearance: float
    at: float
    fraction: float
    obstacle: int | None
    first_contact: float | None
    contact_obstacle: int | None
    free: bool


@dataclass(frozen=True)
class PathClearance:
    """Clearance of the robot along a whole path.

    Attributes
    ----------
    min_clearance : float
        Minimum over all segments (``inf`` for no obstacles or an empty path).
    at : float
        Time along the path where it is attained.
    segment : int or None
        Index of that segment.
    obstacle : int or None
        Index of the obstacle attaining it.
    first_contact : float or None
        Smallest time along the path with clearance ≤ 0, or None.
    contact_segment, contact_obstacle : int or None
        Where the first contact happens and with which obstacle.
    free : bool
        ``min_clearance >= -tol``.
    segments : tuple of Clearance
        Per-segment results (times within each segment).
    """

    min_clearance: float
    at: float
    segment: int | None
    obstacle: int | None
    first_contact: float | None
    contact_segment: int | None
    contact_obstacle: int | None
    free: bool
    segments: tuple[Clearance, ...]


@dataclass(frozen=True)
class BatchClearance:
    """Vectorised results of :func:`batch_clearance` (arrays of shape (N,)).

    ``obstacle`` and ``contact_obstacle`` are −1 where undefined; ``first_contact`` (a
    time within the segment) is NaN where there is no contact.
    """

    min_clearance: np.ndarray
    at: np.ndarray
    fraction: np.ndarray
    obstacle: np.ndarray
    first_contact: np.ndarray
    contact_obstacle: np.ndarray
    free: np.ndarray
    duration: np.ndarray

    def __len__(self) -> int:
        return len(self.min_clearance)

    def item(self, i: int) -> Clearance:
        """Result ``i`` as a :class:`Clearance`."""
        fc = self.first_contact[i]
        ob, co = int(self.obstacle[i]), int(self.contact_obstacle[i])
        return Clearance(float(self.min_clearance[i]), float(self.at[i]), float(self.fraction[i]),
                         None if ob < 0 else ob, None if np.isnan(fc) else float(fc),
                         None if co < 0 else co, bool(self.free[i]))


# ======================================================================================
# public functions
# ======================================================================================
def segment_clearance(q0, segment: Segment, b: float, obstacles, r: float, *, tol: float = FREE_TOL) -> Clearance:
    """Minimum clearance and first contact of the robot along one segment.

    Parameters
    ----------
    q0 : (x, y, θ)
        Start configuration (finite).
    segment : Segment
        A primitive of kind S, P, L or R.
    b : float
        Half axle length (> 0); the swing radius of the centre.
    obstacles : sequence of ConvexShape
        Physical obstacles O_i (not grown).
    r : float
        Robot radius (> 0).
    tol : float
        ``free`` is ``min_clearance >= -tol`` (default 1e-9).

    Returns
    -------
    Clearance

    Raises
    ------
    InvalidConfigurationError
        If ``q0`` is malformed or not finite.
    InvalidInputError
        If ``segment`` is not a primitive Segment or an obstacle is not a ConvexShape.
    InvalidParameterError
        If ``b`` or ``r`` is not finite and positive.

    Examples
    --------
    >>> from mwr.geometry import Disc
    >>> c = segment_clearance((0, 0, 0), Segment("S", 4.0), 0.5, [Disc((2, 1.5), 0.5)], 0.6)
    >>> round(c.min_clearance, 12), round(c.at, 12), c.free
    (0.4, 2.0, True)
    >>> c = segment_clearance((0, 0, 0), Segment("S", 4.0), 0.5, [Disc((2, 0.8), 0.5)], 0.6)
    >>> round(c.min_clearance, 12), round(c.first_contact, 12), c.free
    (-0.3, 1.245016556473, False)
    """
    q = _validate.configuration(q0, "q0")
    if not isinstance(segment, Segment):
        raise InvalidInputError("segment", f"must be a Segment of kind S, P, L or R, got {type(segment).__name__}")
    res = batch_clearance(np.array([q]), [segment.kind], [segment.amount], b, obstacles, r, tol=tol)
    return res.item(0)


def path_clearance(path: Path, obstacles, r: float, *, tol: float = FREE_TOL) -> PathClearance:
    """Minimum clearance and first contact of the robot along a path.

    Parameters
    ----------
    path : Path
        A path of S, P, L, R segments.
    obstacles : sequence of ConvexShape
        Physical obstacles O_i.
    r : float
        Robot radius (> 0).
    tol : float
        ``free`` is ``min_clearance >= -tol`` (default 1e-9).

    Returns
    -------
    PathClearance
        Times are along the whole path (``Path.switch_times`` gives segment starts).

    Raises
    ------
    InvalidInputError
        If ``path`` is not a Path or holds a segment that is not a primitive (e.g. a
        boundary-following segment), naming it.
    InvalidParameterError
        If ``r`` is not finite and positive.

    Examples
    --------
    >>> from mwr.geometry import Disc
    >>> p = Path.from_word("S+1 L+1.5708 S+1", (0, 0, 0), 0.5)
    >>> pc = path_clearance(p, [Disc((3, 0), 0.5)], 0.6)
    >>> pc.free, pc.segment, pc.first_contact is None
    (True, 1, True)
    """
    if not isinstance(path, Path):
        raise InvalidInputError("path", f"must be a Path, got {type(path).__name__}")
    for i, s in enumerate(path.segments):
        if not isinstance(s, Segment):
            raise InvalidInputError(f"path.segments[{i}]", f"kind {getattr(s, 'kind', '?')!r} is not a primitive "
                                                           "S, P, L or R segment; collision checks need primitives")
    obstacles = _obstacles(obstacles)
    r = _validate.positive(r, "r (robot radius)")
    n = len(path.segments)
    if n == 0:
        return PathClearance(math.inf, 0.0, None, None, None, None, None, True, ())
    q = path.junctions[:-1]
    res = batch_clearance(q, [s.kind for s in path.segments], [s.amount for s in path.segments], path.b,
                          obstacles, r, tol=tol)
    starts = path.switch_times()[:-1]
    per = tuple(res.item(i) for i in range(n))
    k = int(np.argmin(res.min_clearance))
    contact = np.nonzero(~np.isnan(res.first_contact))[0]
    if contact.size:
        j = int(contact[0])
        fc, cseg, cob = float(starts[j] + res.first_contact[j]), j, int(res.contact_obstacle[j])
    else:
        fc, cseg, cob = None, None, None
    ob = int(res.obstacle[k])
    mc = float(res.min_clearance[k])
    return PathClearance(mc, float(starts[k] + res.at[k]), k if ob >= 0 else None, None if ob < 0 else ob,
                         fc, cseg, cob, bool(mc >= -tol), per)


def is_free(path: Path, obstacles, r: float, *, tol: float = FREE_TOL) -> bool:
    """Whether the robot keeps clearance ≥ −tol from every obstacle along ``path``.

    Parameters are those of :func:`path_clearance`; the first contact is not computed.

    Examples
    --------
    >>> from mwr.geometry import Polygon
    >>> p = Path.from_word("S+2", (0, 0, 0), 0.5)
    >>> above, across = Polygon([(1, 1), (2, 1), (1.5, 2)]), Polygon([(1, 0.5), (2, 0.5), (1.5, 2)])
    >>> is_free(p, [above], 0.6), is_free(p, [across], 0.6)
    (True, False)
    """
    if not isinstance(path, Path):
        raise InvalidInputError("path", f"must be a Path, got {type(path).__name__}")
    for i, s in enumerate(path.segments):
        if not isinstance(s, Segment):
            raise InvalidInputError(f"path.segments[{i}]", f"kind {getattr(s, 'kind', '?')!r} is not a primitive "
                                                           "S, P, L or R segment")
    if not path.segments:
        return True
    res = batch_clearance(path.junctions[:-1], [s.kind for s in path.segments], [s.amount for s in path.segments],
                          path.b, obstacles, r, tol=tol, contact=False)
    return bool(np.all(res.free))


def segments_clearance(starts, kinds, amounts, b, obstacles, r: float) -> np.ndarray:
    """Minimum clearance along each of N segments, vectorised: (N,) array.

    Parameters
    ----------
    starts : (N, 3) array_like
        Start configurations (x, y, θ).
    kinds : sequence of str, length N
        Segment kinds, each one of "S", "P", "L", "R".
    amounts : (N,) array_like
        Signed amounts (length for S, angle for P, L, R), finite.
    b : float or (N,) array_like
        Half axle length(s), > 0.
    obstacles : sequence of ConvexShape
        Physical obstacles.
    r : float
        Robot radius (> 0).

    Returns
    -------
    numpy.ndarray
        min over each segment of min_i sd(c(t), O_i) − r (``inf`` without obstacles).
        Numpy-vectorised over N for discs and polygons (loops over obstacles and edges
        only); the branch and bound for other shapes is vectorised over the segments
        too, with a Python loop over its levels.

    See Also
    --------
    batch_clearance : the same with locations, obstacles, first contacts.
    """
    return batch_clearance(starts, kinds, amounts, b, obstacles, r, contact=False).min_clearance


def batch_clearance(starts, kinds, amounts, b, obstacles, r: float, *, tol: float = FREE_TOL,
                    contact: bool = True, exact_min: bool = True, timings: dict | None = None) -> BatchClearance:
    """Clearance results for N segments at once (see :func:`segments_clearance`).

    Parameters
    ----------
    starts, kinds, amounts, b, obstacles, r
        As in :func:`segments_clearance`.
    tol : float
        ``free`` is ``min_clearance >= -tol``.
    contact : bool
        Also compute first contacts (default True); without, ``first_contact`` is NaN.
    exact_min : bool
        Certify ``min_clearance`` to ``MIN_TOL`` (default True). With False (and
        ``contact=False``) only ``free`` is certified: the branch and bound of smooth
        shapes drops a segment's intervals once their lower bound is ≥ −``tol`` (they
        cannot make it collide) or once a point below −``tol`` is found (it collides);
        ``min_clearance`` is then an upper bound of the minimum, ≥ −``tol`` exactly
        when the segment is free. The planner's collision checks use this.
    timings : dict, optional
        If given, seconds spent are added to it per obstacle kind (``"disc"``,
        ``"polygon"``, ``"ellipse"``, ...) and under ``"setup"``.

    Returns
    -------
    BatchClearance

    Raises
    ------
    InvalidConfigurationError
        If ``starts`` is not (N, 3) finite data.
    InvalidParameterError
        For an unknown kind (naming ``kinds[i]``), a non-finite amount, b or r not
        finite and positive, or mismatched lengths.
    InvalidInputError
        If an obstacle is not a ConvexShape.
    """
    t0 = time.perf_counter()
    q = _validate.configurations(starts, "starts")
    q = np.atleast_2d(q)
    n = len(q)
    kinds = _kinds(kinds, n)
    amounts = _amounts(amounts, n)
    bb = np.asarray(_validate.positive(b, "b (half axle length)", allow_array=True), dtype=float)
    if bb.ndim == 1 and bb.shape[0] != n:
        raise InvalidParameterError("b (half axle length)", f"must be a scalar or have length {n}, got {bb.shape[0]}")
    bb = np.broadcast_to(bb, (n,))
    r = _validate.positive(r, "r (robot radius)")
    tol = _validate.finite(tol, "tol")
    obstacles = _obstacles(obstacles)

    tr = _traces(q, kinds, amounts, bb)
    order = np.argsort(tr["kind"], kind="stable")
    tr = {k: v[order] for k, v in tr.items()}
    if timings is not None:
        timings["setup"] = timings.get("setup", 0.0) + time.perf_counter() - t0
    if not exact_min and contact:
        raise InvalidParameterError("exact_min", "False needs contact=False (first contacts need the exact minimum)")
    best, bf, bi, fc, ci = _solve(tr, obstacles, r, contact, timings, None if exact_min else r - tol)
    inv = np.empty(n, dtype=int)
    inv[order] = np.arange(n)
    best, bf, bi, fc, ci = best[inv], bf[inv], bi[inv], fc[inv], ci[inv]
    dur = tr["duration"][inv]
    clearance = best - r
    at = bf * dur
    fc_t = np.where(np.isfinite(fc), fc * dur, np.nan)
    return BatchClearance(clearance, at, bf, bi, fc_t, ci, clearance >= -tol, dur)


# ======================================================================================
# input handling and traces
# ======================================================================================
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


def _traces(q: np.ndarray, code: np.ndarray, amount: np.ndarray, b: np.ndarray) -> dict:
    """Centre traces of the segments as flat arrays (see the module docstring)."""
    n = len(q)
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
    return {"kind": kind, "p0": p0, "p1": p1, "d": d, "center": center, "rad": np.abs(pivot), "pivot": pivot,
            "a0": a0, "da": da, "theta0": th, "duration": duration, "length": length, "fmax": fmax,
            "index": np.arange(n)}


def _take(tr: dict, idx) -> dict:
    return {k: v[idx] for k, v in tr.items()}


def _trace_points(tr: dict, f: np.ndarray) -> np.ndarray:
    """Centre positions at fractions f (one per row of ``tr``), in the exact form of Path.state_at."""
    out = tr["p0"] + f[:, None] * tr["d"]
    arc = tr["kind"] == _ARC
    if np.any(arc):
        half = 0.5 * f[arc] * tr["da"][arc]
        chord = tr["pivot"][arc] * 2.0 * np.sin(half)
        mid = tr["theta0"][arc] + half
        out[arc] = tr["p0"][arc] + chord[:, None] * np.column_stack([np.cos(mid), np.sin(mid)])
    return out


def _arc_frac(alpha, a0, da, guard: bool = False):
    """Fraction f ≥ 0 at which the arc angle a0 + f·da first equals ``alpha`` modulo 2π."""
    delta = np.mod(np.where(da >= 0, 1.0, -1.0) * (alpha - a0), _TWO_PI)
    if guard:                                 # a root a rounding error before the start is at the start
        delta = np.where(delta > _TWO_PI - 1e-12, 0.0, delta)
    return delta / np.abs(da)


def _norm(v):
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])


# ======================================================================================
# bounds: the distance from a trace to a point (also the exact disc case)
# ======================================================================================
def _trace_to_point(tr: dict, sl: dict, c) -> tuple[np.ndarray, np.ndarray]:
    """(distance from each trace to the point c, fraction of the nearest trace point)."""
    n = len(tr["kind"])
    dist = np.empty(n)
    frac = np.zeros(n)
    c = np.asarray(c, dtype=float)
    s = sl["point"]
    if s.stop > s.start:
        dist[s] = _norm(tr["p0"][s] - c)
    s = sl["line"]
    if s.stop > s.start:
        p0, d = tr["p0"][s], tr["d"][s]
        w = c - p0
        f = np.clip((w[:, 0] * d[:, 0] + w[:, 1] * d[:, 1]) / (d[:, 0] ** 2 + d[:, 1] ** 2), 0.0, 1.0)
        dist[s] = _norm(w - f[:, None] * d)
        frac[s] = f
    s = sl["arc"]
    if s.stop > s.start:
        w = c - tr["center"][s]
        rho = _norm(w)
        beta = np.arctan2(w[:, 1], w[:, 0])
        f = _arc_frac(beta, tr["a0"][s], tr["da"][s])
        inside = f <= 1.0
        d0 = _norm(tr["p0"][s] - c)
        d1 = _norm(tr["p1"][s] - c)
        end = np.where(d1 < d0, 1.0, 0.0)
        dist[s] = np.where(inside, np.abs(rho - tr["rad"][s]), np.minimum(d0, d1))
        frac[s] = np.where(inside, f, end)
    return dist, frac


def _disc_contact(tr: dict, center, radius: float) -> np.ndarray:
    """First fraction where the trace enters the disc (center, radius); 0 if it starts in it, inf if never."""
    m = len(tr["kind"])
    out = np.full(m, np.inf)
    c = np.asarray(center, dtype=float)
    w0 = tr["p0"] - c
    start_in = w0[:, 0] ** 2 + w0[:, 1] ** 2 <= radius * radius
    out[start_in] = 0.0
    line = (tr["kind"] == _LINE) & ~start_in
    if np.any(line):
        w, d = w0[line], tr["d"][line]
        A = d[:, 0] ** 2 + d[:, 1] ** 2
        B = w[:, 0] * d[:, 0] + w[:, 1] * d[:, 1]
        Cq = w[:, 0] ** 2 + w[:, 1] ** 2 - radius * radius
        disc = B * B - A * Cq
        ok = (B < 0) & (disc >= 0)
        with np.errstate(invalid="ignore", divide="ignore"):
            f = Cq / (-B + np.sqrt(np.maximum(disc, 0.0)))
        out[line] = np.where(ok & (f <= 1.0), f, np.inf)
    arc = (tr["kind"] == _ARC) & ~start_in
    if np.any(arc):
        b = tr["rad"][arc]
        w = c - tr["center"][arc]
        rho = _norm(w)
        beta = np.arctan2(w[:, 1], w[:, 0])
        with np.errstate(invalid="ignore", divide="ignore"):
            x = (b * b + rho * rho - radius * radius) / (2.0 * b * rho)
        ok = np.abs(x) <= 1.0
        ac = np.arccos(np.clip(x, -1.0, 1.0))
        a0, da = tr["a0"][arc], tr["da"][arc]
        f = np.minimum(_arc_frac(beta - ac, a0, da, True), _arc_frac(beta + ac, a0, da, True))
        out[arc] = np.where(ok & (f <= 1.0), f, np.inf)
    return out


# ======================================================================================
# polygons (closed form)
# ======================================================================================
class _Poly:
    def __init__(self, poly):
        v = np.array(poly.vertices if isinstance(poly, Polygon) else poly, dtype=float)
        e = np.roll(v, -1, axis=0) - v
        ln = np.hypot(e[:, 0], e[:, 1])
        self.v, self.len = v, ln
        self.t = e / ln[:, None]
        self.nrm = np.column_stack([self.t[:, 1], -self.t[:, 0]])       # outward for CCW vertices
        self.off = np.einsum("ij,ij->i", self.nrm, v)
        self.nu = np.arctan2(self.nrm[:, 1], self.nrm[:, 0])
        self.n = len(v)
        i, j = np.triu_indices(self.n, 1)
        self.pi, self.pj = i, j

    def point_sd(self, p: np.ndarray) -> np.ndarray:
        """Exact signed distance of points (M, 2)."""
        d = p[:, None, :] - self.v[None]
        t = np.clip(d[..., 0] * self.t[:, 0] + d[..., 1] * self.t[:, 1], 0.0, self.len)
        qx = d[..., 0] - t * self.t[:, 0]
        qy = d[..., 1] - t * self.t[:, 1]
        dist = np.sqrt(np.min(qx * qx + qy * qy, axis=1))
        side = p @ self.nrm.T - self.off
        mx = side.max(axis=1)
        return np.where(mx <= 0.0, mx, dist)

    # --- minimum of sd along a trace ------------------------------------------------
    def _line_outside(self, p0, d):
        """(value, fraction): the least of the ends' distances and the vertices' distances to the segment
        (clipped projections); exact where the segment does not meet the polygon."""
        sd0, sd1 = self.point_sd(p0), self.point_sd(p0 + d)
        dd = d[:, 0] ** 2 + d[:, 1] ** 2
        wx = self.v[None, :, 0] - p0[:, None, 0]
        wy = self.v[None, :, 1] - p0[:, None, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            fv = np.clip((wx * d[:, None, 0] + wy * d[:, None, 1]) / dd[:, None], 0.0, 1.0)
        fv = np.where(np.isfinite(fv), fv, 0.0)
        dv = np.hypot(wx - fv * d[:, None, 0], wy - fv * d[:, None, 1])
        cand = np.concatenate([sd0[:, None], sd1[:, None], dv], axis=1)
        fc = np.concatenate([np.zeros((len(p0), 1)), np.ones((len(p0), 1)), fv], axis=1)
        j = np.argmin(cand, axis=1)
        rows = np.arange(len(p0))
        return cand[rows, j], fc[rows, j]

    def min_line(self, p0, d):
        val, frac = self._line_outside(p0, d)
        # does the segment meet the polygon? (Cyrus–Beck clipping)
        a = d @ self.nrm.T
        k = p0 @ self.nrm.T - self.off
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = -k / a
        lo = np.maximum(0.0, np.max(np.where(a < 0, ratio, -np.inf), axis=1))
        hi = np.minimum(1.0, np.min(np.where(a > 0, ratio, np.inf), axis=1))
        out = np.any((a == 0) & (k > 0), axis=1)
        inter = (lo <= hi) & ~out
        if np.any(inter):
            ai, ki = a[inter], k[inter]
            A_i, A_j = ai[:, :, None], ai[:, None, :]
            K_i, K_j = ki[:, :, None], ki[:, None, :]
            valid = (A_i >= 0) & (A_j < 0)
            with np.errstate(divide="ignore", invalid="ignore"):
                den = A_i - A_j
                v = np.where(valid, (A_i * K_j - A_j * K_i) / den, -np.inf)
                fij = np.where(valid, (K_j - K_i) / den, 0.0)
            m = len(ai)
            best = np.argmax(v.reshape(m, -1), axis=1)
            fs = np.clip(fij.reshape(m, -1)[np.arange(m), best], 0.0, 1.0)
            e = np.max(ai * fs[:, None] + ki, axis=1)
            val[inter] = e
            frac[inter] = fs
        return val, frac

    def _arc_outside(self, c, b, a0, da, p0, p1):
        """(value, fraction, k, sd0, sd1): the least distance candidate along each arc, k_i = n_i·c − off_i, and
        the ends' signed distances.

        Candidates: the ends, the radial projections of the vertices, and the arc point
        with outward direction −n_i where its foot lies on edge i; exact where the arc
        does not meet the polygon.
        """
        m = len(c)
        sd0, sd1 = self.point_sd(p0), self.point_sd(p1)
        wx = self.v[None, :, 0] - c[:, None, 0]
        wy = self.v[None, :, 1] - c[:, None, 1]
        fb = _arc_frac(np.arctan2(wy, wx), a0[:, None], da[:, None])
        cv = np.where(fb <= 1.0, np.abs(np.hypot(wx, wy) - b[:, None]), np.inf)
        k = c @ self.nrm.T - self.off                                   # (m, n)
        fe = _arc_frac(self.nu[None, :] + math.pi, a0[:, None], da[:, None])
        qx = c[:, None, 0] - b[:, None] * self.nrm[None, :, 0]
        qy = c[:, None, 1] - b[:, None] * self.nrm[None, :, 1]
        s = (qx - self.v[None, :, 0]) * self.t[None, :, 0] + (qy - self.v[None, :, 1]) * self.t[None, :, 1]
        ce = np.where((fe <= 1.0) & (s >= 0.0) & (s <= self.len[None, :]), np.abs(k - b[:, None]), np.inf)
        cand = np.concatenate([sd0[:, None], sd1[:, None], cv, ce], axis=1)
        fc = np.concatenate([np.zeros((m, 1)), np.ones((m, 1)), np.minimum(fb, 1.0), np.minimum(fe, 1.0)], axis=1)
        j = np.argmin(cand, axis=1)
        rows = np.arange(m)
        return cand[rows, j], fc[rows, j], k, sd0, sd1

    def min_arc(self, c, b, a0, da, p0, p1):
        val, frac, k, sd0, sd1 = self._arc_outside(c, b, a0, da, p0, p1)
        # does the arc meet the polygon? an end inside, or a crossing of an edge
        with np.errstate(invalid="ignore", divide="ignore"):
            x = -k / b[:, None]
        okx = np.abs(x) <= 1.0
        ac = np.arccos(np.clip(x, -1.0, 1.0))
        inter = (sd0 <= 0.0) | (sd1 <= 0.0)
        for sgn in (-1.0, 1.0):
            al = self.nu[None, :] + sgn * ac
            px = c[:, None, 0] + b[:, None] * np.cos(al)
            py = c[:, None, 1] + b[:, None] * np.sin(al)
            s = (px - self.v[None, :, 0]) * self.t[None, :, 0] + (py - self.v[None, :, 1]) * self.t[None, :, 1]
            hit = okx & (s >= 0.0) & (s <= self.len[None, :]) & (_arc_frac(al, a0[:, None], da[:, None]) <= 1.0)
            inter |= np.any(hit, axis=1)
        if np.any(inter):
            e, fe_ = self._min_inside_arc(c[inter], b[inter], a0[inter], da[inter], k[inter])
            val[inter] = e
            frac[inter] = fe_
        return val, frac

    def _min_inside_arc(self, c, b, a0, da, k):
        """min over the arc of max_i (k_i + b cos(α − ν_i)): candidates ends, single minima, pairwise crossings."""
        m = len(c)
        nu = self.nu
        i, j = self.pi, self.pj
        mid = 0.5 * (nu[i] + nu[j])
        den = 2.0 * b[:, None] * np.sin(0.5 * (nu[j] - nu[i]))[None, :]
        with np.errstate(invalid="ignore", divide="ignore"):
            sv = (k[:, i] - k[:, j]) / den
        oks = np.abs(sv) <= 1.0
        asn = np.arcsin(np.clip(sv, -1.0, 1.0))
        cross1 = mid[None, :] + asn
        cross2 = mid[None, :] + math.pi - asn
        alpha = np.concatenate([a0[:, None], (a0 + da)[:, None], np.broadcast_to(nu + math.pi, (m, self.n)),
                                cross1, cross2], axis=1)
        valid = np.concatenate([np.ones((m, 2), bool), np.ones((m, self.n), bool), oks, oks], axis=1)
        f = _arc_frac(alpha, a0[:, None], da[:, None])
        f[:, 0], f[:, 1] = 0.0, 1.0
        valid &= f <= 1.0
        f = np.where(valid, f, 0.0)
        alpha = np.where(valid, alpha, a0[:, None])
        vals = np.max(k[:, None, :] + b[:, None, None] * np.cos(alpha[:, :, None] - nu[None, None, :]), axis=2)
        jb = np.argmin(vals, axis=1)
        rows = np.arange(m)
        return vals[rows, jb], f[rows, jb]

    # --- first contact ----------------------------------------------------------------
    def contact_line(self, p0, d, r):
        a = d @ self.nrm.T
        k = p0 @ self.nrm.T - self.off
        with np.errstate(divide="ignore", invalid="ignore"):
            fe = (r - k) / a
            px = p0[:, None, 0] + fe * d[:, None, 0]
            py = p0[:, None, 1] + fe * d[:, None, 1]
            s = (px - self.v[None, :, 0]) * self.t[None, :, 0] + (py - self.v[None, :, 1]) * self.t[None, :, 1]
        ok = (a < 0) & (fe >= 0.0) & (fe <= 1.0) & (s >= 0.0) & (s <= self.len[None, :])
        best = np.min(np.where(ok, fe, np.inf), axis=1)
        wx = p0[:, None, 0] - self.v[None, :, 0]
        wy = p0[:, None, 1] - self.v[None, :, 1]
        A = (d[:, 0] ** 2 + d[:, 1] ** 2)[:, None]
        B = wx * d[:, None, 0] + wy * d[:, None, 1]
        Cq = wx * wx + wy * wy - r * r
        disc = B * B - A * Cq
        with np.errstate(invalid="ignore", divide="ignore"):
            fv = Cq / (-B + np.sqrt(np.maximum(disc, 0.0)))
        okv = (B < 0) & (disc >= 0) & (fv <= 1.0)
        best = np.minimum(best, np.min(np.where(okv, np.maximum(fv, 0.0), np.inf), axis=1))
        return best

    def contact_arc(self, c, b, a0, da, r):
        k = c @ self.nrm.T - self.off
        A0, DA, B = a0[:, None], da[:, None], b[:, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            x = (r - k) / B
        okx = np.abs(x) <= 1.0
        ac = np.arccos(np.clip(x, -1.0, 1.0))
        best = np.full(len(c), np.inf)
        for sgn in (-1.0, 1.0):
            al = self.nu[None, :] + sgn * ac
            px = c[:, None, 0] + B * np.cos(al)
            py = c[:, None, 1] + B * np.sin(al)
            s = (px - self.v[None, :, 0]) * self.t[None, :, 0] + (py - self.v[None, :, 1]) * self.t[None, :, 1]
            f = _arc_frac(al, A0, DA, True)
            ok = okx & (s >= 0.0) & (s <= self.len[None, :]) & (f <= 1.0)
            best = np.minimum(best, np.min(np.where(ok, f, np.inf), axis=1))
        wx = self.v[None, :, 0] - c[:, None, 0]
        wy = self.v[None, :, 1] - c[:, None, 1]
        rho = np.hypot(wx, wy)
        beta = np.arctan2(wy, wx)
        with np.errstate(invalid="ignore", divide="ignore"):
            xv = (B * B + rho * rho - r * r) / (2.0 * B * rho)
        okv = np.abs(xv) <= 1.0
        av = np.arccos(np.clip(xv, -1.0, 1.0))
        for sgn in (-1.0, 1.0):
            f = _arc_frac(beta + sgn * av, A0, DA, True)
            best = np.minimum(best, np.min(np.where(okv & (f <= 1.0), f, np.inf), axis=1))
        return best


class _Seg(_Poly):
    """A segment [a, b] (a capsule's core) as a two-edge degenerate polygon.

    The first-contact searches of :class:`_Poly` hold as they are (the offset lines of
    the two edges within their extent and the circles about the two ends are the
    boundary of the stadium of radius r). The distance has no inside, so point
    distances and the minima along a trace are written here: the minimum of the
    distance to [a, b] along a trace is 0 where the trace crosses the segment, and
    otherwise the least of the end-point distances, the ends' distances to the trace
    (segment: clipped projection; arc: radial projection) and, for an arc, the arc points
    whose tangent is parallel to the segment when their foot lies on it.
    """

    def __init__(self, a, b):
        super().__init__(np.array([a, b], dtype=float))
        self.a, self.e = self.v[0], self.v[1] - self.v[0]

    def point_sd(self, p: np.ndarray) -> np.ndarray:
        d = p - self.a
        t = np.clip(d @ self.t[0], 0.0, self.len[0])
        return np.hypot(d[:, 0] - t * self.t[0, 0], d[:, 1] - t * self.t[0, 1])

    def min_line(self, p0, d):
        val, frac = self._line_outside(p0, d)
        # A proper crossing: each segment's ends strictly on both sides of the other's line, every orientation
        # beyond its rounding error. Otherwise an end lies on the other line to rounding, and then either it is
        # on the other segment (a candidate above is ~0) or the segments do not cross.
        ex, ey = self.e
        ax, ay = self.a
        bx, by = ax + ex, ay + ey
        x0, y0 = p0[:, 0], p0[:, 1]
        x1, y1 = x0 + d[:, 0], y0 + d[:, 1]
        o0 = ex * (y0 - ay) - ey * (x0 - ax)
        o1 = ex * (y1 - ay) - ey * (x1 - ax)
        o2 = d[:, 0] * (ay - y0) - d[:, 1] * (ax - x0)
        o3 = d[:, 0] * (by - y0) - d[:, 1] * (bx - x0)
        scale = (np.abs(x0) + np.abs(y0) + np.abs(d).sum(axis=1) + abs(ax) + abs(ay) + abs(ex) + abs(ey)) ** 2
        tol = 16 * np.finfo(float).eps * scale
        sure = (np.abs(o0) > tol) & (np.abs(o1) > tol) & (np.abs(o2) > tol) & (np.abs(o3) > tol)
        cross = sure & (o0 * o1 < 0) & (o2 * o3 < 0)
        val[cross], frac[cross] = 0.0, o0[cross] / (o0[cross] - o1[cross])
        return val, frac

    def min_arc(self, c, b, a0, da, p0, p1):
        m = len(c)
        val, frac, k, _, _ = self._arc_outside(c, b, a0, da, p0, p1)    # k[:, 0]: signed distance of c to the line
        # crossings of the arc with the segment: c + b u(α) on the line, foot within [0, |e|]
        with np.errstate(invalid="ignore", divide="ignore"):
            x = -k[:, 0] / b
        ok = np.abs(x) <= 1.0
        ac = np.arccos(np.clip(x, -1.0, 1.0))
        first = np.full(m, np.inf)
        for sgn in (-1.0, 1.0):
            al = self.nu[0] + sgn * ac
            px, py = c[:, 0] + b * np.cos(al), c[:, 1] + b * np.sin(al)
            sp = (px - self.a[0]) * self.t[0, 0] + (py - self.a[1]) * self.t[0, 1]
            f = _arc_frac(al, a0, da)
            hit = ok & (sp >= 0.0) & (sp <= self.len[0]) & (f <= 1.0)
            first = np.where(hit, np.minimum(first, f), first)
        cross = np.isfinite(first)
        val[cross], frac[cross] = 0.0, first[cross]
        return val, frac


def _core(shape: ConvexShape):
    """(kind, core, ρ) with sd(p, shape) = sd(p, core) − ρ exactly, for the shapes checked in closed form.

    Discs and polygons are their own cores (ρ = 0); a rounded box is its inner rectangle
    ⊕ disc(ρ) and a capsule its core segment ⊕ disc(ρ), since sd(p, K ⊕ disc(ρ)) =
    sd(p, K) − ρ for every convex K and every p. Other shapes: (``"smooth"``, None, 0).
    """
    if isinstance(shape, Disc):
        return "disc", shape, 0.0
    if isinstance(shape, Polygon):
        return "poly", _Poly(shape), 0.0
    if isinstance(shape, Capsule):
        if shape.a == shape.b:
            return "disc", Disc(shape.a, shape.radius), 0.0
        return "poly", _Seg(shape.a, shape.b), float(shape.radius)
    if isinstance(shape, RoundedBox):
        ex, ey = shape.half_inner
        corners = shape._from_frame(np.array([(ex, -ey), (ex, ey), (-ex, ey), (-ex, -ey)]))    # CCW
        return "poly", _Poly(corners), float(shape.radius)
    return "smooth", None, 0.0


# ======================================================================================
# any convex shape: signed distance with a supporting half-plane, branch and bound
# ======================================================================================
class _Smooth:
    """Evaluation of sd(p, O) and a normal θ with p·u(θ) − h(θ) ≤ sd(p), for any ConvexShape."""

    def __init__(self, shape: ConvexShape, center):
        self.shape = shape
        self.center = np.asarray(center, dtype=float)
        self.direct = _direct_normal(shape, self)
        self.own_sd = type(shape).signed_distance is not ConvexShape.signed_distance
        self.own_normal = type(shape).nearest_normal is not ConvexShape.nearest_normal
        self._grid = None

    def _ell(self, p, th):
        return p[:, 0] * np.cos(th) + p[:, 1] * np.sin(th) - self.shape.support(th)

    def _newton(self, p, theta):
        """Local maximiser of f(θ) = p·u(θ) − h(θ) from ``theta``: Newton on f' with a bracket.

        Until f' has changed sign the steps go uphill (Newton when f'' < 0, at least
        1e-3 and at most 0.5 rad); then the bracket [lo, hi] (f' > 0 at lo, < 0 at hi)
        is kept and a step that leaves it, or that did not halve |f'|, is replaced by
        bisection. Converged when |f'| ≤ 1e-13·(1 + |p|) or the bracket is < 1e-14 rad.
        """
        sh = self.shape
        m = len(p)
        theta = np.array(theta, dtype=float)
        ok = np.zeros(m, dtype=bool)
        lo = np.full(m, np.nan)
        hi = np.full(m, np.nan)
        prev = np.full(m, np.inf)
        act = np.arange(m)
        scale = 1e-13 * (1.0 + np.abs(p).max(axis=1))
        for _ in range(100):
            th = theta[act]
            px, py = p[act, 0], p[act, 1]
            c, s = np.cos(th), np.sin(th)
            with np.errstate(invalid="ignore", over="ignore"):
                d1, d2 = sh.support_derivatives(th)
                f1 = -px * s + py * c - d1
                f2 = -(px * c + py * s) - d2
            finite = np.isfinite(f1)
            la, ha = lo[act], hi[act]
            la = np.where(f1 > 0, th, la)
            ha = np.where(f1 < 0, th, ha)
            lo[act], hi[act] = la, ha
            bracketed = np.isfinite(la) & np.isfinite(ha)
            width = np.abs(ha - la)
            done = finite & ((np.abs(f1) <= scale[act]) | (bracketed & (width <= 1e-14)))
            ok[act[done & ((f2 < 0) | bracketed)]] = True
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = np.where(f2 < 0, -f1 / f2, np.nan)
            # before a bracket: uphill, between 1e-3 and 0.5 rad
            free_step = np.copysign(np.clip(np.where(np.isfinite(newton), np.abs(newton), 0.5), 1e-3, 0.5), f1)
            cand = th + np.where(np.isfinite(newton), newton, np.nan)
            inside = bracketed & np.isfinite(cand) & (cand > np.minimum(la, ha)) & (cand < np.maximum(la, ha))
            good = inside & (np.abs(f1) <= 0.5 * prev[act])
            nxt = np.where(bracketed, np.where(good, cand, 0.5 * (la + ha)), th + free_step)
            prev[act] = np.abs(f1)
            keep = ~done & finite
            theta[act[keep]] = nxt[keep]
            act = act[keep]
            if act.size == 0:
                break
        return theta, ok

    def evaluate(self, p: np.ndarray, guess: np.ndarray | None = None):
        """(g, θ, ℓ): g = sd(p, O), θ a normal, ℓ = p·u(θ) − h(θ) (≤ g; = g at the maximiser).

        The local Newton result is used when it is a stationary point with a positive
        value (then it is the global maximum, see the module docstring); other points
        (inside O, or where the iteration failed) use the shape's own ``nearest_normal``
        when its class overrides it (the overrides are exact: disc, ellipse, capsule,
        rounded box), else the certified search :meth:`global_normal`.
        """
        p = np.asarray(p, dtype=float)
        if len(p) == 0:
            e = np.empty(0)
            return e, e, e
        if self.direct:
            th = np.asarray(self.shape.nearest_normal(p), dtype=float)
            ell = self._ell(p, th)
            return self._value(p, ell), th, ell
        if guess is None:
            guess = np.arctan2(p[:, 1] - self.center[1], p[:, 0] - self.center[0])
        th, ok = self._newton(p, guess)
        ell = self._ell(p, th)
        bad = ~ok | ~(ell > 0.0)
        if np.any(bad):
            if self.own_normal:
                th[bad] = np.asarray(self.shape.nearest_normal(p[bad]), dtype=float)
            else:
                th[bad] = self.global_normal(p[bad], th[bad], ell[bad])
            ell[bad] = self._ell(p[bad], th[bad])
        g = ell.copy()
        if self.own_normal and np.any(bad):
            g[bad] = self._value(p[bad], ell[bad])
        return g, th, ell

    def global_normal(self, p: np.ndarray, seed=None, seed_value=None, tol: float = 1e-14) -> np.ndarray:
        """Certified global maximiser of f(θ) = p·u(θ) − h(θ), for any point (inside O too).

        Branch and bound over the normal angle: with support points X_a, X_b of O at the
        ends of a cell, h(θ) ≥ X·u(θ) for both, so G(θ) = h(θ) − p·u(θ) ≥ max_k (X_k − p)·u(θ)
        on the cell, minimised in closed form (its candidates are the cell's ends, the two
        sinusoids' minima and their crossings, where u ⟂ X_a − X_b). Cells whose bound is
        not below the best G found minus ``tol`` are dropped, the others halved; 16 initial
        cells. The bound is exact on a vertex (X_a = X_b) and across an edge, and its gap
        shrinks quadratically on curved parts. At most 64 live cells per point are kept
        (a point at the centre of a round part has G nearly constant over many normals).
        """
        sh = self.shape
        if self._grid is None:
            t = np.linspace(-math.pi, math.pi, 17)
            x = np.asarray(sh.support_point(t), dtype=float)
            self._grid = (t, x)
        t, x = self._grid
        m = len(p)
        k = len(t) - 1
        gv = (x[None, :, 0] - p[:, None, 0]) * np.cos(t)[None, :] + (x[None, :, 1] - p[:, None, 1]) * np.sin(t)[None, :]
        best = gv[:, :k].min(axis=1)
        bth = t[np.argmin(gv[:, :k], axis=1)]
        if seed is not None:                       # a local maximum found before (any normal gives a valid value)
            sv = np.where(np.isfinite(seed_value), -seed_value, np.inf)
            better = sv < best
            best[better], bth[better] = sv[better], seed[better]
        row = np.repeat(np.arange(m), k)
        ta = np.tile(t[:-1], m)
        tb = np.tile(t[1:], m)
        xa = np.tile(x[:-1], (m, 1))
        xb = np.tile(x[1:], (m, 1))
        for _ in range(80):
            lbv = _cell_lb(p[row], ta, tb, xa, xb)
            keep = lbv < best[row] - tol
            keep = _cap_live(row, lbv, keep, m, 64)
            if not np.any(keep):
                break
            row, ta, tb, xa, xb = row[keep], ta[keep], tb[keep], xa[keep], xb[keep]
            tm = 0.5 * (ta + tb)
            xm = np.asarray(sh.support_point(tm), dtype=float)
            q = p[row]
            gm = (xm[:, 0] - q[:, 0]) * np.cos(tm) + (xm[:, 1] - q[:, 1]) * np.sin(tm)
            old = best.copy()
            np.minimum.at(best, row, gm)
            better = (gm == best[row]) & (gm < old[row])
            bth[row[better]] = tm[better]
            row = np.concatenate([row, row])
            ta, tb = np.concatenate([ta, tm]), np.concatenate([tm, tb])
            xa, xb = np.concatenate([xa, xm]), np.concatenate([xm, xb])
        return bth

    def _value(self, p, ell):
        """sd at points where the normal came from the shape: its own signed distance if it has one (ℓ is only a
        lower bound when that normal is inexact, e.g. on a capsule's core segment), else ℓ."""
        if not self.own_sd:
            return ell
        return np.maximum(np.asarray(self.shape.signed_distance(p), dtype=float), ell)


_DIRECT: dict[type, bool] = {}


def _direct_normal(shape: ConvexShape, ev: "_Smooth") -> bool:
    """Whether the class's own ``nearest_normal`` is faster than the local Newton iteration (decided once per class).

    Shapes with a closed-form nearest normal (capsules, rounded boxes, ...) are then
    evaluated directly; shapes whose ``nearest_normal`` is a global search over normal
    angles go through the Newton iteration and call it only where that fails.
    """
    cls = type(shape)
    if cls not in _DIRECT:
        if cls.nearest_normal is ConvexShape.nearest_normal:
            _DIRECT[cls] = False
        else:
            rng = np.random.default_rng(1)
            c, outer = ev.center, float(np.max(shape.support(np.linspace(-3, 3, 7)) - 0.0))
            p = c + rng.normal(size=(256, 2)) * (abs(outer) + 1.0)
            t0 = time.perf_counter()
            shape.nearest_normal(p)
            t1 = time.perf_counter()
            ev._newton(p, np.arctan2(p[:, 1] - c[1], p[:, 0] - c[0]))
            t2 = time.perf_counter()
            _DIRECT[cls] = (t1 - t0) < (t2 - t1)
    return _DIRECT[cls]


def _cell_lb(p, ta, tb, xa, xb):
    """min over θ ∈ [ta, tb] of max_k (x_k − p)·u(θ), k ∈ {a, b} (closed form)."""
    ax, ay = xa[:, 0] - p[:, 0], xa[:, 1] - p[:, 1]
    bx, by = xb[:, 0] - p[:, 0], xb[:, 1] - p[:, 1]
    cross = np.arctan2(xa[:, 1] - xb[:, 1], xa[:, 0] - xb[:, 0]) + 0.5 * math.pi
    cand = np.stack([ta, tb, cross, cross + math.pi, np.arctan2(-ay, -ax), np.arctan2(-by, -bx)])
    dl = np.mod(cand - ta, _TWO_PI)
    tt = np.where(dl <= tb - ta, ta + dl, ta)
    c, s = np.cos(tt), np.sin(tt)
    return np.maximum(ax * c + ay * s, bx * c + by * s).min(axis=0)


def _wrap(a):
    return a - _TWO_PI * np.round(a / _TWO_PI)


def _lower_bound(R: dict, row, fa, fb, ga, gb, la, lb, ta, tb, shape, want_arg: bool = False):
    """Rigorous lower bound of sd over the trace pieces [fa, fb] (see the module docstring).

    With ``want_arg`` also returns where the half-plane part of the bound is lowest (a
    good place to split: the kink of a V-shaped sd, e.g. where the trace crosses a
    capsule's core, is exactly there).
    """
    length = R["length"][row]
    lip = 0.5 * (ga + gb - length * (fb - fa))
    hp = np.full(len(row), -np.inf)
    arg = 0.5 * (fa + fb)
    arc = R["kind"][row] == _ARC
    lin = ~arc
    if np.any(lin):
        d = R["d"][row[lin]]
        sa = d[:, 0] * np.cos(ta[lin]) + d[:, 1] * np.sin(ta[lin])
        sb = d[:, 0] * np.cos(tb[lin]) + d[:, 1] * np.sin(tb[lin])
        fa_, fb_, la_, lb_ = fa[lin], fb[lin], la[lin], lb[lin]
        with np.errstate(divide="ignore", invalid="ignore"):
            fx = (lb_ - la_ + fa_ * sa - fb_ * sb) / (sa - sb)
        fx = np.where(np.isfinite(fx), np.clip(fx, fa_, fb_), fa_)
        best = np.full(len(fa_), np.inf)
        where = fa_.copy()
        for f in (fa_, fb_, fx):
            v = np.maximum(la_ + (f - fa_) * sa, lb_ + (f - fb_) * sb)
            where = np.where(v < best, f, where)
            best = np.minimum(best, v)
        hp[lin] = best
        arg = np.where(lin, 0.0, arg)
        arg[lin] = where
    if np.any(arc):
        ra = row[arc]
        b, a0, da = R["rad"][ra], R["a0"][ra], R["da"][ra]
        ta_, tb_, fa_, fb_ = ta[arc], tb[arc], fa[arc], fb[arc]
        aa, ab = a0 + fa_ * da, a0 + fb_ * da
        Ka = la[arc] - b * np.cos(aa - ta_)
        Kb = lb[arc] - b * np.cos(ab - tb_)
        mid = 0.5 * (ta_ + tb_)
        with np.errstate(divide="ignore", invalid="ignore"):
            sv = (Ka - Kb) / (2.0 * b * np.sin(0.5 * (tb_ - ta_)))
        oks = np.abs(sv) <= 1.0
        asn = np.arcsin(np.clip(sv, -1.0, 1.0))
        width = (fb_ - fa_) * np.abs(da)
        sig = np.where(da >= 0, 1.0, -1.0)
        best = np.maximum(Ka + b * np.cos(ab - ta_), Kb + b * np.cos(ab - tb_))      # the end α = ab
        where = fb_.copy()
        for alpha, ok in ((aa, None), (ta_ + math.pi, None), (tb_ + math.pi, None),
                          (mid + asn, oks), (mid + math.pi - asn, oks)):
            dlt = np.mod(sig * (alpha - aa), _TWO_PI)
            good = dlt <= width
            if ok is not None:
                good &= ok
            al = np.where(good, alpha, aa)              # α = aa (the other end) is the fallback candidate
            v = np.maximum(Ka + b * np.cos(al - ta_), Kb + b * np.cos(al - tb_))
            fv = np.where(good, fa_ + dlt / np.abs(da), fa_)
            where = np.where(v < best, fv, where)
            best = np.minimum(best, v)
        hp[arc] = best
        arg[arc] = where
    out = np.maximum(hp, lip)
    return (out, arg) if want_arg else out


def _initial_nodes(R: dict, span: np.ndarray):
    m = len(span)
    arc = R["kind"] == _ARC
    npc = np.where(arc, np.maximum(1, np.ceil(np.abs(R["da"]) * span / _PIECE - 1e-9)), 1).astype(int)
    counts = npc + 1
    row = np.repeat(np.arange(m), counts)
    start = np.repeat(np.cumsum(counts) - counts, counts)
    k = np.arange(len(row)) - start
    f = span[row] * k / npc[row]
    f[k == npc[row]] = span[row][k == npc[row]]
    return row, f


def _eval_nodes(ev: _Smooth, R: dict, row, f, guess=None):
    pts = _trace_points(_take(R, row), f)
    return ev.evaluate(pts, guess)


def _cap_live(row, lbv, keep, m, cap: int = _MAX_LIVE):
    """Keep at most ``cap`` intervals per row (those with the lowest bounds)."""
    counts = np.bincount(row[keep], minlength=m)
    if counts.max(initial=0) <= cap:
        return keep
    idx = np.nonzero(keep)[0]
    order = idx[np.lexsort((lbv[idx], row[idx]))]
    r_sorted = row[order]
    first = np.searchsorted(r_sorted, r_sorted, side="left")
    rank = np.arange(len(order)) - first
    out = np.zeros_like(keep)
    out[order[rank < cap]] = True
    return out


def _derivs(ev: _Smooth, R: dict, row, f, g, th):
    """g'(f) = p'·u(θ) and g''(f) = p''·u(θ) + (p'·u'(θ))²/(ρ + g), ρ = h + h'' (NaN where not usable)."""
    c, s = np.cos(th), np.sin(th)
    arc = R["kind"][row] == _ARC
    d = R["d"][row]
    dpx, dpy = d[:, 0].copy(), d[:, 1].copy()
    ddx = np.zeros(len(row))
    ddy = np.zeros(len(row))
    if np.any(arc):
        ra = row[arc]
        al = R["a0"][ra] + f[arc] * R["da"][ra]
        k = R["rad"][ra] * R["da"][ra]
        dpx[arc], dpy[arc] = -k * np.sin(al), k * np.cos(al)
        k2 = -k * R["da"][ra]
        ddx[arc], ddy[arc] = k2 * np.cos(al), k2 * np.sin(al)
    slope = dpx * c + dpy * s
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        rho = ev.shape.support(th) + ev.shape.support_dd(th)
        tang = -dpx * s + dpy * c
        curv = ddx * c + ddy * s + tang * tang / (rho + g)
    curv = np.where(np.isfinite(curv) & (rho + g > 0), curv, np.nan)
    return slope, curv


def _split_points(fa, fb, sa, sb, ca, cb, farg, level: int):
    """Where to split an interval.

    Where g' changes sign from − to + over it: a Newton step for the minimum of g from the
    end with the smaller |g'| (quadratic convergence where sd is smooth); failing that,
    the lowest point of the lower bound (exact at a kink of sd); else the midpoint. Every
    third level splits at the midpoint, so that the widths shrink geometrically whatever
    the shape.
    """
    mid = 0.5 * (fa + fb)
    if level % 3 == 2:
        return mid
    w = fb - fa
    with np.errstate(invalid="ignore", divide="ignore"):
        xa = fa - sa / ca
        xb = fb - sb / cb
    use_a = np.abs(sa) <= np.abs(sb)
    x = np.where(use_a, xa, xb)
    alt = np.where(use_a, xb, xa)
    inside = lambda y, m=0.0: np.isfinite(y) & (y > fa + m * w) & (y < fb - m * w)      # noqa: E731
    fallback = np.where(inside(farg, 1e-3), farg, mid)
    x = np.where(inside(x), x, np.where(inside(alt), alt, fallback))
    return np.where((sa < 0) & (sb > 0), x, fallback)


def _bb_min(ev: _Smooth, R: dict, cap: np.ndarray, tol: float = MIN_TOL, stop: float | None = None):
    """Certified minimum of sd along each trace of R (to ``tol``), or a value ≥ cap − tol when it cannot beat cap.

    With ``stop``, a trace is finished as soon as a value below ``stop`` is found (the
    value returned is then that one, not the minimum).
    """
    m = len(cap)
    row, f = _initial_nodes(R, R["fmax"])
    g, th, ell = _eval_nodes(ev, R, row, f)
    sl, cv = _derivs(ev, R, row, f, g, th)
    ub = np.full(m, np.inf)
    np.minimum.at(ub, row, g)
    fbest = np.zeros(m)
    sel = g == ub[row]
    fbest[row[sel]] = f[sel]
    same = row[1:] == row[:-1]
    i0 = np.nonzero(same)[0]
    i1 = i0 + 1
    iv = [row[i0], f[i0], f[i1], g[i0], g[i1], ell[i0], ell[i1], th[i0], th[i1], sl[i0], sl[i1], cv[i0], cv[i1]]
    for level in range(_MAX_LEVELS):
        r_, fa, fb, ga, gb, la, lb, ta, tb = iv[:9]
        if r_.size == 0:
            break
        lbv, farg = _lower_bound(R, r_, fa, fb, ga, gb, la, lb, ta, tb, ev.shape, want_arg=True)
        keep = lbv < np.minimum(ub, cap)[r_] - tol
        if stop is not None:
            keep &= ub[r_] >= stop
        keep = _cap_live(r_, lbv, keep, m)
        if not np.any(keep):
            break
        farg = farg[keep]
        r_, fa, fb, ga, gb, la, lb, ta, tb, sa, sb, ca, cb = (x[keep] for x in iv)
        fm = _split_points(fa, fb, sa, sb, ca, cb, farg, level)
        near_a = (fm - fa) <= (fb - fm)
        guess = np.where(near_a, ta, tb)
        gm, tm, lm = _eval_nodes(ev, R, r_, fm, guess)
        sm, cm = _derivs(ev, R, r_, fm, gm, tm)
        old = ub.copy()
        np.minimum.at(ub, r_, gm)
        better = (gm == ub[r_]) & (gm < old[r_])
        fbest[r_[better]] = fm[better]
        cat = np.concatenate
        iv = [cat([r_, r_]), cat([fa, fm]), cat([fm, fb]), cat([ga, gm]), cat([gm, gb]), cat([la, lm]), cat([lm, lb]),
              cat([ta, tm]), cat([tm, tb]), cat([sa, sm]), cat([sm, sb]), cat([ca, cm]), cat([cm, cb])]
    return ub, fbest


def _bb_contact(ev: _Smooth, R: dict, r: float, fend: np.ndarray, tol: float = CONTACT_TOL):
    """First fraction with sd ≤ r along each trace of R (precondition: sd > r at f = 0); inf when none before fend."""
    m = len(fend)
    span = np.minimum(R["fmax"], fend)
    row, f = _initial_nodes(R, span)
    g, th, ell = _eval_nodes(ev, R, row, f)
    hit = np.full(m, np.inf)
    touch = g <= r
    np.minimum.at(hit, row[touch], f[touch])
    same = row[1:] == row[:-1]
    i0 = np.nonzero(same)[0]
    iv = [row[i0], f[i0], f[i0 + 1], g[i0], g[i0 + 1], ell[i0], ell[i0 + 1], th[i0], th[i0 + 1]]
    result = np.full(m, np.inf)
    done = np.zeros(m, dtype=bool)
    for _ in range(4 * _MAX_LEVELS):
        r_, fa, fb, ga, gb, la, lb, ta, tb = iv
        keep = (fa < hit[r_]) & ~done[r_]
        r_, fa, fb, ga, gb, la, lb, ta, tb = (x[keep] for x in iv)
        bracket = gb <= r
        lbv = np.full(len(r_), -np.inf)
        op = ~bracket
        if np.any(op):
            lbv[op] = _lower_bound(R, r_[op], fa[op], fb[op], ga[op], gb[op], la[op], lb[op], ta[op], tb[op],
                                   ev.shape)
        keep = bracket | (lbv <= r - tol)
        keep = _cap_live(r_, np.where(bracket, -np.inf, lbv), keep, m)
        r_, fa, fb, ga, gb, la, lb, ta, tb, bracket = (x[keep] for x in (r_, fa, fb, ga, gb, la, lb, ta, tb, bracket))
        width = (fb - fa) * R["length"][r_]
        tight = bracket & ((ga - r <= _ROOT_TOL) | (width <= _ROOT_TOL))
        n_open = np.bincount(r_[~bracket], minlength=m)
        n_all = np.bincount(r_, minlength=m)
        # rows without intervals: the contact (if any) is the known hit; rows with only a tight bracket: done
        empty = (n_all == 0) & ~done
        result[empty] = hit[empty]
        done |= empty
        fin = tight & (n_open[r_] == 0)
        if np.any(fin):
            result[r_[fin]] = np.where(ga[fin] - r <= _ROOT_TOL, fa[fin], fb[fin])
            done[r_[fin]] = True
        split = ~tight & ~done[r_]
        carry = tight & ~done[r_]
        if not np.any(split):
            if np.any(carry):
                result[r_[carry]] = np.where(ga[carry] - r <= _ROOT_TOL, fa[carry], fb[carry])
                done[r_[carry]] = True
            break
        s_r, s_fa, s_fb, s_ga, s_gb, s_la, s_lb, s_ta, s_tb, s_br = (
            x[split] for x in (r_, fa, fb, ga, gb, la, lb, ta, tb, bracket))
        x = 0.5 * (s_fa + s_fb)
        if np.any(s_br):        # Newton step from the left end of a bracket (where sd > r)
            rb = s_r[s_br]
            arc = R["kind"][rb] == _ARC
            slope = np.empty(len(rb))
            d = R["d"][rb]
            slope[~arc] = (d[~arc, 0] * np.cos(s_ta[s_br][~arc]) + d[~arc, 1] * np.sin(s_ta[s_br][~arc]))
            aa = R["a0"][rb][arc] + s_fa[s_br][arc] * R["da"][rb][arc]
            slope[arc] = R["rad"][rb][arc] * R["da"][rb][arc] * np.sin(s_ta[s_br][arc] - aa)
            with np.errstate(divide="ignore", invalid="ignore"):
                xn = s_fa[s_br] + (s_ga[s_br] - r) / -slope
            lo, hi = s_fa[s_br], s_fb[s_br]
            okn = (slope < 0) & (xn > lo) & (xn < hi)
            x[s_br] = np.where(okn, xn, x[s_br])
        gx, tx, lx = _eval_nodes(ev, R, s_r, x, s_ta + 0.5 * _wrap(s_tb - s_ta))
        t2 = gx <= r
        np.minimum.at(hit, s_r[t2], x[t2])
        c_r, c_fa, c_fb, c_ga, c_gb, c_la, c_lb, c_ta, c_tb = (
            y[carry] for y in (r_, fa, fb, ga, gb, la, lb, ta, tb))
        iv = [np.concatenate([s_r, s_r, c_r]), np.concatenate([s_fa, x, c_fa]), np.concatenate([x, s_fb, c_fb]),
              np.concatenate([s_ga, gx, c_ga]), np.concatenate([gx, s_gb, c_gb]),
              np.concatenate([s_la, lx, c_la]), np.concatenate([lx, s_lb, c_lb]),
              np.concatenate([s_ta, tx, c_ta]), np.concatenate([tx, s_tb, c_tb])]
    left = ~done
    result[left] = hit[left]
    return result


# ======================================================================================
# the driver
# ======================================================================================
def _bounding(shape: ConvexShape, core=None):
    """(center, outer, inner): |p − c| − outer ≤ sd(p) ≤ |p − c| − inner for every p."""
    kind, pg, rho = core if core is not None else _core(shape)
    if kind == "disc":
        return np.asarray(pg.center, dtype=float), pg.radius, pg.radius
    if kind == "poly":
        v = pg.v
        c = v.mean(axis=0)
        inner = 0.0 if isinstance(pg, _Seg) else float(max(0.0, np.min(pg.off - pg.nrm @ c)))
        return c, float(np.max(np.hypot(*(v - c).T))) + rho, inner + rho
    grid = np.linspace(-math.pi, math.pi, 257)[:-1]
    sp = np.asarray(shape.support_point(grid), dtype=float)
    c = sp.mean(axis=0)                                    # in O: a mean of points of O
    u = np.column_stack([np.cos(grid), np.sin(grid)])
    hc = np.asarray(shape.support(grid), dtype=float) - u @ c
    outer = float(hc.max() / math.cos(math.pi / len(grid)) * (1 + 1e-12) + 1e-12)
    e = np.roll(sp, -1, axis=0) - sp                       # the inscribed polygon of the support points
    ln = np.hypot(e[:, 0], e[:, 1])
    ok = ln > 0
    if np.any(ok):
        nrm = np.column_stack([e[ok, 1], -e[ok, 0]]) / ln[ok, None]
        inner = float(max(0.0, np.min(np.einsum("ij,ij->i", nrm, sp[ok] - c))))
    else:
        inner = 0.0
    return c, outer, inner * (1 - 1e-9)


def _solve(tr: dict, obstacles: list, r: float, want_contact: bool, timings: dict | None, decide=None):
    """Per segment: (min distance to the obstacles, its fraction, obstacle, first contact, its obstacle).

    With ``decide`` (a distance), only whether the minimum is below it is certified
    (``exact_min=False`` of :func:`batch_clearance`).
    """
    n = len(tr["kind"])
    best = np.full(n, np.inf)
    bf = np.zeros(n)
    bi = np.full(n, -1)
    fc = np.full(n, np.nan)
    ci = np.full(n, -1)
    if n == 0 or not obstacles:
        return best, bf, bi, fc, ci
    kinds = tr["kind"]
    bounds = [_slice(kinds, k) for k in (_POINT, _LINE, _ARC)]
    sl = {"point": bounds[0], "line": bounds[1], "arc": bounds[2]}

    def clock(ob, t):
        if timings is not None:
            key = getattr(ob, "kind", type(ob).__name__)
            timings[key] = timings.get(key, 0.0) + time.perf_counter() - t

    # bounds from a circle about each obstacle
    info = []
    prepared = [_prepared(ob) for ob in obstacles]
    cores = [core for core, _, _ in prepared]
    cap = np.full(n, np.inf)
    for ob, (core, (c, outer, inner), _) in zip(obstacles, prepared):
        t = time.perf_counter()
        dist, frac = _trace_to_point(tr, sl, c)
        info.append((c, outer, inner, dist, frac))
        np.minimum(cap, dist - inner, out=cap)
        clock(ob, t)

    def update(rows, val, frac, i):              # rows: unique indices, or None for all
        if rows is None:
            better = val < best
            best[better], bf[better], bi[better] = val[better], frac[better], i
            np.minimum(cap, val, out=cap)
            return
        better = val < best[rows]
        rr = rows[better]
        best[rr], bf[rr], bi[rr] = val[better], frac[better], i
        cap[rows] = np.minimum(cap[rows], val)

    order = sorted(range(len(obstacles)), key=lambda i: ("disc", "poly", "smooth").index(cores[i][0]))
    smooth = {}
    for i in order:
        ob = obstacles[i]
        kind, pg, rho = cores[i]
        t = time.perf_counter()
        c, outer, inner, dist, frac = info[i]
        if kind == "disc":
            update(None, dist - pg.radius, frac, i)
        elif kind == "poly":
            need = dist - outer <= cap
            for key, trace in (("point", _POINT), ("line", _LINE), ("arc", _ARC)):
                s = sl[key]
                rows = s.start + np.nonzero(need[s])[0]
                if rows.size == 0:
                    continue
                if trace == _POINT:
                    val, fr = pg.point_sd(tr["p0"][rows]), np.zeros(rows.size)
                elif trace == _LINE:
                    val, fr = pg.min_line(tr["p0"][rows], tr["d"][rows])
                else:
                    val, fr = pg.min_arc(tr["center"][rows], tr["rad"][rows], tr["a0"][rows], tr["da"][rows],
                                         tr["p0"][rows], tr["p1"][rows])
                update(rows, val - rho, fr, i)
        clock(ob, t)
    for i in order:
        ob = obstacles[i]
        if cores[i][0] != "smooth":
            continue
        t = time.perf_counter()
        c, outer, inner, dist, frac = info[i]
        ev = smooth[i] = prepared[i][2]
        rows = np.nonzero(dist - outer <= cap)[0]
        if decide is not None:
            # cap ≥ the minimum over the obstacles so far: rows with cap below the threshold collide
            # already (best takes cap, an upper bound of the minimum), whatever this obstacle gives
            done = rows[cap[rows] < decide]
            low = cap[done] < best[done]
            best[done[low]] = cap[done[low]]
            rows = rows[cap[rows] >= decide]
        if rows.size:
            R = _take(tr, rows)
            pt = R["kind"] == _POINT
            val = np.empty(rows.size)
            fr = np.zeros(rows.size)
            if np.any(pt):
                val[pt] = ev.evaluate(R["p0"][pt])[0]
            mv = ~pt
            if np.any(mv):
                if decide is None:
                    val[mv], fr[mv] = _bb_min(ev, _take(R, mv), cap[rows[mv]])
                else:
                    val[mv], fr[mv] = _bb_min(ev, _take(R, mv), np.minimum(cap[rows[mv]], decide), stop=decide)
            update(rows, val, fr, i)
        clock(ob, t)

    if not want_contact:
        return best, bf, bi, fc, ci
    fcont = np.full(n, np.inf)
    cont_i = np.full(n, -1)
    cand = best <= r
    for i in order:
        ob = obstacles[i]
        t = time.perf_counter()
        c, outer, inner, dist, frac = info[i]
        rows = np.nonzero(cand & (dist - outer <= r) & (fcont > 0))[0]
        if rows.size == 0:
            clock(ob, t)
            continue
        R = _take(tr, rows)
        kind, pg, rho = cores[i]
        if kind == "disc":
            f = _disc_contact(R, pg.center, pg.radius + r)
        elif kind == "poly":
            rr = r + rho
            f = np.full(rows.size, np.inf)
            sd0 = pg.point_sd(R["p0"])
            f[sd0 <= rr] = 0.0
            lin = (R["kind"] == _LINE) & (sd0 > rr)
            if np.any(lin):
                f[lin] = pg.contact_line(R["p0"][lin], R["d"][lin], rr)
            arc = (R["kind"] == _ARC) & (sd0 > rr)
            if np.any(arc):
                f[arc] = pg.contact_arc(R["center"][arc], R["rad"][arc], R["a0"][arc], R["da"][arc], rr)
        else:
            ev = smooth[i]
            f = np.full(rows.size, np.inf)
            g0 = ev.evaluate(R["p0"])[0]
            f[g0 <= r] = 0.0
            mv = (R["kind"] != _POINT) & (g0 > r)
            if np.any(mv):
                f[mv] = _bb_contact(ev, _take(R, mv), r, fcont[rows[mv]])
        better = f < fcont[rows]
        fcont[rows[better]] = f[better]
        cont_i[rows[better]] = i
        clock(ob, t)
    # a contact exactly when the minimum is ≤ 0 (see the module docstring)
    miss = cand & ~np.isfinite(fcont)
    fcont[miss] = bf[miss]
    cont_i[miss] = bi[miss]
    fcont[~cand] = np.inf
    cont_i[~cand] = -1
    fc = np.where(np.isfinite(fcont), fcont, np.nan)
    return best, bf, bi, fc, cont_i


_PREPARED: dict = {}


def _prepared(shape: ConvexShape):
    """(core, bounding circle, evaluator) of an obstacle, kept between calls.

    They depend on the shape only (shapes are immutable); the cache holds the shape
    itself, so an entry is used only for that very object, and is cleared when large.
    """
    hit = _PREPARED.get(id(shape))
    if hit is not None and hit[0] is shape:
        return hit[1]
    core = _core(shape)
    bound = _bounding(shape, core)
    out = (core, bound, _Smooth(shape, bound[0]) if core[0] == "smooth" else None)
    if len(_PREPARED) >= 4096:
        _PREPARED.clear()
    _PREPARED[id(shape)] = (shape, out)
    return out


def _slice(sorted_kinds: np.ndarray, k: int) -> slice:
    lo = int(np.searchsorted(sorted_kinds, k, side="left"))
    hi = int(np.searchsorted(sorted_kinds, k, side="right"))
    return slice(lo, hi)
