"""Obstacle bounds and the broad phase: which obstacles a trace must be checked against.

Every obstacle gets a bounding circle (c, outer, inner) with
|p − c| − outer ≤ sd(p, O) ≤ |p − c| − inner for every p (:func:`_bounding`).
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry.base import ConvexShape
from .closed_form import _core, _Seg
from .support_distance import _Smooth


def _bounding(shape: ConvexShape, core=None):
    """(center, outer, inner): |p − c| − outer ≤ sd(p) ≤ |p − c| − inner for every p."""
    kind, pg, rho = core if core is not None else _core(shape)
    if kind == "disc":
        return np.asarray(pg.center, dtype=float), pg.radius, pg.radius
    if kind == "poly":
        v = pg.v
        c = v.mean(axis=0)
        inner = 0.0 if isinstance(pg, _Seg) else float(max(0.0, np.min(pg.off - pg.nrm @ c)))
        return c, float(np.max(np.hypot(*(v - c).T))) + rho, inner + rho
    grid = np.linspace(-math.pi, math.pi, 257)[:-1]
    sp = np.asarray(shape.support_point(grid), dtype=float)
    c = sp.mean(axis=0)                                    # in O: a mean of points of O
    u = np.column_stack([np.cos(grid), np.sin(grid)])
    hc = np.asarray(shape.support(grid), dtype=float) - u @ c
    outer = float(hc.max() / math.cos(math.pi / len(grid)) * (1 + 1e-12) + 1e-12)
    e = np.roll(sp, -1, axis=0) - sp                       # the inscribed polygon of the support points
    ln = np.hypot(e[:, 0], e[:, 1])
    ok = ln > 0
    if np.any(ok):
        nrm = np.column_stack([e[ok, 1], -e[ok, 0]]) / ln[ok, None]
        inner = float(max(0.0, np.min(np.einsum("ij,ij->i", nrm, sp[ok] - c))))
    else:
        inner = 0.0
    return c, outer, inner * (1 - 1e-9)


_PREPARED: dict = {}


def _prepared(shape: ConvexShape):
    """(core, bounding circle, evaluator) of an obstacle, kept between calls.

    They depend on the shape only (shapes are immutable); the cache holds the shape
    itself, so an entry is used only for that very object, and is cleared when large.
    """
    hit = _PREPARED.get(id(shape))
    if hit is not None and hit[0] is shape:
        return hit[1]
    core = _core(shape)
    bound = _bounding(shape, core)
    out = (core, bound, _Smooth(shape, bound[0]) if core[0] == "smooth" else None)
    if len(_PREPARED) >= 4096:
        _PREPARED.clear()
    _PREPARED[id(shape)] = (shape, out)
    return out
