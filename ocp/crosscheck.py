"""Graph plan versus OCP in one call: costs, gaps, PMP residuals, jump points, solve times
(docs/theory.md, "The numerical counterpart").

``crosscheck(plan, scene)`` runs the uniform-grid OCP (:mod:`ocp.transcription`) at two
resolutions and the phase OCP (:mod:`ocp.phase`), all seeded from ``plan.path``, the PMP
report (:mod:`ocp.pmp`) at the finer grid, and returns a plain :class:`CrossCheck`
(dataclass of numbers, no pandas) with a printable ``table()``. Relative gaps are
(ocp − graph)/graph: a negative gap beyond the discretisation bound means the OCP found
a cheaper path than the graph (a planner gap).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import validate as _v
from .phase import solve_phase
from .pmp import pmp_report
from .transcription import discretisation_bound, solve_uniform

__all__ = ["CrossCheck", "crosscheck"]


@dataclass
class CrossCheck:
    graph_cost: float
    graph_word: str
    uniform: dict = field(default_factory=dict)     # N -> {cost, gap, bound, status, success, solve_time, build_time}
    phase: dict | None = None                       # {cost, gap, status, success, solve_time, max_violation}
    pmp: object | None = None                       # PMPReport at the finest N
    pmp_summary: dict = field(default_factory=dict)  # check name -> (worst value, tol, passed)
    jump_points: list = field(default_factory=list)  # dicts: obstacle, joins, graph point, ocp point, distance
    graph_time: float | None = None

    @property
    def phase_gap(self) -> float | None:
        return None if self.phase is None else self.phase["gap"]

    @property
    def found_cheaper(self) -> bool:
        """A converged OCP below the graph cost beyond its bound (uniform: discretisation bound; phase: 1e-6
        relative) — a planner gap."""
        for u in self.uniform.values():
            if u["success"] and u["cost"] < self.graph_cost - u["bound"]:
                return True
        return bool(self.phase and self.phase["success"] and self.phase["gap"] < -1e-6)

    def uniform_gaps(self) -> dict:
        return {N: u["gap"] for N, u in self.uniform.items()}

    def table(self) -> str:
        L = [f"cross-check  graph cost {self.graph_cost:.12g}   word {self.graph_word}"]
        if self.graph_time is not None:
            L.append(f"  graph planner time {self.graph_time:.3f}s")
        L.append(f"  {'method':<16} {'cost':>18} {'rel gap':>11} {'bound(rel)':>11} {'status':<26} {'solve':>8} {'build':>7}")
        for N, u in sorted(self.uniform.items()):
            L.append(f"  {'uniform N=' + str(N):<16} {u['cost']:18.12g} {u['gap']:11.2e} {u['bound'] / self.graph_cost:11.1e} "
                     f"{u['status'][:26]:<26} {u['solve_time']:7.2f}s {u['build_time']:6.2f}s")
        if self.phase is not None:
            p = self.phase
            L.append(f"  {'phase':<16} {p['cost']:18.12g} {p['gap']:11.2e} {'':>11} {p['status'][:26]:<26} "
                     f"{p['solve_time']:7.3f}s {p['build_time']:6.2f}s")
        if self.pmp_summary:
            L.append("  PMP residuals (worst over arcs/contacts, at the finest grid):")
            for name, (v, tol, ok) in self.pmp_summary.items():
                L.append(f"    {name:<20} {v:11.3e}  tol {tol:8.1e}  {'pass' if ok else 'FAIL'}")
        L.append("  cheaper than the graph beyond the bounds: " + ("YES (planner gap)" if self.found_cheaper else "no"))
        if self.jump_points:
            L.append("  jump points: graph vs OCP (finest grid contact ends) and phase OCP")
            for j in self.jump_points:
                L.append(f"    obst {j['obstacle']} {'join ' if j['joins'] else 'leave'} graph ({j['graph'][0]:.6f}, "
                         f"{j['graph'][1]:.6f})  uniform dist {j['uniform_distance']:.2e}  phase dist "
                         f"{j['phase_distance']:.2e}")
        return "\n".join(L)


def _resolutions(N) -> tuple[int, ...]:
    """``N`` as a non-empty tuple of distinct grid sizes, each an integer ≥ 2 (a single integer is one size)."""
    if isinstance(N, (int, np.integer)) and not isinstance(N, bool):
        N = (N,)
    if isinstance(N, (str, bytes)) or not hasattr(N, "__iter__"):
        raise _v.OcpInputError("N", f"must be an integer ≥ 2 or a sequence of them (grid sizes), got {N!r}")
    sizes = tuple(_v.check_N(n, "N") for n in N)
    if not sizes:
        raise _v.OcpInputError("N", "must hold at least one grid size, got an empty sequence")
    return tuple(sorted(set(sizes)))


def crosscheck(plan, scene, *, N=(200, 400), time_factor: float = 1.25, ipopt_options=None, phase: bool = True,
               pmp: bool = True) -> CrossCheck:
    """Cross-check ``plan`` (an :class:`mwr.Plan` for ``scene``) against the OCPs (module docstring).

    ``N`` is one grid size or a sequence of them (integers ≥ 2; the finest gets the PMP
    report).

    Raises
    ------
    OcpInputError
        If ``plan`` has no path or an empty one (start equals goal), its path is not
        collision-free / not for this scene, or ``N`` is not grid sizes.
    """
    scene = _v.check_scene(scene)
    path = getattr(plan, "path", None)
    if path is None:
        raise _v.OcpInputError("plan", f"has no path (status {getattr(plan, 'status', '?')!r})")
    _v.check_path(path, scene, "plan.path")
    if not path.duration > 0:
        raise _v.OcpInputError("plan", "has an empty path (its start equals its goal, cost 0): there is no motion "
                                       "for an OCP to cross-check")
    N = _resolutions(N)
    _v.check_free(path, scene, "plan.path")
    cost = float(plan.cost)
    out = CrossCheck(cost, plan.word, graph_time=getattr(plan, "timings", {}).get("total"))
    finest = None
    for n in N:
        res = solve_uniform(scene, path, N=n, time_factor=time_factor, ipopt_options=ipopt_options, check_free=False)
        out.uniform[n] = {"cost": res.cost, "gap": (res.cost - cost) / cost, "bound": discretisation_bound(res, scene),
                          "status": res.status, "success": res.success, "solve_time": res.solve_time,
                          "build_time": res.build_time, "iterations": res.iterations}
        finest = res
    ph = None
    if phase:
        ph = solve_phase(scene, path, ipopt_options=ipopt_options, check_free=False)
        out.phase = {"cost": ph.cost, "gap": (ph.cost - cost) / cost, "status": ph.status, "success": ph.success,
                     "solve_time": ph.solve_time, "build_time": ph.build_time, "max_violation": ph.max_violation}
    rep = None
    if pmp and finest is not None:
        rep = pmp_report(finest, path)
        out.pmp = rep
        for c in rep.checks:
            v, _, ok = out.pmp_summary.get(c.name, (-math.inf, c.tol, True))
            out.pmp_summary[c.name] = (max(v, c.value), c.tol, ok and c.passed)
    ocp_pts = []
    if rep is not None:
        for c in rep.contacts:
            ocp_pts += [np.array(c.entry), np.array(c.exit)]
    ph_pts = []
    if ph is not None:
        for _, a, z in ph.contacts:
            ph_pts += [np.array(a), np.array(z)]
    for jp in getattr(plan, "jump_points", ()):
        p = np.array(jp.point)
        du = min((float(np.hypot(*(p - q))) for q in ocp_pts), default=math.nan)
        dp = min((float(np.hypot(*(p - q))) for q in ph_pts), default=math.nan)
        out.jump_points.append({"obstacle": jp.obstacle, "joins": jp.joins, "graph": tuple(p), "uniform_distance": du,
                                "phase_distance": dp})
    return out
