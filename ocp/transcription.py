"""The uniform-grid transcription of the minimum wheel-rotation problem
(docs/theory.md, "Model and cost" and "The numerical counterpart").

States q_k = (x, y, θ) on N+1 nodes t_k = kT/N, controls held constant on each interval
and split u = p − n with p, n ∈ [0, 1]² so that the cost of docs/theory.md, "Model and cost",

    J ≈ Σ_k (p1 + n1 + p2 + n2)_k / 2 · Δt,        Δt = T/N,

is linear (at an optimum p_i n_i = 0, so this is Σ (|u1| + |u2|)/2 Δt exactly for the
piecewise-constant control). Dynamics by **RK4 multiple shooting**: one classical RK4
step per interval (:mod:`ocp.dynamics`), with the defect written

    g_k = X_{k+1} − F(X_k, U_k) = 0            (the sign convention of docs/theory.md, "The numerical counterpart")

so that λ(t_{k+1}) = +2 μ_k (:mod:`ocp.costates`). Start and goal are fixed (the goal
heading with the winding of the seed). The final time T is fixed and must be at least
the seed path's duration at full wheel speed (cost is invariant to reparametrisation;
a longer T leaves the speed profile non-unique, docs/theory.md, "The numerical counterpart").

Obstacles: m(q) ≥ 0 at every node **and at every RK4 half-step** F(X_k, U_k, Δt/2)
(with nodes only the boundary arc degenerates into alternating steps and the cost comes
out below the optimum: the trap of docs/theory.md, "The numerical counterpart"), in the form of :mod:`ocp.shapes_casadi`
(closed form for discs, one separating angle per constrained point and obstacle
otherwise).

This is an approximation of the continuous problem, from both sides: switch times sit on
the grid (cost above the optimum) and the constraint is imposed at 2N+1 points only, so
a path may cut a boundary arc between them, and RK4 is not the exact flow (cost below).
:func:`ocp.bound.discretisation_bound` estimates how far below, a posteriori, from the
exact flow's end error and dip and the NLP's sensitivities (``mu`` and
``radius_sensitivity``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from mwr.path import Path
from mwr.scene import Scene

from . import validate as _v
from .bound import discretisation_bound
from .dynamics import rk4_function
from .errors import OcpInputError
from .seed import Seed, seed_from_path
from .shapes_casadi import initial_angles, point_constraints, scene_supports

__all__ = ["UniformOCP", "OCPResult", "solve_uniform", "discretisation_bound", "DEFAULT_IPOPT"]

DEFAULT_IPOPT = {"tol": 1e-10, "acceptable_tol": 1e-7, "max_iter": 3000, "print_level": 0, "sb": "yes",
                 "mu_strategy": "adaptive", "bound_relax_factor": 0.0}
"""IPOPT options used unless overridden by ``ipopt_options``.

