"""The exact planner against OMPL, and how its graph grows with the number of obstacles.

(a) Per shipped scene with a path: our cost and time (``mwr.plan``), OMPL's cost after
fixed budgets (InformedRRTstar by default, see ``benchmarks/ompl_peer.py``; each run in
its own subprocess), the ratios OMPL cost / our cost and OMPL time / our time, and a loud
line for any scene where OMPL found a path cheaper than ours − 1e-6 (a planner bug).
(b) Scaling on random scenes (``mwr.scenes.generate.random_scene``): graph build time on
a fresh scene, query time on the built scene, vertex and edge counts per family, and
the log-log slope of build time against obstacle count.
(c) The completeness stages (``mwr.completion``) on 10-obstacle random scenes: the first
query on the built scene with the chain search on, split into its stages (the edge
families — the whole query before the completion stage existed —, polishing, restarts
from contacts, the chain search), the configurations the search had, kept and expanded,
the median first-query time against the 1 s target, and its ratio to the families' time.
(d) ``--scale``: the first plan on a fresh scene of n = 10, 30, 100, 300, 1000 random
obstacles (generator density), each (n, seed) in its own subprocess so that its peak RSS
is its own: the first ``mwr.plan`` (nothing built before it), a warm repeat of the same
query (``cache=False``; the scene's pair edges are kept), peak RSS, the obstacles the
bounded query built its graph on, the pairs and vertices and edges actually built, and
the split into families and chain search; then t(100)/t(10), t(1000)/t(100) and the
RSS targets of the scale issue. A first line gives the bytes per stored pair edge and
per scene-graph edge (tracemalloc, 30 obstacles).
Targets of the issues are printed next to the measurements, never asserted.

Run: ``python benchmarks/bench_planner.py [--budget 2 10] [--planner BITstar] [--quick]
[--skip-ompl] [--skip-scaling] [--skip-stages] [--stage-seeds 10]
[--scale [--scale-sizes 10 30 100 300 1000] [--scale-seeds 3]]`` (OMPL needs
``pip install -e ".[bench]"``).
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from ompl_peer import PLANNERS, ompl_available, ompl_plan

import mwr
from mwr.scenes.generate import random_scene

TOL = 1e-6


def families(counts: dict) -> list[str]:
    """The edge families in ``plan.counts`` (keys E1, E2, …, whatever the planner reports), in order."""
    return sorted((k for k in counts if k[:1] == "E" and k[1:].isdigit()), key=lambda k: int(k[1:]))


def timed(f):
    """(f(), seconds) — as ``timeit`` does: garbage collected before, the collector off while timing.

    The benchmark keeps many scenes' caches alive; a full collection of them would land
    on whichever query happens to run then.
    """
    gc.collect()
    gc.disable()
    try:
        t = time.perf_counter()
        out = f()
        return out, time.perf_counter() - t
    finally:
        gc.enable()


def timed_plan(scene, repeat: int):
    """Cold plan (graph built inside) and the median of ``repeat`` warm queries."""
    p, cold = timed(lambda: mwr.plan(scene, cache=False))
    warm = [timed(lambda: mwr.plan(scene, cache=False))[1] for _ in range(repeat)]
    return p, cold, statistics.median(warm) if warm else math.nan


def reference_note(scene) -> str:
    """The brute-force reference planner's cost, as a second opinion on an alarm."""
    try:
        ref = mwr.plan_reference(scene)
        return f"; reference planner (mwr.plan_reference) cost {ref.cost:.9f}"
    except mwr.MwrError as e:                       # a second opinion only
        return f"; reference planner failed: {type(e).__name__}: {e}"


