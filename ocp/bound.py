"""How far a uniform-grid solution may lie *below* the continuous optimum
(docs/theory.md, "The numerical counterpart").

The grid cost J_N is exact for the grid control (piecewise constant wheels, cost
Σ (|u1| + |u2|)/2 Δt), so everything rests on the exact flow of that control
(:func:`ocp.verify.rollout`): it is a real path of cost J_N from the start, but it ends
at q_e instead of the goal q_g (the RK4 error, δ = q_g − q_e) and it may dip into the
grown obstacles by d between the constrained points (nodes and RK4 half-steps). It is
therefore a feasible path to q_e for the robot of radius r − d, and with V_r(q) the
continuous optimum to q for radius r,

    J* − J_N  ≤  [V_r(q_g) − V_r(q_e)]  +  [V_r(q_e) − V_{r−d}(q_e)]
              =  ∇_q V · δ  +  ∂_r V · d  +  O(|δ|² + d²).

**A posteriori** (the default, :func:`a_posteriori_bound`): the two derivatives are
taken from the NLP's own sensitivities — ∇_q V ≈ ∂J_N/∂q_g = μ_{N−1}, the multiplier of
the last defect (the costate λ(T)/2 of :mod:`ocp.costates`), and ∂_r V ≈ ∂J_N/∂r = S_r,
the obstacle-constraint multipliers times ∂g/∂r (``OCPResult.radius_sensitivity``) —
and the end term is bounded by Cauchy–Schwarz, separately for position and heading, so
that it does not rely on the sign of δ:

    E = |μ_xy|·|δ_xy| + |μ_θ|·|δ_θ| + S_r·d,        bound = 2·E + 1e-8·|J_N|.

Assumptions, stated, not proved: V is differentiable at (q_g, r) and the grid
sensitivities approximate its derivatives (false where V is not differentiable — a goal
reached equally well by two paths, or where V grows like a square root of the end
error); the second-order remainder is below E (|δ| ≤ 3e-5 and d ≤ 1e-2 where it was
measured); d is the largest dip over 16 samples per interval of the exact flow. The
factor 2 is a safety margin and 1e-8·|J_N| covers IPOPT's tolerance; neither is
derived. Measured (``pytest tests/test_ocp_bound.py -m "slow or not slow" -s``), seeded from
a known optimum — obstacle-free pairs (Reeds–Shepp closed form), one- and two-disc scenes
(taut-string closed form), ``single_disc`` (certified plan) at N = 10–100: E is 1.05–1.64
times the gap J* − J_N and the bound 2.1–6.9 times it (2.1–3.3 where the gap is above
5e-8; 6.9 at a gap of 2.4e-8, a third of the floor 1e-8·|J_N|). The dip term's S_r matches the
closed form's derivative in the radius to 1e-7.

**A priori** (:func:`a_priori_bound`, the bound of earlier versions): built from Δt
alone, 4·[chord term + RK4 term] + dip term + 1e-8·|J_N| (its docstring); also a
heuristic, 6e3–6e5 times the measured gap. Kept for comparison, and for a caller who
prefers a bound that does not depend on the multipliers.
"""

from __future__ import annotations

import numpy as np

__all__ = ["discretisation_bound", "a_posteriori_bound", "a_priori_bound", "bound_terms", "METHODS"]

METHODS = ("a-posteriori", "a-priori")

SAFETY = 2.0
"""Factor on the first-order estimate E (a margin, not derived)."""

IPOPT_FLOOR = 1e-8
"""Relative share of |J_N| added for IPOPT's tolerance."""


def bound_terms(res) -> dict:
    """The measured parts of the a-posteriori bound of ``res`` (an ``ocp.OCPResult``).

    Returns a dict: ``delta`` (q_g − q_e, the exact flow's end error, (3,)), ``end``
    (|μ_xy||δ_xy| + |μ_θ||δ_θ|), ``dip`` (d ≥ 0), ``radius_sensitivity`` (S_r),
    ``obstacle`` (S_r·d) and ``estimate`` (E = end + obstacle).
    """
    from .verify import rollout

    ro = rollout(res, per_interval=16)
    delta = np.asarray(res.X[-1], dtype=float) - ro.states[-1]
    mu = np.asarray(res.mu[-1], dtype=float) if len(res.mu) else np.zeros(3)
    end = float(np.hypot(*mu[:2]) * np.hypot(*delta[:2]) + abs(mu[2]) * abs(delta[2]))
    dip = max(0.0, -ro.min_clearance) if res.problem.scene.obstacles else 0.0
    s_r = max(0.0, float(getattr(res, "radius_sensitivity", 0.0)))
    return {"delta": delta, "end": end, "dip": dip, "radius_sensitivity": s_r, "obstacle": s_r * dip,
            "estimate": end + s_r * dip}