``bound_relax_factor`` 0: IPOPT's default (1e-8) relaxes p, n ≥ 0 to ≥ −1e-8, and the
linear cost Σ(p + n)/2 Δt then drops by about 2e-8·T — every solution came out 3e-8
*below* the graph cost. With exact bounds the gaps are ~1e-9."""


@dataclass
class OCPResult:
    """Outcome of one IPOPT solve of the uniform-grid NLP (like scipy's OptimizeResult).

    ``status`` is IPOPT's return status (e.g. "Solve_Succeeded"); ``success`` is True
    only for a converged solve. Nothing is hidden: a failed solve still carries its
    last iterate. ``U`` holds the wheel speeds u = p − n per interval; ``mu`` the
    multipliers of the defects g_k (N, 3); ``X_half`` the RK4 half-step states;
    ``radius_sensitivity`` S_r = ∂J_N/∂r, the first-order change of the grid optimum with
    the robot radius, Σ_i ν_i ∂g_i/∂r over the obstacle constraints g_i ≥ 0 with IPOPT's
    multipliers ν_i (CasADi's sign: ν ≤ 0 on an active lower bound; ∂g_i/∂r = −1 for the
    separating-direction form, −2(R + r) for a disc's |p − c|² − (R + r)²), so S_r ≥ 0.
    """

    status: str
    success: bool
    cost: float
    N: int
    T: float
    t: np.ndarray
    X: np.ndarray
    U: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    X_half: np.ndarray
    mu: np.ndarray
    iterations: int
    solve_time: float
    build_time: float
    seed_label: str
    problem: "UniformOCP" = field(repr=False)
    rounds: int = 1
    n_constraints: int = 0
    verified: bool = True
    radius_sensitivity: float = 0.0

    @property
    def dt(self) -> float:
        return self.T / self.N

    @property
    def l1_cost(self) -> float:
        """Σ (|u1| + |u2|)/2 Δt of the returned control (equals ``cost`` when p·n = 0)."""
        return float(0.5 * np.sum(np.abs(self.U)) * self.dt)

    def discretisation_bound(self) -> float:
        """:func:`ocp.bound.discretisation_bound` of this solution (the a-posteriori estimate)."""
        return discretisation_bound(self, self.problem.scene)

    def __str__(self) -> str:
        return (f"uniform OCP N={self.N} T={self.T:.4g}: {self.status} cost={self.cost:.10g} "
                f"iters={self.iterations} solve={self.solve_time:.2f}s")


class UniformOCP:
    """The uniform-grid NLP for one scene, start, goal and N, solved from any number of seeds.

    Obstacle constraints are *pruned* per seed and then *verified*: for obstacle j the
    points (nodes, half-steps) whose seed neighbourhood (±``window`` intervals) comes
    within ``margin`` of ∂P_j are constrained; after the solve every node and half-step
    is checked against every obstacle, violated ones are added, and the NLP is solved
    again from the last iterate (at most ``max_rounds`` times). So the returned iterate
    satisfies m ≥ 0 at all 2N+1 points for all obstacles (``verified``), exactly as
    the unpruned NLP would require; pruning only makes the NLP smaller.

    Parameters
    ----------
    scene : mwr.Scene
    start, goal : (x, y, θ)
        Fixed end configurations; the goal heading is matched modulo 2π with the winding
        of each seed.
    N : int
        Number of intervals (N + 1 nodes).
    half_steps : bool
        Impose the obstacle constraints at the RK4 half-steps too (default True; see
        the module docstring — False reproduces the trap of docs/theory.md, "The numerical counterpart").
    ipopt_options : dict, optional
        Merged over :data:`DEFAULT_IPOPT`.
    margin : float, optional
        Pruning distance (default 2r); ``math.inf`` keeps every constraint.
    window : int, optional
        Pruning window in intervals (default max(2, N // 50)).

    Raises
    ------
    OcpInputError
        Bad scene, N, or a non-finite start/goal (InvalidConfigurationError).
    UnsupportedShapeError
        An obstacle without a CasADi support function.
    """

    def __init__(self, scene: Scene, start, goal, N: int, *, half_steps: bool = True, ipopt_options=None,
                 margin: float | None = None, window: int | None = None, max_rounds: int = 4):
        t0 = time.perf_counter()
        self.scene = _v.check_scene(scene)
        self.start = _v.check_configuration(start, "start")
        self.goal = _v.check_configuration(goal, "goal")
        self.N = N = _v.check_N(N)
        self.half_steps = bool(half_steps)
        self.ipopt_options = dict(DEFAULT_IPOPT)
        self.ipopt_options.update(ipopt_options or {})
        self.margin = 2.0 * scene.robot.r if margin is None else float(margin)
        self.window = max(2, N // 50) if window is None else int(window)
        self.max_rounds = int(max_rounds)
        self.supports = scene_supports(scene)
        self.F = rk4_function(scene.robot.b)
        T = ca.SX.sym("T")
        X = ca.SX.sym("X", 3, N + 1)
        P = ca.SX.sym("P", 2, N)
        Q = ca.SX.sym("Q", 2, N)
        Fm = self.F.map(N)
        Xh = Fm(X[:, :-1], P - Q, ca.repmat(0.5 * T / N, 1, N))
        self.half_function = ca.Function("Xh", [X, P, Q, T], [Xh])
        self._cache: dict = {}
        self.build_time = time.perf_counter() - t0

    # --- NLP for one constraint mask ------------------------------------------------------
    def _build(self, mask_node: np.ndarray, mask_half: np.ndarray):
        key = (mask_node.tobytes(), mask_half.tobytes())
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        N = self.N
        r = self.scene.robot.r
        T = ca.SX.sym("T")
        dt = T / N
        X = ca.SX.sym("X", 3, N + 1)
        P = ca.SX.sym("P", 2, N)
        Q = ca.SX.sym("Q", 2, N)
        Fm = self.F.map(N)
        Xn = Fm(X[:, :-1], P - Q, ca.repmat(dt, 1, N))
        Xh = Fm(X[:, :-1], P - Q, ca.repmat(0.5 * dt, 1, N))
        g = [ca.vec(X[:, 1:] - Xn)]
        lbg, ubg = [np.zeros(3 * N)], [np.zeros(3 * N)]
        dgdr = []                                       # ∂g/∂r of every obstacle row (for radius_sensitivity)
        angles, layout = [], []
        for j, (sup, disc) in enumerate(self.supports):
            for where, pts, mask in (("node", X, mask_node[j]), ("half", Xh, mask_half[j])):
                idx = np.flatnonzero(mask)
                n = len(idx)
                if n == 0:
                    continue
                sub = ca.horzcat(*[pts[:2, int(i)] for i in idx])
                a = None
                if not disc:
                    a = ca.SX.sym(f"a{j}{where}", 1, n)
                    angles.append(ca.vec(a))
                    layout.append((j, where, idx))
                for expr in point_constraints(sup, disc, sub[0, :], sub[1, :], a, r):
                    g.append(ca.vec(expr))
                    lbg.append(np.zeros(n))
                    ubg.append(np.full(n, np.inf))
                    dgdr.append(np.full(n, -2.0 * (sup.const + r) if disc else -1.0))
        w = ca.vertcat(ca.vec(X), ca.vec(P), ca.vec(Q), *angles)
        f = ca.sum1(ca.sum2(P + Q)) * 0.5 * dt
        gg = ca.vertcat(*g)
        solver = ca.nlpsol("uniform_ocp", "ipopt", {"x": w, "f": f, "g": gg, "p": T},
                           {"ipopt": self.ipopt_options, "print_time": False})
        lbx = np.full(w.numel(), -np.inf)
        ubx = np.full(w.numel(), np.inf)
        o = 3 * (N + 1)
        lbx[o:o + 4 * N] = 0.0
        ubx[o:o + 4 * N] = 1.0
        built = {"solver": solver, "layout": layout, "lbg": np.concatenate(lbg), "ubg": np.concatenate(ubg),
                 "lbx": lbx, "ubx": ubx, "n_constraints": int(gg.numel()) - 3 * N,
                 "dgdr": np.concatenate(dgdr) if dgdr else np.zeros(0)}
        if len(self._cache) > 8:
            self._cache.clear()
        self._cache[key] = built
        return built

    def _clearances(self, X: np.ndarray, Xh: np.ndarray):
        """m_j at nodes (n_obs, N+1) and half-steps (n_obs, N), from mwr's exact signed distances."""
        n = len(self.scene.obstacles)
        mn = np.array([self.scene.grown(j).signed_distance(X[:, :2]) for j in range(n)]).reshape(n, -1)
        mh = np.array([self.scene.grown(j).signed_distance(Xh[:, :2]) for j in range(n)]).reshape(n, -1)
        return mn, mh

    def _initial_mask(self, X: np.ndarray, Xh: np.ndarray):
        mn, mh = self._clearances(X, Xh)
        near_n = mn < self.margin
        near_h = mh < self.margin
        near = near_n[:, :-1] | near_n[:, 1:] | near_h        # per interval
        kernel = np.ones(2 * self.window + 1)
        w = self.window                       # "full" then the centred slice: also right when N < len(kernel)
        grow = np.array([np.convolve(row.astype(float), kernel, mode="full")[w:w + row.size] > 0
                         for row in near]).reshape(near.shape)
        mask_half = grow.copy()
        mask_node = np.zeros(mn.shape, dtype=bool)
        mask_node[:, :-1] |= grow
        mask_node[:, 1:] |= grow
        if not self.half_steps:
            mask_half[:] = False
        if not np.isfinite(self.margin):
            mask_node[:] = True
            mask_half[:] = self.half_steps
        return mask_node, mask_half

    # --- seeds ----------------------------------------------------------------------------
    def goal_heading(self, seed: Seed) -> float:
        """The goal heading plus the multiple of 2π closest to the seed's final heading."""
        g = self.goal[2]
        return g + 2 * math.pi * round((float(seed.X[-1, 2]) - g) / (2 * math.pi))

    def _x0(self, built, X, P, Q, Xh, angles_from=None):
        parts = [X.T.ravel(order="F"), P.T.ravel(order="F"), Q.T.ravel(order="F")]
        for j, where, idx in built["layout"]:
            pts = (X if where == "node" else Xh)[idx]
            a = np.unwrap(initial_angles(self.scene.obstacles[j], pts[:, :2]))
            if angles_from is not None and (j, where) in angles_from:
                old_idx, old_a = angles_from[(j, where)]
                pos = {int(i): v for i, v in zip(old_idx, old_a)}
                a = np.array([pos.get(int(i), v) for i, v in zip(idx, a)])
            parts.append(a)
        return np.concatenate(parts)

    def solve(self, seed: Seed) -> OCPResult:
        """Solve from ``seed`` (its T is the horizon); IPOPT failures are returned, not raised."""
        N = self.N
        if not isinstance(seed, Seed):
            raise OcpInputError("seed", f"must be an ocp.Seed, got {type(seed).__name__}")
        if seed.N != N:
            raise OcpInputError("seed", f"has {seed.N} intervals but the problem has N = {N}")
        T = _v.check_positive(seed.T, "T")
        X = np.array(seed.X, dtype=float)
        if not np.all(np.isfinite(X)) or not np.all(np.isfinite(seed.U)):
            raise OcpInputError("seed", "has non-finite states or controls")
        P = np.maximum(seed.U, 0.0)
        Q = np.maximum(-seed.U, 0.0)
        start = np.array(self.start)
        end = np.array([self.goal[0], self.goal[1], self.goal_heading(seed)])
        X[0], X[-1] = start, end
        Xh = np.array(self.half_function(X.T, P.T, Q.T, T)).T
        n_obs = len(self.scene.obstacles)
        if n_obs:
            mask_node, mask_half = self._initial_mask(X, Xh)
        else:
            mask_node, mask_half = np.zeros((0, N + 1), bool), np.zeros((0, N), bool)
        total_time, iters, rounds = 0.0, 0, 0
        t_build = 0.0
        angles_from = None
        while True:
            rounds += 1
            tb = time.perf_counter()
            built = self._build(mask_node, mask_half)
            t_build += time.perf_counter() - tb
            x0 = self._x0(built, X, P, Q, Xh, angles_from)
            lbx, ubx = built["lbx"].copy(), built["ubx"].copy()
            lbx[0:3] = ubx[0:3] = start
            lbx[3 * N:3 * N + 3] = ubx[3 * N:3 * N + 3] = end
            t0 = time.perf_counter()
            sol = built["solver"](x0=x0, lbx=lbx, ubx=ubx, lbg=built["lbg"], ubg=built["ubg"], p=T)
            total_time += time.perf_counter() - t0
            stats = built["solver"].stats()
            iters += int(stats.get("iter_count", 0))
            w = np.array(sol["x"]).ravel()
            lam = np.array(sol["lam_g"]).ravel()
            X = w[:3 * (N + 1)].reshape(N + 1, 3)
            o = 3 * (N + 1)
            P = w[o:o + 2 * N].reshape(N, 2)
            Q = w[o + 2 * N:o + 4 * N].reshape(N, 2)
            Xh = np.array(self.half_function(X.T, P.T, Q.T, T)).T
            k = o + 4 * N
            angles_from = {}
            for j, where, idx in built["layout"]:
                angles_from[(j, where)] = (idx, w[k:k + len(idx)])
                k += len(idx)
            if not n_obs:
                verified = True
                break
            mn, mh = self._clearances(X, Xh)
            tol = 1e-7
            add_n = (mn < tol) & ~mask_node
            add_h = ((mh < tol) & ~mask_half) if self.half_steps else np.zeros_like(mask_half)
            verified = not (add_n.any() or add_h.any())
            if verified or rounds >= self.max_rounds:
                break
            # add the violated points with their neighbourhoods and re-solve from this iterate
            for arr, add in ((mask_node, add_n), (mask_half, add_h)):
                rows, cols = np.nonzero(add)
                for jj, c in zip(rows, cols):
                    arr[jj, max(0, c - self.window):c + self.window + 1] = True
            if self.half_steps:
                mask_node[:, :-1] |= mask_half
                mask_node[:, 1:] |= mask_half
        status = str(stats.get("return_status", "unknown"))
        success = bool(stats.get("success", False)) and verified
        if not verified:
            status += " (unverified: constraint violations at pruned points after max_rounds)"
        res = OCPResult(status=status, success=success, cost=float(sol["f"]), N=N, T=T,
                        t=np.linspace(0.0, T, N + 1), X=X, U=P - Q, P=P, Q=Q, X_half=Xh,
                        mu=lam[:3 * N].reshape(N, 3), iterations=iters, solve_time=total_time,
                        build_time=self.build_time + t_build, seed_label=seed.label, problem=self)
        res.rounds = rounds
        res.n_constraints = built["n_constraints"]
        res.verified = verified
        res.radius_sensitivity = float(lam[3 * N:] @ built["dgdr"])
        return res


def solve_uniform(scene: Scene, path: Path, *, N: int = 400, T: float | None = None, time_factor: float = 1.25,
                  half_steps: bool = True, ipopt_options=None, check_free: bool = True,
                  margin: float | None = None) -> OCPResult:
    """Uniform-grid OCP from ``path.start`` to ``path``'s end, seeded from ``path`` (docs/theory.md, "The numerical counterpart").

    Parameters
    ----------
    scene : mwr.Scene
    path : mwr.Path
        Seed; must be collision-free in ``scene`` (checked unless ``check_free=False``).
    N : int
        Intervals (default 400).
    T : float, optional
        Final time, at least ``path.duration``; default ``time_factor · path.duration``.
    time_factor : float
        ≥ 1 (default 1.25). With T equal to the seed's duration the horizon binds (the seed
        runs at full wheel speed) and the multipliers carry a time price: φ then leaves
        [−1, 1]. A slack T leaves the cost unchanged (reparametrisation) and gives the
        costates of docs/theory.md, "The maximum principle inside the free space".
    half_steps, ipopt_options, margin : see :class:`UniformOCP`.

    Returns
    -------
    OCPResult
        With ``status`` and ``success``; an IPOPT failure is reported there, not raised.

    Raises
    ------
    OcpInputError
        A path in collision, T shorter than the path's duration, bad N, a non-finite T.
    UnsupportedShapeError
        An obstacle without a CasADi support function.
    """
    scene = _v.check_scene(scene)
    path = _v.check_path(path, scene)
    if check_free:
        _v.check_free(path, scene)
    tf = float(time_factor)
    if not math.isfinite(tf) or tf < 1.0:
        raise OcpInputError("time_factor", f"must be finite and ≥ 1, got {time_factor!r}")
    if T is None:
        T = tf * path.duration
    T = _v.check_positive(T, "T")
    if T < path.duration * (1 - 1e-12):
        raise OcpInputError("T", f"must be at least the seed path's duration {path.duration:.6g}, got {T:.6g}")
    problem = UniformOCP(scene, path.start, path.junctions[-1], N, half_steps=half_steps, ipopt_options=ipopt_options,
                         margin=margin)
    return problem.solve(seed_from_path(path, problem.N, T))
