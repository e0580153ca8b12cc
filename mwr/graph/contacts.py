"""Contact edges (E8, beyond the paper's graph): drive into ∂P_j, rotate in place at the contact, go on.

Found by the OCP cross-check on the seed's Fig. 4 scene (a strip narrower than 2b): the
optimum there is ``L+ S+ R+ P- L-`` (2.7066891; uniform OCP 2.7066889 at N = 800) — a
tight piece, a rotation in place at a point where the robot's disc touches an
obstacle, and a swing to the goal. Rotation in place on ∂P is the boundary piece of a
loose path (seed Lemma 5), with the heading free; the seed's Lemma 6 ("a loose piece
makes the whole path loose") assumes a continuous costate, which such a contact breaks.

For a terminal q and each primitive that moves the centre — the swings about either
wheel in both senses and the straight in both gears — the first contact with ∂P_j is
the first root of m_j along the motion (bracketed on 256 samples, refined by false
position to |m_j| ≤ 1e-14·(1 + |q|); a motion that only grazes ∂P without entering it
is not detected). From the
contact point p three continuations are generated:

* rotate to a tangent heading of ∂P_j (either class, the shorter way) and stop at that
  boundary vertex, joined to the graph by E4 and by every RS word to the other terminal;
* rotate by δ and take RS word w straight to the other terminal, δ a local minimum of
  b|δ| + F_w (:func:`_rotate_then_word`);
* rotate, then one swing reaching some ∂P_k tangentially (:func:`_tangent_swings`) —
  the tail grazing an obstacle, which is what binds on Fig. 4 — and from that vertex
  every RS word to the other terminal.

All candidates are checked for collision by the planner.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..geometry.boundary import GrownBoundary
from ..path import Path, Segment, wrap_angle
from ..reeds_shepp import candidate_costs, candidate_path, free_paths
from .edges import Candidate, Vertex
from .jumps import _amounts_of, _costs_of, _illinois, _lowest, refine_minima

__all__ = ["first_contacts", "contact_edges"]

_SAMPLES = 256


def first_contacts(q, bj: GrownBoundary, b: float) -> list[Segment]:
    """Segments from q that end where the robot first touches ∂P_j (module docstring).

    The motions are the swings about the left and the right wheel (centre moving CCW,
    then CW, about the pivot) and the straight forwards and backwards, in that order. A
    swing whose pivot w has m_j(w) > b cannot reach ∂P_j (its centre stays at distance b
    from w), nor a straight whose line misses P_j (a support-function test): those are
    not sampled. The others are sampled together (one signed-distance call), and the
    first sign change of each is refined by :func:`~mwr.graph.jumps._illinois` to
    |m| ≤ 1e-14·(1 + |q|∞) or a bracket of 4 ulp.
    """
    x, y, th = (float(v) for v in q)
    p = np.array([x, y])
    n = np.array([-math.sin(th), math.cos(th)])
    u = np.array([math.cos(th), math.sin(th)])
    motions = []                # (kind, pivot or None, start angle (swings) or gear (straights), parameter grid)
    for kind, side in (("L", 1.0), ("R", -1.0)):
        w = p + side * b * n
        if float(bj.signed_distance(w)) > b:
            continue
        phi0 = math.atan2(y - w[1], x - w[0])
        for sense in (1.0, -1.0):                      # centre moving CCW or CW about the pivot
            grid = np.r_[phi0 + sense * 1e-12, phi0 + sense * np.linspace(0.0, 2.0 * math.pi, _SAMPLES + 1)[1:]]
            motions.append((kind, w, phi0, grid))
    h_plus = float(bj.shape.support(th + 0.5 * math.pi)) + bj.r      # P_j's extent along ±n
    h_minus = float(bj.shape.support(th - 0.5 * math.pi)) + bj.r
    if n @ p <= h_plus and -(n @ p) <= h_minus:
        far = float(np.max(np.hypot(*(bj.point(np.linspace(0, bj.length, 64)) - p).T)))
        for gear in (1.0, -1.0):
            motions.append(("S", None, gear, np.linspace(0.0, far, _SAMPLES + 1) + 1e-12))
    if not motions:
        return []

    def points(t, k):
        out = np.empty((len(t), 2))
        for m in np.unique(k):
            at = k == m
            kind, w, c, _ = motions[m]
            if kind == "S":
                out[at] = p + np.outer(c * t[at], u)
            else:
                out[at] = w + b * np.column_stack([np.cos(t[at]), np.sin(t[at])])
        return out

    grids = np.array([g for *_, g in motions])
    k_all = np.repeat(np.arange(len(motions)), grids.shape[1])
    v = bj.signed_distance(points(grids.ravel(), k_all)).reshape(grids.shape)
    cross = (v[:, :-1] > 0) & (v[:, 1:] <= 0)
    have = np.nonzero(cross.any(axis=1))[0]
    if not len(have):
        return []
    i = np.argmax(cross[have], axis=1)
    a, z = grids[have, i], grids[have, i + 1]
    fa, fz = v[have, i], v[have, i + 1]
    up = a < z                                     # the CW swings run down in angle
    lo, hi, flo, fhi = np.where(up, a, z), np.where(up, z, a), np.where(up, fa, fz), np.where(up, fz, fa)

    def f(t, rows):
        return bj.signed_distance(points(t, have[rows]))

    root, _ = _illinois(f, lo, hi, flo, fhi, zero=1e-14 * (1.0 + float(np.max(np.abs(p)))))
    out = []
    for m, t in zip(have, root):
        kind, w, c, _ = motions[m]
        if kind == "S":
            out.append(Segment("S", c * float(t)))
        else:
            turn = float(t) - c                        # CCW about a left pivot is forward
            out.append(Segment(kind, turn if kind == "L" else -turn))
    return out


def contact_edges(name: str, q, j: int, bj: GrownBoundary, b: float, other=None, boundaries=(),
                  bound: float = math.inf) -> list[Candidate]:
    """Candidates q → (first contact with ∂P_j, then rotation in place to a tangent heading).

    With ``other`` = (name, configuration) of the other terminal, every RS word from each
    contact vertex to it is returned as well (family "E8"), oriented vertex → other, unless
    a path through the vertex and the word must cost more than ``bound`` (at least the
    straight distance from q to the vertex plus the word); and
    the direct paths q → contact → rotation → RS word → other of :func:`_rotate_then_word`
    (``bound`` goes to it); for every (k, ∂P_k) of ``boundaries``, the paths q → contact →
    rotation → one swing tangent to ∂P_k of :func:`_tangent_swings`, ending at a vertex,
    with the RS words from that vertex to the other terminal. A contact from which no
    path to the other terminal can beat ``bound`` (its cost plus the straight distance
    on) gives nothing.
    """
    out = []
    for seg in first_contacts(q, bj, b):
        path = Path(tuple(float(v) for v in q), (seg,), b)
        e = path.end
        if other is not None and seg.cost(b) + math.hypot(e[0] - other[1][0], e[1] - other[1][1]) > bound:
            continue                  # every continuation to the other terminal is at least the straight distance
        s, _ = bj.nearest(np.array(e[:2]))
        s = float(s)
        tau = float(bj.heading(s))
        for c in (1, -1):
            turn = wrap_angle(tau + (0.0 if c == 1 else math.pi) - e[2])
            full = Path(path.start, (seg, Segment("P", turn)), b).simplified(tol=1e-12)
            v = Vertex(j, round(s, 12), c)
            out.append(Candidate(name, v, full, "E8"))
            if other is not None:
                p = bj.point(s)
                cfg = (float(p[0]), float(p[1]), tau + (0.0 if c == 1 else math.pi))
                lead = math.hypot(p[0] - q[0], p[1] - q[1])          # any path through v costs at least this to v
                out.extend(Candidate(v, other[0], fp.path, "E8")
                           for fp in free_paths(cfg, other[1], b, max_cost=bound - lead) if lead + fp.cost <= bound)
        if other is not None:
            for tail in _rotate_then_word(e, other[1], b, bound - seg.cost(b)):
                out.append(Candidate(name, other[0], Path(path.start, (seg,) + tail.segments, b).simplified(tol=1e-12),
                                     "E8"))
        for k, bk in boundaries:
            for tail, vertex in _tangent_swings(e, k, bk, b):
                out.append(Candidate(name, vertex, Path(path.start, (seg,) + tail.segments, b).simplified(tol=1e-12),
                                     "E8"))
                if other is not None:
                    lead = math.hypot(tail.end[0] - q[0], tail.end[1] - q[1])
                    out.extend(Candidate(vertex, other[0], fp.path, "E8")
                               for fp in free_paths(tail.end, other[1], b, max_cost=bound - lead)
                               if lead + fp.cost <= bound)
    return out


def _tangent_swings(q, k: int, bk: GrownBoundary, b: float) -> list[tuple[Path, Vertex]]:
    """From position q (any heading): rotate in place, then one swing that reaches ∂P_k tangentially.

    The swing's centre circle (radius b about a pivot w with |w − p| = b) is tangent to
    ∂P_k iff m_k(w) = b (it cannot contain ∂P_k: curvature ≤ 1/r < 1/b); the pivots are
    the roots on the circle |w − p| = b, bracketed on 256 samples and refined by Brent to
    1e-14. For each pivot, both wheels and both senses round the pivot to the tangency
    point T are built (the collision check keeps the free ones); the vertex is T with
    its tangent class. The rotation is the shorter way round. Where m_k(p) > 2b no pivot
    qualifies, and nothing is sampled.
    """
    x, y, th = (float(v) for v in q)
    p = np.array([x, y])
    if float(bk.signed_distance(p)) > 2.0 * b:      # then m_k(w) > b on the whole circle |w − p| = b
        return []
    ang = np.linspace(0.0, 2.0 * math.pi, _SAMPLES + 1)

    def m(a):
        return bk.signed_distance(p + b * np.column_stack([np.cos(a), np.sin(a)])) - b

    v = m(ang)
    out = []
    for i in np.nonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0)[0]:
        a = brentq(lambda z: float(m(np.array([z]))[0]), ang[i], ang[i + 1], xtol=1e-14, rtol=1e-15)
        w = p + b * np.array([math.cos(a), math.sin(a)])
        t, _ = bk.nearest(w)
        t = float(t)
        tp = bk.point(t)
        for kind, side in (("L", 1.0), ("R", -1.0)):       # pivot on the left (L) or right (R) of the heading
            # heading at p with w on its left (L) or right (R): w − p = side·b·n(heading)
            heading = math.atan2(w[1] - p[1], w[0] - p[0]) - side * 0.5 * math.pi
            turn = wrap_angle(heading - th)
            phi0 = math.atan2(p[1] - w[1], p[0] - w[0])
            phi1 = math.atan2(tp[1] - w[1], tp[0] - w[0])
            for sense in (1.0, -1.0):                      # centre CCW or CW about the pivot
                delta = sense * ((sense * (phi1 - phi0)) % (2.0 * math.pi))
                amount = delta if kind == "L" else -delta
                path = Path((x, y, th), (Segment("P", turn), Segment(kind, amount)), b)
                e = path.end
                tau = float(bk.heading(t))
                if abs(math.sin(e[2] - tau)) > 1e-7 or math.hypot(e[0] - tp[0], e[1] - tp[1]) > 1e-9:
                    continue
                c = 1 if math.cos(e[2] - tau) > 0 else -1
                out.append((path, Vertex(k, round(t, 12), c)))
    return out


def _rotate_then_word(q, target, b: float, bound: float = math.inf, n: int = 128) -> list[Path]:
    """Rotations in place at q by δ followed by an RS word to ``target`` (local minima in δ).

    ``g_w(δ) = b|δ| + F_w((x, y, θ + δ), target)`` for each of the 44 candidates w,
    bracketed on n values of δ ∈ [−π, π) (grid values ≤ ``bound`` only) and refined by
    :func:`~mwr.graph.jumps.refine_minima` to 1e-12 (Brent's method; minima on a kink —
    a vanishing segment of w, or δ = 0 — solved directly). Where the optimum of a tail is
    constrained instead (it grazes an obstacle), :func:`_tangent_swings` builds it.
    """
    x, y, th = (float(v) for v in q)
    target = np.asarray(target, dtype=float)
    h = 2 * math.pi / n
    d = -math.pi + h * np.arange(n)

    def configs(delta):
        return np.column_stack([np.full(len(delta), x), np.full(len(delta), y), th + delta])

    def build(delta, words):
        out = []
        for dk, wk in zip(delta, words):
            try:
                word = candidate_path(int(wk), target, (x, y, th + float(dk)), b).reversed()
            except ValueError:                       # the word does not exist there
                continue
            out.append(Path((x, y, th), (Segment("P", float(dk)),) + word.segments, b))
        return out

    cost = candidate_costs(target, configs(d), b) + b * np.abs(d)[:, None]
    cost[~np.isfinite(cost)] = np.inf
    result: list[Path] = []
    i, w = np.nonzero((cost[1:-1] < cost[:-2]) & (cost[1:-1] <= cost[2:]) & (cost[1:-1] <= bound))
    i = i + 1
    if len(i):
        def g(z, rows):
            return _costs_of(w[rows], target, configs(z), b) + b * np.abs(z)

        def amounts(z, rows):
            return _amounts_of(w[rows], target, configs(z), b)

        lower = cost[i - 1, w] <= cost[i + 1, w]        # Brent starts from the parabola through the grid values
        start = (d[i], cost[i, w], np.where(lower, d[i] - h, d[i] + h), np.where(lower, cost[i - 1, w], cost[i + 1, w]),
                 np.where(lower, d[i] + h, d[i] - h), np.where(lower, cost[i + 1, w], cost[i - 1, w]))
        star, _ = refine_minima(g, amounts, d[i] - h, d[i] + h, 1e-12, _no_rotation, start)
        result += build(star, w)
    return result


def _no_rotation(g, rows, a, z, tol):
    """The kink of b|δ| at δ = 0 where a bracket holds it: the ``corners`` of :func:`~mwr.graph.jumps.refine_minima`."""
    inside = (a < 0.0) & (z > 0.0)
    accept = np.zeros(len(rows), dtype=bool)
    k = np.nonzero(inside)[0]
    if k.size:
        accept[k[_lowest(g, rows[k], np.zeros(k.size), a[k], z[k], tol[k])]] = True
    return accept, np.zeros(len(rows))
