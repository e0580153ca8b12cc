"""One task of a sweep on a worker: build the scene once, plan its queries, one row (a plain dict) per query.

:func:`run_task` is what a Dask worker (or the in-process loop) runs for a
:class:`~mwr.sweep.spec.Task`: the scene is built from its recipe and (for scenes of at
most ``mwr.planner.RESTRICT_ABOVE`` obstacles) its graph (:func:`mwr.build_graph`) once;
a larger scene's queries build and keep the obstacle pairs they need. Then every query
not already done is planned with
:func:`mwr.plan` (``cache=False``, so that the timings are the planner's own) and read
into a row (:func:`plan_row`). Nothing raised by one query leaves it: a query that fails
becomes a row with ``status`` "error", its exception's type and message; a scene that
cannot be built gives such a row for each of its queries.
"""

from __future__ import annotations

import math
import os
import socket
import sys
import time
import zlib
from collections.abc import Iterator

import numpy as np

__all__ = ["run_task", "iter_task", "build_scene", "task_queries", "plan_row", "RANDOM_QUERY_TRIES"]

RANDOM_QUERY_TRIES = 1000
"""Draws per configuration of a random query before it is reported as an error."""


def build_scene(source: dict, scene_id: str):
    """The :class:`mwr.Scene` of a recipe (``random``, ``adversarial``, ``file``, ``shipped`` or ``scene``)."""
    from .. import scenes
    from ..scene import Scene, load_scene

    if "random" in source:
        from ..scenes.generate import random_scene

        p = dict(source["random"])
        kinds = p.pop("kinds", "all")
        if kinds != "all":
            p["kinds"] = tuple(k.strip() for k in kinds.split("+"))
        return random_scene(p.pop("seed"), p.pop("n_obstacles"), **p)
    if "adversarial" in source:
        from ..scenes.adversarial import adversarial_scene

        p = source["adversarial"]
        return adversarial_scene(p["seed"], p.get("kind"))
    if "file" in source:
        return load_scene(source["file"])
    if "shipped" in source:
        return scenes.load(source["shipped"])
    return Scene.from_dict(source["scene"], source=scene_id)


def task_queries(task, scene) -> list[tuple[str, tuple | None, tuple | None, str]]:
    """The task's queries in order: (query set, start, goal, error message or "").

    ``own`` is the scene's start and goal; ``random`` draws with ``numpy.random.default_rng``
    seeded by (seed, CRC-32 of the scene id), every query of the set in turn, so query k
    is the same whichever queries are skipped.
    """
    out = []
    for qs in task.queries:
        if qs[0] == "own":
            if scene.start is None or scene.goal is None:
                out.append(("own", None, None, "the scene has no start and goal ('own' query)"))
            else:
                out.append(("own", scene.start, scene.goal, ""))
        elif qs[0] == "pairs":
            out += [("pairs", s, g, "") for s, g in qs[1]]
        else:
            _, count, seed, margin = qs
            rng = np.random.default_rng([seed, zlib.crc32(task.scene_id.encode())])
            for _ in range(count):
                ends, msg = [], ""
                for label in ("start", "goal"):
                    q = _draw(scene, rng, margin)
                    if q is None and not msg:
                        msg = (f"random query: no {label} with clearance ≥ {margin:g} in {RANDOM_QUERY_TRIES} "
                               f"draws in the scene's bounds")
                    ends.append(q)
                out.append(("random", *ends, msg) if not msg else ("random", None, None, msg))
    return out


def _draw(scene, rng, margin: float):
    x0, y0, x1, y1 = scene.bounds
    for _ in range(RANDOM_QUERY_TRIES):
        p = rng.uniform((x0, y0), (x1, y1))
        theta = float(rng.uniform(-math.pi, math.pi))
        if not scene.obstacles or float(scene.clearance(p)) >= margin:
            return float(p[0]), float(p[1]), theta
    return None


def _scene_columns(scene) -> dict:
    x0, y0, x1, y1 = scene.bounds
    area = sum(float(o.area) for o in scene.obstacles)
    return {"scene_name": scene.name, "obstacles": len(scene.obstacles),
            "obstacle_types": "+".join(sorted({o.to_dict()["type"] for o in scene.obstacles})),
            "coverage": area / ((x1 - x0) * (y1 - y0)), "b": scene.robot.b, "r": scene.robot.r}


def _families(plan) -> str:
    """The families of the edges of the families' graph path (Dijkstra on ``plan.graph``), I to G."""
    import networkx as nx

    try:
        nodes = nx.dijkstra_path(plan.graph, "I", "G", weight="cost")
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        return ""
    return " ".join(plan.graph.edges[a, z]["family"] for a, z in zip(nodes, nodes[1:]))


