"""Exact polishing of a contact chain (docs/theory.md, "Polishing").

For a chain of fixed combinatorics (:mod:`mwr.chain`) the cost

    J(x) = Σ_k d_RS(departure_k, arrival_{k+1}) + Σ_k cost(event_k)

is an exact function of the events' continuous parameters x (s_a, s_b of an arc; s of
a touch; s and the unpinned headings θ_a, θ_b of a rotation), evaluated with the
closed-form RS distance (one vectorised call for many x, :func:`batch_cost`), so the free
pieces' words may change as x moves — except for a piece whose word the chain fixes
(``Chain.words``), which costs that word's closed form. J has kinks (a word's segment vanishing, the optimal word changing, a junction
of a boundary's pieces), and its unconstrained minimum usually cuts into an obstacle
(shortening an arc makes the free piece before it enter P). So :func:`polish` descends
by a compass search from the given (free) chain that accepts a step only where the
chain's words stay collision-free, each round evaluating all moves in one call (every
coordinate, and per rotation the diagonals θ_a ± θ_b, so that a cusp can open), refining the step by 4 down to 1e-8 of its start; then takes up to 20 BFGS steps
on central differences from there (accepted only if free). A chain whose own words
collide is minimised without the constraint (BFGS, then the compass search) and the
result kept only if free. A result is accepted only if the chain's exact path
(:meth:`~mwr.chain.Chain.path`) passes the exact collision check and is cheaper. With
``penalised=True`` a descent on J + μ·(exact depth of each piece's word in the obstacles),
each piece taking the best of its four cheapest words, follows where the feasible descent
jams on a constraint active at the optimum (:func:`_penalised_descent`); with ``sampled=True``
as well, that descent starts with gradient sampling (:func:`_sampled_descent`), which follows a
kink of J that runs obliquely to every coordinate.

Stationarity is the jump condition of the first variation (seed §IV-B; F'(s) = ±1 at
arc ends and touches, and ∂J/∂s = ∂J/∂θ_a = ∂J/∂θ_b = 0 at a rotation):
``PolishResult.gradient`` is the central-difference gradient of J at the result (step
1e-6), which is small where J is smooth there and O(1) on a kink; the tolerance of the
minimisation is a compass step of 1e-8 of its start (0.05·b in arc length, 0.05 rad)
and BFGS's gradient tolerance 1e-10. Approximate: a local method, from the chain given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import minimize, nnls

from .chain import Chain, piece_costs, segments_free
from .path import Path
from .reeds_shepp import candidate_costs, candidate_paths

__all__ = ["PolishResult", "polish", "batch_cost", "penetration"]

_PENALTY = 1e3          # μ·b of the penalised descent: a depth of 1e-3·b costs as much as b of path
SAMPLED_ITERATIONS = 100
"""Steps of gradient sampling in a ``sampled`` polish (:func:`_sampled_descent`)."""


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


def polish(chain: Chain, scene, *, step: float | None = None, penalised: bool = False,
           sampled: bool = False) -> PolishResult:
    """Minimise the chain's exact cost over its events' continuous parameters (module docstring).

    Parameters
    ----------
    chain : mwr.chain.Chain
    scene : mwr.Scene
    step : float, optional
        Initial compass step in arc length (default 0.05·b; 0.05 rad in headings).
    penalised : bool
        Where the feasible descent stops off stationarity (|∂J/∂x| > 1e-6: a constraint
        active at the optimum, or a free piece whose shortest word starts to collide), run
        the penalised descent (:func:`_penalised_descent`: J + μ·exact depth, each free
        piece taking the best of its 4 cheapest words) and the feasible descent again from
        its result; also from a chain whose own words collide. Slower; default False.
    sampled : bool
        With ``penalised``: the penalised descent starts with :data:`SAMPLED_ITERATIONS` steps
        of gradient sampling (:func:`_sampled_descent`) before its compass search — for a
        chain held on an oblique kink of J (a word's segment vanishing where the constraint
        binds), along which no coordinate move descends. Slower still (the whole polish
        4.5 s with 5 parameters on adversarial scene 97, 26 s with 10 on scene 41); default False.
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

    def consider(x, base=chain):
        nonlocal best_chain, best_path, best_cost
        cand = base.with_params(x, scene)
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
        # a constraint active at the optimum jams the feasible compass search: the penalised descent, then
        # the feasible one again from where it stopped
        jammed = penalised and np.max(np.abs(_gradient(lambda X: batch_cost(chain, scene, X),
                                                       best_chain.params))) > 1e-6
        worded, x3 = (_penalised_descent(chain, scene, best_chain.params, scale, _PENALTY / b, sampled) if jammed
                      else (chain, best_chain.params))
        if jammed and _free(worded, scene, x3[None])[0]:
            x4, _, more = _feasible_descent(worded, scene, x3, scale * 1e-2)
            evaluations += more
            consider(x4, worded)
    else:
        # no free start (a free piece's optimal words collide): the unconstrained minimiser, kept only if free
        x, _, evaluations = _minimise(chain, scene, x0, scale)
        consider(x)
        worded, x3 = (_penalised_descent(chain, scene, x0, scale, _PENALTY / b, sampled) if penalised
                      else (chain, x0))
        if penalised and _free(worded, scene, x3[None])[0]:
            x4, _, more = _feasible_descent(worded, scene, x3, scale * 1e-2)
            evaluations += more
            consider(x4, worded)
    grad = _gradient(lambda X: batch_cost(chain, scene, X), best_chain.params)
    cost = best_path.cost if best_path is not None else best_chain.cost(scene)
    return PolishResult(best_chain, best_path, cost, f0, grad, evaluations,
                        best_path is not None and (path0 is None or best_path.cost < path0.cost - 1e-12))


