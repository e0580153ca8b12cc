"""mwr — exact minimum wheel-rotation paths for a differential-drive disc robot.

The obstacle-free optimum is the Reeds–Shepp path with turning radius b (``docs/theory.md``,
"Model and cost"); paths are sequences of full-wheel-speed primitives integrated in closed
form. Among convex obstacles (``mwr.geometry``, ``mwr.scene``) the planner searches the
nonholonomic visibility graph of the seed paper (``mwr.planner``), then completes its
answer over contact chains (``mwr.chain``, ``mwr.polish``, ``mwr.chain_search``) and
says what it certifies (``mwr.certificate``); the theory is in ``docs/theory.md``.
``mwr.plot`` (matplotlib drawings) and ``mwr.sweep`` (Dask sweeps) are imported on first use.
"""

from . import errors, geometry
from .errors import MwrError
from .extremal import Extremal, extremal
from .loose import loose_paths
from .path import Path, Segment, wrap_angle
from .reeds_shepp import FreePath, free_distance, free_paths, shortest_free_path
from .robot import Robot
from .scene import Scene, load_scene
from . import scenes
from .collision import is_free, path_clearance, segment_clearance
from .chain import Chain, ContactEvent
from .chain_search import Resolution
from .certificate import Certificate
from .planner import Plan, build_graph, plan
from .reference import plan_reference

__all__ = ["errors", "geometry", "MwrError", "Path", "Segment", "wrap_angle", "Robot",
           "FreePath", "free_distance", "free_paths", "shortest_free_path", "loose_paths",
           "Extremal", "extremal", "Scene", "load_scene", "scenes",
           "is_free", "path_clearance", "segment_clearance", "Plan", "build_graph", "plan", "plan_reference",
           "Chain", "ContactEvent", "Resolution", "Certificate"]
__version__ = "0.1.0"


def __getattr__(name):
    # imported on first use: mwr.sweep needs the optional sweep extra (dask, pandas, pyarrow), and
    # mwr.plot imports matplotlib.pyplot, which `import mwr` should not pay for
    if name in ("sweep", "plot"):
        import importlib
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'mwr' has no attribute {name!r}")