_CERT_FLOATS = ("families_cost", "polished_cost", "search_cost", "final_cost", "bound", "gradient_norm",
                "max_tangent_error", "max_lambda3", "max_residual", "max_abs_phi")
_CERT_INTS = ("configurations", "tube", "expanded", "checked")
_PLAN_TIMINGS = ("families", "polish", "restarts", "chain_search", "verify", "total")


def plan_row(plan, scene, start, goal) -> dict:
    """The columns of one plan: status, cost, RS bound, word, contact events by kind, families, certificate.

    ``rs_bound`` is the obstacle-free optimum d_RS(start, goal) at turning radius b
    (:func:`mwr.free_distance`), a lower bound of every path's cost; ``cost_ratio`` is
    cost / rs_bound (NaN when the bound is 0). The contact events are those of the
    certificate's chain (:meth:`mwr.Chain.from_path` of the returned path).
    """
    from ..chain import Chain
    from ..reeds_shepp import free_distance

    bound = float(free_distance(start, goal, scene.robot.b))
    row = {"status": plan.status, "cost": float(plan.cost), "rs_bound": bound,
           "cost_ratio": float(plan.cost) / bound if bound > 0 else math.nan, "word": plan.word,
           "message": plan.reason or None}
    for k in _PLAN_TIMINGS:
        row[f"time_{k}"] = float(plan.timings[k]) if k in plan.timings else math.nan
    if plan.path is None:
        return row
    cert = plan.certificate
    chain = cert.chain if cert is not None else Chain.from_path(plan.path, scene)
    kinds = [ev.kind for ev in chain.events]
    row.update({"segments": len(plan.path.segments),
                "boundary_segments": sum(1 for s in plan.path.segments if s.kind == "B"),
                "n_arc": kinds.count("arc"), "n_touch": kinds.count("touch"), "n_rotation": kinds.count("rotation"),
                "chain": chain.kinds, "families": _families(plan), "jump_points": len(plan.jump_points)})
    if cert is not None:
        row.update({f"cert_{k}": float(getattr(cert, k)) for k in _CERT_FLOATS})
        row.update({f"cert_{k}": int(getattr(cert, k)) for k in _CERT_INTS})
        row["cert_source"] = cert.source
        row["cert_exhaustive"] = bool(cert.exhaustive)
    return row


def _options(opts: dict) -> dict:
    from ..chain_search import Resolution

    res = opts["resolution"]
    return {"resolution": None if res is None else Resolution(res[0], res[1]), "slack": opts["slack"],
            "max_expansions": opts["max_expansions"]}


def _option_columns(opts: dict) -> dict:
    res = opts["resolution"]
    return {"resolution_samples": None if res is None else res[0],
            "resolution_headings": None if res is None else res[1], "slack": opts["slack"],
            "max_expansions": opts["max_expansions"]}


def _error(exc: BaseException) -> dict:
    return {"status": "error", "error_type": type(exc).__name__, "message": " ".join(str(exc).split())}


def _ocp_columns(plan, scene, settings: dict) -> dict:
    t0 = time.perf_counter()
    try:
        import ocp
        kw = {"N": tuple(settings.get("N", (200,))), "phase": settings.get("phase", True), "pmp": False}
        if "time_factor" in settings:
            kw["time_factor"] = settings["time_factor"]
        cc = ocp.crosscheck(plan, scene, **kw)
    except Exception as exc:  # noqa: BLE001 -- a failed check is a column, never a failed sweep
        return {"ocp_status": f"error: {type(exc).__name__}: {' '.join(str(exc).split())}",
                "time_ocp": time.perf_counter() - t0}
    n = max(cc.uniform)
    u = cc.uniform[n]
    out = {"ocp_status": u["status"], "ocp_N": n, "ocp_cost": float(u["cost"]), "ocp_gap": float(u["gap"]),
           "ocp_bound": float(u["bound"]) / cc.graph_cost, "ocp_found_cheaper": bool(cc.found_cheaper),
           "time_ocp": time.perf_counter() - t0}
    if cc.phase is not None:
        out.update(ocp_phase_cost=float(cc.phase["cost"]), ocp_phase_gap=float(cc.phase["gap"]))
    return out


def ompl_peer():
    """The OMPL peer of the source checkout (``benchmarks/ompl_peer.py``), or raise ImportError saying why."""
    import importlib
    import importlib.util
    import pathlib

    if importlib.util.find_spec("ompl") is None:
        raise ImportError("the OMPL Python bindings (package 'ompl') are not installed")
    bench = pathlib.Path(__file__).resolve().parents[2] / "benchmarks"
    if not (bench / "ompl_peer.py").is_file():
        raise ImportError(f"the OMPL peer needs a source checkout with benchmarks/ompl_peer.py (not at {bench})")
    if str(bench) not in sys.path:
        sys.path.insert(0, str(bench))         # by name, so that its spawned children can import it
    return importlib.import_module("ompl_peer")