def batch_cost(chain: Chain, scene, X) -> np.ndarray:
    """J at many parameter vectors X (K, n) at once: one vectorised RS call over all their free pieces."""
    frm, to, words, events = _batch_ends(chain, scene, X)
    m = len(chain.events) + 1
    return events + piece_costs(frm, to, scene.robot.b, words).reshape(m, -1).sum(axis=0)


def _batch_ends(chain: Chain, scene, X):
    """The free pieces' (from, to) configurations and words, piece-major ((m+1)·K rows), and Σ event costs (K,)."""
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
            i += 1
            for end, pin, ref in ((a, ev.pin_a, ev.theta_a), (d, ev.pin_b, ev.theta_b)):
                if pin:       # on the tangent of that class, unwrapped next to the event's own heading
                    h = pose[:, 2] + (0.0 if pin == 1 else math.pi)
                    end[:, 2] = ref + np.remainder(h - ref + math.pi, 2 * math.pi) - math.pi
                else:
                    end[:, 2] = X[:, i]
                    i += 1
            total += b * np.abs(d[:, 2] - a[:, 2])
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
    m = len(ends) // 2
    words = np.repeat(np.array([chain.word_of(i) for i in range(m)], dtype=int), K)
    return frm, to, words, total


def _minimise(chain: Chain, scene, x0: np.ndarray, scale: np.ndarray, *, compass: bool = True,
              maxiter: int = 60) -> tuple[np.ndarray, float, int]:
    """BFGS on batched central differences, then a batched compass search for kinks (module docstring)."""
    n = len(x0)
    count = [0]
    h = 1e-7
    eye = np.eye(n)

    def fg(x):
        X = np.vstack([x, x + h * eye, x - h * eye])
        if not np.all(np.isfinite(X)):
            return math.inf, np.zeros(n)
        v = batch_cost(chain, scene, X)
        count[0] += len(X)
        if not np.all(np.isfinite(v)):         # a fixed word that does not exist here: a wall, not a slope
            return (float(v[0]) if np.isfinite(v[0]) else math.inf), np.zeros(n)
        return float(v[0]), (v[1:n + 1] - v[n + 1:]) / (2 * h)

    x, fx = x0.copy(), fg(x0)[0]
    with np.errstate(all="ignore"):
        res = minimize(fg, x, jac=True, method="BFGS", options={"gtol": 1e-10, "maxiter": maxiter})
    if np.all(np.isfinite(res.x)) and res.fun < fx:
        x, fx = np.asarray(res.x, dtype=float), float(res.fun)
    if not compass or np.max(np.abs(fg(x)[1])) < 1e-7:
        return x, fx, count[0]
    # compass search (for kinks): all 2n moves evaluated in one call; the best improving one is taken
    # (an improvement must exceed the rounding of J, 64 ulp, or the search would wander on noise)
    t, D = 1.0, _directions(chain, scale)
    noise = 64 * np.spacing(max(abs(fx), 1.0))
    for _ in range(150):
        if t <= 1e-8:
            break
        X = np.vstack([x + t * D, x - t * D])
        v = batch_cost(chain, scene, X)
        count[0] += len(X)
        k = int(np.argmin(v))
        gain = fx - float(v[k])
        if gain > noise:
            x, fx = X[k], float(v[k])
        if gain <= 1e-12:                  # nothing (or nothing that matters) at this step: refine it
            t *= 0.25
    return x, fx, count[0]


