"""Exact polishing of a contact chain (docs/theory.md, "Polishing").

For a chain of fixed combinatorics (:mod:`mwr.chain`) the cost

    J(x) = Σ_k d_RS(departure_k, arrival_{k+1}) + Σ_k cost(event_k)

is an exact function of the events' continuous parameters x (s_a, s_b of an arc; s of
a touch; s, θ_a, θ_b of a rotation), evaluated with the closed-form RS distance (one
vectorised call for many x, :func:`batch_cost`), so the free pieces' words may change as
x moves. J has kinks (a word's segment vanishing, the optimal word changing, a junction
of a boundary's pieces), and its unconstrained minimum usually cuts into an obstacle
(shortening an arc makes the free piece before it enter P). So :func:`polish` descends
by a compass search from the given (free) chain that accepts a step only where the
chain's RS-optimal words stay collision-free, each round evaluating all 2n moves in one
call, refining the step by 4 down to 1e-8 of its start; then takes up to 20 BFGS steps
on central differences from there (accepted only if free). A chain whose own words
collide is minimised without the constraint (BFGS, then the compass search) and the
result kept only if free. A result is accepted only if the chain's exact path
(:meth:`~mwr.chain.Chain.path`) passes the exact collision check and is cheaper.

Stationarity is the jump condition of the first variation (seed §IV-B; F'(s) = ±1 at
arc ends and touches, and ∂J/∂s = ∂J/∂θ_a = ∂J/∂θ_b = 0 at a rotation):
``PolishResult.gradient`` is the central-difference gradient of J at the result (step
1e-6), which is small where J is smooth there and O(1) on a kink; the tolerance of the
minimisation is a compass step of 1e-8 of its start (0.05·b in arc length, 0.05 rad)
and BFGS's gradient tolerance 1e-10. Approximate: a local method, from the chain given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from .chain import Chain, segments_free
from .path import Path
from .reeds_shepp import free_distance, shortest_free_paths

__all__ = ["PolishResult", "polish", "batch_cost"]


@dataclass(frozen=True)
class PolishResult:
    """The polished chain, its exact path and the stationarity data."""

    chain: Chain
    path: Path | None                 # the exact path of ``chain`` (None: no free realisation)
    cost: float                       # J at the result (= path.cost where path is not None)
    start_cost: float                 # J at the chain given
    gradient: np.ndarray              # central-difference ∂J/∂x at the result
    evaluations: int
    improved: bool                    # a free chain cheaper than the one given (by > 1e-12) was found

    @property
    def gradient_norm(self) -> float:
        return float(np.linalg.norm(self.gradient)) if len(self.gradient) else 0.0


def polish(chain: Chain, scene, *, step: float | None = None) -> PolishResult:
    """Minimise the chain's exact cost over its events' continuous parameters (module docstring).

    Parameters
    ----------
    chain : mwr.chain.Chain
    scene : mwr.Scene
    step : float, optional
        Initial compass step in arc length (default 0.05·b; 0.05 rad in headings).
    """
    b = scene.robot.b
    x0 = chain.params
    f0 = chain.cost(scene)
    path0 = chain.path(scene)
    if not len(x0):
        return PolishResult(chain, path0, f0, f0, np.zeros(0), 0, False)
    grad0 = _gradient(lambda X: batch_cost(chain, scene, X), x0)
    if np.max(np.abs(grad0)) < 1e-7:
        # already stationary where J is smooth (arc ends and touches placed by the jump condition)
        return PolishResult(chain, path0, f0, f0, grad0, 2 * len(x0), False)
    scale = _scales(chain, b if step is None else step)
    best_chain, best_path, best_cost = chain, path0, (path0.cost if path0 is not None else math.inf)

    def consider(x):
        nonlocal best_chain, best_path, best_cost
        cand = chain.with_params(x)
        if cand.cost(scene) < best_cost - 1e-12:
            p = cand.path(scene)
            if p is not None and p.cost < best_cost - 1e-12:
                best_chain, best_path, best_cost = cand, p, p.cost

    if path0 is not None:
        # from a free start: a compass search that keeps every step collision-free, then a few BFGS steps
        # from its result (an interior optimum to full precision; kept only if free)
        x, _, evaluations = _feasible_descent(chain, scene, x0, scale)
        consider(x)
        x2, _, more = _minimise(chain, scene, best_chain.params, scale, compass=False, maxiter=20)
        evaluations += more
        consider(x2)
    else:
        # no free start (a free piece's optimal words collide): the unconstrained minimiser, kept only if free
        x, _, evaluations = _minimise(chain, scene, x0, scale)
        consider(x)
    grad = _gradient(lambda X: batch_cost(chain, scene, X), best_chain.params)
    cost = best_path.cost if best_path is not None else best_chain.cost(scene)
    return PolishResult(best_chain, best_path, cost, f0, grad, evaluations,
                        best_path is not None and (path0 is None or best_path.cost < path0.cost - 1e-12))


def batch_cost(chain: Chain, scene, X) -> np.ndarray:
    """J at many parameter vectors X (K, n) at once: one vectorised RS call over all their free pieces."""
    b = scene.robot.b
    X = np.atleast_2d(np.asarray(X, dtype=float))
    K = len(X)
    ends = [np.broadcast_to(np.asarray(chain.start, dtype=float), (K, 3))]
    total = np.zeros(K)
    i = 0
    for ev in chain.events:
        g = scene.grown(ev.obstacle)
        if ev.kind == "rotation":
            pose = g.pose(X[:, i])
            a, d = pose.copy(), pose.copy()
            a[:, 2], d[:, 2] = X[:, i + 1], X[:, i + 2]
            total += b * np.abs(X[:, i + 2] - X[:, i + 1])
            i += 3
        else:
            turn = 0.0 if ev.heading_class == 1 else math.pi
            a = g.pose(X[:, i])
            a[:, 2] += turn
            if ev.kind == "arc":
                d = g.pose(X[:, i + 1])
                d[:, 2] += turn
                total += np.abs(X[:, i + 1] - X[:, i])
                i += 2
            else:
                d = a
                i += 1
        ends += [a, d]
    ends.append(np.broadcast_to(np.asarray(chain.goal, dtype=float), (K, 3)))
    frm = np.concatenate(ends[0::2])
    to = np.concatenate(ends[1::2])
    dist = np.asarray(free_distance(frm, to, b)).reshape(len(ends) // 2, K)
    return total + dist.sum(axis=0)


def _minimise(chain: Chain, scene, x0: np.ndarray, scale: np.ndarray, *, compass: bool = True,
              maxiter: int = 60) -> tuple[np.ndarray, float, int]:
    """BFGS on batched central differences, then a batched compass search for kinks (module docstring)."""
    n = len(x0)
    count = [0]
    h = 1e-7
    eye = np.eye(n)

    def fg(x):
        X = np.vstack([x, x + h * eye, x - h * eye])
        v = batch_cost(chain, scene, X)
        count[0] += len(X)
        return float(v[0]), (v[1:n + 1] - v[n + 1:]) / (2 * h)

    x, fx = x0.copy(), fg(x0)[0]
    res = minimize(fg, x, jac=True, method="BFGS", options={"gtol": 1e-10, "maxiter": maxiter})
    if np.all(np.isfinite(res.x)) and res.fun < fx:
        x, fx = np.asarray(res.x, dtype=float), float(res.fun)
    if not compass or np.max(np.abs(fg(x)[1])) < 1e-7:
        return x, fx, count[0]
    # compass search (for kinks): all 2n moves evaluated in one call; the best improving one is taken
    # (an improvement must exceed the rounding of J, 64 ulp, or the search would wander on noise)
    step = scale.copy()
    noise = 64 * np.spacing(max(abs(fx), 1.0))
    for _ in range(150):
        if np.max(step / scale) <= 1e-8:
            break
        X = np.vstack([x + np.diag(step), x - np.diag(step)])
        v = batch_cost(chain, scene, X)
        count[0] += len(X)
        k = int(np.argmin(v))
        gain = fx - float(v[k])
        if gain > noise:
            x, fx = X[k], float(v[k])
        if gain <= 1e-12:                  # nothing (or nothing that matters) at this step: refine it
            step = step * 0.25
    return x, fx, count[0]


def _free(chain: Chain, scene, X) -> np.ndarray:
    """Whether the chain at each parameter vector of X is free with its RS-optimal words (one batched check)."""
    b = scene.robot.b
    chains = [chain.with_params(x) for x in X]
    pairs = [pq for c in chains for pq in c.ends(scene)]
    paths = shortest_free_paths(np.array([p for p, _ in pairs]), np.array([q for _, q in pairs]), b)
    ok = segments_free(paths, scene)
    return ok.reshape(len(chains), -1).all(axis=1)


def _feasible_descent(chain: Chain, scene, x0: np.ndarray, scale: np.ndarray, top: int = 4):
    """Compass search from a free point that accepts only collision-free moves (the best of ``top`` improving ones)."""
    x, fx = x0.copy(), float(batch_cost(chain, scene, x0)[0])
    n = len(x)
    count = 1
    step = scale.copy()
    for _ in range(200):
        if np.max(step / scale) <= 1e-8:
            break
        X = np.vstack([x + np.diag(step), x - np.diag(step)])
        v = batch_cost(chain, scene, X)
        count += 2 * n
        order = [k for k in np.argsort(v)[:top] if fx - v[k] > 1e-12]
        moved = False
        if order:
            ok = _free(chain, scene, X[order])
            for k, f in zip(order, ok):
                if f:
                    x, fx, moved = X[k], float(v[k]), True
                    break
        if not moved:
            step = step * 0.25
    return x, fx, count


def _scales(chain: Chain, length: float) -> np.ndarray:
    out = []
    for ev in chain.events:
        if ev.kind == "rotation":
            out += [0.05 * length, 0.05, 0.05]
        else:
            out += [0.05 * length] * len(ev.params)
    return np.array(out, dtype=float)


def _gradient(f, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences of the batched objective ``f`` at x (one call)."""
    n = len(x)
    v = f(np.vstack([x + h * np.eye(n), x - h * np.eye(n)]))
    return (v[:n] - v[n:]) / (2 * h)