def bench_scenes(budgets, planner: str, repeat: int) -> list[str]:
    print(f"(a) shipped scenes: mwr.plan against OMPL {planner} (budgets {', '.join(f'{b:g} s' for b in budgets)}; "
          "cost = sum of mwr.free_distance over OMPL's states; time ratio = OMPL budget / our cold time)")
    head = f"  {'scene':18s} {'ours cost':>11s} {'cold ms':>8s} {'warm ms':>8s}"
    for b in budgets:
        head += f" | {'OMPL@' + format(b, 'g') + 's':>11s} {'ratio':>9s} {'t ratio':>8s}"
    print(head)
    alarms = []
    have_ompl = ompl_available()
    for name in mwr.scenes.names():
        scene = mwr.scenes.load(name)
        p, cold, warm = timed_plan(scene, repeat)
        if p.status != "optimal":
            print(f"  {name:18s} {p.status}: {p.reason} (skipped)")
            continue
        line = f"  {name:18s} {p.cost:11.6f} {cold * 1e3:8.1f} {warm * 1e3:8.1f}"
        for b in budgets:
            if not have_ompl:
                line += f" | {'no ompl':>11s} {'':>9s} {'':>8s}"
                continue
            res = ompl_plan(scene, planner, b)
            if not res.ok:
                line += f" | {res.status[:11]:>11s} {'':>9s} {'':>8s}"
                continue
            flag = "" if res.verified else "!"
            line += f" | {res.cost:10.6f}{flag or ' '} {res.cost / p.cost:9.6f} {b / cold:8.1f}"
            if not res.verified:
                alarms.append(f"{name}: OMPL path at {b:g} s failed the exact re-check (mwr.is_free)")
            if res.cost < p.cost - TOL:
                alarms.append(f"{name}: OMPL {planner} at {b:g} s found cost {res.cost:.9f} < ours {p.cost:.9f} "
                              f"(by {p.cost - res.cost:.3g}){'' if res.verified else ' [unverified path]'}"
                              f"{reference_note(scene)}")
        print(line, flush=True)
    if not have_ompl:
        print("  (ompl not importable: OMPL columns skipped)")
    if alarms:
        print("  " + "!" * 78)
        for a in alarms:
            print(f"  !!! PLANNER BUG? {a}")
        print("  " + "!" * 78)
    else:
        print(f"  OMPL never found a path cheaper than ours − {TOL:g} on these scenes.")
    return alarms


def bench_scaling(sizes, seeds_for, repeat: int) -> None:
    print()
    print("(b) scaling on random scenes (random_scene(seed, n)); build = build_graph on a fresh scene, "
          "query = the first mwr.plan on the built scene (nothing of the query cached yet), "
          f"warm = median of {repeat} more of the same query (1 for n >= 20); counts kept/candidates, means over seeds; "
          "garbage collected before each timing and off during it, as timeit does")
    rows, printed_header = [], False
    for n in sizes:
        builds, queries, warms, totals, verts, edges = [], [], [], [], [], []
        fam: dict = {}
        seeds = seeds_for(n)
        for seed in seeds:
            scene = random_scene(seed, n)
            _, build = timed(lambda: mwr.build_graph(scene))
            p, query = timed(lambda: mwr.plan(scene, cache=False))
            q = [timed(lambda: mwr.plan(scene, cache=False))[1] for _ in range(max(1, repeat if n < 20 else 1))]
            builds.append(build)
            queries.append(query)
            warms.append(statistics.median(q))
            totals.append(build + query)
            verts.append(p.counts.get("vertices", 0))
            edges.append(p.graph.number_of_edges())
            for f in families(p.counts):
                fam.setdefault(f, []).append(p.counts[f])
        mean = statistics.fmean
        if not printed_header:
            print(f"  {'n':>3s} {'seeds':>5s} {'build ms':>9s} {'query ms':>9s} {'warm ms':>8s} {'total ms':>9s} {'verts':>6s} "
                  f"{'edges':>6s}  " + "  ".join(f"{f:>13s}" for f in fam))
            printed_header = True
        cells = "  ".join(f"{mean(k for _, k in v):6.0f}/{mean(c for c, _ in v):<6.0f}" for v in fam.values())
        print(f"  {n:3d} {len(seeds):5d} {mean(builds) * 1e3:9.1f} {mean(queries) * 1e3:9.1f} {mean(warms) * 1e3:8.1f} "
              f"{mean(totals) * 1e3:9.1f} {mean(verts):6.0f} {mean(edges):6.0f}  {cells}", flush=True)
        rows.append((n, mean(builds), mean(queries), mean(totals), max(totals), max(queries)))
    ns = np.array([r[0] for r in rows], dtype=float)
    tb = np.array([r[1] for r in rows])
    if len(ns) >= 2:
        slope, _ = np.polyfit(np.log(ns), np.log(tb), 1)
        big = ns >= 10
        tail = (f"; over n >= 10 alone: {np.polyfit(np.log(ns[big]), np.log(tb[big]), 1)[0]:.2f}"
                if big.sum() >= 2 else "")
        print(f"  Graph build time grows like n^{slope:.2f} in the obstacle count n (log-log least-squares slope "
              f"over n = {', '.join(str(int(v)) for v in ns)}{tail}).")
    for n, _, mq, mt, wt, wq in rows:
        if n == 10:
            print(f"  Target, 10 obstacles built and queried < 1 s: measured mean {mt:.3f} s, worst {wt:.3f} s -> "
                  f"{'met' if wt < 1 else 'NOT met'}.")
            print(f"  Target, query alone < 100 ms (first query on the built scene): measured mean {mq * 1e3:.1f} ms, "
                  f"worst {wq * 1e3:.1f} ms -> "
                  f"{'met' if wq < 0.1 else 'NOT met'}.")


