"""The shortest distance around one grown obstacle (mwr.graph.geodesic), the planner's pruning bound.

Oracles: the closed form for a disc (tangent length + arc), and for every shape a brute force on
20 000 boundary samples (visible samples at their straight distance, the others relaxed along the
boundary by exact arc length): a feasible curve, so never below the true value, and above it by at
most about one sample spacing (the tangent point falls between samples).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr.geometry as geo
from mwr.geometry.boundary import GrownBoundary
from mwr.graph.geodesic import geodesic_to_boundary
from mwr.graph.jumps import _grid_poses

R_ROBOT, B = 0.6, 0.5

SHAPES = {
    "disc": geo.Disc((0.4, -0.2), 1.1),
    "polygon": geo.Polygon([(0, 0), (2, -0.5), (2.5, 1.0), (0.5, 1.8)]),
    "ellipse": geo.Ellipse((0.0, 0.5), (1.6, 0.4), 0.7),
    "capsule": geo.Capsule((-1.0, 0.0), (1.2, 0.6), 0.3),
    "rounded_box": geo.RoundedBox((0.3, 0.3), (2.0, 1.0), 0.2, -0.4),
}


def outside_points(g: GrownBoundary, rng, n: int) -> np.ndarray:
    x0, y0, x1, y1 = g.shape.bounding_box()
    c, size = np.array([(x0 + x1) / 2, (y0 + y1) / 2]), max(x1 - x0, y1 - y0) + 2 * g.r
    pts = c + rng.uniform(-2.5, 2.5, (4 * n, 2)) * size
    return pts[g.signed_distance(pts) > 0.05][:n]


def brute(g: GrownBoundary, p: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, float]:
    ss = np.sort(np.r_[np.linspace(0, g.length, 20000, endpoint=False), s])
    pts = g.point(ss)
    nrm = g.normal_at(ss)
    vis = (p[0] - pts[:, 0]) * np.cos(nrm) + (p[1] - pts[:, 1]) * np.sin(nrm) >= 0
    d = np.where(vis, np.hypot(*(pts - p).T), np.inf)
    chord = np.diff(np.r_[ss, ss[0] + g.length])           # arc length to the next sample
    n = len(ss)
    for _ in range(2):                               # relax both ways round (twice: wrap-around)
        for k in range(1, n + 1):
            d[k % n] = min(d[k % n], d[k - 1] + chord[k - 1])
        for k in range(n, 0, -1):
            d[(k - 1) % n] = min(d[(k - 1) % n], d[k % n] + chord[(k - 1) % n])
    return d[np.searchsorted(ss, s)], float(chord.max())


@pytest.mark.parametrize("name", list(SHAPES))
def test_geodesic_is_the_brute_force_distance_around_the_obstacle(name):
    g = GrownBoundary(SHAPES[name], R_ROBOT)
    s, pose = _grid_poses(g, B)
    for p in outside_points(g, np.random.default_rng(len(name)), 4):
        got = geodesic_to_boundary(g, p, s, pose)
        ref, step = brute(g, p, s)
        assert np.all(got <= ref + 1e-9), float(np.max(got - ref))          # a lower bound, never above
        assert np.all(ref - got <= 2 * step), float(np.max(ref - got))      # and as close as the samples allow


def test_geodesic_around_a_disc_is_the_closed_form():
    disc = SHAPES["disc"]
    g = GrownBoundary(disc, R_ROBOT)
    s, pose = _grid_poses(g, B)
    rad = disc.radius + R_ROBOT
    c = np.array(disc.center)
    for p in outside_points(g, np.random.default_rng(7), 10):
        dist = float(np.hypot(*(p - c)))
        phi = np.arctan2(pose[:, 1] - c[1], pose[:, 0] - c[0]) - math.atan2(p[1] - c[1], p[0] - c[0])
        phi = np.abs(np.remainder(phi + math.pi, 2 * math.pi) - math.pi)
        seen = np.cos(phi) >= rad / dist
        exact = np.where(seen, np.hypot(pose[:, 0] - p[0], pose[:, 1] - p[1]),
                         math.sqrt(dist ** 2 - rad ** 2) + rad * (phi - math.acos(rad / dist)))
        assert np.max(np.abs(geodesic_to_boundary(g, p, s, pose) - exact)) <= 1e-12 * (1 + dist)