def ompl_label(budget: float) -> str:
    return f"{budget:g}s"


def _ompl_columns(plan, scene, start, goal, budgets, planner: str) -> dict:
    import multiprocessing

    out = {}
    try:
        if multiprocessing.current_process().daemon:
            raise RuntimeError("OMPL runs in a child process, which this daemonic Dask worker cannot start: "
                               "make the cluster with distributed.worker.daemon = False "
                               "(mwr.sweep.local_cluster(ompl=True))")
        peer = ompl_peer()
        query = scene.with_start_goal(start, goal)
    except Exception as exc:  # noqa: BLE001
        msg = f"error: {type(exc).__name__}: {' '.join(str(exc).split())}"
        return {f"ompl_status_{ompl_label(b)}": msg for b in budgets}
    for b in budgets:
        lab = ompl_label(b)
        try:
            res = peer.ompl_plan(query, planner, b)
        except Exception as exc:  # noqa: BLE001
            out[f"ompl_status_{lab}"] = f"error: {type(exc).__name__}: {' '.join(str(exc).split())}"
            continue
        out[f"ompl_status_{lab}"] = res.status
        out[f"ompl_verified_{lab}"] = bool(res.verified)
        if res.ok and res.cost is not None:
            out[f"ompl_cost_{lab}"] = float(res.cost)
            out[f"ompl_excess_{lab}"] = float(res.cost) / float(plan.cost) - 1.0
        out[f"time_ompl_{lab}"] = float(res.time)
    return out


def iter_task(task, skip=frozenset()) -> Iterator[dict]:
    """The rows of ``task`` whose keys are not in ``skip``, option sets × queries in order (module docstring)."""
    from ..planner import RESTRICT_ABOVE, build_graph, plan as mwr_plan

    todo = [(oid, opts, i) for oid, opts, i in task.rows if task.key(oid, i) not in skip]
    if not todo:
        return
    base = {"scene_id": task.scene_id, **task.params, "worker": f"{socket.gethostname()}:{os.getpid()}"}
    t0 = time.perf_counter()
    try:
        scene = build_scene(task.source, task.scene_id)
        if len(scene.obstacles) <= RESTRICT_ABOVE:
            build_graph(scene)          # the whole scene graph, which a small scene's queries use; larger
            #                             scenes build the pairs their queries need (mwr.planner._families_bounded)
        queries = task_queries(task, scene)
    except Exception as exc:  # noqa: BLE001 -- a scene that cannot be built gives error rows
        err = _error(exc)
        err["message"] = "scene: " + err["message"]
        for oid, opts, i in todo:
            yield {"key": task.key(oid, i), **base, "options_id": oid, **_option_columns(opts), "query": i, **err}
        return
    base.update(_scene_columns(scene), time_scene=time.perf_counter() - t0)
    checks = task.checks
    for oid, opts, i in todo:
        label, start, goal, msg = queries[i]
        row = {"key": task.key(oid, i), **base, "options_id": oid, **_option_columns(opts), "query": i,
               "query_set": label}
        if msg:
            yield {**row, "status": "error", "error_type": "QueryError", "message": msg}
            continue
        row.update(zip(("start_x", "start_y", "start_theta"), start))
        row.update(zip(("goal_x", "goal_y", "goal_theta"), goal))
        t1, c1 = time.perf_counter(), time.thread_time()
        try:
            plan = mwr_plan(scene, start, goal, cache=False, **_options(opts))
            row["time_plan"] = time.perf_counter() - t1
            row["time_plan_cpu"] = time.thread_time() - c1        # CPU time: what a loaded machine does not stretch
            row.update(plan_row(plan, scene, start, goal))
        except Exception as exc:  # noqa: BLE001 -- a failing query is a row, never a failed sweep
            row.update(_error(exc), time_plan=time.perf_counter() - t1)
            yield row
            continue
        if plan.path is not None and checks.get("ocp") is not None:
            row.update(_ocp_columns(plan, scene, checks["ocp"]))
        if plan.path is not None and checks.get("ompl"):
            row.update(_ompl_columns(plan, scene, start, goal, checks["ompl"], checks["ompl_planner"]))
        yield row


def run_task(task, skip=frozenset()) -> list[dict]:
    """All rows of :func:`iter_task` (what a Dask worker runs and sends back)."""
    return list(iter_task(task, skip))
