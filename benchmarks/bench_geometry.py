"""Collision checking: exact clearance of 10^5 random S/L/R segments against 20 mixed obstacles.

Prints the time of :func:`mwr.collision.segments_clearance` (minimum clearance of every
segment, exact: closed forms for discs and polygons, certified branch and bound for
the other shapes) in total and split by obstacle type, against the target of 1 s on
this machine, and the time of a sampled check with shapely measured in the same
process as a peer: 10^3 segments × 200 samples each, ``shapely.distance`` of the
sample points to every obstacle (curved ones as 256-gons), scaled up to 10^5
segments. The peer is neither exact (sampling, polygonised curves) nor asked for the
location of the minimum; it is the cost of the usual "sample the motion and query a
geometry library" approach.

Run: ``python benchmarks/bench_geometry.py [--segments N] [--repeat R] [--seed S]``.
Timings are medians of R repeats.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

import mwr.geometry as geo
from mwr.collision import batch_clearance, segments_clearance


def scene(rng: np.random.Generator):
    """20 obstacles on a jittered 5×4 grid of 5×5 cells: 8 discs, 8 polygons, 4 ellipses (other types if present
    replace one of each in turn)."""
    kinds = ["disc"] * 8 + ["polygon"] * 8 + ["ellipse"] * 4
    extra = [k for k in ("Superellipse", "Capsule", "RoundedBox") if hasattr(geo, k)]
    # other available types replace one disc, one polygon and one ellipse (in that order)
    for slot, k in zip((0, 8, 16), extra):
        kinds[slot] = k
    rng.shuffle(kinds)
    obs = []
    for idx, kind in enumerate(kinds):
        cx = 2.5 + 5.0 * (idx % 5) + rng.uniform(-0.7, 0.7)
        cy = 2.5 + 5.0 * (idx // 5) + rng.uniform(-0.7, 0.7)
        size = rng.uniform(0.5, 1.1)
        ang = rng.uniform(-math.pi, math.pi)
        if kind == "disc":
            obs.append(geo.Disc((cx, cy), size))
        elif kind == "polygon":
            k = int(rng.integers(3, 9))
            t = np.sort(rng.uniform(0, 2 * math.pi, k))
            while np.max(np.diff(np.r_[t, t[0] + 2 * math.pi])) > 0.9 * math.pi:
                t = np.sort(rng.uniform(0, 2 * math.pi, k))
            obs.append(geo.Polygon(np.column_stack([cx + size * np.cos(t), cy + size * np.sin(t)])))
        elif kind == "ellipse":
            obs.append(geo.Ellipse((cx, cy), (size, size * rng.uniform(0.3, 0.9)), ang))
        elif kind == "Superellipse":
            obs.append(geo.Superellipse((cx, cy), (size, 0.6 * size), 3.0, ang))
        elif kind == "Capsule":
            d = 0.6 * size * np.array([math.cos(ang), math.sin(ang)])
            obs.append(geo.Capsule(tuple(np.array([cx, cy]) - d), tuple(np.array([cx, cy]) + d), 0.4 * size))
        elif kind == "RoundedBox":
            obs.append(geo.RoundedBox((cx, cy), (1.6 * size, size), 0.25 * size, ang))
    return obs


def segments(rng: np.random.Generator, n: int):
    """n random S/L/R segments starting anywhere in the 25×20 scene (lengths ≤ 3, swings ≤ 3 rad)."""
    q = np.column_stack([rng.uniform(0, 25, n), rng.uniform(0, 20, n), rng.uniform(-math.pi, math.pi, n)])
    kinds = rng.choice(np.array(["S", "L", "R"]), n, p=[0.4, 0.3, 0.3])
    amounts = np.where(kinds == "S", rng.uniform(-3, 3, n), rng.uniform(-3, 3, n))
    return q, kinds, amounts


def shapely_peer(obs, q, kinds, amounts, b, r, samples: int) -> tuple[float, np.ndarray]:
    import shapely

    from mwr.path import Path, Segment

    geoms = []
    for o in obs:
        if isinstance(o, geo.Polygon):
            geoms.append(shapely.Polygon(o.vertices))
        else:
            geoms.append(shapely.Polygon(o.outline(256)))
    shapely.prepare(geoms)
    t0 = time.perf_counter()
    pts = np.concatenate([Path(tuple(q[i]), (Segment(str(kinds[i]), float(amounts[i])),), b)
                          .sample(samples)[:, :2] for i in range(len(q))])
    t1 = time.perf_counter()
    points = shapely.points(pts)
    dist = np.min(np.stack([shapely.distance(points, g) for g in geoms]), axis=0) - r
    mins = dist.reshape(len(q), samples).min(axis=1)
    t2 = time.perf_counter()
    return t2 - t0, t2 - t1, mins


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--segments", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--peer-segments", type=int, default=1000)
    ap.add_argument("--peer-samples", type=int, default=200)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    b, r = 0.5, 0.8
    obs = scene(rng)
    q, kinds, amounts = segments(rng, args.segments)
    counts = {}
    for o in obs:
        counts[o.kind] = counts.get(o.kind, 0) + 1
    print(f"scene: {len(obs)} obstacles ({', '.join(f'{v} {k}' for k, v in counts.items())}); "
          f"{args.segments} segments (S/L/R), b = {b}, r = {r}")
    segments_clearance(q[:1000], kinds[:1000], amounts[:1000], b, obs, r)      # warm-up

    totals, splits = [], []
    for _ in range(args.repeat):
        timing: dict = {}
        t0 = time.perf_counter()
        res = batch_clearance(q, kinds, amounts, b, obs, r, contact=False, timings=timing)
        totals.append(time.perf_counter() - t0)
        splits.append(timing)
    total = statistics.median(totals)
    clear = res.min_clearance
    print(f"segments_clearance, {args.segments} segments x {len(obs)} obstacles: {total:.3f} s "
          f"({1e6 * total / args.segments:.2f} us/segment; target < 1 s: {'met' if total < 1 else 'NOT met'})")
    print(f"  colliding segments: {np.mean(clear < 0):.1%}; "
          f"min clearance within 0.5: {np.mean(np.abs(clear) < 0.5):.1%}")
    keys = sorted({k for s in splits for k in s})
    for k in keys:
        v = statistics.median([s.get(k, 0.0) for s in splits])
        each = f"  ({counts[k]} obstacles, {v / counts[k]:.3f} s each)" if k in counts else ""
        print(f"  {k:>12}: {v:.3f} s{each}")
    closed = sum(statistics.median([s.get(k, 0.0) for s in splits]) for k in ("disc", "polygon", "setup"))
    smooth = total - closed
    print(f"  discs + polygons + setup: {closed:.3f} s (target < 1 s: {'met' if closed < 1 else 'NOT met'}); "
          f"the {sum(v for k, v in counts.items() if k not in ('disc', 'polygon'))} other obstacles: {smooth:.3f} s")

    m = args.peer_segments
    idx = rng.choice(args.segments, m, replace=False)
    t_peer, t_query, mins = shapely_peer(obs, q[idx], kinds[idx], amounts[idx], b, r, args.peer_samples)
    scaled, scaled_q = t_peer * args.segments / m, t_query * args.segments / m
    print(f"peer: shapely sampled check, {m} segments x {args.peer_samples} samples: {t_peer:.3f} s "
          f"(of which shapely.distance {t_query:.3f} s), scaled to {args.segments}: {scaled:.1f} s "
          f"({scaled_q:.1f} s)")
    print(f"  ratio ours/peer = {total / scaled:.4f} (against the distance queries alone: {total / scaled_q:.4f})")
    ok = clear[idx] >= 0
    gap = mins[ok] - clear[idx][ok]
    print(f"  on the free segments of the subsample the sampled minimum overestimates the exact one by up to "
          f"{gap.max():.1e}; sampling missed a collision in {int(np.sum((mins >= 0) & ~ok))} of {int(np.sum(~ok))}")


if __name__ == "__main__":
    main()
