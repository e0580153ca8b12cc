"""The planner's completeness stage: polish the families' chain, search the sampled chains, polish what they find.

After the edge families (:mod:`mwr.planner`) have produced a path of cost U:

1. the path is read as a contact chain (:meth:`mwr.chain.Chain.from_path`) and polished
   (:func:`mwr.polish.polish`): its events' parameters move to the stationary point of
   the exact chain cost, keeping the path collision-free;
1b. restarts from contacts: at every rotation in place at a contact, the families are run
   again from the configuration after the rotation to the goal and from the start to the
   configuration before it, and the joined paths polished — a contact that the families
   reach is then a terminal with every family of its own (the cheap partial step of the
   chain search);
2. the bounded chain search (:func:`mwr.chain_search.chain_search`) looks for a chain of
   sampled contact configurations cheaper than ``U·(1 + slack)``, with the polished
   chain's own contacts, the start's and goal's nearest boundary points and their swing
   contacts (:func:`_swing_contacts`) added to the samples (so that starts and goals right
   at an obstacle are resolved);
3. the chain it finds (if any) is polished;
4. steps 1b–3 are repeated from the new best path while a round improves it (at most 3
   rounds by default);
5. refinement: where the best chain or the terminals have rotation sites (rotations at a
   contact, terminals within 4b of an obstacle), steps 1b–4 run again with
   :data:`CONTACT_HEADINGS` further headings at those sites, and the search also returns up
   to :data:`ALTERNATIVES` further sampled chains that reach the goal through other last
   contacts below 2 % above the bound (:data:`EXPLORE`), which are polished too: sampling
   can leave the optimal chain's sampled neighbours above the bound while its polish is
   below it. After the plain rounds, not instead of them: a finer search can find a
   cheaper *sampled* chain whose polish is a dearer local minimum (adversarial scene 32:
   4.224820 with the fine headings from the start, 4.223533 this way);
6. constraint activation: where the best chain is not stationary (|∂J/∂x| > :data:`STATIONARY`)
   and a free piece of its path grazes an obstacle (:func:`_grazes`), a touch is inserted
   there and the chain polished (penalised) from :data:`TOUCH_SHIFTS` offsets of the touch,
   each result kept only where it is a chain of extremals (:func:`_extremal_pieces`:
   stationary, or every free piece satisfying the control law); if that improves the path,
   steps 1b–4 run once more from it;
6b. kink descent: where the best chain is still not stationary and has at most
   :data:`SAMPLED_MAX_PARAMS` parameters, its penalised polish with gradient sampling
   (:func:`mwr.polish.polish` with ``sampled=True``), kept on the same rule as a touch
   insertion (:func:`_extremal_pieces`). A chain can stop on an oblique kink of J — after
   a rotation at a contact, the next piece's word about to lose a turn while its shortest
   word would back into the contact — where every coordinate move climbs a wall of the
   valley (adversarial scene 97: |∂J/∂x| = 1.5 at 14.663875; the gradient-sampling polish
   follows the valley to 14.663380, the OCP's 14.663380 from the same combinatorics); if
   that improves the path, steps 1b–4 run once more from it;
6c. earlier local minima: where the best chain is still not stationary, the refinement
   (step 5) once more, its samples also at the contacts of every chain polished so far
   that came within :data:`EXPLORE` of the best (with their own headings, merged where
   within COALESCE·b of each other: :func:`_merged_samples`), and every
   sampled chain it finds polished also with its near-coincident events merged
   (:func:`_coalesced`: an arc to one sample, a hop of 1e-4 b, a touch at the next). The
   optimum's sampled neighbours can be the contacts of a local minimum that a restart has
   since undercut (adversarial scene 102: 6.940348 → 6.935812). Last, so that it can only
   improve the answer: with those samples from the start, scene 178's search finds a
   cheaper sampled chain whose polish is a dearer minimum (8.143111 against 8.126507;
   8.122523 this way);
7. with ``thorough``: the penalised polish of the best chain, steps 1b–4 again with every
   polish penalised (and the alternatives), and each event of the best chain dropped in turn
   and the rest polished (a contact the search or the families put in that the optimum no
   longer needs).

The cheapest free result is returned.

Every path this returns is an exact path (RS words, rotations, boundary arcs) that the
exact collision check passed; the planner verifies it once more.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from .certificate import Certificate, lemma_checks
from .chain import Chain, ContactEvent, piece_costs
from .chain_search import Resolution, chain_search
from .errors import MwrError
from .collision import batch_clearance
from .path import Path, Segment
from .polish import polish

__all__ = ["Completion", "complete"]


@dataclass(frozen=True)
class Completion:
    path: Path
    source: str
    families_cost: float
    polished_cost: float
    search: object                    # SearchResult or None
    chain: Chain
    gradient_norm: float
    resolution: Resolution | None
    timings: dict

    def certificate(self, jump_points) -> Certificate:
        """The plan's :class:`~mwr.certificate.Certificate`, with the lemma checks from its jump points."""
        s = self.search
        terr, lam, res, phi = lemma_checks(jump_points)
        return Certificate(
            families_cost=self.families_cost, polished_cost=self.polished_cost,
            search_cost=s.cost if s is not None else math.inf, final_cost=self.path.cost, source=self.source,
            resolution=self.resolution if s is not None else None, bound=s.bound if s is not None else math.nan,
            exhaustive=bool(s.exhaustive) if s is not None else False,
            configurations=s.nodes if s is not None else 0, tube=s.tube if s is not None else 0,
            expanded=s.expanded if s is not None else 0, checked=s.checked if s is not None else 0,
            chain=self.chain, gradient_norm=self.gradient_norm, max_tangent_error=terr, max_lambda3=lam,
            max_residual=res, max_abs_phi=phi)


