"""ocp — the numerical counterpart of mwr (issue 5): CasADi/IPOPT cross-checks of the exact planner.

* :mod:`ocp.transcription` — uniform grid, RK4 multiple shooting, u = p − n (linear L1
  cost), obstacle constraints at nodes and RK4 half-steps (docs/theory.md, "The numerical counterpart"): ``solve_uniform``,
  ``UniformOCP`` (build once, solve from many seeds).
* :mod:`ocp.phase` — one phase per segment of a Path, exact closed-form flows, free
  durations, boundary pieces by entry/exit on ∂P: ``solve_phase``.
* :mod:`ocp.shapes_casadi` — support functions of every mwr shape in CasADi and the
  separating-direction constraint n·p − h(n) ≥ r.
* :mod:`ocp.seed` — initial guesses from any Path, interpolation, perturbations.
* :mod:`ocp.costates` — λ(t) = 2μ from the defect multipliers, φ1, φ2, H.
* :mod:`ocp.pmp` — the conditions of docs/theory.md, "The maximum principle inside the free
  space" and "Jump points and the paper's lemmas", as a report with tolerances.
* :mod:`ocp.ladder` — the uniform OCP re-solved on a fixed ladder of grids until IPOPT
  converges (``solve_converged``): a failed solve cannot disagree with the plan.
* :mod:`ocp.multistart` — many seeds with a progress bar: anything cheaper than the graph?
* :mod:`ocp.crosscheck` — graph plan vs OCPs in one call.
* :mod:`ocp.verify` — exact flow of a grid control: is the grid solution a real path?
* :mod:`ocp.bound` — how far a grid solution may lie below the continuous optimum
  (a posteriori, from the exact flow's end error and dip and the NLP's sensitivities).

It imports mwr; mwr never imports it (nor CasADi). Errors are :mod:`mwr.errors` members
(:mod:`ocp.errors`); IPOPT failures are reported in results (``status``, ``success``).
"""

from .bound import a_posteriori_bound, a_priori_bound, bound_terms
from .costates import Costates, costates
from .crosscheck import CrossCheck, crosscheck
from .errors import OcpError, OcpInputError, UnsupportedShapeError
from .ladder import LADDER, Converged, solve_converged
from .multistart import MultiStartResult, multistart
from .phase import PhaseOCP, PhaseResult, solve_phase
from .pmp import PMPReport, pmp_report
from .seed import Seed, interpolation_seed, perturbed_seed, seed_from_path
from .shapes_casadi import casadi_support
from .transcription import OCPResult, UniformOCP, discretisation_bound, solve_uniform
from .verify import Rollout, rollout

__all__ = ["solve_uniform", "UniformOCP", "OCPResult", "discretisation_bound", "solve_phase", "PhaseOCP",
           "PhaseResult", "Seed", "seed_from_path", "interpolation_seed", "perturbed_seed", "costates", "Costates",
           "pmp_report", "PMPReport", "multistart", "MultiStartResult", "crosscheck", "CrossCheck",
           "casadi_support", "rollout", "Rollout", "a_posteriori_bound", "a_priori_bound", "bound_terms",
           "UnsupportedShapeError", "OcpInputError", "OcpError",
           "solve_converged", "Converged", "LADDER"]
