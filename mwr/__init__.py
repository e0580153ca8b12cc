"""mwr — exact minimum wheel-rotation paths for a differential-drive disc robot.

The obstacle-free optimum is the Reeds–Shepp path with turning radius b (MATH.md §2);
paths are sequences of full-wheel-speed primitives integrated in closed form.
"""

from . import errors
from .errors import MwrError
from .extremal import Extremal, extremal
from .loose import loose_paths
from .path import Path, Segment, wrap_angle
from .reeds_shepp import FreePath, free_distance, free_paths, shortest_free_path
from .robot import Robot

__all__ = ["errors", "MwrError", "Path", "Segment", "wrap_angle", "Robot",
           "FreePath", "free_distance", "free_paths", "shortest_free_path", "loose_paths",
           "Extremal", "extremal"]
__version__ = "0.1.0"

from . import scenes
from .scene import Scene, load_scene

__all__ += ["Scene", "load_scene", "scenes"]