CONTACT_HEADINGS = 64
"""Evenly spaced headings added at the search's rotation sites: the chain's rotation contacts and the terminals'
contacts (their nearest ∂P points and swing contacts). A rotation's exit heading is continuous; on the search's own
grid (16 headings, 22.5° apart) the chain "rotate at the contact, swing, join a boundary arc" can cost more than the
bound at every sampled exit heading although its polish is below it (adversarial scene 16: 4.381749 → 4.362101 at
64 headings, the OCP's optimum). At these few samples only, so the search's graph grows by 64 configurations per
site; and in the refinement rounds only (module docstring, step 5)."""


def _event_samples(ev: ContactEvent, fine: tuple = ()) -> list:
    """The search samples (obstacle, s, headings) at a contact event: a rotation's point with both its headings
    (and ``fine``), an arc's two ends, a touch's point."""
    if ev.kind == "rotation":
        return [(ev.obstacle, ev.s, (ev.theta_a, ev.theta_b) + fine)]
    if ev.kind == "arc":
        return [(ev.obstacle, ev.s, ()), (ev.obstacle, ev.s + ev.ds, ())]
    return [(ev.obstacle, ev.s, ())]


def _merged_samples(scene, samples: list, anchors: list) -> list:
    """The ``samples`` (obstacle, s, headings) not within COALESCE·b of an ``anchor`` or of each other.

    Where one is that close, its headings (those not within 1e-3 rad of one already there)
    join the nearer sample instead. The contacts of the chains polished so far (step 6c)
    are many polishes of the same few minima, a polishing tolerance apart (adversarial
    scene 102: 350 of them at 16 distinct points to 0.01 b); two samples that close are
    one contact to the search, and only give it near-coincident events to chain
    (:func:`_coalesced`).
    """
    b = scene.robot.b
    kept = [[j, float(s), list(h)] for j, s, h in anchors]
    n_anchor = len(kept)
    for j, s, heads in samples:
        length = scene.grown(j).length
        near = [k for k in kept if k[0] == j and abs(math.remainder(s - k[1], length)) < COALESCE * b]
        if not near:
            kept.append([j, float(s), list(heads)])
            continue
        k = min(near, key=lambda k: abs(math.remainder(s - k[1], length)))
        k[2] += [h for h in heads if all(abs(math.remainder(h - g, 2 * math.pi)) > 1e-3 for g in k[2])]
    return [(j, s, tuple(h)) for j, s, h in kept[n_anchor:]] + [
        (j, s, tuple(h)) for (j, s, h), (_, _, h0) in zip(kept[:n_anchor], anchors) if len(h) > len(h0)]


