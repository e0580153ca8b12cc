"""Why a free piece of an optimal chain need not be the shortest RS word: adversarial scene 10.

The chain read from the OCP's path on ``adversarial_scene(10)`` (an arc on obstacle 1, a
rotation in place at a contact with obstacle 0; parameters below, from
``ocp.solve_uniform(scene, mwr.plan(scene).path, N=300, time_factor=1.5)``) is evaluated
piece by piece: the four cheapest candidate words with their closed-form cost and the exact
depth by which each enters an obstacle (``_RSRows.exact_depth``). Then the penalised polish
(``mwr.polish.polish(..., penalised=True)``) is run from it. The figures quoted in
``docs/theory.md`` ("Free pieces need only be local optima") are this script's output.
Run: ``python benchmarks/chain_words_case.py``.
"""

from __future__ import annotations

import numpy as np

from mwr.chain import Chain, ContactEvent
from mwr.chain_search import _RSRows
from mwr.polish import _batch_ends, polish
from mwr.reeds_shepp import CANDIDATES, candidate_costs
from mwr.scenes.adversarial import adversarial_scene

EVENTS = (ContactEvent("arc", 1, 4.322896070595261, 4.012932727266805 - 4.322896070595261, -1),
          ContactEvent("rotation", 0, 3.0795652204790933, theta_a=-3.655971648811524, theta_b=-4.020533794873151))


def main() -> None:
    sc = adversarial_scene(10)
    b = sc.robot.b
    chain = Chain(sc.start, sc.goal, EVENTS)
    print(f"chain {chain}\nJ with the shortest words: {chain.cost(sc):.9f}")
    frm, to, _, _ = _batch_ends(chain, sc, chain.params[None])
    costs = candidate_costs(frm, to, b)
    for i in range(len(frm)):
        order = np.argsort(np.where(np.isnan(costs[i]), np.inf, costs[i]))[:4]
        depth = _RSRows(np.repeat(frm[i:i + 1], 4, 0), np.repeat(to[i:i + 1], 4, 0), b, order).exact_depth(sc)
        words = ", ".join(f"{CANDIDATES[k].kinds} {costs[i, k]:.5f} (depth {d:.1e})" for k, d in zip(order, depth))
        print(f"piece {i}: {words}")
    res = polish(chain, sc, penalised=True)
    print(f"penalised polish: {res.cost:.9f}, free exact path: {res.path is not None}, words {res.chain.words}")


if __name__ == "__main__":
    main()
