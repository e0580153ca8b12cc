"""Shapes by their JSON ``type`` (the scene schema of issue 3): ``from_dict`` and ``to_dict``."""

from __future__ import annotations

from typing import Callable

from ..errors import InvalidShapeError
from .base import ConvexShape
from .disc import Disc
from .ellipse import Ellipse
from .polygon import Polygon

__all__ = ["SHAPE_TYPES", "from_dict", "register"]


def _disc(d):
    return Disc(d["center"], d["radius"])


def _polygon(d):
    return Polygon(d["vertices"])


def _ellipse(d):
    return Ellipse(d["center"], d["axes"], d.get("angle", 0.0))


SHAPE_TYPES: dict[str, Callable[[dict], ConvexShape]] = {"disc": _disc, "polygon": _polygon, "ellipse": _ellipse}
"""JSON type → constructor from the dict; extended by :func:`register`."""


def register(kind: str, builder: Callable[[dict], ConvexShape]) -> None:
    """Make ``{"type": kind, ...}`` loadable; ``builder`` takes the dict and returns the shape."""
    SHAPE_TYPES[kind] = builder


def from_dict(d: dict, name: str = "obstacle") -> ConvexShape:
    """Build a shape from its JSON form; errors name ``name`` and the missing or bad field."""
    if not isinstance(d, dict):
        raise InvalidShapeError(name, f"must be an object with a 'type', got {type(d).__name__}")
    kind = d.get("type")
    if kind not in SHAPE_TYPES:
        raise InvalidShapeError(name, f"unknown type {kind!r}; known: {', '.join(sorted(SHAPE_TYPES))}")
    try:
        return SHAPE_TYPES[kind](d)
    except KeyError as exc:
        raise InvalidShapeError(name, f"{kind} needs the field {exc.args[0]!r}") from None
    except InvalidShapeError as exc:
        raise InvalidShapeError(name, f"{kind}: {exc.rule}") from None
    except (TypeError, ValueError) as exc:
        raise InvalidShapeError(name, f"{kind}: {exc}") from None
