"""Multi-start search on the uniform grid: can any seed find a path cheaper than the graph's?
(docs/theory.md, "The numerical counterpart")

Seeds (all on one horizon T = ``time_factor`` × the longest path seed's duration):

* the graph path itself;
* other graph paths: the next shortest simple paths of ``plan.graph`` (networkx),
  assembled from their edges' paths;
* the obstacle-free optimum (RS path at radius b, ``mwr.shortest_free_path``), even if
  it collides (IPOPT may push it out);
* a plain straight-line interpolation of (x, y, θ);
* perturbed copies of the graph path (smooth random state noise of amplitude
  r·{0.2, 0.5, 1, 1.5, …}) until ``n_seeds`` seeds.

Each solve is verified at all nodes and half-steps (:class:`ocp.transcription.UniformOCP`);
a converged, verified solve below ``graph cost − discretisation bound`` is reported as
``cheaper`` — a planner gap, never a tolerance to widen.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import networkx as nx
import numpy as np
from tqdm.auto import tqdm

from mwr.path import Path
from mwr.reeds_shepp import shortest_free_path

from . import validate as _v
from .seed import interpolation_seed, perturbed_seed, seed_from_path
from .transcription import UniformOCP, discretisation_bound

__all__ = ["MultiStartResult", "multistart", "graph_alternatives"]


@dataclass
class MultiStartResult:
    graph_cost: float
    runs: list = field(default_factory=list)       # dicts: label, status, success, cost, bound, gap, time

    @property
    def feasible(self) -> list:
        return [r for r in self.runs if r["success"]]

    @property
    def best(self) -> dict | None:
        f = self.feasible
        return min(f, key=lambda r: r["cost"]) if f else None

    @property
    def cheaper(self) -> list:
        """Converged runs cheaper than the graph cost by more than their discretisation bound."""
        return [r for r in self.feasible if r["cost"] < self.graph_cost - r["bound"]]

    def table(self) -> str:
        lines = [f"multi-start: graph cost {self.graph_cost:.10g}",
                 f"{'seed':<34} {'status':<28} {'cost':>14} {'rel gap':>10} {'bound':>9} {'time':>7}"]
        for r in self.runs:
            lines.append(f"{r['label'][:34]:<34} {r['status'][:28]:<28} {r['cost']:14.10g} {r['gap']:10.2e} "
                         f"{r['bound']:9.1e} {r['time']:6.2f}s")
        lines.append("cheaper than the graph beyond the bound: " +
                     (", ".join(r["label"] for r in self.cheaper) if self.cheaper else "none"))
        return "\n".join(lines)


def graph_alternatives(plan, k: int = 3) -> list:
    """Up to k graph paths after the optimal one: the next shortest simple paths of ``plan.graph``."""
    g = plan.graph
    if plan.path is None or "I" not in g or "G" not in g:
        return []
    out = []
    try:
        gen = nx.shortest_simple_paths(g, "I", "G", weight="cost")
        for nodes in itertools.islice(gen, 1, k + 1):
            path = Path(plan.path.start, (), plan.path.b)
            for a, z in zip(nodes, nodes[1:]):
                data = g.edges[a, z]
                piece = data["path"] if data["tail"] == a else data["path"].reversed()
                path = path.concatenate(piece, tol=1e-9)
            out.append(path.simplified(tol=0.0))
    except (nx.NetworkXException, ValueError, KeyError):      # alternatives are optional (IncompatiblePaths is a ValueError)
        pass
    return out


def multistart(scene, plan, *, n_seeds: int = 10, N: int = 200, time_factor: float = 1.5, rng=0,
               alternatives: int = 3, progress: bool = True, ipopt_options=None) -> MultiStartResult:
    """Solve the uniform OCP from ``n_seeds`` seeds (module docstring) and compare with ``plan.cost``.

    Parameters
    ----------
    scene : mwr.Scene
    plan : mwr.Plan
        Its path is the reference and the first seed; its graph gives alternatives.
    n_seeds : int
        Number of seeds in total (≥ 1).
    N : int
        Grid intervals.
    time_factor : float
        Horizon over the longest path seed's duration (≥ 1).
    rng : int or numpy Generator
        For the perturbations.
    progress : bool
        Show a tqdm progress bar.
    """
    scene = _v.check_scene(scene)
    path = _v.check_path(plan.path, scene, "plan.path")
    n_seeds = _v.check_N(n_seeds + 1, "n_seeds + 1") - 1
    rng = np.random.default_rng(rng)
    b, r = scene.robot.b, scene.robot.r
    alts = graph_alternatives(plan, alternatives)
    q0, q1 = path.start, tuple(path.junctions[-1])
    rs = shortest_free_path(q0, q1, b)
    paths = [("graph path", path)] + [(f"graph alternative {i + 1} ({p.cost:.6g})", p) for i, p in enumerate(alts)]
    if rs is not None and rs.segments:
        paths.append(("RS free path", rs))
    T = float(time_factor) * max(p.duration for _, p in paths)
    problem = UniformOCP(scene, q0, q1, N, ipopt_options=ipopt_options)
    base = seed_from_path(path, N, T, "graph path")
    seeds = [seed_from_path(p, N, T, label) for label, p in paths]
    seeds.append(interpolation_seed(q0, q1, N, T, b))
    amps = [0.2, 0.5, 1.0, 1.5, 2.0, 3.0]
    i = 0
    while len(seeds) < n_seeds:
        a = amps[i % len(amps)] * r * (1 + i // len(amps))
        seeds.append(perturbed_seed(base, rng, a, f"graph path + noise {a:.2g}"))
        i += 1
    seeds = seeds[:n_seeds]
    out = MultiStartResult(float(plan.cost))
    for seed in tqdm(seeds, desc="multi-start", disable=not progress, leave=False):
        res = problem.solve(seed)
        bound = discretisation_bound(res, scene)
        out.runs.append({"label": seed.label, "status": res.status, "success": res.success, "cost": res.cost,
                         "bound": bound, "gap": (res.cost - plan.cost) / plan.cost if plan.cost else math.nan,
                         "time": res.solve_time, "result": res})
    return out