def penetration(chain: Chain, scene, X) -> np.ndarray:
    """Σ over free pieces of the depth by which the piece's word enters an obstacle (exact), at each x of X (K,)."""
    from .chain_search import _RSRows

    X = np.atleast_2d(np.asarray(X, dtype=float))
    frm, to, words, _ = _batch_ends(chain, scene, X)
    depth = _RSRows(frm, to, scene.robot.b, words).exact_depth(scene)
    return depth.reshape(-1, len(X)).sum(axis=0)


def _penalised_pieces(chain: Chain, scene, X, mu: float, words: int = 4, per_segment: int = 8):
    """Per x of X: Σ_events cost + Σ_pieces min over the piece's ``words`` cheapest words of (cost + μ·depth).

    Returns (values (K,), chosen word per piece (K, m)). Taking the best penalised word per
    piece lets a piece whose shortest word enters an obstacle move to the extremal word
    that stays free (a free piece of an optimal path need only be locally optimal). The
    word is chosen by its sampled depth (``per_segment`` points a segment: cheap), and
    penalised by the exact depth of the chosen word (the sampled trace misses the
    shallow entries next to a contact that matter here).
    """
    from .chain_search import _RSRows

    b = scene.robot.b
    X = np.atleast_2d(np.asarray(X, dtype=float))
    K, m = len(X), len(chain.events) + 1
    frm, to, _, events = _batch_ends(chain, scene, X)
    costs = candidate_costs(frm, to, b)
    costs = np.where(np.isnan(costs), np.inf, costs)
    top = np.argsort(costs, axis=1)[:, :words]                          # (R, w)
    c_top = np.take_along_axis(costs, top, axis=1)
    R = len(frm)
    rows = _RSRows(np.repeat(frm, words, axis=0), np.repeat(to, words, axis=0), b, top.ravel())
    depth = rows.depth(scene, per_segment).reshape(R, words)
    val = np.where(np.isfinite(c_top), c_top + mu * depth, np.inf)
    k = np.argmin(val, axis=1)
    chosen = top[np.arange(R), k]
    exact = _RSRows(frm, to, b, chosen).exact_depth(scene)
    value = c_top[np.arange(R), k] + mu * exact
    chosen = np.where(k == 0, -1, chosen)                               # the cheapest word: −1
    return events + value.reshape(m, K).sum(axis=0), chosen.reshape(m, K).T


