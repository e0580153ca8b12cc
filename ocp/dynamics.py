"""The model of docs/theory.md, "Model and cost" in CasADi: q̇ = u1 f1(q) + u2 f2(q) and its RK4 step.

One RK4 step per interval.
"""

from __future__ import annotations

import casadi as ca

__all__ = ["vector_field", "rk4_function"]


def vector_field(q, u, b: float):
    """ẋ = (u1+u2)/2 cos θ, ẏ = (u1+u2)/2 sin θ, θ̇ = (u2−u1)/(2b) (docs/theory.md, "Model and cost")."""
    v = 0.5 * (u[0] + u[1])
    return ca.vertcat(v * ca.cos(q[2]), v * ca.sin(q[2]), (u[1] - u[0]) / (2.0 * b))


def rk4_function(b: float, name: str = "F") -> ca.Function:
    """F(q, u, h): one classical RK4 step of length h with the control u held constant."""
    q = ca.SX.sym("q", 3)
    u = ca.SX.sym("u", 2)
    h = ca.SX.sym("h")
    k1 = vector_field(q, u, b)
    k2 = vector_field(q + 0.5 * h * k1, u, b)
    k3 = vector_field(q + 0.5 * h * k2, u, b)
    k4 = vector_field(q + h * k3, u, b)
    return ca.Function(name, [q, u, h], [q + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)], ["q", "u", "h"], ["q_next"])
