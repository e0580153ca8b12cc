"""Contact chains: the structure of optimal paths among obstacles (docs/theory.md, "Contact chains").

An optimal path is a chain ``q_I → c_1 → … → c_m → q_G`` of *contact events* ``c_k``
on the grown boundaries ∂P_j, joined by *free pieces* that are obstacle-free optima
between their end configurations (an RS(b)-shortest word, or an equal-cost loose path)
and collision-free. An event is

* ``"arc"`` — arrive at (γ(s), tangent heading), follow ∂P_j for the signed arc length
  ``ds`` (cost |ds|), leave at (γ(s + ds), tangent heading); parameters (s, s + ds);
* ``"touch"`` — an arc with ds = 0: a free motion grazes ∂P_j at γ(s) with the heading
  tangent there; parameter s;
* ``"rotation"`` — arrive at γ(s) with heading θ_a, rotate in place to θ_b (cost
  b|θ_b − θ_a|; a disc rotating in place never collides), leave; parameters
  (s, θ_a, θ_b). A cusp at a contact is a rotation with θ_a = θ_b. Either heading may be
  *pinned* to a tangent of ∂P_j at γ(s) (``pin_a``, ``pin_b`` = ±1, the heading class):
  the free piece then arrives (or leaves) tangentially, and the pinned heading is no
  longer a parameter. Pinning is how a constraint that is active at the optimum — the
  arriving piece grazing ∂P_j at the contact — becomes part of the combinatorics
  (:mod:`mwr.refine`).

A free piece is, by default, an obstacle-free optimum (its cost the RS distance); a
chain may instead fix the RS word of a piece (``Chain.words``: an index into
:data:`mwr.reeds_shepp.CANDIDATES` per piece, −1 for the shortest). A free piece of an
optimal path need only be a *local* optimum in C_free: where the shortest word between
its ends enters an obstacle (e.g. backs into the contact it arrives at), the optimal
path uses another extremal word, whose cost is then that word's closed-form cost.

A chain's cost is the sum of the events' costs and the costs of its free pieces,
so it is a function of the events' continuous parameters once its combinatorics (which
boundaries, which kinds, in which order) is fixed; :mod:`mwr.polish` minimises it.
:meth:`Chain.from_path` reads any planned path as a chain and :meth:`Chain.path` turns a
chain back into an exact :class:`~mwr.path.Path` (``None`` where a free piece has no
collision-free optimal word).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .boundary_motion import BoundarySegment
from .collision import FREE_TOL, batch_clearance
from .errors import InvalidInputError
from .loose import loose_paths
from .path import Path, Segment
from .reeds_shepp import CANDIDATES, candidate_costs, candidate_paths, free_distance, free_paths

__all__ = ["ContactEvent", "Chain", "segments_free", "free_piece_candidates"]

_ON_BOUNDARY = 1e-7          # a junction this close to ∂P_j is a contact (as in the planner's jump points)
_WORD_TOL = 1e-9            # primitives this short (in b) are ignored when a piece's word is identified
_TANGENT = 1e-6              # heading this close to a tangent heading (mod π) counts as tangent


@dataclass(frozen=True)
class ContactEvent:
    """One contact event of a chain (module docstring): ``kind`` "arc", "touch" or "rotation"."""

    kind: str
    obstacle: int
    s: float
    ds: float = 0.0                   # arc: signed arc length (> 0 counter-clockwise)
    heading_class: int = 1            # arc, touch: +1 on the CCW tangent, −1 on its opposite
    theta_a: float = math.nan         # rotation: heading on arrival (unwrapped)
    theta_b: float = math.nan         # rotation: heading on departure; θ_b − θ_a is the rotation
    pin_a: int = 0                    # rotation: 0 (θ_a free) or ±1 (θ_a on that tangent class at s)
    pin_b: int = 0

    def __post_init__(self):
        if self.kind not in ("arc", "touch", "rotation"):
            raise InvalidInputError("kind", f"must be 'arc', 'touch' or 'rotation', got {self.kind!r}")
        if self.kind != "rotation" and self.heading_class not in (1, -1):
            raise InvalidInputError("heading_class", f"must be +1 or -1, got {self.heading_class!r}")
        if self.pin_a not in (0, 1, -1) or self.pin_b not in (0, 1, -1) or (
                self.kind != "rotation" and (self.pin_a or self.pin_b)):
            raise InvalidInputError("pin_a/pin_b", "must be 0, +1 or -1, and only on a rotation")

    # --- the event's continuous parameters (what mwr.polish varies) ---------------------
    @property
    def params(self) -> tuple[float, ...]:
        if self.kind == "arc":
            return (self.s, self.s + self.ds)
        if self.kind == "touch":
            return (self.s,)
        return (self.s,) + ((self.theta_a,) if not self.pin_a else ()) + ((self.theta_b,) if not self.pin_b else ())

    def with_params(self, x, boundary=None) -> "ContactEvent":
        """The event with new parameters (a rotation with a pinned heading needs its ``boundary``)."""
        x = [float(v) for v in x]
        if self.kind == "arc":
            return replace(self, s=x[0], ds=x[1] - x[0])
        if self.kind == "touch":
            return replace(self, s=x[0])
        rest = iter(x[1:])
        ta = next(rest) if not self.pin_a else self.theta_a
        tb = next(rest) if not self.pin_b else self.theta_b
        if self.pin_a or self.pin_b:
            tangent = float(boundary.heading(x[0]))
            if self.pin_a:
                ta = _near(tangent + (0.0 if self.pin_a == 1 else math.pi), self.theta_a)
            if self.pin_b:
                tb = _near(tangent + (0.0 if self.pin_b == 1 else math.pi), self.theta_b)
        return replace(self, s=x[0], theta_a=ta, theta_b=tb)

    def pinned(self, pin_a: int, pin_b: int, boundary) -> "ContactEvent":
        """This rotation with its headings pinned to the given tangent classes (0: free, as they are)."""
        return replace(self, pin_a=pin_a, pin_b=pin_b).with_params(self.params[:1] + tuple(
            v for v, p in ((self.theta_a, pin_a), (self.theta_b, pin_b)) if not p), boundary)

    def cost(self, b: float) -> float:
        if self.kind == "rotation":
            return b * abs(self.theta_b - self.theta_a)
        return abs(self.ds)

    def ends(self, boundary) -> tuple[tuple, tuple]:
        """(arrival, departure) configurations on ``boundary`` (= scene.grown(obstacle))."""
        if self.kind == "rotation":
            _, x, y, _ = boundary._scalar(self.s)
            return (x, y, self.theta_a), (x, y, self.theta_b)
        turn = 0.0 if self.heading_class == 1 else math.pi
        th0, x0, y0, _ = boundary._scalar(self.s)
        a = (x0, y0, th0 + 0.5 * math.pi + turn)
        if self.ds == 0.0:
            return a, a
        th1, x1, y1, _ = boundary._scalar(self.s + self.ds)
        return a, (x1, y1, th1 + 0.5 * math.pi + turn)

    def piece(self, boundary, arrival, b: float) -> Path:
        """The event's own motion from ``arrival``: the boundary arc or the rotation (possibly empty)."""
        if self.kind == "rotation":
            segs = (Segment("P", self.theta_b - self.theta_a),) if self.theta_b != self.theta_a else ()
        elif self.ds != 0.0:
            segs = (BoundarySegment(boundary, self.s, self.ds, self.heading_class, self.obstacle),)
        else:
            segs = ()
        return Path(arrival, segs, b)

    def __str__(self) -> str:
        if self.kind == "rotation":
            return f"rotation@{self.obstacle}(s={self.s:.4f}, {self.theta_a:.4f}→{self.theta_b:.4f})"
        if self.kind == "touch":
            return f"touch@{self.obstacle}(s={self.s:.4f}, {'+' if self.heading_class == 1 else '-'})"
        return f"arc@{self.obstacle}(s={self.s:.4f}, ds={self.ds:+.4f}, {'+' if self.heading_class == 1 else '-'})"