def _extra_samples(scene, chain: Chain, q0, q1, headings: int = 0, others=()) -> list:
    """Samples to add to the search: the chain's contacts (with their headings) and the terminals' nearest ∂P points.

    The rotation sites among them (the chain's rotations, the terminals' contacts) also get
    ``headings`` evenly spaced headings (the refinement rounds: :data:`CONTACT_HEADINGS`).
    The contacts of the ``others`` chains (earlier local minima, step 6c) are added with
    their own headings only, merged where they are within COALESCE·b of each other or of
    the samples above (:func:`_merged_samples`).
    """
    fine = tuple((2 * math.pi * np.arange(headings) / headings).tolist()) if headings else ()
    out = [x for e in chain.events for x in _event_samples(e, fine)]
    b = scene.robot.b
    r = scene.robot.r
    boxes = np.array([ob.bounding_box() for ob in scene.obstacles], dtype=float).reshape(-1, 4)
    for q in (q0, q1):
        # the distance to an obstacle's bounding box is at most its distance: only near boxes can be within 4b of ∂P
        dx = np.maximum(0.0, np.maximum(boxes[:, 0] - q[0], q[0] - boxes[:, 2]))
        dy = np.maximum(0.0, np.maximum(boxes[:, 1] - q[1], q[1] - boxes[:, 3]))
        for j in np.nonzero(np.hypot(dx, dy) - r <= 4 * b + 1e-6 * (1.0 + b))[0].tolist():
            g = scene.grown(j)
            s, m = g.nearest(np.array([q[:2]]))
            if float(m[0]) <= 4 * b:
                out.append((j, float(s[0]), (float(q[2]), float(q[2]) + math.pi) + fine))
                out += [(j, sc, (th, th + math.pi) + fine) for sc, th in _swing_contacts(g, q, b)]
    if others:
        out += _merged_samples(scene, [x for ch in others for e in ch.events for x in _event_samples(e)], out)
    return out


_SWING_GRID = 64           # pivot angles bracketing the circle's crossings of ∂P_j


def _swing_contacts(g, q, b: float) -> list:
    """Contacts one swing away from the terminal q: where the circle of radius b round either wheel of q crosses ∂P_j.

    A swing (one wheel still) keeps the centre on that circle with the heading tied to
    the position; a crossing c is a configuration (c, θ_c) of ∂P_j from which q is one
    swing away — the last contact of an arrival that rotates at a contact and then
    swings into the terminal. The crossings are bracketed on :data:`_SWING_GRID` angles
    and refined by brentq (xtol 1e-14); returns (s, θ_c) pairs. These are search samples,
    not a claim: two crossings within one bracket (a circle that barely dips into P_j)
    are missed, which leaves the search's graph smaller, never its answer wrong.
    """
    from scipy.optimize import brentq

    x, y, th = (float(v) for v in q)
    left = np.array([-math.sin(th), math.cos(th)])
    out = []
    for side in (1.0, -1.0):                       # pivot on the left (+) or the right (−) wheel
        w = np.array([x, y]) + side * b * left
        alpha = np.linspace(0.0, 2.0 * math.pi, _SWING_GRID + 1)

        def on_circle(a):
            a = np.atleast_1d(np.asarray(a, dtype=float))
            return np.column_stack([w[0] + b * np.cos(a), w[1] + b * np.sin(a)])

        f = g.signed_distance(on_circle(alpha))
        for i in np.nonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)[0].tolist():
            a = brentq(lambda t: float(g.signed_distance(on_circle(t))[0]), alpha[i], alpha[i + 1], xtol=1e-14)
            c = on_circle(a)[0]
            n = side * (w - c) / b                 # the left normal (−sin θ, cos θ) of the heading at c
            s_c, _ = g.nearest(c[None])
            out.append((float(s_c[0]), math.atan2(-n[0], n[1])))
    return out


