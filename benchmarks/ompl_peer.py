"""OMPL as a peer planner for benchmarks and slow tests (ORACLES.md, OMPL section).

``ompl_plan(scene, planner="InformedRRTstar", budget=2.0)`` runs one OMPL asymptotically
optimal planner (``InformedRRTstar`` or ``BITstar``) on ``ob.ReedsSheppStateSpace(b)``
(turning radius b) inside the scene's bounds, with

* state validity ``scene.clearance(p) >= margin``;
* a conservative motion validator (the default one samples uniformly and skips cusps):
  the motion between two states is *our* shortest Reeds–Shepp curve
  (``mwr.shortest_free_path``, the curve whose length ``mwr.free_distance`` gives), sampled
  at cost spacing ≤ ``step`` plus every segment junction (cusps included), each sample
  required to have ``scene.clearance >= margin`` with ``margin = step²/(8b) + step²/(8r)``:
  between two samples on one arc of radius ≥ b the robot disc stays inside the union of
  the two sample discs grown by that margin;
* ``ob.PathLengthOptimizationObjective``, ``ss.solve(budget)``, then ``og.PathSimplifier``
  (kept only if it lowers the cost).

The result's ``cost`` is the sum of ``mwr.free_distance`` over consecutive states of the
returned path (never OMPL's distance over interpolated states: OMPL's RS is too long for
short moves), reported only for an exact solution whose endpoints match the query.
The concatenated curve is then re-checked with the project's exact collision check
(``mwr.is_free``); ``verified`` says whether it passed.

Every call runs in a fresh subprocess (``spawn``) with a watchdog, so a crash or a
planner that ignores its time limit cannot take the caller down; the child ends with
``os._exit(0)`` (the bindings print a leak report at exit otherwise).
"""

from __future__ import annotations

import itertools
import math
import multiprocessing as mp
import os
import time
from dataclasses import dataclass

import numpy as np

PLANNERS = ("InformedRRTstar", "BITstar")


@dataclass(frozen=True)
class PeerResult:
    """What one OMPL run gave. ``cost`` is None unless ``ok``."""

    ok: bool
    cost: float | None              # sum of mwr.free_distance over consecutive states
    ompl_cost: float | None         # OMPL's own path length (its RS distance), for reference
    verified: bool                  # the concatenated mwr curve passed mwr.is_free exactly
    states: int
    status: str                     # OMPL's status string, or "crash" / "timeout" / "error: ..."
    time: float                     # wall time of the child's solve + simplify
    wall: float                     # wall time of the whole call, subprocess start included
    planner: str
    budget: float
    states_xyt: tuple = ()          # the path's states (x, y, θ), for re-checking a surprising answer


def _wrap(theta: float) -> float:
    """Heading in [-π, π) (OMPL rejects π)."""
    w = float(np.remainder(theta + math.pi, 2 * math.pi) - math.pi)
    return -math.pi if w >= math.pi else w