def a_posteriori_bound(res) -> float:
    """2·E + 1e-8·|J_N| with E the first-order estimate of the module docstring (:func:`bound_terms`)."""
    return SAFETY * bound_terms(res)["estimate"] + IPOPT_FLOOR * abs(res.cost)


def a_priori_bound(res, scene) -> float:
    """The Δt-only bound of earlier versions: approximate, and far above the measured gap.

    Three effects: (i) between constrained points (nodes and half-steps, at most ℓ/2
    apart, ℓ = max_k |v_k| Δt) the path may cut a boundary arc of radius of curvature ≥ r
    (paper Proposition 1, docs/theory.md, "Model and cost"); a chord of an arc of angle δ = ℓ/(2r) saves rδ³/24,
    so over the contact length A (the length of the intervals with an end within ℓ²/(8r)
    of some ∂P_j — four times the sagitta (ℓ/2)²/(8r) of such a chord) the saving is
    ≤ A (ℓ/2)² / (24 r²); (ii) the RK4 local error for a turn rate ≤ 1/b is of order
    Δt (Δt/b)⁴/120 per step; (iii) the measured dip d of the exact flow, charged
    d·(Θ + 2) with Θ = Σ|ω|Δt the total turning. Bound = 4·[(i) + T(Δt/b)⁴/120] + (iii)
    + 1e-8·|J_N|. The factor 4 is a safety margin, not derived: a stated heuristic, not a
    proof; measured 6e3–6e5 times the gap of the cases of ``tests/test_ocp_bound.py``.
    """
    b, r = scene.robot.b, scene.robot.r
    dt = res.T / res.N
    v = 0.5 * np.abs(res.U[:, 0] + res.U[:, 1])
    ell = float(np.max(v)) * dt if len(v) else 0.0
    J = abs(res.cost)
    chord = 0.0
    if scene.obstacles and len(v):
        m = np.asarray(scene.clearance(res.X[:, :2]), dtype=float)
        near = np.minimum(m[:-1], m[1:]) <= ell * ell / (8.0 * r) + 1e-9   # may cut ∂P (4× the sagitta)
        contact = float(np.sum(v[near]) * dt)
        chord = contact * (0.5 * ell) ** 2 / (24.0 * r * r)
    rk4 = res.T * (dt / b) ** 4 / 120.0
    dip_term = 0.0
    if scene.obstacles and len(v):
        from .verify import rollout
        dip = max(0.0, -rollout(res, per_interval=16).min_clearance)
        turning = float(np.sum(np.abs(res.U[:, 1] - res.U[:, 0])) / (2.0 * b) * dt)
        dip_term = dip * (turning + 2.0)
    return 4.0 * (chord + rk4) + dip_term + IPOPT_FLOOR * J


def discretisation_bound(res, scene, method: str = "a-posteriori") -> float:
    """How far the grid solution ``res`` may lie below the continuous optimum (module docstring).

    Parameters
    ----------
    res : ocp.OCPResult
        A uniform-grid solution.
    scene : mwr.Scene
        Its scene (used by the a-priori method; the a-posteriori one reads
        ``res.problem.scene`` through the exact flow).
    method : {"a-posteriori", "a-priori"}
        The default first-order estimate from the measured end error and dip with the NLP's
        sensitivities (:func:`a_posteriori_bound`), or the Δt-only bound of earlier
        versions (:func:`a_priori_bound`). Both are approximate; neither is a proof.

    Raises
    ------
    ValueError
        An unknown ``method``.
    """
    if method == "a-posteriori":
        return a_posteriori_bound(res)
    if method == "a-priori":
        return a_priori_bound(res, scene)
    raise ValueError(f"method must be one of {METHODS}, got {method!r}")
