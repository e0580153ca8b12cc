"""Example scenes shipped with mwr as JSON package data: ``names()``, ``load(name)``, ``path(name)``.

Every scene has a ``description``, a start and a goal, and passes :class:`mwr.Scene`
validation. Files whose name starts with ``invalid_`` are deliberately invalid
(error demos): they are listed by :func:`invalid_names`, not by :func:`names`, and
:func:`load` raises the validation error for them.

Examples
--------
>>> import mwr
>>> "single_disc" in mwr.scenes.names()
True
>>> scene = mwr.scenes.load("single_disc")
>>> scene.start, scene.goal
((-4.0, 0.0, 0.0), (4.0, 0.0, 0.0))
"""

from __future__ import annotations

import pathlib
from importlib import resources

from ..errors import InvalidParameterError
from ..scene import Scene, load_scene

__all__ = ["names", "invalid_names", "load", "path"]


def _files() -> list[pathlib.Path]:
    root = pathlib.Path(str(resources.files(__name__)))
    return sorted(root.glob("*.json"))


def names() -> list[str]:
    """Sorted names of the valid shipped scenes."""
    return sorted(p.stem for p in _files() if not p.stem.startswith("invalid_"))


def invalid_names() -> list[str]:
    """Sorted names of the deliberately invalid scenes (error demos)."""
    return sorted(p.stem for p in _files() if p.stem.startswith("invalid_"))


def path(name: str) -> pathlib.Path:
    """The JSON file of the shipped scene ``name``."""
    for p in _files():
        if p.stem == name:
            return p
    raise InvalidParameterError(
        "name", f"no shipped scene {name!r}; known: {', '.join(names() + invalid_names())}")


def load(name: str) -> Scene:
    """The shipped scene ``name`` with its start and goal (validated)."""
    return load_scene(path(name), name=f"{name}.json")