EXPLORE = 0.02
"""The search runs on to 2 % above the bound, collecting :data:`ALTERNATIVES` further chains to polish."""
ALTERNATIVES = 2


def _drops(chain: Chain) -> list[Chain]:
    """The chain without each one of its events in turn (with the words of the pieces merged set free)."""
    out = []
    for i in range(len(chain.events)):
        words = ()
        if chain.words:
            w = list(chain.words)
            words = tuple(w[:i] + [-1] + w[i + 2:])
        out.append(replace(chain, events=chain.events[:i] + chain.events[i + 1:], words=words))
    return out


COALESCE = 1e-2
"""Neighbouring events on one obstacle joined by a free piece cheaper than COALESCE·b are merged (:func:`_coalesced`)."""


def _is_point(ev: ContactEvent, b: float) -> bool:
    """A touch, an arc of zero length or a rotation cheaper than COALESCE·b: an event that (nearly) only fixes a point."""
    if ev.kind == "rotation":
        return ev.cost(b) < COALESCE * b
    return ev.kind == "touch" or ev.ds == 0.0


def _coalesced(scene, chain: Chain) -> Chain | None:
    """The chain with near-coincident neighbouring events merged, or ``None`` where there are none.

    The chain search's samples include the contacts of earlier chains (:func:`_extra_samples`),
    a hair's breadth from its grid samples, so a sampled chain can run along an arc to one
    sample, hop by a free piece of length ~1e-4 b to the next and touch there, or rotate
    by zero just before an arc. Each such pair is one contact of the optimum; polished as
    two, the free piece between them sits on a kink of J (its word degenerates as it
    vanishes) and the polish stops there. Merged, a pair becomes one event that arrives where
    the first arrives and departs where the second departs: an arc absorbs a neighbouring
    point event (touch, zero arc, zero rotation) and a neighbouring arc of its tangent class;
    of two point events the first is kept. This only changes where a polish starts — its
    result is checked like any other.
    """
    b = scene.robot.b
    pairs = chain.ends(scene)
    gaps = piece_costs(np.array([p for p, _ in pairs], dtype=float), np.array([q for _, q in pairs], dtype=float), b,
                       np.full(len(pairs), -1))
    out: list = []
    for i, ev in enumerate(chain.events):
        a = out[-1] if out else None
        if a is not None and a.kind == ev.kind == "rotation" and a.obstacle == ev.obstacle and abs(
                math.remainder(ev.s - a.s, scene.grown(ev.obstacle).length)) <= 1e-9 * b:
            # two rotations at one point, joined by a free piece that only turns: one rotation
            turn = math.remainder(ev.theta_a - a.theta_b, 2 * math.pi)
            out[-1] = replace(a, theta_b=a.theta_b + turn + (ev.theta_b - ev.theta_a), pin_b=ev.pin_b)
            continue
        if a is None or a.obstacle != ev.obstacle or not gaps[i] < COALESCE * b:
            out.append(ev)
            continue
        # the merged event arrives where ``a`` arrives and departs where ``ev`` departs (on the arcs' own tangent class)
        gap = math.remainder(ev.s - (a.s + a.ds), scene.grown(ev.obstacle).length)
        same = ev.kind == "rotation" or a.kind == "rotation" or ev.heading_class == a.heading_class
        if _is_point(ev, b) and (a.kind != "arc" or same):
            if a.kind == "arc":
                out[-1] = replace(a, ds=a.ds + gap + ev.ds)
        elif _is_point(a, b) and ev.kind == "arc" and same:
            out[-1] = replace(ev, s=a.s, ds=ev.ds + gap)
        elif a.kind == ev.kind == "arc" and same:
            out[-1] = replace(a, ds=a.ds + gap + ev.ds)
        else:
            out.append(ev)
    if len(out) == len(chain.events):
        return None
    return replace(chain, events=tuple(out), words=())


