"""Independent check of a grid solution: the exact flow of its piecewise-constant control
(docs/theory.md, "Model and cost").

On an interval with constant wheels (u1, u2) the motion is closed form — a translation
(ω = 0) or a rotation about the instantaneous centre (v/ω to the left) — so the control
returned by the uniform OCP defines a continuous trajectory exactly, without RK4. This
module integrates it from X_0 (``rollout``), and reports where it ends against the goal
and its clearance from every obstacle on ``per_interval`` points per interval (mwr's
signed distances): the evidence that a grid solution is a real, feasible path of its
cost (the cost Σ (|u1| + |u2|)/2 Δt is exact for that control).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Rollout", "rollout"]


@dataclass(frozen=True)
class Rollout:
    states: np.ndarray          # (N·per_interval + 1, 3)
    end_error: float            # max |exact end − X_N| over x, y, θ
    min_clearance: float        # min over samples and obstacles of sd − r
    cost: float                 # Σ (|u1| + |u2|)/2 Δt


def _flow(q, u1, u2, t, b):
    v = 0.5 * (u1 + u2)
    w = (u2 - u1) / (2.0 * b)
    th = q[2] + w * t
    if abs(w) * max(np.max(np.abs(t)), 1e-300) < 1e-9:
        mid = q[2] + 0.5 * w * t
        return np.stack([q[0] + v * t * np.cos(mid), q[1] + v * t * np.sin(mid), th], axis=-1)
    return np.stack([q[0] + v / w * (np.sin(th) - np.sin(q[2])), q[1] - v / w * (np.cos(th) - np.cos(q[2])), th],
                    axis=-1)


def rollout(res, per_interval: int = 16) -> Rollout:
    """Exact flow of ``res.U`` from ``res.X[0]`` (module docstring)."""
    scene = res.problem.scene
    b = scene.robot.b
    dt = res.dt
    q = np.array(res.X[0], dtype=float)
    out = [q[None, :]]
    frac = np.arange(1, per_interval + 1) / per_interval * dt
    for u1, u2 in res.U:
        seg = _flow(q, float(u1), float(u2), frac, b)
        out.append(seg)
        q = seg[-1]
    states = np.concatenate(out)
    end_error = float(np.max(np.abs(states[-1] - res.X[-1])))
    clear = float(np.min(scene.clearance(states[:, :2]))) if scene.obstacles else float("inf")
    return Rollout(states, end_error, clear, float(0.5 * np.sum(np.abs(res.U)) * dt))
