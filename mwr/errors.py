"""The one exception family of mwr: every error names the offending input and the rule.

All exceptions derive from :class:`MwrError`; those about bad arguments also derive
from :class:`ValueError` so that generic callers can catch them as such.
"""

from __future__ import annotations

__all__ = ["MwrError", "InvalidInputError", "InvalidConfigurationError", "InvalidParameterError",
           "InvalidShapeError", "InvalidSceneError", "IncompatiblePathsError"]


class MwrError(Exception):
    """Base class of every error raised by mwr."""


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


class IncompatiblePathsError(MwrError, ValueError):
    """Two paths cannot be joined (the first does not end where the second starts, or b differs)."""
