"""The phase-structured transcription: one phase per segment of a given Path, free phase durations
(docs/theory.md, "The numerical counterpart").

A primitive segment (S, P, L, R of docs/theory.md, "Model and cost") is a phase with its wheel speeds held at
their saturated values (u1, u2) ∈ {0, ±1}² and a free duration τ_j ≥ 0. With constant
wheels the flow is closed form (a translation, or a rotation about a pivot on the axle
at offset ρ = 0, ±b), so the phase end state is exact in τ_j — no integration error:

    S: (x + g τ cos θ, y + g τ sin θ, θ)               g = ±1 the gear
    P, L, R: θ' = θ + δ,  (x, y)' = (x, y) + ρ·2 sin(δ/2)·(cos, sin)(θ + δ/2),
             δ = ω τ,  ω = (u2 − u1)/(2b)

Cost rate (|u1| + |u2|)/2: 1 for S and P, 1/2 for swings.

A boundary piece (kind "B", :mod:`mwr.boundary_motion`) follows ∂P_j at full speed with
the heading tangent (Lemma 3); its cost is the arc length |Δs| (docs/theory.md, "Jump points and the paper's lemmas"). Its phase
has two free variables, the entry and the exit position on ∂P_j, each on the boundary
piece of ∂P_j (arc, edge or smooth curve) that holds it in the seed:

* on an edge: the distance t along it; point p₀ + t d, heading fixed, s = s₀ + t;
* elsewhere: the outward normal angle ν, with the local support function h_a of O there
  (:mod:`ocp.shapes_casadi`, the maximising support point fixed): point
  p(ν) = h_a u + h_a' u' + r u, heading ν + π/2 (+π for the opposite class), and
  s(ν) − s(ν_ref) = h_a'(ν) − h_a'(ν_ref) + ∫_{ν_ref}^{ν} h_a + r (ν − ν_ref)
  (mwr/geometry/boundary.py), the integral by 20-point Gauss–Legendre in CasADi
  (approximate to ~1e-15 for the small moves of ν around the seed).

Continuity of the state chains the phases; start and goal are fixed (goal heading with the
seed's winding). The obstacle constraints m ≥ 0 of :mod:`ocp.shapes_casadi` are imposed at
``samples`` interior points of every primitive phase. The optimum, with exact switch
times, must equal the graph cost to rounding when the graph path is right.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from mwr.boundary_motion import BoundarySegment
from mwr.collision import segment_clearance
from mwr.path import Path, Segment, _PIVOT
from mwr.scene import Scene

from . import validate as _v
from .errors import OcpInputError
from .shapes_casadi import casadi_support, initial_angles, point_constraints, scene_supports

__all__ = ["PhaseOCP", "PhaseResult", "solve_phase", "PHASE_IPOPT"]

PHASE_IPOPT = {"tol": 1e-12, "acceptable_tol": 1e-9, "max_iter": 500, "print_level": 0, "sb": "yes"}
"""IPOPT options of the phase NLP unless overridden."""

_GL_X, _GL_W = np.polynomial.legendre.leggauss(20)
_RATE = {"S": 1.0, "P": 1.0, "L": 0.5, "R": 0.5}        # cost per unit time at full wheel speed


@dataclass
class PhaseResult:
    """Outcome of the phase NLP: ``status``/``success`` from IPOPT, the cost, the re-built path.

    ``durations`` are the phase durations at full wheel speed, ``switch_times`` their
    cumulative sums; ``path`` is the seed's word with the optimised amounts;
    ``contacts`` lists (obstacle, entry point, exit point) of every boundary phase.
    """

    status: str
    success: bool
    cost: float
    path: Path | None
    durations: np.ndarray
    switch_times: np.ndarray
    contacts: list
    iterations: int
    solve_time: float
    build_time: float
    max_violation: float
    problem: "PhaseOCP" = field(repr=False)
    rounds: int = 1
    samples: int = 0
    verified: bool = False
    collision: str = ""

    def __str__(self) -> str:
        return (f"phase OCP ({len(self.durations)} phases): {self.status} cost={self.cost:.12g} "
                f"iters={self.iterations} solve={self.solve_time:.3f}s")


def _primitive_end(q, kind: str, wheels, tau, b: float):
    x, y, th = q[0], q[1], q[2]
    u1, u2 = wheels
    if kind == "S":
        g = u1
        return ca.vertcat(x + g * tau * ca.cos(th), y + g * tau * ca.sin(th), th), th
    omega = (u2 - u1) / (2.0 * b)
    rho = _PIVOT[kind] * b
    d = omega * tau
    mid = th + 0.5 * d
    s = 2.0 * ca.sin(0.5 * d)
    return ca.vertcat(x + rho * s * ca.cos(mid), y + rho * s * ca.sin(mid), th + d), mid


class _BoundaryEnd:
    """Symbolic entry or exit of a boundary phase (module docstring): point, heading and s − s_ref in one variable."""

    def __init__(self, boundary, shape, s_ref: float, inward: float, heading_ref: float, heading_class: int, name: str):
        self.boundary = boundary
        self.s_ref = float(s_ref)
        r = boundary.r
        probe = s_ref + inward * 1e-9 * max(1.0, boundary.length)
        kappa = float(boundary.curvature(probe))
        nu_probe = float(boundary.normal_at(probe))       # the piece's normal just inside the travelled part
        nu_ref = nu_probe + math.remainder(float(boundary.normal_at(s_ref)) - nu_probe, 2 * math.pi)
        self.var = ca.SX.sym(name)
        v = self.var
        p_ref = np.asarray(boundary.point(s_ref), dtype=float)
        offset = 0.0 if heading_class == 1 else math.pi
        if kappa == 0.0:                                  # an edge of ∂P (grown polygon side)
            self.kind = "flat"
            tangent = nu_probe + 0.5 * math.pi
            self.point = ca.vertcat(p_ref[0] + v * math.cos(tangent), p_ref[1] + v * math.sin(tangent))
            base = tangent + offset
            self.heading = base + 2 * math.pi * round((heading_ref - base) / (2 * math.pi)) + 0 * v
            self.ds = v
            self.x0 = 0.0
        else:
            self.kind = "curve"
            sup = casadi_support(shape, "obstacle")
            w = sup.points[int(np.argmax(sup.points @ np.array([math.cos(nu_probe), math.sin(nu_probe)])))]

            def h(a):
                c, s = ca.cos(a), ca.sin(a)
                return sup.const + sup.smooth_part(c, s) + float(w[0]) * c + float(w[1]) * s

            a = ca.SX.sym("a")
            hf = ca.Function("h", [a], [h(a)])
            dh = ca.Function("dh", [a], [ca.jacobian(h(a), a)])
            hv, dhv = hf(v), dh(v)
            p = ca.vertcat(hv * ca.cos(v) - dhv * ca.sin(v) + r * ca.cos(v),
                           hv * ca.sin(v) + dhv * ca.cos(v) + r * ca.sin(v))
            self.point = p
            half = 0.5 * (v - nu_ref)
            mid = 0.5 * (v + nu_ref)
            integral = half * sum(float(wi) * hf(mid + half * float(xi)) for xi, wi in zip(_GL_X, _GL_W))
            self.ds = dhv - float(dh(nu_ref)) + integral + r * (v - nu_ref)
            base = nu_ref + 0.5 * math.pi + offset
            k = round((heading_ref - base) / (2 * math.pi))
            self.heading = v + 0.5 * math.pi + offset + 2 * math.pi * k
            self.x0 = nu_ref
            # the seed point from the symbolic form should be the boundary's own
            gap = float(np.max(np.abs(np.array(ca.Function("p", [v], [p])(nu_ref)).ravel() - p_ref)))
            if gap > 1e-7 * max(1.0, float(np.max(np.abs(p_ref)))):
                raise OcpInputError(name, f"seed position on the boundary is not reproduced by the support form "
                                          f"(gap {gap:.3g})")
        self.state = ca.vertcat(self.point, self.heading)


class PhaseOCP:
    """The phase NLP for the word of ``path`` in ``scene`` (module docstring).

    Parameters
    ----------
    scene : mwr.Scene
    path : mwr.Path
        Seed and word: S/P/L/R segments and boundary pieces (kind "B").
    samples : int
        Interior points per primitive phase where m ≥ 0 is imposed (default 8).
    ipopt_options : dict, optional
        Merged over :data:`PHASE_IPOPT`.
    min_amount : float
        Primitive segments with |amount| ≤ min_amount are dropped first (``Path.simplified``):
        a phase of near-zero length sits on its bound τ ≥ 0 and made IPOPT report local
        infeasibility (seen on a planner path with a 1.4e-6 rad swing before a boundary piece).
        The seed then misses continuity by up to that amount; IPOPT restores it.
    """

    def __init__(self, scene: Scene, path: Path, *, samples: int = 8, ipopt_options=None, check_free: bool = True,
                 min_amount: float = 1e-5, extra_samples: dict | None = None):
        t0 = time.perf_counter()
        self.scene = scene = _v.check_scene(scene)
        path = _v.check_path(path, scene)
        if check_free:
            _v.check_free(path, scene)
        self.original_path = path
        self.path = path = path.simplified(tol=min_amount)
        self.samples = _v.check_N(samples + 1, "samples + 1") - 1 if samples else 0
        extra = dict(extra_samples or {})
        b, r = scene.robot.b, scene.robot.r
        opts = dict(PHASE_IPOPT)
        opts.update(ipopt_options or {})
        self.ipopt_options = opts
        q = path.junctions
        q[0] = self.original_path.junctions[0]
        self.phases = []                      # per segment: dict
        w, w0, lbw, ubw = [], [], [], []
        g, lbg, ubg = [], [], []
        cost = 0
        state = ca.DM(q[0])
        states = [state]
        supports = scene_supports(scene) if scene.obstacles else []
        sample_pts = []                       # (x, y) symbolic, numeric seed point
        for k, seg in enumerate(path.segments):
            if isinstance(seg, Segment):
                tau = ca.SX.sym(f"tau{k}")
                w.append(tau)
                w0.append(seg.duration(b))
                lbw.append(0.0)
                ubw.append(np.inf)
                nxt, _ = _primitive_end(state, seg.kind, seg.wheels, tau, b)
                cost = cost + _RATE[seg.kind] * tau
                self.phases.append({"kind": seg.kind, "wheels": seg.wheels, "var": tau})
                if (self.samples or extra.get(k)) and supports:
                    fracs = [(i + 0.5) / self.samples for i in range(self.samples)] + list(extra.get(k, ()))
                    for f in fracs:
                        ps, _ = _primitive_end(state, seg.kind, seg.wheels, tau * f, b)
                        seedq = Path(tuple(q[k]), (seg,), b).state_at(f * seg.duration(b))
                        sample_pts.append((ps, np.asarray(seedq)))
                state = nxt
            elif isinstance(seg, BoundarySegment):
                j = seg.obstacle if seg.obstacle is not None else _which(scene, seg)
                shape = scene.obstacles[j]
                sgn = 1.0 if seg.ds >= 0 else -1.0
                ent = _BoundaryEnd(seg.boundary, shape, seg.s0, sgn, float(q[k][2]), seg.heading_class, f"enter{k}")
                ext = _BoundaryEnd(seg.boundary, shape, seg.s1, -sgn, float(q[k + 1][2]), seg.heading_class, f"exit{k}")
                for e in (ent, ext):
                    w.append(e.var)
                    w0.append(e.x0)
                    lbw.append(-np.inf)
                    ubw.append(np.inf)
                g.append(state - ent.state)
                lbg += [0.0] * 3
                ubg += [0.0] * 3
                ds = seg.ds + ext.ds - ent.ds                      # signed arc length travelled
                cost = cost + sgn * ds
                g.append(sgn * ds)                                 # the phase runs forward in its sense
                lbg.append(0.0)
                ubg.append(np.inf)
                self.phases.append({"kind": "B", "segment": seg, "enter": ent, "exit": ext, "obstacle": j, "ds": ds})
                state = ext.state
            else:
                raise OcpInputError(f"path.segments[{k}]", f"kind {getattr(seg, 'kind', '?')!r} is not supported")
            states.append(state)
        goal = np.array(self.original_path.junctions[-1], dtype=float)     # not the simplified path's end
        g.append(state - ca.DM(goal))
        lbg += [0.0] * 3
        ubg += [0.0] * 3
        n_eq = len(lbg)
        for ps, seedq in sample_pts:
            for j, (sup, disc) in enumerate(supports):
                a = None
                if not disc:
                    a = ca.SX.sym("alpha")
                    w.append(a)
                    w0.append(float(initial_angles(scene.obstacles[j], seedq[None, :2])[0]))
                    lbw.append(-np.inf)
                    ubw.append(np.inf)
                for expr in point_constraints(sup, disc, ps[0], ps[1], a, r):
                    g.append(expr)
                    lbg.append(0.0)
                    ubg.append(np.inf)
        self.n_equalities = n_eq
        self.w = ca.vertcat(*w)
        self.w0 = np.array(w0, dtype=float)
        self.lbw, self.ubw = np.array(lbw), np.array(ubw)
        self.g = ca.vertcat(*g)
        self.lbg, self.ubg = np.array(lbg), np.array(ubg)
        self.cost = cost
        self._states = ca.Function("states", [self.w], [ca.horzcat(*states)])
        self._ds = [ca.Function("ds", [self.w], [p["ds"]]) for p in self.phases if p["kind"] == "B"]
        self.solver = ca.nlpsol("phase_ocp", "ipopt", {"x": self.w, "f": cost, "g": self.g},
                                {"ipopt": opts, "print_time": False})
        self._g = ca.Function("g", [self.w], [self.g])
        self.build_time = time.perf_counter() - t0

    def solve(self) -> PhaseResult:
        t0 = time.perf_counter()
        sol = self.solver(x0=self.w0, lbx=self.lbw, ubx=self.ubw, lbg=self.lbg, ubg=self.ubg)
        elapsed = time.perf_counter() - t0
        stats = self.solver.stats()
        wv = np.array(sol["x"]).ravel()
        gv = np.array(self._g(wv)).ravel()
        viol = float(np.max(np.r_[self.lbg - gv, gv - self.ubg, 0.0]))
        path, durations, contacts = self._rebuild(wv)
        return PhaseResult(status=str(stats.get("return_status", "unknown")), success=bool(stats.get("success", False)),
                           cost=float(sol["f"]), path=path, durations=durations,
                           switch_times=np.r_[0.0, np.cumsum(durations)], contacts=contacts,
                           iterations=int(stats.get("iter_count", -1)), solve_time=elapsed, build_time=self.build_time,
                           max_violation=viol, problem=self)

    def _rebuild(self, wv):
        b = self.scene.robot.b
        states = np.array(self._states(wv))
        segs, durations, contacts = [], [], []
        ib = 0
        idx = 0
        for k, ph in enumerate(self.phases):
            if ph["kind"] == "B":
                seg = ph["segment"]
                idx += 2                                # entry and exit variables
                dsv = float(self._ds[ib](wv))
                ib += 1
                s0 = seg.s0 + float(ca.Function("e", [self.w], [ph["enter"].ds])(wv))
                try:
                    new = BoundarySegment(seg.boundary, s0, dsv, seg.heading_class, seg.obstacle)
                    segs.append(new)
                    durations.append(new.duration(b))
                except Exception:                       # noqa: BLE001 - a degenerate piece: report without it
                    durations.append(float("nan"))
                contacts.append((ph["obstacle"], tuple(states[:2, k]), tuple(states[:2, k + 1])))
            else:
                tau = float(wv[idx])
                idx += 1
                u1, u2 = ph["wheels"]
                if ph["kind"] == "S":
                    amount = u1 * tau
                elif ph["kind"] == "P":
                    amount = tau * (u2 - u1) / (2.0 * b)
                else:                                   # L: θ̇ = u2/(2b), R: θ̇ = −u1/(2b), amount = gear·|Δθ|
                    amount = (u2 if ph["kind"] == "L" else u1) * tau / (2.0 * b)
                segs.append(Segment(ph["kind"], amount))
                durations.append(tau)
        try:
            path = Path(self.path.start, tuple(segs), b)
        except Exception:                               # noqa: BLE001
            path = None
        return path, np.array(durations), contacts


def _which(scene: Scene, seg: BoundarySegment) -> int:
    for j in range(len(scene.obstacles)):
        if scene.grown(j) is seg.boundary or scene.grown(j).shape == seg.boundary.shape:
            return j
    raise OcpInputError("path", f"boundary segment {seg} follows no obstacle of the scene")


def solve_phase(scene: Scene, path: Path, *, samples: int = 8, ipopt_options=None,
                check_free: bool = True, min_amount: float = 1e-5, max_rounds: int = 3) -> PhaseResult:
    """Build and solve the phase NLP of ``path`` (module docstring); IPOPT failures are reported in the result.

    The obstacle constraint is imposed on samples only, so the solution is then checked
    with mwr's exact clearance (primitive segments; boundary pieces on 64 samples); if it
    collides, the NLP is rebuilt with 4× the samples plus 33 samples around the deepest
    point of each colliding segment (a swing touching an obstacle between samples), and
    solved again, up to ``max_rounds`` times. ``result.verified`` says whether the final path passed; ``success`` requires it.

    Raises
    ------
    OcpInputError
        A path in collision or with unsupported segments; UnsupportedShapeError for obstacles
        without a CasADi support function.
    """
    n = samples
    extra: dict = {}
    for round_ in range(1, max_rounds + 1):
        res = PhaseOCP(scene, path, samples=n, ipopt_options=ipopt_options, check_free=check_free and round_ == 1,
                       min_amount=min_amount, extra_samples=extra).solve()
        res.rounds = round_
        res.samples = n
        res.verified = False
        if res.path is not None:
            try:
                _v.check_free(res.path, scene, "phase solution")
                res.verified = True
            except OcpInputError as exc:
                res.collision = str(exc)
        if res.verified or not res.success or res.path is None:
            break
        # refine: 4× the samples, and 33 more around the deepest point of every colliding segment
        q = res.path.junctions
        for k, seg in enumerate(res.path.segments):
            if isinstance(seg, Segment) and scene.obstacles:
                c = segment_clearance(tuple(q[k]), seg, scene.robot.b, scene.obstacles, scene.robot.r)
                if c.min_clearance < _v.FREE_TOL:
                    w = 1.0 / n
                    fs = np.clip(c.fraction + np.linspace(-w, w, 33), 1e-9, 1 - 1e-9)
                    extra[k] = sorted(set(extra.get(k, [])) | set(float(f) for f in fs))
        n *= 4
    if not res.verified:
        res.success = False
        res.status += " (unverified: the solution path collides or could not be rebuilt)"
    return res