def _penalised_descent(chain: Chain, scene, x_free: np.ndarray, scale: np.ndarray, mu: float,
                       sampled: bool = False):
    """Compass search on the penalised cost (:func:`_penalised_pieces`), then back to the last free point.

    With ``sampled``, gradient sampling (:func:`_sampled_descent`) on the penalised cost first.

    The penalty lets arcs shorten, contacts slide and free pieces change word where the
    feasible compass search jams on a constraint that is active at the optimum (a free
    piece grazing ∂P_j, or its shortest word backing into the contact it arrives at). Its
    minimum may enter an obstacle by O(1/μ²): the result, with the words it chose, is
    pulled back along the segment to ``x_free`` by bisection on the exact check (the
    largest free fraction). Returns the chain with those words and its parameters.
    """
    def F(X):
        return _penalised_pieces(chain, scene, X, mu)

    v0, w0 = F(x_free[None])
    x, fx = x_free.copy(), float(v0[0])
    if sampled:
        x, fx = _sampled_descent(lambda X: F(X)[0], x, fx, scale)
    t, D = 1.0, _directions(chain, scale)
    for _ in range(120):
        if t <= 1e-6:           # the feasible descent that follows refines to 1e-8
            break
        X = np.vstack([x + t * D, x - t * D])
        v, _ = F(X)
        k = int(np.argmin(v))
        if fx - float(v[k]) > 1e-12:
            x, fx = X[k], float(v[k])
            t = min(2.0 * t, 1.0)                     # a successful move: the next may be longer
        else:
            t *= 0.25
    words = F(x[None])[1][0]
    out = replace(chain, words=tuple(int(w) for w in words) if np.any(words >= 0) else ())
    if _free(out, scene, x[None])[0]:
        return out, x
    if not _free(out, scene, x_free[None])[0]:
        return out, x
    lo, hi = 0.0, 1.0                       # x_free + t (x − x_free): free at lo
    for _ in range(40):
        t = 0.5 * (lo + hi)
        if _free(out, scene, (x_free + t * (x - x_free))[None])[0]:
            lo = t
        else:
            hi = t
        if hi - lo < 1e-12:
            break
    return out, x_free + lo * (x - x_free)


def _sampled_descent(f, x0: np.ndarray, f0: float, scale: np.ndarray, iterations: int | None = None,
                     seed: int = 0) -> tuple[np.ndarray, float]:
    """Gradient sampling (Burke, Lewis & Overton 2005) on the batched objective ``f`` from x0.

    Each step takes the gradient at x (central differences, step 1e-7 of ``scale``) and at n + 1
    points drawn uniformly from the ball of radius ε (in units of ``scale``) around it (forward
    differences: those points are off every kink almost surely), and
    moves along minus the least-norm element of their convex hull (a small NNLS problem),
    with an Armijo backtracking line search. Across a kink the sampled gradients lie on
    both sides and the least-norm element points along it: the descent follows an oblique
    valley of J on which a compass search stalls (every coordinate move climbs one of its
    walls). ε starts at 1e-2 and shrinks ten-fold whenever the least-norm gradient vanishes
    or the line search fails, down to 1e-9. Approximate (a local method; linear
    convergence); seeded, so reproducible. Returns (x, f(x)).
    """
    n = len(x0)
    rng = np.random.default_rng(seed)
    h = 1e-7
    E = np.eye(n) * h * scale
    x, fx, eps = x0.copy(), float(f0), 1e-2
    for _ in range(SAMPLED_ITERATIONS if iterations is None else iterations):
        if eps < 1e-9:
            break
        U = rng.normal(size=(n + 1, n))
        U *= (rng.uniform(size=(n + 1, 1)) ** (1.0 / n)) / np.linalg.norm(U, axis=1)[:, None]
        P = x + eps * U * scale
        v = f(np.vstack([P, (P[:, None, :] + E[None]).reshape(-1, n), x + E, x - E]))
        m = n + 1
        G = (v[m:m + m * n].reshape(m, n) - v[:m, None]) / h                # gradients in units of scale
        # at x itself central differences: x is typically where a descent stopped, on the kink, where a
        # one-sided difference mixes the two branches into a vector of neither
        G = np.vstack([(v[-2 * n:-n] - v[-n:]) / (2 * h), G])
        G = G[np.all(np.isfinite(G), axis=1)]
        d = -_least_norm(G) if len(G) else np.zeros(n)
        dd = float(d @ d)
        if not dd > 1e-20:
            eps *= 0.1
            continue
        t, moved = 1.0, False
        for _ in range(40):
            xt = x + t * d * scale
            ft = float(f(xt[None])[0])
            if ft < fx - 1e-6 * t * dd:
                x, fx, moved = xt, ft, True
                break
            t *= 0.5
        if not moved:
            eps *= 0.1
    return x, fx


