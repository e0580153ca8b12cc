"""Input checks shared by the OCP entry points; each failure names the argument and the rule."""

from __future__ import annotations

import math

import numpy as np

from mwr import _validate
from mwr.boundary_motion import BoundarySegment
from mwr.collision import batch_clearance
from mwr.path import Path, Segment
from mwr.scene import Scene

from .errors import OcpInputError

__all__ = ["check_scene", "check_path", "check_N", "check_positive", "check_free"]

FREE_TOL = 1e-7
"""Allowed clearance deficit of a seed path (boundary pieces are checked on samples, 1e-7)."""


def check_scene(scene) -> Scene:
    if not isinstance(scene, Scene):
        raise OcpInputError("scene", f"must be an mwr.Scene, got {type(scene).__name__}")
    return scene


def check_path(path, scene: Scene, name: str = "path") -> Path:
    if not isinstance(path, Path):
        raise OcpInputError(name, f"must be an mwr.Path, got {type(path).__name__}")
    if abs(path.b - scene.robot.b) > 1e-12 * max(1.0, scene.robot.b):
        raise OcpInputError(name, f"has half axle b = {path.b} but the scene's robot has b = {scene.robot.b}")
    if not np.all(np.isfinite(path.junctions)):
        raise OcpInputError(name, "has non-finite junction configurations")
    return path


def check_free(path: Path, scene: Scene, name: str = "path") -> None:
    """Raise OcpInputError if ``path`` is not collision-free in ``scene``.

    Primitive segments: mwr's exact clearance (tolerance 1e-7). Boundary pieces: their
    clearance to every obstacle on 64 samples each (they sit on ∂P_j by construction;
    the samples catch a piece placed on the wrong obstacle or crossing another).
    """
    if not scene.obstacles or not path.segments:
        return
    q = path.junctions
    prim = [(k, s) for k, s in enumerate(path.segments) if isinstance(s, Segment)]
    if prim:
        res = batch_clearance(np.array([q[k] for k, _ in prim]), [s.kind for _, s in prim],
                              np.array([s.amount for _, s in prim]), path.b, scene.obstacles, scene.robot.r,
                              tol=FREE_TOL, contact=False)
        if not np.all(res.free):
            i = int(np.argmin(res.min_clearance))
            k, s = prim[i]
            raise OcpInputError(name, f"is not collision-free: segment {k} ({s}) has clearance "
                                      f"{res.min_clearance[i]:.3g} < 0")
    for k, s in enumerate(path.segments):
        if isinstance(s, BoundarySegment):
            pts = s.states(tuple(q[k]), path.b, np.linspace(0, 1, 64))[:, :2]
            m = float(np.min(scene.clearance(pts)))
            if m < -FREE_TOL:
                raise OcpInputError(name, f"is not collision-free: boundary segment {k} ({s}) has clearance {m:.3g} < 0")


def check_N(N, name: str = "N") -> int:
    if isinstance(N, bool) or not isinstance(N, (int, np.integer)) or N < 2:
        raise OcpInputError(name, f"must be an integer ≥ 2, got {N!r}")
    return int(N)


def check_positive(value, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise OcpInputError(name, f"must be a finite positive number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise OcpInputError(name, f"must be a finite positive number, got {value!r}")
    return v


def check_configuration(q, name: str):
    return _validate.configuration(q, name)