GRAZE = 0.05
"""A free piece of the best path whose exact clearance to ∂P_j has an interior minimum below GRAZE·b grazes it."""
TOUCH_SHIFTS = (0.0, 0.25, -0.25, 0.5, -0.5)
"""Arc-length offsets (in b) of the inserted touch from the graze point, one polish each (:func:`_touch_insertions`)."""
MAX_GRAZES = 2
STATIONARY = 1e-6
"""|∂J/∂x| at or below which the best chain counts as stationary and no touch is inserted."""
SAMPLED_MAX_PARAMS = 16
"""Chains with more parameters skip the kink descent (step 6b): a step costs (n + 1)² + 2n evaluations of the
penalised cost (n + 1 sampled points with n differences each, and the centre's 2n), and chains that long are
boundary-hugging runs of tiny events (adversarial scene 172: about 100), not an oblique kink."""
INSERTED_STATIONARY = 1e-3
"""An inserted touch's polish with |∂J/∂x| at most this is kept; above it only where :func:`_extremal_pieces` holds."""
EXTREMAL_TOL = (1e-9, 1e-6, 1e-7)
"""(control-law residual, |φ| − 1, tangent error at jump points) within which :func:`_extremal_pieces` accepts a path."""


def _extremal_pieces(scene, pol) -> bool:
    """Whether an inserted touch's polish is a chain of extremals: stationary, or every free piece an extremal.

    The polish of a chain with an inserted touch can stop off stationarity for two reasons.
    On a kink of J, where a free piece's optimal word is about to change into one that
    enters the obstacle it leaves (adversarial scene 184: |∂J/∂x| = 3.7e-3 along the
    touch's s), the constraint binds at an instant and every free piece is still an
    extremal (residual of the control law (24) 3e-13, |φ| = 1): a path the PMP admits.
    Pulled back by the penalised descent to the last free point short of a further contact
    (random_scene(38, 3): |∂J/∂x| = 0.059), a free piece next to the touch is no extremal
    (residual 5.6e-2): a path cheaper than the best but one no optimum looks like, which
    the lemma checks reject. The second is refused: the checks are those of the plan's jump
    points (:func:`mwr.planner.jump_points`; docs/theory.md §3 and §4) within :data:`EXTREMAL_TOL`.
    Lemma 4 (λ3 = 0 where a tight piece leaves an arc tangentially) is not part of the rule:
    scene 184's kept result has |λ3| = 4.2e-2 at its arc's tangent end although ∂J/∂s there
    is 9e-6 (the binding direction is the touch's s). Why Lemma 4 fails next to a binding
    word change is open; the certificate reports |λ3| as measured.
    """
    if pol.gradient_norm <= INSERTED_STATIONARY:
        return True
    from .planner import jump_points        # the planner imports this module

    res_tol, phi_tol, tan_tol = EXTREMAL_TOL
    terr, _, res, phi = lemma_checks(jump_points(pol.path, scene))
    return terr <= tan_tol and res <= res_tol and not phi > 1.0 + phi_tol      # phi is NaN without free pieces


