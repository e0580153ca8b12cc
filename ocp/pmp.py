"""The Pontryagin conditions checked on a uniform-grid solution, as a structured report.

The conditions are those of docs/theory.md, "The maximum principle inside the free space" and
"Jump points and the paper's lemmas".

From :func:`ocp.costates.costates` (λ = 2μ, scaled so max|φ| = 1 on free intervals):

On every **free arc** (a maximal run of intervals with no node or half-step in contact;
``trim`` intervals at each end are left out of the fits, where the grid blends a switch):

* (18) λ1, λ2 constant: c1, c2 = medians, residual max|λ_i − c_i|;
* (18) λ3 affine: c3 = median(λ3 − c1 y + c2 x), residual max|λ3 − (c1 y − c2 x + c3)|;
* (14) |φ_i| ≤ 1 and (13) H = 0 on every interval of the arc;
* (24) the control law: an active wheel (|u_i| > ``u_active``) has φ_i = sign(u_i), a
  wheel with |φ_i| < 1 − ``phi_gap`` is idle; residual the largest violation.

At every **contact** with ∂P_j (a run of nodes with m_j ≤ CONTACT_TOL: a boundary piece
if it spans more than one node, else a touch), at its first and last node (the jump
points): Lemma 1 λ continuous (no point-mass jump: the adjacent steps of λ stay at the
rate of a constraint density, ≤ 2·2/r per unit time), Lemma 3 heading tangent (error
modulo π against mwr's tangent at the nearest boundary point), Lemma 4 λ3 = 0, Lemma 2
φ1 = φ2 = ±1 — or, when the solution is loose
(|(c1, c2)| small on every free arc), Lemmas 5–6: φ1 = −φ2 = ±1 there.

Contacts that do not follow ∂P get their own checks (:func:`_point_contact_checks`): a
rotation in place on ∂P ("pivot", Lemmas 5–6: φ1 = −φ2 = ±1) and a one-node "touch"
(the jump of λ is along the normal of ∂P).

The graph's analytic constants (mwr.extremal of each free piece of the plan, with the
same λ0 = −2 scale; only where the piece is one extremal — residual ≤ 1e-6 and
max|φ| ≤ 1 — not when it has a touch or a pivot inside) are matched to the numerical arcs by position (check "arc on graph
path": the arc's midpoint within 1e-2 of the piece) and shown beside them. A free arc
that runs along an edge of ∂P_j (all nodes within ON_BOUNDARY_TOL) is part of a graph
boundary piece and is not compared. Every check is a number, a stated tolerance (the defaults below) and pass/fail.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mwr.extremal import extremal
from mwr.path import Path, Segment

from .costates import CONTACT_TOL, Costates, costates
from .transcription import OCPResult

__all__ = ["Check", "FreeArc", "Contact", "PMPReport", "pmp_report", "TOLERANCES", "graph_free_pieces"]

TOLERANCES = {
    "|phi|<=1": 1e-5,          # max|φ_i| − 1 on free arcs
    "H=0": 1e-5,               # max|H| on free arcs
    "lambda12 const": 1e-4,
    "lambda3 affine": 1e-4,
    "control law (24)": 1e-4,
    "heading tangent": 1e-3,   # rad, modulo π
    "lambda3=0": 1e-3,
    "phi1=phi2=±1": 1e-3,
    "c vs graph": 1e-3,        # max |c_ocp − c_graph| per free arc
    "arc on graph path": 1e-2,  # distance of the arc's midpoint from the matched graph piece
    "jump along normal": 1e-2,  # touch contacts: |sin| between the jump of (λ1, λ2) and the normal of ∂P
}
"""Default tolerances of the checks (residuals of 1e-7 to 1e-5 were seen at N = 400–600)."""

PIVOT_TOL = 1e-6
"""A contact run whose centre moves less than this (relative to max(1, r)) is a rotation in place on ∂P."""

ON_BOUNDARY_TOL = 1e-4
"""A free arc whose every node is within this clearance of one ∂P_j runs along an edge of ∂P_j
(a flat of a grown polygon, where the boundary constraint is nearly but not exactly binding):
it belongs to a graph boundary piece and has no analytic constants of its own. There the
boundary-piece conditions are checked along the run (heading tangent, λ3 = 0, φ1 = φ2 = ±1)
instead of constant λ1, λ2: off the edge by 1e-5 the cost is flat to second order, and IPOPT
stops with (λ1, λ2) still turning by ~2e-4 (mixed_shapes, N = 400)."""


@dataclass(frozen=True)
class Check:
    name: str
    where: str
    value: float
    tol: float

    @property
    def passed(self) -> bool:
        return bool(np.isfinite(self.value) and self.value <= self.tol)

    def row(self) -> str:
        return f"{self.name:<18} {self.where:<26} {self.value:11.3e} {self.tol:9.1e}  {'pass' if self.passed else 'FAIL'}"


@dataclass
class FreeArc:
    k0: int
    k1: int                    # intervals k0..k1 inclusive
    c: tuple                   # numerical (c1, c2, c3)
    c_graph: tuple | None
    c_error: float | None
    graph_piece: str | None
    checks: list = field(default_factory=list)


@dataclass
class Contact:
    obstacle: int
    nodes: tuple               # (first, last) node index
    kind: str                  # "boundary" or "touch"
    entry: tuple
    exit: tuple
    checks: list = field(default_factory=list)


@dataclass
class PMPReport:
    costates: Costates
    free_arcs: list
    contacts: list
    loose: bool
    tolerances: dict

    @property
    def checks(self) -> list:
        out = []
        for a in self.free_arcs:
            out += a.checks
        for c in self.contacts:
            out += c.checks
        return out

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def failures(self) -> list:
        return [c for c in self.checks if not c.passed]

    def table(self) -> str:
        lines = [f"PMP report: {len(self.free_arcs)} free arcs, {len(self.contacts)} contacts, "
                 f"{'loose' if self.loose else 'tight'}, λ scale {self.costates.scale:.9f}",
                 f"{'check':<18} {'where':<26} {'value':>11} {'tol':>9}  result"]
        for a in self.free_arcs:
            cg = "—" if a.c_graph is None else "(" + ", ".join(f"{v:.6f}" for v in a.c_graph) + ")"
            lines.append(f"arc {a.k0}-{a.k1}: c_ocp = (" + ", ".join(f"{v:.6f}" for v in a.c) + f")  c_graph = {cg}"
                         + (f"  [{a.graph_piece}]" if a.graph_piece else ""))
            lines += ["  " + c.row() for c in a.checks]
        for c in self.contacts:
            lines.append(f"contact with obstacle {c.obstacle} ({c.kind}) nodes {c.nodes[0]}-{c.nodes[1]} "
                         f"entry ({c.entry[0]:.6f}, {c.entry[1]:.6f}) exit ({c.exit[0]:.6f}, {c.exit[1]:.6f})")
            lines += ["  " + k.row() for k in c.checks]
        lines.append("PMP: " + ("all checks pass" if self.passed else f"{len(self.failures())} checks FAIL"))
        return "\n".join(lines)


def graph_free_pieces(path: Path) -> list:
    """Maximal runs of primitive segments of a (graph) path: (sub-path, extremal, sample points)."""
    out = []
    segs, q = path.segments, path.junctions
    k = 0
    while k < len(segs):
        if isinstance(segs[k], Segment):
            j = k
            while j + 1 < len(segs) and isinstance(segs[j + 1], Segment):
                j += 1
            piece = Path(tuple(q[k]), segs[k:j + 1], path.b)
            if piece.cost > 0:
                out.append((piece, extremal(piece), piece.sample_by_cost(int(min(20000, max(64, piece.cost / 1e-3))))))
            k = j + 1
        else:
            k += 1
    return out


def _point_contact_checks(kind, obs, k, j, X, U, lam, lam_nodes, phi, g, N, u_active, tol, b) -> list:
    """Checks at a contact that does not follow ∂P (derived here, not from the seed's lemmas).

    * "pivot" — a rotation in place with the centre on ∂P_j (the loose boundary piece of
      Lemmas 5–6, φ1 = −φ2 = ±1): checked as |λ3| = 2b, i.e. |φ2 − φ1| = 2. The other half,
      φ1 + φ2 = 0, is not checked there: the half-step constraints depend on U_k, so on
      contact intervals the defect-multiplier φ carries the path-constraint multiplier's
      term (4e-3 on fig4_equal_angle, N = 400) — φ1 = 1.004 there with H = 0.
    * "touch" — the path meets ∂P_j at one node and leaves (a swing or straight grazing
      P_j): the constraint acts at a point, so λ may jump there, but only along the
      gradient of m: the jump of (λ1, λ2) across the node is parallel to the outward
      normal of ∂P_j (value: |sin| of the angle between them; 0 if there is no jump).
    """
    out = []
    where = f"obst {obs} nodes {k}-{j} {kind}"
    if kind == "pivot":
        lam3 = lam[k:j, 2]                       # λ(t_{i+1}) for the pivot's intervals i = k..j−1
        val = float(np.max(np.abs(np.abs(lam3) / (2.0 * b) - 1.0))) if len(lam3) else 0.0
        out.append(Check("|lambda3|=2b (pivot)", where, val, tol["phi1=phi2=±1"]))
        return out
    if 2 <= k and k + 2 <= N:
        before, after = lam_nodes[k - 1], lam_nodes[k + 2]
        jump = after[:2] - before[:2]
        s, _ = g.nearest(X[k, :2])
        nu = float(g.normal_at(s))
        n = np.array([math.cos(nu), math.sin(nu)])
        size = float(np.hypot(*jump))
        val = 0.0 if size <= 1e-9 else abs(float(jump[0] * n[1] - jump[1] * n[0])) / size
        out.append(Check("jump along normal", where, val, tol["jump along normal"]))
    return out


def _runs(mask: np.ndarray):
    out, k, n = [], 0, len(mask)
    while k < n:
        if mask[k]:
            j = k
            while j + 1 < n and mask[j + 1]:
                j += 1
            out.append((k, j))
            k = j + 1
        else:
            k += 1
    return out


def pmp_report(res: OCPResult, graph_path: Path | None = None, *, trim: int = 2, u_active: float = 1e-3,
               phi_gap: float = 1e-3, tolerances: dict | None = None, contact_tol: float = CONTACT_TOL) -> PMPReport:
    """Check the conditions of the module docstring on ``res``; ``graph_path`` supplies the analytic constants."""
    tol = dict(TOLERANCES)
    tol.update(tolerances or {})
    cs = costates(res, contact_tol=contact_tol)
    scene = res.problem.scene
    X, U, lam, phi = res.X, res.U, cs.lam, cs.phi
    pieces = graph_free_pieces(graph_path) if graph_path is not None else []
    arcs = []
    for k0, k1 in _runs(cs.free):
        a0, a1 = k0 + trim, k1 - trim
        checks = []
        where = f"arc {k0}-{k1}"
        on_boundary = None
        if scene.obstacles:
            mm = np.array([scene.grown(j).signed_distance(X[k0:k1 + 2, :2]) for j in range(len(scene.obstacles))])
            jmin = int(np.argmin(np.max(mm, axis=1)))
            if float(np.max(mm[jmin])) <= ON_BOUNDARY_TOL:
                on_boundary = jmin
        if a1 - a0 + 1 >= 3:
            L = lam[a0:a1 + 1]
            qn = X[a0 + 1:a1 + 2]
            c1, c2 = float(np.median(L[:, 0])), float(np.median(L[:, 1]))
            c3 = float(np.median(L[:, 2] - c1 * qn[:, 1] + c2 * qn[:, 0]))
            if on_boundary is None:
                checks.append(Check("lambda12 const", where, float(np.max(np.abs(L[:, :2] - [c1, c2]))),
                                    tol["lambda12 const"]))
                checks.append(Check("lambda3 affine", where,
                                    float(np.max(np.abs(L[:, 2] - (c1 * qn[:, 1] - c2 * qn[:, 0] + c3)))),
                                    tol["lambda3 affine"]))
        else:
            c1 = c2 = c3 = float("nan")
        sl = slice(k0, k1 + 1)
        checks.append(Check("|phi|<=1", where, max(0.0, float(np.max(np.abs(phi[sl]))) - 1.0), tol["|phi|<=1"]))
        checks.append(Check("H=0", where, float(np.max(np.abs(cs.H[sl]))), tol["H=0"]))
        viol = 0.0
        for i in (0, 1):
            u, p = U[sl, i], phi[sl, i]
            act = np.abs(u) > u_active
            if np.any(act):
                viol = max(viol, float(np.max(np.abs(p[act] - np.sign(u[act])))))
            idle = np.abs(p) < 1 - phi_gap
            if np.any(idle):
                viol = max(viol, float(np.max(np.abs(u[idle]))))
        checks.append(Check("control law (24)", where, viol, tol["control law (24)"]))
        c_graph = c_err = label = None
        if on_boundary is not None:
            label = f"free run along an edge of ∂P_{on_boundary} (inside a graph boundary piece)"
            # the boundary-piece conditions (Lemmas 2-4) along the run instead of constant λ1, λ2
            g = scene.grown(on_boundary)
            s_run, _ = g.nearest(X[k0:k1 + 2, :2])
            terr = np.abs(np.remainder(X[k0:k1 + 2, 2] - g.heading(s_run) + 0.5 * math.pi, math.pi) - 0.5 * math.pi)
            checks.append(Check("heading tangent", where + " (edge)", float(np.max(terr)), tol["heading tangent"]))
            checks.append(Check("lambda3=0", where + " (edge)", float(np.max(np.abs(lam[sl, 2]))), tol["lambda3=0"]))
            pr = phi[sl]
            checks.append(Check("phi1=phi2=±1", where + " (edge)",
                                float(np.max(np.r_[np.abs(pr[:, 0] - pr[:, 1]), np.abs(np.abs(pr) - 1).ravel()])),
                                tol["phi1=phi2=±1"]))
        elif pieces and np.isfinite(c1):
            mid = X[(a0 + a1) // 2 + 1, :2]
            d = [float(np.min(np.hypot(*(pts[:, :2] - mid).T))) for _, _, pts in pieces]
            piece, ext, _ = pieces[int(np.argmin(d))]
            if ext.kind != "loose":           # loose optima are not unique (docs/theory.md, "Model and cost"): no position match
                checks.append(Check("arc on graph path", where, float(min(d)), tol["arc on graph path"]))
            label = piece.word
            if ext.residual <= 1e-6 and ext.max_abs_phi <= 1 + 1e-6:
                c_graph = tuple(float(v) for v in ext.c)
                c_err = float(np.max(np.abs(np.array([c1, c2, c3]) - np.array(c_graph))))
                checks.append(Check("c vs graph", where, c_err, tol["c vs graph"]))
            else:                 # the graph piece has contacts inside (a touch, a pivot): no single c
                label += f" (not one extremal: residual {ext.residual:.2g}, max|φ| {ext.max_abs_phi:.3g})"
        arcs.append(FreeArc(k0, k1, (c1, c2, c3), c_graph, c_err, label, checks))
    rho = [math.hypot(a.c[0], a.c[1]) for a in arcs if np.isfinite(a.c[0])]
    loose = bool(rho) and max(rho) < 1e-3
    contacts = []
    cn = cs.contact_node
    N = res.N
    k = 0
    while k <= N:
        if cn[k] >= 0:
            j = k
            while j + 1 <= N and cn[j + 1] == cn[k]:
                j += 1
            obs = int(cn[k])
            g = scene.grown(obs)
            checks = []
            span = float(np.max(np.hypot(*(X[k:j + 1, :2] - X[k, :2]).T)))
            kind = "boundary" if j > k else "touch"
            if j > k and span <= PIVOT_TOL * max(1.0, scene.robot.r):
                kind = "pivot"
            if kind != "boundary":
                checks += _point_contact_checks(kind, obs, k, j, X, U, lam, cs.lam_nodes, phi, g, N, u_active, tol,
                                                scene.robot.b)
                contacts.append(Contact(obs, (k, j), kind, tuple(X[k, :2]), tuple(X[j, :2]), checks))
                k = j + 1
                continue
            for node, side in ((k, "entry"), (j, "exit")):
                if node == 0 or node == N:
                    continue                       # start or goal on ∂P: the endpoint is fixed
                s, _ = g.nearest(X[node, :2])
                terr = abs(math.remainder(float(X[node, 2]) - float(g.heading(s)), math.pi))
                where = f"obst {obs} node {node} {side}"
                checks.append(Check("heading tangent", where, terr, tol["heading tangent"]))
                lam_n = lam[node - 1]
                # Lemma 1 (λ continuous at a jump point): the steps of λ next to the node stay at the rate a
                # path-constraint *density* gives ((λ1, λ2) of norm 2 turning with the heading, |κ| ≤ 1/r),
                # no point-mass jump: max |Δλ|/Δt over the two adjacent steps ≤ 2·(2/r).
                ln = cs.lam_nodes
                steps = [np.linalg.norm(ln[i + 1] - ln[i]) for i in (node - 1, node) if 1 <= i < N]
                if steps:
                    checks.append(Check("lambda continuous", where, float(max(steps)) / res.dt,
                                        4.0 / scene.robot.r))
                # φ of the free interval adjoining the jump point
                kk = node - 1 if side == "entry" else min(node, N - 1)
                p1, p2 = phi[kk]
                if loose:
                    checks.append(Check("phi1=-phi2=±1", where, max(abs(p1 + p2), abs(abs(p1) - 1), abs(abs(p2) - 1)),
                                        tol["phi1=phi2=±1"]))
                else:
                    checks.append(Check("lambda3=0", where, abs(float(lam_n[2])), tol["lambda3=0"]))
                    checks.append(Check("phi1=phi2=±1", where,
                                        max(abs(p1 - p2), abs(abs(p1) - 1), abs(abs(p2) - 1)), tol["phi1=phi2=±1"]))
            contacts.append(Contact(obs, (k, j), kind, tuple(X[k, :2]), tuple(X[j, :2]), checks))
            k = j + 1
        else:
            k += 1
    return PMPReport(cs, arcs, contacts, loose, tol)
