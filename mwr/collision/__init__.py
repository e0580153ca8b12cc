"""Clearance of the robot disc along S, P, L, R segments and paths among convex obstacles, without sampling.

The robot is the disc of radius ``r`` centred at the axle midpoint c(t), so along a
motion its clearance to the physical obstacles O_i is (docs/theory.md, "Model and cost")

    clearance(t) = min_i sd(c(t), O_i) − r,

sd the signed distance (distance outside, minus the depth inside). A motion is *free*
when clearance(t) ≥ 0 throughout (touching allowed), i.e. the centre stays out of the
interiors of the grown obstacles P_i = O_i ⊕ disc(r).

For every segment: the minimum of clearance over the segment and where it is attained,
and the first contact: the smallest t with clearance(t) ≤ 0 (0 when the segment starts
in contact, ``None`` when it never happens). The package, one idea a module:

* :mod:`~mwr.collision.traces` — the centre's trace along a segment (a point for P, a
  line segment for S, an arc of radius b about the fixed wheel for L and R), the
  checks of the input, the distance from a trace to a point, bounding circles;
* :mod:`~mwr.collision.closed_form` — discs and polygons in closed form, capsules and
  rounded boxes as a core ⊕ disc(ρ);
* :mod:`~mwr.collision.support_distance` and :mod:`~mwr.collision.branch_bound` — every
  other convex shape, from its support function: sd with a supporting half-plane, and
  the certified branch and bound over the trace parameter;
* :mod:`~mwr.collision.index` — obstacle bounds and the broad phase, a k-d tree over
  the obstacles' bounding circles that gives each trace the obstacles it must be
  checked against exactly;
* :mod:`~mwr.collision.solve` — the driver over obstacles;
* :mod:`~mwr.collision.tolerances` — the accuracy of every result.

Discs, polygons, capsules and rounded boxes are exact up to rounding; the minimum for
other shapes is certified to ``MIN_TOL`` = 1e-13, first contacts to 1e-13 with grazes
shallower than ``CONTACT_TOL`` = 1e-12 not reported; ``free`` means min clearance ≥ −tol,
``tol`` = ``FREE_TOL`` = 1e-9 by default, so that paths running along ∂P (optimal paths
do) count as free.

Boundary-following segments (:class:`mwr.boundary_motion.BoundarySegment`, kind
``"B"``) are not primitives and are not handled here; :func:`path_clearance` raises
for them.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import _validate
from ..errors import InvalidInputError, InvalidParameterError
from ..path import Path, Segment
from .solve import _solve
from .tolerances import CONTACT_TOL, FREE_TOL, MIN_TOL  # noqa: F401
from .traces import Traces, _amounts, _kinds, _obstacles, _traces  # noqa: F401

# the private names of the module this package was split from, still importable from mwr.collision
from .branch_bound import _bb_contact, _bb_min, _lower_bound  # noqa: F401, E402
from .closed_form import _core, _disc_contact, _Poly, _Seg  # noqa: F401, E402
from .index import _PREPARED, _bounding, _prepared  # noqa: F401, E402
from .support_distance import _cell_lb, _direct_normal, _Smooth  # noqa: F401, E402
from .traces import _arc_frac, _norm, _trace_points, _trace_to_point  # noqa: F401, E402

__all__ = ["Clearance", "PathClearance", "BatchClearance", "segment_clearance", "path_clearance",
           "is_free", "segments_clearance", "batch_clearance", "FREE_TOL", "MIN_TOL", "CONTACT_TOL"]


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
        when the segment is free, and only obstacles that can come within r − tol of
        a segment are checked for it. The planner's collision checks use this.
    timings : dict, optional
        If given, seconds spent are added to it per obstacle kind (``"disc"``,
        ``"polygon"``, ``"ellipse"``, ...), under ``"setup"`` and under ``"index"``
        (the broad phase).

    Notes
    -----
    From a few tens of obstacles on, each segment is checked exactly only against the
    obstacles that a k-d tree over their bounding circles cannot rule out
    (:mod:`mwr.collision.index`, :mod:`mwr.collision.solve`); the results are those of
    checking every obstacle: the same minimum, place, obstacle and first contact (bit
    for bit) and the same ``free``.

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
    order = np.argsort(tr.kind, kind="stable")
    tr = tr.take(order)
    if timings is not None:
        timings["setup"] = timings.get("setup", 0.0) + time.perf_counter() - t0
    if not exact_min and contact:
        raise InvalidParameterError("exact_min", "False needs contact=False (first contacts need the exact minimum)")
    best, bf, bi, fc, ci = _solve(tr, obstacles, r, contact, timings, None if exact_min else r - tol)
    inv = np.empty(n, dtype=int)
    inv[order] = np.arange(n)
    best, bf, bi, fc, ci = best[inv], bf[inv], bi[inv], fc[inv], ci[inv]
    dur = tr.duration[inv]
    clearance = best - r
    at = bf * dur
    fc_t = np.where(np.isfinite(fc), fc * dur, np.nan)
    return BatchClearance(clearance, at, bf, bi, fc_t, ci, clearance >= -tol, dur)
