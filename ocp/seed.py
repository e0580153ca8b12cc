"""Initial guesses on a uniform grid: a Path sampled in time, or a plain interpolation
(docs/theory.md, "The numerical counterpart").

A path of duration D (at full wheel speed) is run slowed down to the OCP horizon T ≥ D:
q_k = q(t_k·D/T) with t_k = kT/N, and the wheel speeds are the path's scaled by D/T,
averaged over each interval (8-point midpoint rule, so an interval containing a switch
gets the fractional average). The split u = p − n takes p = max(u, 0), n = max(−u, 0).
Headings are the path's unwrapped headings; the goal heading of the OCP is taken from
the seed's end so the seed and the constraint agree on the winding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mwr.path import Path

from .errors import OcpInputError

__all__ = ["Seed", "seed_from_path", "interpolation_seed", "perturbed_seed"]


@dataclass(frozen=True)
class Seed:
    """States X (N+1, 3) on t_k = kT/N and wheel speeds U (N, 2) (interval averages); ``label`` for reports."""

    X: np.ndarray
    U: np.ndarray
    T: float
    label: str = ""

    @property
    def N(self) -> int:
        return len(self.U)


def seed_from_path(path: Path, N: int, T: float, label: str = "path") -> Seed:
    """Sample ``path`` onto the grid of N intervals over [0, T] (module docstring); T ≥ path.duration."""
    if not isinstance(path, Path):
        raise OcpInputError("path", f"must be an mwr.Path, got {type(path).__name__}")
    D = path.duration
    if not (math.isfinite(T) and T >= D * (1 - 1e-12)) or T <= 0:
        raise OcpInputError("T", f"must be finite and at least the seed path's duration {D:.6g}, got {T!r}")
    t = np.linspace(0.0, T, N + 1)
    scale = D / T
    X = path.state_at(t * scale) if D > 0 else np.tile(np.array(path.start), (N + 1, 1))
    sub = (np.arange(8) + 0.5) / 8
    tm = (t[:-1, None] + sub[None, :] * (T / N)) * scale
    if D > 0:
        u1, u2 = path.wheel_speeds(tm)
        U = np.stack([u1.mean(axis=1), u2.mean(axis=1)], axis=1) * scale
    else:
        U = np.zeros((N, 2))
    return Seed(np.asarray(X, dtype=float), np.clip(U, -1.0, 1.0), float(T), label)


def interpolation_seed(q0, q1, N: int, T: float, b: float, label: str = "interpolation") -> Seed:
    """Straight-line interpolation of (x, y, θ) from q0 to q1 (θ linearly, unwrapped as given).

    Wheel speeds from finite differences: v = Δp·u(θ)/Δt, ω = Δθ/Δt, u1 = v − bω,
    u2 = v + bω, clipped to [−1, 1]. Not dynamically consistent: a plain, structure-free
    guess for the multi-start search.
    """
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    f = np.linspace(0.0, 1.0, N + 1)[:, None]
    X = (1 - f) * q0 + f * q1
    dt = T / N
    d = np.diff(X, axis=0)
    thm = 0.5 * (X[:-1, 2] + X[1:, 2])
    v = (d[:, 0] * np.cos(thm) + d[:, 1] * np.sin(thm)) / dt
    w = d[:, 2] / dt
    U = np.clip(np.stack([v - b * w, v + b * w], axis=1), -1.0, 1.0)
    return Seed(X, U, float(T), label)


def perturbed_seed(seed: Seed, rng: np.random.Generator, amplitude: float, label: str | None = None) -> Seed:
    """``seed`` plus smooth random noise on the interior states (a few sine modes, ends kept) and on the controls."""
    N = seed.N
    s = np.linspace(0.0, 1.0, N + 1)
    noise = np.zeros_like(seed.X)
    for m in range(1, 4):
        noise += rng.normal(0.0, amplitude / m, 3)[None, :] * np.sin(m * math.pi * s)[:, None]
    U = np.clip(seed.U + rng.normal(0.0, 0.1, seed.U.shape), -1.0, 1.0)
    return Seed(seed.X + noise, U, seed.T, label or f"{seed.label}+noise({amplitude:g})")