def bench_stages(seeds) -> None:
    print()
    print("(c) completeness stages, 10 random obstacles: the first mwr.plan on the built scene (chain search at the "
          "default mwr.chain_search.Resolution()), seconds per stage; 'families' is the query as it was before the "
          "completion stage")
    stages = ("families", "polish", "restarts", "chain_search")
    print(f"  {'seed':>4s} {'total':>7s} " + " ".join(f"{s:>12s}" for s in stages) +
          f" {'configs':>8s} {'tube':>6s} {'expanded':>8s} {'gain':>9s}  source")
    totals, fams = [], []
    for seed in seeds:
        scene = random_scene(seed, 10)
        mwr.build_graph(scene)
        p, t = timed(lambda: mwr.plan(scene, cache=False))
        c = p.certificate
        totals.append(t)
        fams.append(p.timings["families"])
        print(f"  {seed:4d} {t:7.3f} " + " ".join(f"{p.timings.get(s, 0.0):12.3f}" for s in stages) +
              f" {c.configurations:8d} {c.tube:6d} {c.expanded:8d} {c.families_cost - c.final_cost:9.2e}  {c.source}",
              flush=True)
    med = statistics.median(totals)
    print(f"  Target, median first query with the chain search <= 1 s: measured {med:.3f} s "
          f"(mean {statistics.fmean(totals):.3f}, worst {max(totals):.3f}) -> {'met' if med <= 1 else 'NOT met'}; "
          f"ratio to the families' time: median {statistics.median(t / f for t, f in zip(totals, fams)):.1f}x, "
          f"of medians {med / statistics.median(fams):.1f}x.")


def scale_one(n: int, seed: int) -> dict:
    """One (n, seed) of (d), in this process: generate, first plan, warm plan, peak RSS."""
    from mwr import planner
    t = time.perf_counter()
    scene = random_scene(seed, n)
    gen = time.perf_counter() - t
    p, first = timed(lambda: mwr.plan(scene, cache=False))
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    _, warm = timed(lambda: mwr.plan(scene, cache=False))
    store = planner._pair_store(scene)
    return {"n": n, "seed": seed, "generate": gen, "first": first, "warm": warm, "rss_mb": rss, "cost": p.cost,
            "status": p.status, "graph_obstacles": p.counts.get("scene_obstacles", n),
            "pairs": len(store.kept), "all_pairs": n * (n - 1) // 2, "vertices": p.counts.get("vertices", 0),
            "edges": p.graph.number_of_edges(), "families": p.timings.get("families", math.nan),
            "chain_search": p.timings.get("chain_search", math.nan)}


def edge_bytes(n: int = 30, seed: int = 0) -> str:
    """Bytes per stored pair edge and per scene-graph edge (tracemalloc) on random_scene(seed, n)."""
    import tracemalloc
    from mwr import planner
    scene = random_scene(seed, n)
    for j in range(n):
        scene.grown(j)
    gc.collect()
    tracemalloc.start()
    a = tracemalloc.get_traced_memory()[0]
    store = planner._build_pairs(scene, [(j, k) for j in range(n) for k in range(j + 1, n)], {})
    gc.collect()
    b = tracemalloc.get_traced_memory()[0]
    sg = planner._scene_graph(scene, None)
    gc.collect()
    c = tracemalloc.get_traced_memory()[0]
    tracemalloc.stop()
    stored = sum(len(v) for v in store.kept.values())
    edges = sg.graph.number_of_edges()
    return (f"  storage, random_scene({seed}, {n}): {(b - a) / stored:.0f} bytes per stored pair edge "
            f"({stored} edges: Candidate, Path, vertices), {(c - b) / edges:.0f} bytes per scene-graph edge "
            f"({edges}, E4 without paths until read)")


