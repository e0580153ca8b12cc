"""The ``mwr`` command: ``mwr demo`` plans an obstacle-free path and draws it.

Exit codes: 0 success; 2 bad input (argument syntax or an :class:`mwr.errors.MwrError`),
reported as one line ``mwr: error: <message>`` on stderr; 1 when the figure cannot be
written.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path as FsPath

from . import __version__
from .errors import MwrError

__all__ = ["main"]

DEFAULT_START = (0.0, 0.0, 0.0)
DEFAULT_GOAL = (2.0, 1.5, 2.5)      # free optimum L+ S+ L+ | R-: straight, swings and a cusp
DEFAULT_B = 0.5
DEFAULT_R = 0.6

_TRIPLE_OPTIONS = ("--start", "--goal")
_LOOKS_NUMERIC = re.compile(r"^-[\d.]")


class _UsageError(Exception):
    """Raised instead of argparse's print-usage-and-exit, so that main reports one line."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):            # argparse calls this for every syntax error
        raise _UsageError(message)


def _triple(text: str) -> tuple[float, float, float]:
    """Parse ``"x,y,theta"`` into three finite floats (argparse type)."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(
            f"expected x,y,theta (three numbers separated by commas), got {text!r} with {len(parts)} part(s)")
    values = []
    for name, p in zip(("x", "y", "theta"), parts):
        try:
            v = float(p)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} in {text!r} is not a number: {p!r}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{name} in {text!r} must be finite, got {p!r}")
        values.append(v)
    return values[0], values[1], values[2]


def _fmt_q(q) -> str:
    return "(" + ", ".join(f"{float(v):.6g}" for v in q) + ")"


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="mwr", description="Minimum wheel-rotation paths for a differential-drive disc robot.")
    parser.add_argument("--version", action="version", version=f"mwr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    demo = sub.add_parser(
        "demo", help="shortest obstacle-free path between two configurations, printed and drawn",
        description="Compute the obstacle-free minimum wheel-rotation path (Reeds-Shepp at turning "
                    "radius b), print its word, cost, duration and end configuration, and draw it.")
    demo.add_argument("--start", type=_triple, default=DEFAULT_START, metavar="X,Y,THETA",
                      help=f"start configuration (default {','.join(f'{v:g}' for v in DEFAULT_START)})")
    demo.add_argument("--goal", type=_triple, default=DEFAULT_GOAL, metavar="X,Y,THETA",
                      help=f"goal configuration (default {','.join(f'{v:g}' for v in DEFAULT_GOAL)})")
    demo.add_argument("--b", type=float, default=DEFAULT_B, help=f"half axle length, > 0 (default {DEFAULT_B})")
    demo.add_argument("--r", type=float, default=DEFAULT_R, help=f"robot radius, > b (default {DEFAULT_R})")
    demo.add_argument("--out", default="demo.png", metavar="FILE",
                      help="figure to write; format from the extension (default demo.png)")
    demo.set_defaults(run=_demo)
    return parser


def _glue_negative_triples(argv: list[str]) -> list[str]:
    """Turn ``--start -1,0,0`` into ``--start=-1,0,0`` (argparse would read -1,0,0 as an option)."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in _TRIPLE_OPTIONS and i + 1 < len(argv) and _LOOKS_NUMERIC.match(argv[i + 1]):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def _use_headless_backend() -> None:
    """Select Agg unless pyplot is already in use (then keep the caller's backend and figures)."""
    if "matplotlib.pyplot" not in sys.modules:
        import matplotlib
        matplotlib.use("Agg")


def _demo(args) -> int:
    from . import Robot, shortest_free_path, wrap_angle

    robot = Robot(args.b, args.r)          # validates b > 0 and r > b
    out = FsPath(args.out)
    _use_headless_backend()
    import matplotlib.pyplot as plt
    from matplotlib.backend_bases import FigureCanvasBase

    from .plot import plot_path

    formats = FigureCanvasBase.get_supported_filetypes()
    suffix = out.suffix.lower().lstrip(".")
    if suffix not in formats:
        raise _UsageError(f"argument --out: {args.out!r} must end in a format matplotlib writes "
                          f"({', '.join('.' + f for f in sorted(formats))})")

    path = shortest_free_path(args.start, args.goal, robot.b)
    end = path.end
    err = max(abs(end[0] - args.goal[0]), abs(end[1] - args.goal[1]), abs(wrap_angle(end[2] - args.goal[2])))
    print(f"robot:    b = {robot.b:g}, r = {robot.r:g}")
    print(f"start:    {_fmt_q(args.start)}")
    print(f"goal:     {_fmt_q(args.goal)}")
    print(f"word:     {path.word or '(empty)'}")
    print(f"cost:     {path.cost:.10g}")
    print(f"duration: {path.duration:.10g}")
    print(f"end:      {_fmt_q(end)}")
    print(f"endpoint error: {err:.3g}")
    fig = plot_path(path, robot=robot)
    try:
        fig.savefig(out, dpi=150, format=suffix)
    except OSError as exc:
        print(f"mwr: error: cannot write {str(out)!r}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    finally:
        plt.close(fig)
    print(f"figure:   {out}")
    return 0


def main(argv=None) -> int:
    """Run the ``mwr`` command with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    argv = _glue_negative_triples(list(sys.argv[1:] if argv is None else argv))
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
        return int(args.run(args))
    except SystemExit as exc:             # --help / --version
        return exc.code if isinstance(exc.code, int) else 0
    except _UsageError as exc:
        print("mwr: error: " + " ".join(str(exc).split()) + " (see mwr --help)", file=sys.stderr)
        return 2
    except MwrError as exc:
        print("mwr: error: " + " ".join(str(exc).split()), file=sys.stderr)
        return 2
