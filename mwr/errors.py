"""The one exception family of mwr: every error names the offending input and the rule.

All exceptions derive from :class:`MwrError`; those about bad arguments also derive
from :class:`ValueError` so that generic callers can catch them as such.
"""

from __future__ import annotations

import re

__all__ = ["MwrError", "InvalidInputError", "InvalidConfigurationError", "InvalidParameterError",
           "InvalidShapeError", "InvalidSceneError", "IncompatiblePathsError", "ResourceLimitError", "combine"]


class MwrError(Exception):
    """Base class of every error raised by mwr.

    ``problems`` lists every rule broken, one line each (scene validation reports them
    all, ``mwr validate`` prints one line per problem); for a single problem it is
    ``(str(error),)``.
    """

    @property
    def problems(self) -> tuple[str, ...]:
        return getattr(self, "_problems", None) or (" ".join(str(self).split()),)


class InvalidInputError(MwrError, ValueError):
    """An argument breaks a documented rule; ``argument`` names it."""

    def __init__(self, argument: str, rule: str):
        self.argument = argument
        self.rule = rule
        super().__init__(f"{argument}: {rule}")


class InvalidConfigurationError(InvalidInputError):
    """A configuration (x, y, θ) or an array of them is malformed or not finite."""


class InvalidParameterError(InvalidInputError):
    """A scalar parameter (half axle b, radius r, a segment amount, ...) is out of range."""


class InvalidShapeError(InvalidInputError):
    """An obstacle shape is malformed: not convex, degenerate, self-intersecting, non-finite."""


class InvalidSceneError(MwrError, ValueError):
    """A scene breaks a rule of the method (r ≤ b, overlapping grown obstacles, start or goal in collision)."""


class ResourceLimitError(MwrError, ValueError):
    """A valid request needs more than a stated cap (grid points, samples) allows; names the input and the cap."""


class IncompatiblePathsError(MwrError, ValueError):
    """Two paths cannot be joined (the first does not end where the second starts, or b differs)."""


_OVERLAP = re.compile(r"(^|: )grown obstacles \d+ and \d+ overlap: ")


def _is_overlap(line: str) -> bool:
    return _OVERLAP.search(line) is not None


def prefixed(error: MwrError, prefix: str) -> MwrError:
    """The same error (same class, same problems) with every message prefixed by ``prefix: ``."""
    if isinstance(error, InvalidInputError):
        out = type(error)(f"{prefix}: {error.argument}", error.rule)
    else:
        out = type(error)(f"{prefix}: {error}")
    out._problems = tuple(f"{prefix}: {p}" for p in error.problems)
    return out


def combine(errors) -> MwrError:
    """One error for several broken rules: the first one's class and message, all of them in ``problems``.

    The message is the first problem followed by a count of the others, e.g.
    ``"grown obstacles 0 and 1 overlap: ... (1 more overlapping pair, 1 more problem)"``.
    """
    errors = list(errors)
    if not errors:
        raise ValueError("combine needs at least one error")
    lines = tuple(p for e in errors for p in e.problems)
    first = errors[0]
    if len(lines) == 1:
        return first
    rest = lines[1:]
    pairs = sum(map(_is_overlap, rest))
    parts = []
    if pairs:
        parts.append(f"{pairs} more overlapping pair{'s' if pairs > 1 else ''}")
    if len(rest) - pairs:
        parts.append(f"{len(rest) - pairs} more problem{'s' if len(rest) - pairs > 1 else ''}")
    suffix = f" ({', '.join(parts)})"
    head = first.problems[0]
    if isinstance(first, InvalidInputError):
        arg = first.argument
        out = type(first)(arg, (head[len(arg) + 2:] if head.startswith(arg + ": ") else head) + suffix)
    else:
        out = type(first)(head + suffix)
    out._problems = lines
    return out
