"""Shapes by their JSON ``type`` (the scene schema of issue 3): ``from_dict`` and ``to_dict``."""

from __future__ import annotations

from typing import Callable, Iterable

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

SHAPE_FIELDS: dict[str, tuple[str, ...]] = {"disc": ("center", "radius"), "polygon": ("vertices",),
                                            "ellipse": ("center", "axes", "angle")}
"""JSON type → the fields its objects may hold besides ``type`` (others are errors: usually typos).

A type registered without ``fields`` is not checked (its builder sees every field).
"""


def register(kind: str, builder: Callable[[dict], ConvexShape], fields: Iterable[str] | None = None) -> None:
    """Make ``{"type": kind, ...}`` loadable; ``builder`` takes the dict and returns the shape.

    ``fields`` lists the fields allowed besides ``type``; :func:`from_dict` then rejects
    any other one, naming it.
    """
    SHAPE_TYPES[kind] = builder
    if fields is None:
        SHAPE_FIELDS.pop(kind, None)
    else:
        SHAPE_FIELDS[kind] = tuple(fields)


def _show(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def from_dict(d: dict, name: str = "obstacle") -> ConvexShape:
    """Build a shape from its JSON form; errors name ``name`` and the missing, unknown or bad field."""
    if not isinstance(d, dict):
        raise InvalidShapeError(name, f"must be an object with a 'type', got {type(d).__name__}")
    kind = d.get("type")
    if not isinstance(kind, str):
        raise InvalidShapeError(name, f"'type' must be a string naming the shape ({', '.join(sorted(SHAPE_TYPES))}), "
                                      f"got {_show(kind) if 'type' in d else 'no type'}")
    if kind not in SHAPE_TYPES:
        raise InvalidShapeError(name, f"unknown type {_show(kind)}; known: {', '.join(sorted(SHAPE_TYPES))}")
    allowed = SHAPE_FIELDS.get(kind)
    if allowed is not None:
        unknown = [k for k in d if k != "type" and k not in allowed]
        if unknown:
            raise InvalidShapeError(name, f"{kind}: unknown field {_show(unknown[0])}; known: "
                                          f"{', '.join(('type',) + allowed)}")
    try:
        return SHAPE_TYPES[kind](d)
    except KeyError as exc:
        raise InvalidShapeError(name, f"{kind} needs the field {exc.args[0]!r}") from None
    except InvalidShapeError as exc:
        raise InvalidShapeError(name, f"{kind}: {exc.rule}") from None
    except (TypeError, ValueError) as exc:
        raise InvalidShapeError(name, f"{kind}: {exc}") from None


# --- further shape types (superellipse, capsule, rounded box, hull, Minkowski sum) -----------------
from .capsule import Capsule  # noqa: E402
from .hull import ConvexHull  # noqa: E402
from .minkowski import MinkowskiSum  # noqa: E402
from .rounded_box import RoundedBox  # noqa: E402
from .superellipse import Superellipse  # noqa: E402


def _superellipse(d):
    return Superellipse(d["center"], d["axes"], d["exponent"], d.get("angle", 0.0))


def _capsule(d):
    return Capsule(d["a"], d["b"], d["radius"])


def _rounded_box(d):
    return RoundedBox(d["center"], d["size"], d["radius"], d.get("angle", 0.0))


def _hull(d):
    return ConvexHull(d["points"])


def _minkowski(d):
    shapes = d["shapes"]
    if not isinstance(shapes, (list, tuple)):
        raise InvalidShapeError("minkowski", f"'shapes' must be a list of shape objects, got {type(shapes).__name__}")
    summands = []
    for i, s in enumerate(shapes):
        try:
            summands.append(from_dict(s, name=f"shapes[{i}]"))
        except InvalidShapeError as exc:          # keep the summand's index in the message
            raise InvalidShapeError("minkowski", f"{exc.argument}: {exc.rule}") from None
    return MinkowskiSum(tuple(summands))


register("superellipse", _superellipse, ("center", "axes", "exponent", "angle"))
register("capsule", _capsule, ("a", "b", "radius"))
register("rounded_box", _rounded_box, ("center", "size", "radius", "angle"))
register("hull", _hull, ("points",))
register("minkowski", _minkowski, ("shapes",))
