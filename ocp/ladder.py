"""The uniform OCP seeded from a path, re-solved on other grids until IPOPT converges.

IPOPT can stop short on one (N, T) and converge on its neighbours: on adversarial scenes
160 and 36 the uniform OCP at N = 300, T = 1.5·duration ends with "Maximum_Iterations_Exceeded"
or "Restoration_Failed", and converges at T = 1.25·duration or N = 400 to within its
discretisation bound of the plan. A failed solve says nothing about the plan, so an oracle
that stops there cannot disagree with it; :func:`solve_converged` keeps going down a fixed
ladder of grids (:data:`LADDER`) and returns the first converged solve, with every attempt.

The ladder is fixed in advance and does not depend on the answer: it is a retry on
non-convergence only, never a search for the grid that agrees with the plan.
"""

from __future__ import annotations

from dataclasses import dataclass

from .transcription import OCPResult, solve_uniform

__all__ = ["LADDER", "Converged", "solve_converged"]

LADDER = ((300, 1.5), (300, 1.25), (400, 1.5), (300, 2.0), (240, 1.5), (600, 1.5))
"""(N, time_factor) of the uniform OCP, tried in order until a solve converges."""


@dataclass(frozen=True)
class Converged:
    """The first converged solve of the ladder (``result``; the last attempt where none converged)."""

    result: OCPResult
    attempts: tuple            # ((N, time_factor, status), …) in the order tried

    @property
    def success(self) -> bool:
        return self.result.success


def solve_converged(scene, path, *, ladder=LADDER, **options) -> Converged:
    """:func:`ocp.solve_uniform` from ``path`` at each (N, time_factor) of ``ladder`` until one converges.

    ``options`` go to every :func:`~ocp.solve_uniform` call (e.g. ``ipopt_options``).
    Input errors (a seed in collision, a bad N) are raised at the first attempt.
    """
    attempts, res = [], None
    for N, tf in ladder:
        res = solve_uniform(scene, path, N=N, time_factor=tf, **options)
        attempts.append((N, tf, res.status))
        if res.success:
            break
    return Converged(res, tuple(attempts))
