"""The completeness check of issue 12 as a report: plan, OCP and reference on adversarial scenes, one line each.

For seeds ``--first`` … ``--first + --n − 1`` of :func:`mwr.scenes.adversarial.adversarial_scene`:
the plan (with the families' cost and where the final path came from), the uniform OCP
seeded from it (N = 300, horizon 1.5× the duration; where IPOPT does not converge there, the
next grid of :data:`ocp.ladder.LADDER`) with its discretisation bound, and the
reference planner at levels 1 and 2. A line is flagged ``OCP<`` where the OCP is cheaper than
the plan by more than its bound, ``REF<`` where a reference is below the plan − 1e-9.
The same checks as ``pytest -m slow tests/test_adversarial.py``, with the figures printed.
Run: ``python benchmarks/adversarial_check.py [--n 300] [--first 0] [--seeds 16,41] [--resolution 4,32]
[--no-reference] [--no-ocp] [--thorough]`` (``--seeds`` overrides ``--first``/``--n``; ``--resolution``
is the chain search's ``samples_per_b,headings``, default the planner's).
``--against REPORT`` runs only the references, against the plan costs printed in an earlier
report of this script (9 decimals, so a reference is flagged below ``plan − 1e-9 − 5e-10``):
``python benchmarks/adversarial_check.py --against report.txt``.
"""

from __future__ import annotations

import argparse
import time

import mwr
from mwr.scenes.adversarial import adversarial_scene


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--no-ocp", action="store_true")
    ap.add_argument("--no-reference", action="store_true")
    ap.add_argument("--thorough", action="store_true", help="plan with mwr.plan(..., thorough=True)")
    ap.add_argument("--seeds", type=str, default=None, help="comma-separated seeds (instead of --first/--n)")
    ap.add_argument("--resolution", type=str, default=None, help="samples_per_b,headings of the chain search")
    ap.add_argument("--against", type=str, default=None, help="a report of this script: references only")
    args = ap.parse_args()
    if args.against:
        return references_against(args.against)
    seeds = ([int(v) for v in args.seeds.split(",")] if args.seeds else list(range(args.first, args.first + args.n)))
    options = {"cache": False, "thorough": args.thorough}
    if args.resolution:
        spb, hd = (int(v) for v in args.resolution.split(","))
        options["resolution"] = mwr.chain_search.Resolution(spb, hd)
    if not args.no_ocp:
        import ocp
    flags = {"OCP<": 0, "REF<": 0, "improved": 0, "ocp_failed": 0}
    worst_gap = 0.0
    t_all = time.perf_counter()
    for seed in seeds:
        sc = adversarial_scene(seed)
        t = time.perf_counter()
        p = mwr.plan(sc, **options)
        tp = time.perf_counter() - t
        c = p.certificate
        line = (f"{seed:4d} {sc.name:28s} plan {p.cost:.9f} families {c.families_cost:.9f} ({c.source}) "
                f"exp {c.expanded} {tp:.2f}s")
        flag = []
        if c.improved:
            flags["improved"] += 1
        if not args.no_ocp:
            solved = ocp.solve_converged(sc, p.path)      # N = 300, T = 1.5·duration unless IPOPT fails there
            res = solved.result
            if len(solved.attempts) > 1:
                line += f" [OCP at N={res.N}, T={res.T:.3g} after {len(solved.attempts) - 1} failed]"
            bound = res.discretisation_bound()
            gap = (p.cost - res.cost) / p.cost
            line += f" | OCP {res.cost:.9f} ({res.status[:12]}) bound {bound:.1e} gap {gap:+.1e}"
            if not res.success:
                flags["ocp_failed"] += 1
                flag.append("OCP-FAILED")
            elif res.cost < p.cost - bound - 1e-9:
                flags["OCP<"] += 1
                flag.append("OCP<")
            if res.success:
                worst_gap = max(worst_gap, gap)
        if not args.no_reference:
            for level in (1, 2):
                ref = mwr.plan_reference(sc, resolution=level)
                line += f" | ref{level} {ref.cost:.6f}"
                if ref.cost < p.cost - 1e-9:
                    flags["REF<"] += 1
                    flag.append(f"REF{level}<")
        print(line + ("  " + " ".join(flag) if flag else ""), flush=True)
    print(f"{len(seeds)} scenes in {time.perf_counter() - t_all:.0f} s: {flags}; largest relative OCP gain over the "
          f"plan {worst_gap:.2e}", flush=True)


def references_against(report: str) -> None:
    """The reference at levels 1 and 2 against each plan cost of ``report`` (lines "seed name plan cost …")."""
    import re
    plans = {}
    with open(report) as f:
        for line in f:
            m = re.match(r"\s*(\d+) (adversarial_\S+)\s+plan (\d+\.\d+)", line)
            if m:
                plans[int(m.group(1))] = float(m.group(3))
    below, worst, t_all = 0, -float("inf"), time.perf_counter()
    for seed, cost in sorted(plans.items()):
        sc = adversarial_scene(seed)
        line = f"{seed:4d} {sc.name:28s} plan {cost:.9f}"
        for level in (1, 2):
            ref = mwr.plan_reference(sc, resolution=level)
            line += f" | ref{level} {ref.cost:.9f} ({ref.status})"
            worst = max(worst, cost - ref.cost)
            if ref.cost < cost - 1e-9 - 5e-10:
                below += 1
                line += f"  REF{level}<"
        print(line, flush=True)
    print(f"{len(plans)} scenes in {time.perf_counter() - t_all:.0f} s: a reference below the plan on {below}; "
          f"largest plan − reference {worst:.2e}", flush=True)


if __name__ == "__main__":
    main()