def _grazes(scene, path: Path, chain: Chain) -> list:
    """(piece index, obstacle, s, heading class) where a free piece of ``path`` grazes ∂P_j, closest first.

    A graze is an interior minimum of a primitive segment's exact clearance
    (:func:`mwr.collision.batch_clearance`) to one obstacle that is below GRAZE·b: a
    constraint the polish jams on (moving the chain would make the piece collide there), so
    the point where the optimum may carry a touch event. The piece is located by the cost
    of the path up to the graze against the chain's piece and event costs.
    """
    b, r = scene.robot.b, scene.robot.r
    q = path.junctions
    marks = path._cost_marks()
    prim = [k for k, seg in enumerate(path.segments) if isinstance(seg, Segment) and seg.kind != "P"]
    if not prim or not scene.obstacles:
        return []
    ends = chain.ends(scene)
    pc = piece_costs(np.array([a for a, _ in ends], dtype=float), np.array([z for _, z in ends], dtype=float), b,
                     np.array([chain.word_of(i) for i in range(len(ends))]))
    spans, c = [], 0.0
    for i, cost in enumerate(pc):
        spans.append((c, c + float(cost)))
        c += float(cost) + (chain.events[i].cost(b) if i < len(chain.events) else 0.0)
    starts = np.array([q[k] for k in prim], dtype=float)
    kinds = [path.segments[k].kind for k in prim]
    amounts = np.array([path.segments[k].amount for k in prim], dtype=float)
    out = []
    for j, ob in enumerate(scene.obstacles):
        res = batch_clearance(starts, kinds, amounts, b, [ob], r, contact=False)
        for k, m, f in zip(prim, res.min_clearance, res.fraction):
            if not (m <= GRAZE * b and 1e-9 < f < 1 - 1e-9):
                continue
            at = marks[k] + f * (marks[k + 1] - marks[k])
            # away from the piece's ends: there the clearance is the event's own contact
            piece = next((i for i, (a, z) in enumerate(spans) if a + 1e-3 * b < at < z - 1e-3 * b), None)
            if piece is None:
                continue
            pose = path.state_at_cost(np.array([at]))[0]
            g = scene.grown(j)
            sj = float(g.nearest(np.array([pose[:2]]))[0][0])
            cls = 1 if abs(math.remainder(float(pose[2]) - float(g.heading(sj)), 2 * math.pi)) < 0.5 * math.pi else -1
            out.append((float(m), piece, j, sj, cls))
    return [o[1:] for o in sorted(out)[:MAX_GRAZES]]


def _touch_insertions(scene, path: Path, chain: Chain) -> list[Chain]:
    """The chain with a touch inserted at each graze (:func:`_grazes`), at the offsets TOUCH_SHIFTS·b along ∂P_j.

    On adversarial scene 94 (a pocket) the plan's first piece grazes a wall that the OCP's
    optimum touches 0.42 b further on; the chain with a touch at the graze polishes to a
    nearby stationary point (5.847059), with the touch 0.25–0.5 b on to the OCP's (5.838510,
    the OCP 5.838487 within its bound): the offsets restart the polish in the neighbouring
    basins of the touch's position.
    """
    b = scene.robot.b
    out = []
    for piece, j, sj, cls in _grazes(scene, path, chain):
        words = ()
        if chain.words:
            w = list(chain.words)
            words = tuple(w[:piece] + [-1, -1] + w[piece + 1:])
        for shift in TOUCH_SHIFTS:
            ev = ContactEvent("touch", j, sj + shift * b, 0.0, cls)
            out.append(replace(chain, events=chain.events[:piece] + (ev,) + chain.events[piece:], words=words))
    return out


def _gain(best: Path) -> float:
    """A path replaces ``best`` only if cheaper by more than 1e-9 relative.

    Below that a "gain" is the families' own placement tolerance, or a step across a kink
    of the chain cost that trades an extremal departure (e.g. a loose piece leaving an
    arc) for a non-extremal one at the same cost: ties keep the families' path.
    """
    return best.cost - 1e-9 * (1.0 + best.cost)


