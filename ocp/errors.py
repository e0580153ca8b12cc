"""Errors of the ocp package: members of the :mod:`mwr.errors` family, naming the input and the rule."""

from __future__ import annotations

from mwr.errors import InvalidInputError, InvalidShapeError, MwrError

__all__ = ["UnsupportedShapeError", "OcpInputError", "OcpError"]


class UnsupportedShapeError(InvalidShapeError):
    """An obstacle has no CasADi support function (e.g. a SupportShape given by Python callables)."""


class OcpInputError(InvalidInputError):
    """An argument of an OCP function breaks a documented rule (path in collision, T too short, NaN, ...)."""


class OcpError(MwrError):
    """Internal failure of an OCP construction (not raised for IPOPT failures: those are reported in results)."""