@dataclass(frozen=True)
class Chain:
    """``start → events → goal``: contact events joined by obstacle-free optimal pieces (module docstring)."""

    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    events: tuple[ContactEvent, ...]
    words: tuple[int, ...] = ()       # per free piece: a CANDIDATES index, −1 the shortest word (() = all −1)

    def word_of(self, i: int) -> int:
        return self.words[i] if self.words else -1

    def ends(self, scene) -> list[tuple[tuple, tuple]]:
        """The free pieces' (from, to) configurations, start to goal (len(events) + 1 of them)."""
        pts = [self.start]
        for ev in self.events:
            a, d = ev.ends(scene.grown(ev.obstacle))
            pts += [a, d]
        pts.append(self.goal)
        return [(pts[2 * i], pts[2 * i + 1]) for i in range(len(pts) // 2)]

    def cost(self, scene) -> float:
        """Σ RS distances of the free pieces + Σ event costs (the chain's exact cost as a function of its parameters)."""
        b = scene.robot.b
        pairs = self.ends(scene)
        d = piece_costs(np.array([p for p, _ in pairs], dtype=float), np.array([q for _, q in pairs], dtype=float), b,
                        np.array([self.word_of(i) for i in range(len(pairs))]))
        return float(np.sum(d)) + sum(ev.cost(b) for ev in self.events)

    @property
    def params(self) -> np.ndarray:
        return np.array([v for ev in self.events for v in ev.params], dtype=float)

    def with_params(self, x, scene=None) -> "Chain":
        """The chain with new event parameters (``scene`` is needed where a rotation has a pinned heading)."""
        out, i = [], 0
        for ev in self.events:
            n = len(ev.params)
            out.append(ev.with_params(x[i:i + n], scene.grown(ev.obstacle) if scene is not None else None))
            i += n
        return replace(self, events=tuple(out))

    @property
    def kinds(self) -> str:
        """The combinatorics, e.g. ``"rotation@0 arc@1"``."""
        return " ".join(f"{ev.kind}@{ev.obstacle}" for ev in self.events)

    def path(self, scene, *, exhaustive: bool = True) -> Path | None:
        """The exact path of this chain, or ``None`` where some free piece has no free optimal word.

        Each free piece is the first collision-free one (by the exact check of
        :mod:`mwr.collision`) of :func:`free_piece_candidates`: the RS words whose cost
        equals the RS distance (to 1e-9 relative), then the loose paths of that cost.
        """
        b = scene.robot.b
        ends = self.ends(scene)
        fixed = [i for i in range(len(ends)) if self.word_of(i) >= 0]
        own = candidate_paths(np.array([ends[i][0] for i in fixed]), np.array([ends[i][1] for i in fixed]), b,
                              np.array([self.word_of(i) for i in fixed], dtype=int)) if fixed else []
        own = dict(zip(fixed, own))
        pieces = [([own[i].simplified(tol=0.0)] if own[i] is not None else []) if i in own
                  else free_piece_candidates(p, q, b, exhaustive=exhaustive) for i, (p, q) in enumerate(ends)]
        flat = [c for cs in pieces for c in cs]
        ok = segments_free(flat, scene)
        chosen, i = [], 0
        for cs in pieces:
            pick = next((c for c, f in zip(cs, ok[i:i + len(cs)]) if f), None)
            if pick is None:
                return None
            chosen.append(pick)
            i += len(cs)
        out = chosen[0]
        for ev, nxt in zip(self.events, chosen[1:]):
            out = out.concatenate(ev.piece(scene.grown(ev.obstacle), tuple(out.junctions[-1]), b), tol=1e-9)
            out = out.concatenate(nxt, tol=1e-9)
        return out.simplified(tol=0.0)

    @classmethod
    def from_path(cls, path: Path, scene) -> "Chain":
        """Read a planned path as a chain.

        Boundary segments are arc events; a rotation in place whose centre lies on ∂P_j
        (within 1e-7) is a rotation event; a junction of two free segments on ∂P_j is a
        touch where the heading is tangent and a zero rotation (a cusp at the contact)
        otherwise; a segment that grazes ∂P_j inside is cut there into a touch
        (:func:`mwr.graph.touches.split_at_touches`). Everything between events is a free
        piece. The chain's :meth:`cost` is at most the path's cost, with equality where
        every free piece is an obstacle-free optimum.
        """
        from .graph.touches import split_at_touches

        if scene.obstacles:
            path, _ = split_at_touches(path, scene.obstacles, scene.robot.r)
        q = path.junctions
        segs = path.segments
        events: list[ContactEvent] = []
        pieces: list[list] = [[]]                # each free piece's (start, segment) list
        after_event = True                       # q[0] is the start, not a contact
        for k, seg in enumerate(segs):
            if isinstance(seg, BoundarySegment):
                j = seg.obstacle if seg.obstacle is not None else scene.nearest_boundary(q[k])[0]
                events.append(ContactEvent("arc", int(j), float(seg.s0), float(seg.ds), int(seg.heading_class)))
                pieces.append([])
                after_event = True
                continue
            if seg.kind == "P" and scene.obstacles:
                j, dist = scene.nearest_boundary(q[k])
                if dist <= _ON_BOUNDARY:
                    s = float(scene.grown(j).nearest(np.array(q[k][:2]))[0])
                    events.append(ContactEvent("rotation", j, s, theta_a=float(q[k][2]),
                                               theta_b=float(q[k][2] + seg.amount)))
                    pieces.append([])
                    after_event = True
                    continue
            if not after_event:
                ev = _junction_event(q[k], scene)
                if ev is not None:
                    events.append(ev)
                    pieces.append([])
            pieces[-1].append((q[k], seg))
            after_event = False
        words = tuple(_word_index(piece, path.b) for piece in pieces)
        return cls(tuple(float(v) for v in path.start), tuple(float(v) for v in q[-1]), tuple(events),
                   words if any(w >= 0 for w in words) else ())

    def __str__(self) -> str:
        return "I → " + " → ".join(str(ev) for ev in self.events) + (" → " if self.events else "") + "G"


def piece_costs(frm: np.ndarray, to: np.ndarray, b: float, words: np.ndarray) -> np.ndarray:
    """Cost of each free piece: the RS distance for word −1, that candidate's cost otherwise (inf where absent)."""
    if not np.any(words >= 0):
        return np.asarray(free_distance(frm, to, b), dtype=float).reshape(-1)
    costs = candidate_costs(frm, to, b)
    best = np.nanmin(np.where(np.isnan(costs), np.inf, costs), axis=1)
    own = costs[np.arange(len(words)), np.maximum(words, 0)]
    return np.where(words >= 0, np.where(np.isnan(own), np.inf, own), best)


def _word_index(piece: list, b: float) -> int:
    """The candidate word a free piece of a planned path uses: −1 when it is a shortest word (or not a candidate)."""
    if not piece:
        return -1
    q0 = piece[0][0]
    segs = [seg for _, seg in piece]
    if any(not isinstance(g, Segment) or g.kind == "P" for g in segs):
        return -1
    p = Path(tuple(q0), tuple(segs), b)
    q1 = p.junctions[-1]
    d = float(free_distance(q0, q1, b))
    if p.cost <= d * (1 + 1e-9) + 1e-12 * b:
        return -1
    costs = candidate_costs(np.asarray(q0, dtype=float), np.asarray(q1, dtype=float), b)[0]
    # primitives of length ≤ _WORD_TOL·b are dropped on both sides: a candidate matching the piece "L S" may end
    # in a round-off turn (the R of "L S R" at ~1e-13 b), which an exact comparison would count as a third primitive
    sig = [(g.kind, g.amount) for g in p.simplified(tol=_WORD_TOL * b).segments]
    for k in np.argsort(np.where(np.isnan(costs), np.inf, costs)):
        if not np.isfinite(costs[k]) or costs[k] > p.cost * (1 + 1e-9) + 1e-12 * b:
            break
        cand = candidate_paths(np.asarray(q0, dtype=float), np.asarray(q1, dtype=float), b, np.array([k]))[0]
        if cand is None:
            continue
        cs = [(g.kind, g.amount) for g in cand.simplified(tol=_WORD_TOL * b).segments]
        if len(cs) == len(sig) and all(a == c and abs(x - y) <= 1e-9 * (1 + abs(y)) for (a, x), (c, y) in zip(cs, sig)):
            return int(k)
    return -1


def _near(angle: float, ref: float) -> float:
    """``angle`` + 2πk closest to ``ref`` (a pinned heading keeps the unwrapping of the one it replaces)."""
    return angle if not math.isfinite(ref) else ref + math.remainder(angle - ref, 2 * math.pi)


def _junction_event(q, scene) -> ContactEvent | None:
    """The contact at a junction of two free segments: a touch (tangent heading) or a cusp (zero rotation)."""
    if not scene.obstacles:
        return None
    j, dist = scene.nearest_boundary(q)
    if dist > _ON_BOUNDARY:
        return None
    g = scene.grown(j)
    s = float(g.nearest(np.array(q[:2]))[0])
    tau = float(g.heading(s))
    err = math.remainder(float(q[2]) - tau, 2 * math.pi)
    if abs(err) <= _TANGENT:
        return ContactEvent("touch", j, s, 0.0, 1)
    if abs(abs(err) - math.pi) <= _TANGENT:
        return ContactEvent("touch", j, s, 0.0, -1)
    return ContactEvent("rotation", j, s, theta_a=float(q[2]), theta_b=float(q[2]))


def free_piece_candidates(q0, q1, b: float, *, exhaustive: bool = True, tol: float = 1e-9) -> list[Path]:
    """The obstacle-free optimal paths from q0 to q1 that a chain may use, cheapest word first.

    Every RS word whose cost is within ``tol`` (relative) of the RS distance, then (with
    ``exhaustive``) the loose paths where b|Δθ| is that distance (:func:`mwr.loose.loose_paths`)
    that end at q1 to rounding (1e-12; the loose construction's own tolerance is 1e-9).
    """
    d = float(free_distance(q0, q1, b))
    cap = d * (1.0 + tol) + tol * b
    # tol 1e-15: free_paths drops segments below tol·b, and a dropped 1e-9 segment moves the end by as much
    out = [fp.path for fp in free_paths(q0, q1, b, max_cost=cap, tol=1e-15) if fp.cost <= cap]
    if exhaustive and d > 0.0:
        # loose members are built to a 1e-9 tolerance: keep only those that reach q1 to rounding
        end_tol = 1e-12 * (1.0 + abs(q1[0]) + abs(q1[1]))
        for p in loose_paths(q0, q1, b):
            e = p.junctions[-1]
            if (p.cost <= cap and abs(e[0] - q1[0]) <= end_tol and abs(e[1] - q1[1]) <= end_tol
                    and abs(math.remainder(e[2] - q1[2], 2 * math.pi)) <= end_tol):
                out.append(p)
    return out


def segments_free(paths: list[Path], scene) -> np.ndarray:
    """Whether each path's primitive segments are free: one batched exact check (:func:`mwr.collision.batch_clearance`).

    Boundary segments are free by construction (a point of ∂P_j is at distance r from O_j
    and, the grown obstacles being disjoint, farther than r from every other obstacle).
    """
    free = np.ones(len(paths), dtype=bool)
    if not paths or not scene.obstacles:
        return free
    starts, kinds, amounts, owner = [], [], [], []
    for i, p in enumerate(paths):
        q = p.junctions
        for k, seg in enumerate(p.segments):
            if isinstance(seg, Segment):
                starts.append(q[k])
                kinds.append(seg.kind)
                amounts.append(seg.amount)
                owner.append(i)
    if starts:
        res = batch_clearance(np.array(starts), kinds, np.array(amounts), scene.robot.b, scene.obstacles,
                              scene.robot.r, tol=FREE_TOL, contact=False, exact_min=False)
        free[np.asarray(owner)[~res.free]] = False
    return free
