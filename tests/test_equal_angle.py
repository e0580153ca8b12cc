"""E3 equal-angle swing edges (mwr.graph.equal_angle): the inverse problem recovers arches built forwards."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr
from mwr.extremal import extremal
from mwr.geometry import Disc, GrownBoundary
from mwr.graph.equal_angle import _arch_segments, equal_angle_edges, equal_angle_residuals

B, R_ROBOT, R_DISC = 0.5, 0.6, 0.05


def placements(n, alpha):
    """Two-arch paths from (0, 0, α) with a small disc whose grown boundary touches each end tangentially.

    Yields (path, disc at the start, disc at the end) for every wheel order, gear and side
    where the grown discs are disjoint and the path is free among them.
    """
    rho = R_DISC + R_ROBOT
    for first in "LR":
        for gear in (1, -1):
            p = mwr.Path((0.0, 0.0, alpha), _arch_segments(first, gear, 0.5 * math.pi - alpha, n), B)
            a, z = p.start, p.end
            for sa in (1, -1):
                for sz in (1, -1):
                    ca = np.array(a[:2]) + sa * rho * np.array([-math.sin(a[2]), math.cos(a[2])])
                    cz = np.array(z[:2]) + sz * rho * np.array([-math.sin(z[2]), math.cos(z[2])])
                    if np.hypot(*(ca - cz)) <= 2 * rho + 1e-3:
                        continue
                    da, dz = Disc(tuple(ca), R_DISC), Disc(tuple(cz), R_DISC)
                    if mwr.path_clearance(p, (da, dz), R_ROBOT).free:
                        yield p, da, dz


@pytest.mark.parametrize("alpha", [0.1, 0.25, 0.4])
def test_two_arch_edges_are_recovered(alpha):
    """MATH.md §4: an arch is two swings of π/2 − α; two arches (seed Fig. 4, R L R L) are an E3 edge."""
    tried = 0
    for path, da, dz in placements(2, alpha):
        tried += 1
        ga, gz = GrownBoundary(da, R_ROBOT), GrownBoundary(dz, R_ROBOT)
        edges = equal_angle_edges(0, ga, 1, gz, B, n_max=2)
        hits = [e for e in edges if abs(e.cost - path.cost) <= 1e-9
                and np.abs(np.array(e.path.start[:2]) - path.start[:2]).max() <= 1e-8]
        assert hits, (alpha, path.word)
        for e in edges:               # every edge returned is a genuine arch path between the two boundaries
            assert abs(float(ga.signed_distance(np.array(e.path.start[:2])))) <= 1e-9
            assert abs(float(gz.signed_distance(np.array(e.path.end[:2])))) <= 1e-9
            ext = extremal(e.path)      # an extremal (MATH.md §4): |φi| ≤ 1 with the active wheel at 1
            assert ext.residual <= 1e-9 and ext.max_abs_phi <= 1 + 1e-9
            if ext.kind == "tight":      # the arch law: 2n swings of π/2 − α, α = arccos(1/k)
                n = len(e.path.segments) // 2
                assert e.cost == pytest.approx(2 * n * B * (0.5 * math.pi - ext.alpha), rel=1e-9)
            else:                        # a one-arch C|C turns one way: also loose, cost b·|Δθ|
                assert ext.kind == "loose" and len(e.path.segments) == 2
    assert tried >= 2


def test_residuals_vanish_on_a_constructed_arch():
    path, da, dz = next(placements(2, 0.25))
    ga, gz = GrownBoundary(da, R_ROBOT), GrownBoundary(dz, R_ROBOT)
    s, _ = ga.nearest(np.array(path.start[:2]))
    t, _ = gz.nearest(np.array(path.end[:2]))
    r = equal_angle_residuals(ga, gz, np.array([float(s)]), np.array([float(t)]), B, 2)
    assert np.abs(r).max() <= 1e-9
