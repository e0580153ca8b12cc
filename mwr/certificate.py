"""What ``Plan.status == "optimal"`` certifies (docs/theory.md, "What the certificate says").

A :class:`Certificate` records, for one planned query:

* the cost the edge families found, and what polishing and the chain search did to it;
* the chain search's resolution, its bound, whether it was **exhaustive** below that
  bound (it ran to its end: no sampled chain cheaper than the bound was left
  unexplored), and how many configurations it had, kept in its tube and expanded;
* the returned path read as a contact chain, with the polish result (gradient of the
  chain's exact cost in its events' parameters: the jump conditions);
* the PMP and lemma checks at every event (from the plan's jump points): the tangent
  heading at arc ends and touches (Lemma 3), λ3 = 0 there for tight pieces (Lemma 4),
  and the control law (24) with |φ_i| ≤ 1 on every free piece.

What it proves: the path is feasible (exact collision check) and its cost is exact; it is
the optimum of the families' graph joined with the sampled chain graph at the stated
resolution (nothing in that graph below the bound was missed, when ``exhaustive``); its
free pieces are extremals and its events satisfy the first-order conditions to the
printed residuals. Where a boundary is so long relative to b that a grid's stated cap
bound (``grid_spacing``), the graph and the search are those of the coarser spacing. What it does not prove: global optimality among all paths — a
cheaper chain whose events fall between the samples by more than the sampling can
resolve is not excluded. Finer resolutions narrow that gap (:mod:`mwr.chain_search`).

A scene with an obstacle more than ``mwr.planner.MAX_SCALE_RATIO`` b across is planned by
the small-b limit (:mod:`mwr.limit`, ``source`` "limit"): the certificate then proves
more, global optimality to within ``limit_gap`` (every path costs at least the Euclidean
length of the centre's shortest path), and the search and lemma fields are empty (NaN, 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["Certificate", "lemma_checks"]


@dataclass(frozen=True)
class Certificate:
    """The evidence behind one plan (module docstring). Costs are wheel rotation; counts are configurations."""

    families_cost: float              # the edge families' shortest path
    polished_cost: float              # after polishing the families' chain
    search_cost: float                # the cheapest sampled chain the search found below its bound (inf: none)
    final_cost: float
    source: str                       # "families", "polish", "restart", "chain search", "touch insertion", "kink descent" or "limit"
    resolution: object                # mwr.chain_search.Resolution (None: search off)
    bound: float                      # the search looked for chains cheaper than this
    exhaustive: bool
    configurations: int
    tube: int                         # configurations with d(I, v) + d(v, G) < bound
    expanded: int
    checked: int                      # free-piece edges collision-checked
    chain: object                     # the returned path as an mwr.chain.Chain
    gradient_norm: float              # |∂J/∂x| of that chain at its parameters (central differences)
    max_tangent_error: float          # Lemma 3 at arc ends and touches
    max_lambda3: float                # Lemma 4: |λ3| at tangent jump points of tight pieces
    max_residual: float               # control law (24) on the free pieces
    max_abs_phi: float                # max |φ_i| on the free pieces (≤ 1)
    # {obstacle: {grid: spacing}} where a stated cap made a boundary grid coarser than its b/k (scene units):
    # "jumps" (b/8), "equal_angle" (b/16), "chain_search" (b/samples_per_b), "detour" (b/2); empty: none bound
    grid_spacing: dict = field(default_factory=dict)
    # source "limit" (obstacles beyond mwr.planner.MAX_SCALE_RATIO b): cost − optimum ≤ limit_gap, proved (mwr.limit)
    limit_gap: float = math.nan

    @property
    def improved(self) -> bool:
        """Whether polishing or the chain search found something cheaper than the families."""
        return self.final_cost < self.families_cost - 1e-12

    def summary(self) -> str:
        if self.source == "limit":
            return (f"small-b limit (an obstacle is beyond mwr.planner.MAX_SCALE_RATIO half axles across): the "
                    f"Euclidean shortest path of the centre, E = {self.final_cost - self.limit_gap:.15g}, driven "
                    f"with rotations in place at its ends; returned {self.final_cost:.15g}, within "
                    f"{self.limit_gap:.3g} of the optimum (every path costs at least E)")
        res = self.resolution
        searched = f"{self.search_cost:.9f}" if self.resolution is not None else "off"
        lines = [f"families {self.families_cost:.9f}, polished {self.polished_cost:.9f}, "
                 f"chain search {searched}: returned {self.final_cost:.9f} (from {self.source})"]
        if res is not None:
            lines.append(f"chain search at {res.samples_per_b} samples per b, {res.headings} headings: "
                         f"{'exhaustive' if self.exhaustive else 'NOT exhaustive'} below {self.bound:.9f}; "
                         f"{self.configurations} configurations, {self.tube} in the tube, {self.expanded} expanded, "
                         f"{self.checked} free pieces checked")
        lines.append(f"chain {self.chain.kinds or '(free)'}; |∂J/∂x| = {self.gradient_norm:.2e}; "
                     f"Lemma 3 {self.max_tangent_error:.1e}, Lemma 4 |λ3| {self.max_lambda3:.1e}, "
                     f"law (24) residual {self.max_residual:.1e}, max|φ| {self.max_abs_phi:.9f}")
        if self.grid_spacing:
            lines.append("capped grids (spacing, coarser than the usual b/k): " + "; ".join(
                f"obstacle {j} " + ", ".join(f"{name} {h:.4g}" for name, h in grids.items())
                for j, grids in sorted(self.grid_spacing.items())))
        return "\n".join(lines)


def lemma_checks(jump_points) -> tuple[float, float, float, float]:
    """(max tangent error, max |λ3| at tight tangent jumps, max control-law residual, max |φ|) over jump points."""
    terr = lam = res = phi = 0.0
    for jp in jump_points:
        if jp.kind in ("tangent", "touch"):
            terr = max(terr, jp.tangent_error)
        ext = jp.free_piece
        if ext is None or ext.kind == "trivial":
            continue
        res = max(res, float(ext.residual))
        phi = max(phi, float(ext.max_abs_phi))
        if jp.kind == "tangent" and ext.kind == "tight" and jp.lambda3 is not None:
            lam = max(lam, abs(jp.lambda3))
    return terr, lam, res, phi if phi else math.nan
