"""Convex obstacle shapes, their support functions, and the obstacles grown by the robot radius.

Every shape implements :class:`ConvexShape` (support function h and h', boundary
pieces by normal angle, area, perimeter, rigid placement, JSON form); the grown
boundary ∂P of P = O ⊕ disc(r) (seed eq. 5) is :class:`GrownBoundary`.
"""

from .base import ConvexShape, unit, unit_perp
from .boundary import GrownBoundary, grow
from .disc import Disc
from .ellipse import Ellipse
from .pieces import Arc, Curve, Flat
from .polygon import Polygon
from .registry import SHAPE_TYPES, from_dict, register
from .capsule import Capsule
from .hull import ConvexHull
from .minkowski import MinkowskiSum
from .rounded_box import RoundedBox
from .superellipse import Superellipse
from .support_shape import SupportShape

__all__ = ["ConvexShape", "GrownBoundary", "grow", "Disc", "Polygon", "Ellipse", "Arc", "Flat", "Curve",
           "unit", "unit_perp", "SHAPE_TYPES", "from_dict", "register"]
__all__ += ["Superellipse", "Capsule", "RoundedBox", "ConvexHull", "MinkowskiSum", "SupportShape"]
