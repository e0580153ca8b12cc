"""Convex polygon obstacle: h(θ) = max_i v_i·u(θ); distances and pieces in closed form."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidShapeError
from .base import ConvexShape, unit, unit_perp
from .pieces import Arc, Flat

__all__ = ["Polygon", "convex_polygon_vertices"]

_REL_TOL = 1e-12


def convex_polygon_vertices(vertices, name: str = "polygon") -> np.ndarray:
    """Validate and return the vertices as a CCW (n, 2) array.

    Rules: at least 3 finite vertices, no repeated or collinear consecutive vertices,
    strictly convex (every turn the same way), simple (the edges wind once).
    """
    try:
        v = np.asarray(vertices, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidShapeError(name, f"vertices must be numeric (x, y) pairs, got {vertices!r}") from exc
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
        raise InvalidShapeError(name, f"needs at least 3 vertices of shape (n, 2), got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise InvalidShapeError(name, "vertices must be finite")
    scale = max(1.0, float(np.abs(v).max()))
    e = np.roll(v, -1, axis=0) - v
    lengths = np.hypot(e[:, 0], e[:, 1])
    if np.any(lengths <= _REL_TOL * scale):
        i = int(np.argmin(lengths))
        raise InvalidShapeError(name, f"vertices {i} and {(i + 1) % len(v)} coincide")
    w = v - v.mean(axis=0)                 # about the centroid: no cancellation far from the origin
    ext = float(np.abs(w).max())
    area2 = float(np.sum(w[:, 0] * np.roll(w[:, 1], -1) - np.roll(w[:, 0], -1) * w[:, 1]))
    if abs(area2) <= _REL_TOL * ext * ext:      # relative to the polygon's own size (scale-invariant)
        raise InvalidShapeError(name, "is degenerate (zero area: all vertices collinear)")
    if area2 < 0:
        v, e = v[::-1].copy(), None
        e = np.roll(v, -1, axis=0) - v
        lengths = np.hypot(e[:, 0], e[:, 1])
    cross = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
    sine = cross / (lengths * np.roll(lengths, -1))
    if np.any(np.abs(sine) <= 1e-12):
        i = int(np.argmin(np.abs(sine)))
        raise InvalidShapeError(name, f"has collinear vertices at vertex {(i + 1) % len(v)}; drop it")
    if np.any(sine < 0):
        i = int(np.argmin(sine))
        raise InvalidShapeError(name, f"is not convex: the boundary turns the other way at vertex {(i + 1) % len(v)}")
    turning = np.sum(np.diff(np.unwrap(np.r_[np.arctan2(e[:, 1], e[:, 0]), math.atan2(e[0, 1], e[0, 0])])))
    if abs(turning - 2 * math.pi) > 1e-9:
        raise InvalidShapeError(name, f"is self-intersecting (its edges turn by {turning / (2 * math.pi):.0f} full turns)")
    return v


@dataclass(frozen=True, repr=False)
class Polygon(ConvexShape):
    vertices: tuple[tuple[float, float], ...]
    kind = "polygon"

    def __post_init__(self):
        v = convex_polygon_vertices(self.vertices)
        object.__setattr__(self, "vertices", tuple((float(a), float(b)) for a, b in v))

    @property
    def _v(self) -> np.ndarray:
        return np.array(self.vertices)

    def _support_vertex(self, theta) -> np.ndarray:
        return np.argmax(unit(theta) @ self._v.T, axis=-1)

    def support(self, theta):
        return np.max(unit(theta) @ self._v.T, axis=-1)

    def support_d(self, theta):
        v = self._v[self._support_vertex(theta)]
        return np.einsum("...i,...i->...", unit_perp(theta), v)

    def support_dd(self, theta):
        v = self._v[self._support_vertex(theta)]
        return -np.einsum("...i,...i->...", unit(theta), v)

    def edge_normals(self) -> np.ndarray:
        """Outward normal angle of edge i (v_i → v_{i+1}), unwrapped increasing from edge 0."""
        v = self._v
        e = np.roll(v, -1, axis=0) - v
        return np.unwrap(np.arctan2(e[:, 1], e[:, 0]) - 0.5 * math.pi)

    def pieces(self):
        v = self._v
        a = self.edge_normals()
        n = len(v)
        out = []
        for i in range(n):
            out.append(Flat(tuple(v[i]), tuple(v[(i + 1) % n]), float(a[i])))
            nxt = a[i + 1] if i + 1 < n else a[0] + 2 * math.pi
            out.append(Arc(tuple(v[(i + 1) % n]), 0.0, float(a[i]), float(nxt)))
        return tuple(out)

    @property
    def area(self) -> float:
        v = self._v
        return 0.5 * float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))

    @property
    def perimeter(self) -> float:
        e = np.roll(self._v, -1, axis=0) - self._v
        return float(np.sum(np.hypot(e[:, 0], e[:, 1])))

    def moved(self, angle: float = 0.0, translation=(0.0, 0.0)) -> "Polygon":
        c, s = math.cos(angle), math.sin(angle)
        rot = np.array([[c, -s], [s, c]])
        return Polygon(tuple(map(tuple, self._v @ rot.T + np.asarray(translation, dtype=float))))

    def to_dict(self) -> dict:
        return {"type": "polygon", "vertices": [list(p) for p in self.vertices]}

    def signed_distance(self, points) -> np.ndarray:
        """Exact: distance to the nearest edge outside, minus the distance to the nearest edge line inside."""
        p = np.asarray(points, dtype=float)
        flat = p.reshape(-1, 2)
        v = self._v
        e = np.roll(v, -1, axis=0) - v
        length2 = np.sum(e * e, axis=1)
        d = flat[:, None, :] - v[None, :, :]                          # (N, n, 2)
        t = np.clip(np.einsum("kni,ni->kn", d, e) / length2, 0.0, 1.0)
        closest = d - t[..., None] * e
        dist = np.sqrt(np.min(np.sum(closest * closest, axis=-1), axis=1))
        side = (e[None, :, 0] * d[..., 1] - e[None, :, 1] * d[..., 0]) / np.sqrt(length2)   # > 0 inside (CCW)
        inside = np.all(side >= 0, axis=1)
        out = np.where(inside, -np.min(side, axis=1), dist)
        return out.reshape(p.shape[:-1])
