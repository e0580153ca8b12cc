"""The test oracles of tests/oracles.py against mwr's own signed distances (two independent computations)."""

from __future__ import annotations

import numpy as np
import pytest

from mwr import scenes

from . import oracles


def _shipped_shapes():
    out = []
    for name in scenes.names():
        for k, o in enumerate(scenes.load(name).obstacles):
            out.append(pytest.param(o, id=f"{name}-{k}-{type(o).__name__}"))
    return out


SHAPES = {p.id.rsplit("-", 1)[1] for p in _shipped_shapes()}


def test_every_shipped_shape_kind_has_an_oracle():
    assert SHAPES <= {"Disc", "Polygon", "Ellipse", "Superellipse", "Capsule", "RoundedBox"}


@pytest.mark.parametrize("kind", sorted(SHAPES))
def test_the_oracle_is_mwrs_signed_distance(kind):
    """Agreement to 1e-12 on 600 points around every shipped shape of each kind (measured: 1.8e-15 at most), so
    either computation being wrong by more fails here; the far points get the documented lower bound."""
    rng = np.random.default_rng(7)
    checked = 0
    for p in _shipped_shapes():
        o = p.values[0]
        if type(o).__name__ != kind:
            continue
        x0, y0, x1, y1 = o.bounding_box()
        xy = rng.uniform([x0 - 1, y0 - 1], [x1 + 1, y1 + 1], (600, 2))
        want = np.asarray(o.signed_distance(xy))
        np.testing.assert_allclose(oracles.signed_distance(o, xy), want, rtol=0, atol=1e-12)
        far = oracles.signed_distance(o, xy, far=0.3)
        assert np.all(far <= want + 1e-12) and np.all(far[want <= 0.3] == pytest.approx(want[want <= 0.3], abs=1e-12))
        assert np.any(want < 0) and np.any(want > 0)
        checked += 1
    assert checked > 0


def test_the_oracle_is_mwrs_signed_distance_on_random_scene_shapes():
    """The kinds random_scene draws (convex hulls among them, by shapely's hull of the same points)."""
    from mwr.scenes.generate import random_scene

    rng = np.random.default_rng(8)
    kinds = set()
    for seed in range(12):
        for o in random_scene(seed, 3).obstacles:
            x0, y0, x1, y1 = o.bounding_box()
            xy = rng.uniform([x0 - 1, y0 - 1], [x1 + 1, y1 + 1], (300, 2))
            np.testing.assert_allclose(oracles.signed_distance(o, xy), np.asarray(o.signed_distance(xy)),
                                       rtol=0, atol=1e-12)
            kinds.add(type(o).__name__)
    assert kinds == {"Disc", "ConvexHull", "Ellipse", "Capsule", "RoundedBox"}
