"""The nonholonomic visibility graph (the paper's §V, completed): tangents, vertices and edge families E1–E7."""

from .tangents import Tangent, common_tangents

__all__ = ["Tangent", "common_tangents"]