def _solve(scene_dict: dict, planner: str, budget: float, step: float | None, seed: int | None) -> dict:
    """The body of the child process: one OMPL planning run, returned as a plain dict."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    import mwr
    from mwr.scene import Scene

    ou.setLogLevel(ou.LOG_ERROR) if hasattr(ou, "setLogLevel") else None
    if seed is not None and hasattr(ou, "RNG"):
        ou.RNG.setSeed(int(seed))
    scene = Scene.from_dict(scene_dict)
    b, r = scene.robot.b, scene.robot.r
    step = 0.1 * b if step is None else float(step)
    margin = step ** 2 / (8 * b) + step ** 2 / (8 * r)

    sp = ob.ReedsSheppStateSpace(b)
    bounds = ob.RealVectorBounds(2)
    x0, y0, x1, y1 = scene.bounds
    bounds.setLow(0, x0)
    bounds.setLow(1, y0)
    bounds.setHigh(0, x1)
    bounds.setHigh(1, y1)
    sp.setBounds(bounds)
    sp.setLongestValidSegmentFraction(step / sp.getMaximumExtent())
    ss = og.SimpleSetup(sp)
    si = ss.getSpaceInformation()

    # Bounding discs (centre c, outer R, inner ρ: |p−c| − R ≤ sd(p) ≤ |p−c| − ρ) decide most points
    # without the exact signed distance, which is slow for smooth shapes (ellipses: ms per batch).
    # The answer is that of scene.clearance(p) >= margin, only computed faster.
    from mwr.collision import _bounding
    discs = [_bounding(o) for o in scene.obstacles]

    def clear(pts: np.ndarray) -> bool:
        for o, (c, outer, inner) in zip(scene.obstacles, discs):
            d = np.hypot(pts[:, 0] - c[0], pts[:, 1] - c[1])
            if np.any(d - inner - r < margin):
                return False
            near = d - outer - r < margin
            if np.any(near) and np.min(np.asarray(o.signed_distance(pts[near]), dtype=float)) - r < margin:
                return False
        return True

    def valid(s) -> bool:
        return clear(np.array([[s.getX(), s.getY()]]))

    def motion_free(qa, qb) -> bool:
        path = mwr.shortest_free_path(qa, qb, b)
        if not path.segments:
            return True
        n = max(2, math.ceil(path.cost / step) + 1)
        pts = np.vstack([path.state_at_cost(np.linspace(0.0, path.cost, n)), path.junctions])
        return clear(pts[:, :2])

    class Validator(ob.MotionValidator):
        def checkMotion(self, s1, s2):
            return motion_free((s1.getX(), s1.getY(), s1.getYaw()), (s2.getX(), s2.getY(), s2.getYaw()))

    ss.setStateValidityChecker(valid)
    mv = Validator(si)
    si.setMotionValidator(mv)                    # keep the Python reference `mv` alive

    start, goal = sp.allocState(), sp.allocState()
    for st, q in ((start, scene.start), (goal, scene.goal)):
        st.setX(float(q[0]))
        st.setY(float(q[1]))
        st.setYaw(_wrap(q[2]))
    ss.setStartAndGoalStates(start, goal)
    ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    ss.setPlanner(getattr(og, planner)(si))

    t0 = time.perf_counter()
    status = ss.solve(float(budget)).asString()
    out = {"status": status, "ok": False, "cost": None, "ompl_cost": None, "verified": False, "states": 0}
    if status != "Exact solution":
        out["time"] = time.perf_counter() - t0
        return out

    def read(path):
        return np.array([[s.getX(), s.getY(), s.getYaw()] for s in path.getStates()])

    def our_cost(q):
        return float(np.sum(mwr.free_distance(q[:-1], q[1:], b))) if len(q) > 1 else 0.0

    path = ss.getSolutionPath()
    q = read(path)
    cost = our_cost(q)
    ompl_cost = float(path.length())
    simp = og.PathGeometric(path)
    og.PathSimplifier(si).simplifyMax(simp)
    q2 = read(simp)
    c2 = our_cost(q2)
    if len(q2) >= 2 and c2 < cost:
        q, cost, ompl_cost = q2, c2, float(simp.length())
    out["time"] = time.perf_counter() - t0

    def same(a, c) -> bool:
        return (abs(a[0] - c[0]) <= 1e-6 and abs(a[1] - c[1]) <= 1e-6
                and abs(math.remainder(a[2] - c[2], 2 * math.pi)) <= 1e-6)

    if len(q) < 2 or not same(q[0], scene.start) or not same(q[-1], scene.goal):
        out["status"] = status + " (endpoints do not match the query)"
        return out
    whole = mwr.Path(tuple(q[0]), (), b)
    for a, c in itertools.pairwise(q):
        whole = whole.concatenate(mwr.shortest_free_path(tuple(a), tuple(c), b), tol=1e-6)
    out.update(ok=True, cost=cost, ompl_cost=ompl_cost, states=len(q), states_xyt=[tuple(map(float, x)) for x in q],
               verified=bool(mwr.is_free(whole, scene.obstacles, r)))
    return out


def _child(conn, scene_dict, planner, budget, step, seed) -> None:
    try:
        conn.send(_solve(scene_dict, planner, budget, step, seed))
    except Exception as e:  # noqa: BLE001 -- the child reports any failure as a status; a failed send is a "crash"
        conn.send({"status": f"error: {type(e).__name__}: {e}"})
    conn.close()
    os._exit(0)


def ompl_plan(scene, planner: str = "InformedRRTstar", budget: float = 2.0, *, step: float | None = None,
              seed: int | None = None, slack: float = 30.0) -> PeerResult:
    """One OMPL run on ``scene``'s query in a subprocess (killed after ``budget + slack`` s)."""
    if planner not in PLANNERS:
        raise ValueError(f"planner: must be one of {PLANNERS}, got {planner!r}")
    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe(duplex=False)
    t0 = time.perf_counter()
    proc = ctx.Process(target=_child, args=(child, scene.to_dict(), planner, float(budget), step, seed),
                       daemon=True)
    proc.start()
    child.close()
    res = None
    if parent.poll(budget + slack):
        try:
            res = parent.recv()
        except EOFError:
            res = {"status": "crash"}
    else:
        res = {"status": "timeout" if proc.is_alive() else "crash"}
    proc.join(5.0)
    if proc.is_alive():
        proc.kill()
        proc.join()
    parent.close()
    wall = time.perf_counter() - t0
    return PeerResult(ok=bool(res.get("ok", False)), cost=res.get("cost"), ompl_cost=res.get("ompl_cost"),
                      verified=bool(res.get("verified", False)), states=int(res.get("states", 0)),
                      status=str(res.get("status")), time=float(res.get("time", math.nan)), wall=wall,
                      planner=planner, budget=float(budget), states_xyt=tuple(res.get("states_xyt", ())))


def ompl_available() -> bool:
    """Whether the OMPL bindings are installed (found, not imported: importing them here would
    make the bindings print a leak report when this process exits)."""
    import importlib.util
    try:
        return importlib.util.find_spec("ompl") is not None
    except (ImportError, ValueError):
        return False