def bench_scale(sizes, seeds: int) -> None:
    print()
    print("(d) scale: the first mwr.plan on a fresh random_scene(seed, n) (graph built inside), each run in its own "
          "subprocess; warm = the same query again (cache=False); RSS = the subprocess's peak; graph obst = obstacles "
          "the bounded query built its graph on; pairs = obstacle pairs whose edges were built (of all n(n-1)/2)")
    print(edge_bytes(), flush=True)
    print(f"  {'n':>5s} {'seed':>4s} {'first s':>8s} {'warm s':>7s} {'RSS MB':>7s} {'graph obst':>10s} "
          f"{'pairs':>14s} {'verts':>6s} {'edges':>6s} {'families':>8s} {'search':>7s} {'gen s':>6s}  cost")
    per_n: dict = {}
    for n in sizes:
        for seed in range(seeds if n < 300 else max(1, seeds - 1) if n < 1000 else max(1, seeds - 2)):
            out = subprocess.run([sys.executable, os.path.abspath(__file__), "--scale-one", str(n), str(seed)],
                                 capture_output=True, text=True)
            if out.returncode != 0:
                print(f"  {n:5d} {seed:4d} FAILED: {out.stderr.strip().splitlines()[-1] if out.stderr else out.returncode}")
                continue
            r = json.loads(out.stdout.strip().splitlines()[-1])
            per_n.setdefault(n, []).append(r)
            print(f"  {n:5d} {seed:4d} {r['first']:8.2f} {r['warm']:7.2f} {r['rss_mb']:7.0f} {r['graph_obstacles']:10d} "
                  f"{r['pairs']:6d}/{r['all_pairs']:<7d} {r['vertices']:6d} {r['edges']:6d} {r['families']:8.2f} "
                  f"{r['chain_search']:7.2f} {r['generate']:6.1f}  {r['cost']:.6f}", flush=True)
    mean = {n: statistics.fmean(r["first"] for r in rs) for n, rs in per_n.items()}
    rss = {n: max(r["rss_mb"] for r in rs) for n, rs in per_n.items()}
    for a, z in ((10, 100), (100, 1000)):
        if a in mean and z in mean:
            ratio = mean[z] / mean[a]
            print(f"  Target, first plan t({z})/t({a}) <= 15: measured {mean[z]:.2f} s / {mean[a]:.2f} s = {ratio:.1f} "
                  f"-> {'met' if ratio <= 15 else 'NOT met'}.")
    for n, cap in ((100, 500), (1000, 4096)):
        if n in rss:
            print(f"  Target, peak RSS at n = {n} <= {cap} MB: measured {rss[n]:.0f} MB -> "
                  f"{'met' if rss[n] <= cap else 'NOT met'}.")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=float, nargs="+", default=None, help="OMPL time budgets in s (default 2 10)")
    ap.add_argument("--planner", choices=PLANNERS, default="InformedRRTstar")
    ap.add_argument("--quick", action="store_true", help="one 1 s budget, fewer seeds, no 50-obstacle scenes")
    ap.add_argument("--repeat", type=int, default=3, help="warm repeats of each query")
    ap.add_argument("--skip-ompl", action="store_true")
    ap.add_argument("--skip-scaling", action="store_true")
    ap.add_argument("--seeds", type=int, default=3, help="random scenes per size below 50 obstacles (default 3)")
    ap.add_argument("--skip-stages", action="store_true")
    ap.add_argument("--stage-seeds", type=int, default=10, help="random 10-obstacle scenes for (c) (default 10)")
    ap.add_argument("--scale", action="store_true", help="run (d), the first-plan scaling table (alone)")
    ap.add_argument("--scale-sizes", type=int, nargs="+", default=[10, 30, 100, 300, 1000])
    ap.add_argument("--scale-seeds", type=int, default=3,
                    help="seeds per size below 300 (one fewer at 300, two fewer at 1000; default 3)")
    ap.add_argument("--scale-one", type=int, nargs=2, metavar=("N", "SEED"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.scale_one:
        print(json.dumps(scale_one(*args.scale_one)))
        return
    budgets = args.budget or ([1.0] if args.quick else [2.0, 10.0])
    print(f"bench_planner: {time.strftime('%Y-%m-%d %H:%M:%S')}, {os.cpu_count()} CPUs visible, "
          f"python {sys.version.split()[0]}")
    if args.scale:
        bench_scale(args.scale_sizes, args.scale_seeds)
        return
    if not args.skip_ompl:
        bench_scenes(budgets, args.planner, args.repeat)
    if not args.skip_scaling:
        if args.quick:
            bench_scaling([2, 5, 10, 20], lambda n: [0, 1], max(1, args.repeat // 2))
        else:
            bench_scaling([2, 5, 10, 20, 50], lambda n: [0] if n >= 50 else list(range(args.seeds)), args.repeat)
    if not args.skip_stages:
        bench_stages(range(args.stage_seeds))


if __name__ == "__main__":
    main()