def _restarts(scene, path: Path, q0, q1, families) -> list[Path]:
    """Paths through each contact rotation of ``path`` with the families re-run from/to the contact (step 1b)."""
    out = []
    q = path.junctions
    for k, seg in enumerate(path.segments):
        if not (isinstance(seg, Segment) and seg.kind == "P") or not scene.obstacles:
            continue
        if scene.nearest_boundary(q[k])[1] > 1e-7:
            continue
        # a restart is optional: a query the families cannot answer from a contact is skipped, never raised
        try:
            tail = families(tuple(q[k + 1]), q1)
            if tail is not None:
                out.append(Path(path.start, path.segments[:k + 1], path.b).concatenate(tail, tol=1e-9))
        except MwrError:
            pass
        try:
            lead = families(q0, tuple(q[k]))
            if lead is not None:
                out.append(lead.concatenate(Path(tuple(q[k]), path.segments[k:], path.b), tol=1e-9))
        except MwrError:
            pass
    return out


def complete(scene, path: Path, q0, q1, *, resolution: Resolution | None = Resolution(), slack: float = 0.0,
             families=None, max_expansions: int | None = None, rounds: int = 3, thorough: bool = False) -> Completion:
    """Steps 1–7 of the module docstring from the families' ``path``.

    ``families(qa, qb)`` returns the families' path between two configurations (or None),
    for the restarts of step 1b (skipped without it); ``resolution=None`` skips the search.
    Steps 1b–3 are repeated from the new best path while a round improves it (at most
    ``rounds``): a chain found by the search brings contacts of its own to restart from
    and to sample at. The last search run is the one the certificate reports (the
    refinement's, where it ran: the same resolution with more headings at the rotation
    sites). With ``thorough``, step 7 runs from the default answer — so a thorough answer
    is never dearer than the default one.
    """
    t0 = time.perf_counter()
    families_cost = path.cost
    chain0 = Chain.from_path(path, scene)
    pol0 = polish(chain0, scene)
    best, source, best_chain, grad = path, "families", chain0, pol0.gradient_norm
    if pol0.path is not None and pol0.path.cost < _gain(best):
        best, source, best_chain = pol0.path, "polish", pol0.chain
    polished = best.cost
    t1 = time.perf_counter()
    search = None
    t_restart = t_search = t_polish = 0.0

    pool: list = []

    def take(p, src, ch, gr):
        """Keep ``p`` if it is cheaper than the best by more than the gain threshold."""
        nonlocal best, source, best_chain, grad
        if p is not None and ch is not None:
            pool.append((p.cost, ch))
        if p is not None and p.cost < _gain(best):
            best, source, best_chain, grad = p, src, ch if ch is not None else Chain.from_path(p, scene), gr

    def take_extremal(pol, src):
        """Keep a polish that stopped off stationarity only where it is a chain of extremals (steps 6, 6b)."""
        if pol.path is not None and pol.path.cost < _gain(best) and _extremal_pieces(scene, pol):
            take(pol.path, src, pol.chain, pol.gradient_norm)

    def best_gradient() -> float:
        """|∂J/∂x| at the best chain (polished once where the best path was taken unpolished)."""
        nonlocal grad
        if math.isnan(grad):
            grad = polish(best_chain, scene).gradient_norm
        return grad

    def run_rounds(penalised: bool, headings: int = 0, undercut: bool = False) -> None:
        nonlocal search, t_restart, t_search, t_polish
        for _ in range(max(1, int(rounds))):
            before = best.cost
            ta = time.perf_counter()
            if families is not None:
                for cand in _restarts(scene, best, q0, q1, families):
                    pol = polish(Chain.from_path(cand, scene), scene, penalised=penalised)
                    take(cand, "restart", None, math.nan)
                    take(pol.path, "restart", pol.chain, pol.gradient_norm)
            tb = time.perf_counter()
            t_restart += tb - ta
            if resolution is None or not scene.obstacles:
                break
            # strictly cheaper sampled chains only: the best chain itself is among the samples (its contacts are added)
            bound = best.cost * (1.0 + slack) - 1e-9 * (1.0 + best.cost)
            search = chain_search(scene, q0, q1, bound=bound, resolution=resolution,
                                  extra=_extra_samples(scene, best_chain, q0, q1, headings, others=[
                                      ch for c, ch in pool if undercut and c < best.cost * (1.0 + EXPLORE)]),
                                  max_expansions=max_expansions, explore=bound * (1.0 + EXPLORE),
                                  alternatives=ALTERNATIVES if penalised or headings else 0)
            tc = time.perf_counter()
            t_search += tc - tb
            if search.path is not None:
                take(search.path, "chain search", search.chain, math.nan)
            for ch in ((search.chain,) if search.chain is not None else ()) + tuple(search.alternatives):
                for start in (ch, _coalesced(scene, ch) if undercut else None):
                    if start is not None:
                        pol = polish(start, scene, penalised=penalised)
                        take(pol.path, "chain search", pol.chain, pol.gradient_norm)
            t_polish += time.perf_counter() - tc
            if not best.cost < before - 1e-12 * (1.0 + before):
                break              # this round found nothing: its search certifies the answer at its resolution

    run_rounds(False)
    # refinement: the rounds again with CONTACT_HEADINGS at the rotation sites, where there are any (after the
    # plain rounds, whose answer it can only improve: a finer search may polish to a dearer local minimum first)
    # (a rotation site is a sample that got the extra headings: only those carry more than their own two)
    if resolution is not None and scene.obstacles and any(
            len(h) > 2 for _, _, h in _extra_samples(scene, best_chain, q0, q1, CONTACT_HEADINGS)):
        run_rounds(False, CONTACT_HEADINGS)
    # constraint activation: a touch where the best path grazes an obstacle, polished from a few positions
    # (only where the best chain is not stationary: a graze that binds holds the polish off its minimum)
    td = time.perf_counter()
    before = best.cost
    if best_gradient() > STATIONARY:
        for ch in _touch_insertions(scene, best, best_chain):
            take_extremal(polish(ch, scene, penalised=True), "touch insertion")
    # kink descent: gradient sampling along an oblique valley of J that the compass search cannot follow
    if grad > STATIONARY and 0 < len(best_chain.params) <= SAMPLED_MAX_PARAMS:
        take_extremal(polish(best_chain, scene, penalised=True, sampled=True), "kink descent")
    t_polish += time.perf_counter() - td
    if best.cost < before - 1e-12 * (1.0 + before):
        run_rounds(False)
    # earlier local minima: where the answer is still not stationary, the refinement once more with the contacts of
    # every chain polished so far within EXPLORE of it among the samples, and merged near-coincident events
    # (after everything above, so that it can only improve the answer: more samples can also polish to a dearer
    # minimum first, adversarial scene 178)
    if best_gradient() > STATIONARY and resolution is not None and scene.obstacles and len(pool) > 1:
        run_rounds(False, CONTACT_HEADINGS, undercut=True)
    if thorough:
        td = time.perf_counter()
        pol = polish(best_chain, scene, penalised=True)
        take(pol.path, source if source != "families" else "polish", pol.chain, pol.gradient_norm)
        t_polish += time.perf_counter() - td
        run_rounds(True, CONTACT_HEADINGS)
        # structural moves: a contact the polish left in place but that no longer carries the path is dropped
        td = time.perf_counter()
        for ch in _drops(best_chain):
            pol = polish(ch, scene, penalised=True)
            take(pol.path, "polish", pol.chain, pol.gradient_norm)
        t_polish += time.perf_counter() - td
    best_gradient()
    timings = {"polish": (t1 - t0) + t_polish, "restarts": t_restart, "chain_search": t_search}
    return Completion(best, source, families_cost, polished, search, best_chain, grad, resolution, timings)
