"""Costates of the uniform-grid solution from the defect multipliers (docs/theory.md, "The numerical counterpart").

Convention (docs/theory.md, "The numerical counterpart", checked there numerically): with the defect written
g_k = X_{k+1} − F(X_k, U_k) (:mod:`ocp.transcription`) and μ_k IPOPT's multiplier of g_k
(CasADi's Lagrangian f + μᵀg), the costate of docs/theory.md, "The maximum principle inside the free space" with λ0 = −2 is

    λ(t_{k+1}) = +2 μ_k,        k = 0 … N−1

(the 2 undoes the ½ of the cost; writing F − X_{k+1} would flip the sign; dividing the
defect by Δt would give 2μ_k/Δt). The exact discrete switching functions are

    φ_i,k = 2 μ_kᵀ ∂F/∂u_i (X_k, U_k) / Δt          (one per interval and wheel),

which satisfy the discrete control law exactly at a KKT point; the continuous
φ_i = ⟨λ, f_i⟩ of seed eq. (12) with λ at the interval midpoint (mean of its end values)
agrees to O(Δt). H_k = u1 φ1 + u2 φ2 − (|u1| + |u2|) (seed eq. 13).

Normalisation: λ is scaled by s = 1/max|φ_i| over the free intervals (no node or
half-step in contact), so that max|φ| = 1 there; s is reported (it is 1 to rounding when
the convention above holds, docs/theory.md, "The numerical counterpart") and H is computed with the scaled λ and λ0 = −2.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .transcription import OCPResult

__all__ = ["Costates", "costates", "contact_mask", "CONTACT_TOL"]

CONTACT_TOL = 1e-6
"""A node or half-step is in contact with obstacle j when m_j ≤ CONTACT_TOL (relative to max(1, r))."""


@dataclass(frozen=True)
class Costates:
    """λ at the nodes t_1..t_N, the switching functions and H per interval (module docstring).

    Attributes
    ----------
    t : (N+1,) node times; ``lam[k]`` is λ(t_{k+1}) (``lam_nodes`` adds NaN at t_0).
    lam : (N, 3) scaled costates λ(t_1..t_N).
    phi : (N, 2) discrete switching functions per interval (scaled).
    phi_continuous : (N, 2) ⟨λ_mid, f_i(q_mid)⟩ per interval (scaled).
    H : (N,) Hamiltonian per interval with the discrete φ.
    scale : the normalisation s (1 when the sign/scale convention holds).
    free : (N,) bool, interval free of contact (both nodes and the half-step).
    contact_node : (N+1,) obstacle index in contact at each node, −1 if none.
    """

    t: np.ndarray
    lam: np.ndarray
    phi: np.ndarray
    phi_continuous: np.ndarray
    H: np.ndarray
    scale: float
    free: np.ndarray
    contact_node: np.ndarray
    contact_half: np.ndarray

    @property
    def lam_nodes(self) -> np.ndarray:
        return np.vstack([np.full((1, 3), np.nan), self.lam])


def contact_mask(res: OCPResult, tol: float = CONTACT_TOL):
    """(contact index per node, per half-step): the obstacle with m_j ≤ tol·max(1, r), or −1."""
    scene = res.problem.scene
    n = len(scene.obstacles)
    N = res.N
    if n == 0:
        return np.full(N + 1, -1), np.full(N, -1)
    t = tol * max(1.0, scene.robot.r)
    mn = np.array([scene.grown(j).signed_distance(res.X[:, :2]) for j in range(n)]).reshape(n, -1)
    mh = np.array([scene.grown(j).signed_distance(res.X_half[:, :2]) for j in range(n)]).reshape(n, -1)
    cn = np.where(mn.min(axis=0) <= t, np.argmin(mn, axis=0), -1)
    ch = np.where(mh.min(axis=0) <= t, np.argmin(mh, axis=0), -1)
    return cn, ch


def costates(res: OCPResult, *, contact_tol: float = CONTACT_TOL, normalise: bool = True) -> Costates:
    """λ(t), φ1(t), φ2(t), H(t) of a uniform-grid solution (module docstring)."""
    N, dt = res.N, res.dt
    b = res.problem.scene.robot.b
    F = res.problem.F
    q, u, h = ca.SX.sym("q", 3), ca.SX.sym("u", 2), ca.SX.sym("h")
    dFdu = ca.Function("dFdu", [q, u, h], [ca.jacobian(F(q, u, h), u)]).map(N)
    J = np.array(dFdu(res.X[:-1].T, res.U.T, np.full((1, N), dt)))      # (3, 2N): blocks per interval
    J = J.reshape(3, 2, N, order="F").transpose(0, 2, 1)              # [row, k, wheel]; column 2k + wheel
    lam = 2.0 * res.mu                                                 # λ(t_{k+1})
    phi = np.einsum("ki,ikw->kw", lam, J) / dt
    lam_prev = np.vstack([lam[:1], lam[:-1]])
    lam_mid = 0.5 * (lam + lam_prev)
    th = 0.5 * (res.X[:-1, 2] + res.X[1:, 2])
    hv = 0.5 * (lam_mid[:, 0] * np.cos(th) + lam_mid[:, 1] * np.sin(th))
    phi_c = np.stack([hv - lam_mid[:, 2] / (2 * b), hv + lam_mid[:, 2] / (2 * b)], axis=1)
    cn, ch = contact_mask(res, contact_tol)
    free = (cn[:-1] < 0) & (cn[1:] < 0) & (ch < 0)
    scale = 1.0
    if normalise and np.any(free):
        m = float(np.max(np.abs(phi[free])))
        if m > 0:
            scale = 1.0 / m
    lam, phi, phi_c = lam * scale, phi * scale, phi_c * scale
    U = res.U
    H = U[:, 0] * phi[:, 0] + U[:, 1] * phi[:, 1] - (np.abs(U[:, 0]) + np.abs(U[:, 1]))
    return Costates(res.t, lam, phi, phi_c, H, scale, free, cn, ch)
