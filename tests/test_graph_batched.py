"""The batched scene-graph builders agree with their one-at-a-time forms (mwr.graph.edges,
mwr.graph.tangents, mwr.graph.equal_angle)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwr
from mwr.collision import batch_clearance
from mwr.geometry import Disc
from mwr.graph.edges import (all_pair_edges, bitangent_edges, first_free, reversal_edges, reversal_groups,
                             reversal_rows, terminal_edges, terminal_edges_many, vertex_at, vertices_at)
from mwr.graph.equal_angle import equal_angle_roots, equal_angle_roots_all
from mwr.graph.tangents import common_tangents, common_tangents_many
from mwr.scenes.generate import random_scene


def _scenes():
    return [mwr.scenes.load("mixed_shapes"), mwr.scenes.load("polygons"), random_scene(0, 6)]


def _pairs(scene):
    n = len(scene.obstacles)
    return [(j, k) for j in range(n) for k in range(j + 1, n)]


@pytest.mark.parametrize("scene", _scenes())
def test_tangents_many_touch_both_sets_and_match_one_pair(scene):
    items = [(scene.grown(j).shape, scene.grown(j).r, scene.grown(k).shape, scene.grown(k).r)
             for j, k in _pairs(scene)]
    for item, ts in zip(items, common_tangents_many(items)):
        a, ra, b, rb = item
        one = common_tangents(*item)
        assert [t.kind for t in ts] == [t.kind for t in one]
        for t, u in zip(ts, one):
            assert abs(math.remainder(t.phi - u.phi, 2 * math.pi)) < 1e-13
            assert np.allclose(t.p_a, u.p_a, atol=1e-12) and np.allclose(t.p_b, u.p_b, atol=1e-12)
            n_a = np.array([math.cos(t.phi), math.sin(t.phi)])
            n_b = n_a if t.kind == "outer" else -n_a
            # both touch points on the line, each a support point of its grown set
            assert float(np.dot(t.p_a, n_a)) == pytest.approx(float(a.support(np.array(t.phi))) + ra, abs=1e-12)
            phi_b = t.phi if t.kind == "outer" else t.phi + math.pi
            assert float(np.dot(t.p_b, n_b)) == pytest.approx(float(b.support(np.array(phi_b))) + rb, abs=1e-12)


def test_vertices_at_is_vertex_at_elementwise():
    scene = mwr.scenes.load("mixed_shapes")
    rng = np.random.default_rng(3)
    for j in range(len(scene.obstacles)):
        bj = scene.grown(j)
        s = rng.uniform(0, bj.length, 12)
        pose = bj.pose(s)
        flips = rng.choice([0.0, math.pi, -math.pi, 3 * math.pi], size=len(s))
        batch = vertices_at(bj, j, pose[:, :2], pose[:, 2] + flips)
        for (v, q), p, flip, s0 in zip(batch, pose, flips, s):
            v1, q1 = vertex_at(bj, j, p[:2], p[2] + flip)
            assert (v.obstacle, v.c) == (v1.obstacle, v1.c) == (j, 1 if math.cos(flip) > 0 else -1)
            assert abs(v.s - v1.s) <= 1e-11 and abs(math.remainder(v.s - s0, bj.length)) <= 1e-9
            assert q == pytest.approx(q1, abs=1e-12)
            assert q[2] == pytest.approx(p[2] + flip, abs=1e-9)         # heading kept continuous


@pytest.mark.parametrize("scene", _scenes())
def test_all_pair_edges_match_the_per_pair_functions(scene):
    b = scene.robot.b
    boundaries = [scene.grown(j) for j in range(len(scene.obstacles))]
    e1, groups = all_pair_edges(boundaries, b)
    ref1, ref2 = [], []
    for j, k in _pairs(scene):
        ref1 += bitangent_edges(j, boundaries[j], k, boundaries[k], b)
        ref2 += reversal_edges(j, boundaries[j], k, boundaries[k], b)
    assert [(c.u, c.v) for c in e1] == [(c.u, c.v) for c in ref1]
    assert [c.path.start for c in e1] == [c.path.start for c in ref1]
    assert [c.cost for c in e1] == [c.cost for c in ref1]
    assert len(groups) == len(ref2)
    for g, placements in zip(groups, ref2):
        assert g.count == len(placements)
        for i, c in enumerate(placements):
            d = g.candidate(i)
            assert (d.u, d.v, d.path.start, d.path.word, d.cost) == (c.u, c.v, c.path.start, c.path.word, c.cost)
            assert d.cost == pytest.approx(g.free + 2 * b + (math.pi - 2) * b, rel=1e-12)


@pytest.mark.parametrize("scene", _scenes())
def test_reversal_rows_are_the_paths_segments_bitwise(scene):
    b = scene.robot.b
    groups = []
    for j, k in _pairs(scene):
        groups += reversal_groups(j, scene.grown(j), k, scene.grown(k), b)
    gi = np.repeat(np.arange(len(groups)), [g.count for g in groups])
    pi = np.concatenate([np.arange(g.count) for g in groups])
    starts, kinds, amounts, owners = reversal_rows(groups, gi, pi)
    rows: dict = {}
    for q, kind, amount, own in zip(starts, kinds, amounts, owners):
        for m in own[own >= 0]:
            rows.setdefault(int(m), []).append((tuple(q), str(kind), float(amount)))
    for m, (g, i) in enumerate(zip(gi, pi)):
        path = groups[g].candidate(int(i)).path
        want = sorted((tuple(path.junctions[n]), s.kind, s.amount) for n, s in enumerate(path.segments))
        assert sorted(rows[m]) == want


def test_first_free_is_the_first_placement_whose_path_is_free():
    scene = mwr.scenes.load("cluttered")
    b = scene.robot.b
    groups = []
    for j, k in _pairs(scene):
        groups += reversal_groups(j, scene.grown(j), k, scene.grown(k), b)
    assert groups

    def check(starts, kinds, amounts):
        return batch_clearance(starts, kinds, amounts, b, scene.obstacles, scene.robot.r, contact=False).free
    chosen = first_free(groups, check)
    starts, kinds, amounts, owner = [], [], [], []             # every placement's own Path, row by row
    for n, g in enumerate(groups):
        for i in range(g.count):
            path = g.candidate(i).path
            for q, seg in zip(path.junctions, path.segments):
                starts.append(q)
                kinds.append(seg.kind)
                amounts.append(seg.amount)
                owner.append((n, i))
    free = check(np.array(starts), kinds, np.array(amounts))
    ok = {(n, i): True for n, g in enumerate(groups) for i in range(g.count)}
    for o, f in zip(owner, free):
        ok[o] &= bool(f)
    for n, g in enumerate(groups):
        first = [i for i in range(g.count) if ok[(n, i)]]
        assert chosen[n] == (first[0] if first else -1)
    assert (chosen >= 0).any() and (chosen < 0).any()


@pytest.mark.parametrize("name", ["mixed_shapes", "polygons", "fig4_equal_angle", "cluttered"])
def test_equal_angle_roots_all_is_per_count(name):
    scene = mwr.scenes.load(name)
    b = scene.robot.b
    for j, k in _pairs(scene):
        both = equal_angle_roots_all(scene.grown(j), scene.grown(k), b, (1, 2))
        for n in (1, 2):
            assert both[n] == equal_angle_roots(scene.grown(j), scene.grown(k), b, n)


def test_terminal_edges_many_is_per_obstacle():
    scene = mwr.scenes.load("mixed_shapes")
    b = scene.robot.b
    obstacles = [(j, scene.grown(j)) for j in range(len(scene.obstacles))]
    for q in (scene.start, scene.goal):
        many = terminal_edges_many("I", q, obstacles, b)
        for (j, bj), cands in zip(obstacles, many):
            one = terminal_edges("I", q, j, bj, b)
            assert [(c.v, c.path.word) for c in cands] == [(c.v, c.path.word) for c in one]
            assert [c.cost for c in cands] == pytest.approx([c.cost for c in one], abs=1e-12)


def test_tangents_of_a_circle_and_a_disc_closed_form():
    a, b = Disc((0.0, 0.0), 0.5), Disc((3.0, 1.0), 0.8)
    (ts,) = common_tangents_many([(a, 0.0, b, 0.2)])
    d = math.hypot(3.0, 1.0)
    assert sorted(t.length for t in ts if t.kind == "outer") == pytest.approx([math.sqrt(d * d - 0.5 ** 2)] * 2)
    assert sorted(t.length for t in ts if t.kind == "inner") == pytest.approx([math.sqrt(d * d - 1.5 ** 2)] * 2)


def test_touch_pieces_checked_from_amounts_agree_with_their_paths():
    """E9's grid pieces are checked without building paths (mwr.graph.touches._words_free): the same decisions
    as candidate_path + the path check, False where the word does not exist."""
    from mwr.graph.jumps import _grid_poses
    from mwr.graph.touches import _words_free
    from mwr.planner import _paths_free, _segments_free
    from mwr.reeds_shepp import CANDIDATES, candidate_costs, candidate_path

    rng = np.random.default_rng(3)
    for scene in (random_scene(0, 10), mwr.scenes.load("mixed_shapes")):
        b = scene.robot.b
        g = scene.grown(int(rng.integers(len(scene.obstacles))))
        _, pose = _grid_poses(g, b)
        n = 300
        at_end = rng.integers(len(pose), size=n)
        ends = pose[at_end] + np.where(rng.random(n) < 0.5, 0.0, math.pi)[:, None] * [0, 0, 1]
        # starts a little outside ∂P, a few grid steps away: short words along P, free or grazing other obstacles
        near = pose[(at_end + rng.integers(-6, 7, size=n)) % len(pose)]
        out = near[:, 2] - 0.5 * math.pi
        starts = near + np.column_stack([0.3 * np.cos(out), 0.3 * np.sin(out), rng.normal(0, 0.3, n)])
        words = rng.integers(len(CANDIDATES), size=n)
        cheapest = np.nanargmin(np.where(np.isnan(c := candidate_costs(starts, ends, b)), np.inf, c), axis=1)
        words[::2] = cheapest[::2]                # the cheapest word is often free
        got = _words_free(words, starts, ends, b, lambda *rows: _segments_free(*rows, scene))
        want = np.zeros(n, dtype=bool)
        paths, at = [], []
        for k in range(n):
            try:
                paths.append(candidate_path(int(words[k]), starts[k], ends[k], b))
                at.append(k)
            except ValueError:
                pass
        want[at] = _paths_free(paths, scene)
        np.testing.assert_array_equal(got, want)
        assert 0 < got.sum() < len(at)            # both outcomes occur