def _least_norm(G: np.ndarray) -> np.ndarray:
    """The least-norm point of the convex hull of the rows of G, approximately: NNLS on ‖Gᵀw‖² + ρ²(Σw − 1)² with
    ρ = 1e3·(1 + max|G|), then w/Σw (exact as ρ → ∞; a descent direction needs no more)."""
    m = len(G)
    rho = 1e3 * (1.0 + float(np.max(np.abs(G))))
    A = np.vstack([G.T, rho * np.ones(m)])
    y = np.zeros(len(A))
    y[-1] = rho
    w, _ = nnls(A, y, maxiter=50 * m)
    return (w / w.sum()) @ G if w.sum() > 0 else G[0]


def _free(chain: Chain, scene, X) -> np.ndarray:
    """Whether the chain at each parameter vector of X is free with its RS-optimal words (one batched check)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    frm, to, words, _ = _batch_ends(chain, scene, X)
    paths = candidate_paths(frm, to, scene.robot.b, words)
    exists = np.array([p is not None for p in paths])
    ok = np.zeros(len(paths), dtype=bool)
    ok[exists] = segments_free([p for p in paths if p is not None], scene)
    return ok.reshape(-1, len(X)).all(axis=0)


def _feasible_descent(chain: Chain, scene, x0: np.ndarray, scale: np.ndarray, top: int = 4):
    """Compass search from a free point that accepts only collision-free moves (the best of ``top`` improving ones)."""
    x, fx = x0.copy(), float(batch_cost(chain, scene, x0)[0])
    n = len(x)
    count = 1
    t, D = 1.0, _directions(chain, scale)
    for _ in range(200):
        if t <= 1e-8:
            break
        X = np.vstack([x + t * D, x - t * D])
        v = batch_cost(chain, scene, X)
        count += len(X)
        order = [k for k in np.argsort(v)[:top] if fx - v[k] > 1e-12]
        moved = False
        # the cheapest improving move first (it is usually free), the others in one batch only where it is not
        if order and _free(chain, scene, X[order[0]][None])[0]:
            x, fx, moved = X[order[0]], float(v[order[0]]), True
        elif len(order) > 1:
            ok = _free(chain, scene, X[order[1:]])
            for k, f in zip(order[1:], ok):
                if f:
                    x, fx, moved = X[k], float(v[k]), True
                    break
        if not moved:
            t *= 0.25
    return x, fx, count


def _scales(chain: Chain, length: float) -> np.ndarray:
    out = []
    for ev in chain.events:
        if ev.kind == "rotation":
            out += [0.05 * length] + [0.05] * (len(ev.params) - 1)
        else:
            out += [0.05 * length] * len(ev.params)
    return np.array(out, dtype=float)


def _directions(chain: Chain, scale: np.ndarray) -> np.ndarray:
    """The compass search's directions (rows, scaled): every coordinate, and per rotation with both headings free
    the two diagonals (θ_a + θ_b turns the whole rotation, θ_b − θ_a changes its amount), without which a cusp
    (θ_a = θ_b, a kink of b|θ_b − θ_a|) cannot open into a rotation when only the joint move descends."""
    n = len(scale)
    rows = list(np.diag(scale))
    i = 0
    for ev in chain.events:
        k = len(ev.params)
        if ev.kind == "rotation" and k == 3:
            for sign in (1.0, -1.0):
                d = np.zeros(n)
                d[i + 1], d[i + 2] = scale[i + 1], sign * scale[i + 2]
                rows.append(d)
        i += k
    return np.array(rows).reshape(-1, n)


def _gradient(f, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences of the batched objective ``f`` at x (one call)."""
    n = len(x)
    v = f(np.vstack([x + h * np.eye(n), x - h * np.eye(n)]))
    with np.errstate(invalid="ignore"):          # a fixed word that stops existing: J = inf, a wall
        g = (v[:n] - v[n:]) / (2 * h)
    return np.where(np.isfinite(g), g, np.inf)
