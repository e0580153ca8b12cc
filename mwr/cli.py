"""The ``mwr`` command: plan in a scene, validate and list scenes, make the paper figures, demo.

Subcommands::

    mwr plan SCENE [--start X,Y,T] [--goal X,Y,T] [--plot F.png] [--animate F.gif] [--json F.json] [--check-ocp]
    mwr validate SCENE
    mwr scenes
    mwr figures [--out DIR] [--fast] [--only NAME ...]
    mwr demo [--start X,Y,T] [--goal X,Y,T] [--b B] [--r R] [--out F.png]
    mwr sweep SPEC.json [-o OUT.parquet] [--workers N] [--scheduler ADDRESS] (mwr.cli_sweep)

``SCENE`` is a scene JSON file or the name of a shipped scene (``mwr scenes``).
``plan`` prints a human-readable summary (cost, word, jump points, graph counts,
timings, the certificate); ``--json FILE`` (``-`` for stdout) writes the machine-readable plan of
:func:`plan_document`: segments, a sampled trajectory and the wheel-speed commands.

Exit codes: 0 success; 1 an output cannot be written (or ``mwr figures`` has no
source checkout to run); 2 bad input (argument syntax or an :class:`mwr.errors.MwrError`,
e.g. an invalid scene file), reported as one line ``mwr: error: <message>`` on stderr;
3 no feasible plan (e.g. ``--start`` in collision), reported as one line
``mwr: infeasible: <reason>``; 4 ``--check-ocp`` could not run (the ``ocp`` package
or its ``crosscheck`` is missing) or an OCP found a path cheaper than the plan beyond
its discretisation bound (the planner missed something).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path as FsPath

import numpy as np

from . import __version__
from .errors import MwrError

__all__ = ["main", "plan_document", "load_scene_arg", "EXIT_OK", "EXIT_OUTPUT", "EXIT_INPUT", "EXIT_INFEASIBLE",
           "EXIT_OCP"]

EXIT_OK, EXIT_OUTPUT, EXIT_INPUT, EXIT_INFEASIBLE, EXIT_OCP = 0, 1, 2, 3, 4
JSON_FORMAT = "mwr-plan/1"
WHEEL_SAMPLE_STEP = 0.005
"""Time step of the sampled wheel speeds exported for curved smooth boundary pieces (below the cap)."""
WHEEL_MAX_SAMPLES = 4001
"""Cap on the samples of one such piece: a longer piece gets this many, (duration)/(WHEEL_MAX_SAMPLES − 1) apart."""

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


def _chain_search(text: str):
    """Parse ``"samples,headings"`` (or ``off``) into an mwr.chain_search.Resolution or None (argparse type)."""
    from .chain_search import Resolution

    if text.strip().lower() == "off":
        return None
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 2 or not all(p.isdigit() for p in parts) or int(parts[0]) < 1:
        raise argparse.ArgumentTypeError(f"expected SAMPLES,HEADINGS (integers, samples >= 1) or 'off', got {text!r}")
    return Resolution(int(parts[0]), int(parts[1]))


def _triple(text: str) -> tuple[float, float, float]:
    """Parse ``"x,y,theta"`` into three finite floats, theta wrapped to [−π, π] (argparse type)."""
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
    from ._validate import heading

    return values[0], values[1], heading(values[2])        # wrapped to [-pi, pi]: the same pose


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

    plan = sub.add_parser(
        "plan", help="minimum wheel-rotation path in a scene: summary, figure, animation, JSON",
        description="Plan with the nonholonomic visibility graph (mwr.plan) and print cost, word, jump points, "
                    "graph counts and timings. Exit 3 (one line 'mwr: infeasible: ...') when there is no "
                    "feasible plan, e.g. a start or goal in collision.")
    plan.add_argument("scene", metavar="SCENE", help="scene JSON file, or the name of a shipped scene (mwr scenes)")
    plan.add_argument("--start", type=_triple, metavar="X,Y,THETA", help="start (default: the scene's)")
    plan.add_argument("--goal", type=_triple, metavar="X,Y,THETA", help="goal (default: the scene's)")
    plan.add_argument("--plot", metavar="FILE", help="figure of scene, graph by family, path and wheel speeds")
    plan.add_argument("--animate", metavar="FILE.gif", help="GIF of the robot moving along the path (pillow)")
    plan.add_argument("--frames", type=int, default=60, help="animation frames (default 60)")
    plan.add_argument("--json", metavar="FILE", help="machine-readable plan ('-' for stdout, then no summary)")
    plan.add_argument("--samples", type=int, default=400,
                      help="trajectory samples in the JSON, evenly in time, switch times added (default 400)")
    plan.add_argument("--check-ocp", action="store_true",
                      help="cross-check the plan with the optimal-control solver (ocp.crosscheck)")
    plan.add_argument("--chain-search", type=_chain_search, default="2,16", metavar="SAMPLES,HEADINGS",
                      help="resolution of the bounded chain search after the edge families: samples per length b "
                           "of each obstacle boundary and grid headings per sample (default 2,16), or 'off'")
    plan.set_defaults(run=_plan)

    validate = sub.add_parser("validate", help="check a scene file against the method's rules",
                              description="Load and validate a scene (r > b, convex obstacles, grown obstacles "
                                          "disjoint, start and goal free); one line per rule broken is the error.")
    validate.add_argument("scene", metavar="SCENE", help="scene JSON file, or the name of a shipped scene")
    validate.set_defaults(run=_validate_cmd)

    scenes = sub.add_parser("scenes", help="list the shipped scenes",
                            description="List the shipped scenes (name, obstacles, description); the "
                                        "deliberately invalid ones (error demos) are listed last.")
    scenes.set_defaults(run=_scenes)

    figures = sub.add_parser("figures", help="make the paper figures (paper_figures/make_all.py)",
                             description="Run paper_figures/make_all.py of the source checkout: PNG and PDF of "
                                         "every figure in paper_figures/out/ (or --out).")
    figures.add_argument("--out", metavar="DIR", help="output directory (default paper_figures/out)")
    figures.add_argument("--fast", action="store_true", help="coarser grids and fewer frames (for tests)")
    figures.add_argument("--only", nargs="+", metavar="NAME", help="make only these figures")
    figures.set_defaults(run=_figures)
    from .cli_sweep import add_sweep_parser      # mwr sweep (mwr.sweep)
    add_sweep_parser(sub)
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


# --------------------------------------------------------------------------------------
# scenes
def load_scene_arg(text: str):
    """A scene from a JSON file path or, failing that, a shipped scene name (``mwr.scenes``)."""
    from . import scenes
    from .errors import InvalidSceneError
    from .scene import load_scene

    p = FsPath(text)
    if p.is_file() or p.suffix.lower() == ".json" or "/" in text or "\\" in text:
        if not p.exists():
            raise InvalidSceneError(f"{text}: no such scene file")
        return load_scene(p)
    shipped = scenes.names() + scenes.invalid_names()
    if text in shipped:
        return scenes.load(text)
    raise InvalidSceneError(f"{text!r} is neither a scene file nor a shipped scene; shipped: {', '.join(shipped)}")


def _first_sentence(text: str, limit: int = 90) -> str:
    s = " ".join(text.split())
    m = re.search(r"(?<!Fig)(?<!Eq)\.\s", s)          # "Seed Fig. 3: ..." is one sentence
    s = s if m is None else s[:m.start() + 1]
    return s if len(s) <= limit else s[:limit - 1] + "…"


def _count(n: int, noun: str) -> str:
    """``1 obstacle``, ``3 obstacles``."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _scenes(args) -> int:
    from . import scenes

    rows = []
    for name in scenes.names():
        sc = scenes.load(name)
        rows.append((name, _count(len(sc.obstacles), "obstacle"), _first_sentence(sc.description)))
    for name in scenes.invalid_names():
        desc = json.loads(scenes.path(name).read_text()).get("description", "")
        rows.append((name, "invalid", _first_sentence(desc)))
    width = max(len(r[0]) for r in rows)
    for name, what, desc in rows:
        print(f"{name:<{width}}  {what:<12}  {desc}")
    return EXIT_OK


def _say(text: str, file=None) -> None:
    """Print one line, escaping what the stream cannot encode (a lone surrogate, a non-UTF-8 terminal)."""
    file = sys.stdout if file is None else file
    enc = getattr(file, "encoding", None) or "utf-8"
    print(text.encode(enc, "backslashreplace").decode(enc, "replace"), file=file)


def _error_lines(exc: MwrError) -> list[str]:
    """``mwr: error: <problem>``, one line per rule broken (see :attr:`mwr.errors.MwrError.problems`)."""
    return ["mwr: error: " + " ".join(p.split()) for p in exc.problems]


def _validate_cmd(args) -> int:
    try:
        scene = load_scene_arg(args.scene)
    except MwrError as exc:
        for line in _error_lines(exc):
            _say(line, sys.stderr)
        return EXIT_INPUT
    r = scene.robot
    _say(f"ok: {scene.name or args.scene}: {_count(len(scene.obstacles), 'obstacle')}, b = {r.b:g}, r = {r.r:g}; "
          f"grown obstacles pairwise disjoint"
          + ("; start and goal free" if scene.start is not None and scene.goal is not None else "")
          + (f"; {len(scene.queries)} stored queries" if scene.queries else ""))
    return EXIT_OK


# --------------------------------------------------------------------------------------
# plan
def _check_suffix(option: str, name: str | None, allowed=None) -> None:
    if name is None or name == "-":
        return
    from matplotlib.backend_bases import FigureCanvasBase

    formats = allowed or FigureCanvasBase.get_supported_filetypes()
    suffix = FsPath(name).suffix.lower().lstrip(".")
    if suffix not in formats:
        raise _UsageError(f"argument {option}: {name!r} must end in "
                          + ", ".join("." + f for f in sorted(formats)))


def _summary(plan, scene, start, goal) -> list[str]:
    r = scene.robot
    lines = [f"scene:    {scene.name or '(unnamed)'} ({_count(len(scene.obstacles), 'obstacle')}), b = {r.b:g}, "
             f"r = {r.r:g}",
             f"start:    {_fmt_q(start)}",
             f"goal:     {_fmt_q(goal)}",
             f"status:   {plan.status}",
             f"cost:     {plan.cost:.10g}",
             f"duration: {plan.path.duration:.10g}",
             f"word:     {plan.word or '(empty)'}"]
    n_b = sum(1 for s in plan.path.segments if s.kind == "B")
    lines.append(f"segments: {len(plan.path.segments)} ({n_b} along obstacle boundaries)")
    lines.append(f"jump points: {len(plan.jump_points)}")
    for jp in sorted(plan.jump_points, key=lambda j: _jump_time(plan.path, j)):
        lam = "" if jp.lambda3 is None else f", lambda3 = {jp.lambda3:.2g}"
        phi = "" if jp.phi is None else f", phi = ({jp.phi[0]:.6g}, {jp.phi[1]:.6g})"
        lines.append(f"  t = {_jump_time(plan.path, jp):.6g}: {'joins' if jp.joins else 'leaves'} dP{jp.obstacle} "
                     f"at ({jp.point[0]:.6g}, {jp.point[1]:.6g}), heading {jp.heading:.6g}, "
                     f"tangent error {jp.tangent_error:.2g}{lam}{phi}")
    if plan.certificate is not None and plan.certificate.source == "limit":
        lines.append("graph:    none (small-b limit: the Euclidean shortest path of the centre, see the certificate)")
    else:
        fams = []
        for k, v in sorted(plan.counts.items()):
            if isinstance(v, (tuple, list)) and len(v) == 2:
                fams.append(f"{k} {v[1]}/{v[0]}")
            elif not isinstance(v, dict):      # frame, grid spacings, limit: printed below and in the certificate
                fams.append(f"{k} {v}")
        # the graph keeps one edge per vertex pair (the cheapest), so its edges per family (the --plot legend's
        # counts) can be fewer than the free candidates found; both are printed, labelled
        in_graph: dict[str, int] = {}
        for _, _, data in plan.graph.edges(data=True):
            in_graph[data.get("family", "?")] = in_graph.get(data.get("family", "?"), 0) + 1
        lines.append(f"graph:    {plan.graph.number_of_nodes()} nodes, {plan.graph.number_of_edges()} edges "
                     f"(one per vertex pair, the cheapest): "
                     + ", ".join(f"{k} {v}" for k, v in sorted(in_graph.items())))
        lines.append(f"edges:    free/candidates per family: {', '.join(fams)}")
    frame = plan.counts.get("frame")
    if frame:
        lines.append(f"frame:    planned at unit {frame['unit']:.6g}, centre ({frame['centre'][0]:.6g}, "
                     f"{frame['centre'][1]:.6g}) (the normalised frame: p = centre + unit·p')")
    lines.append("timings:  " + ", ".join(f"{k} {v:.3g} s" for k, v in plan.timings.items()))
    if plan.certificate is not None:
        lines.append("certificate:")
        lines += ["  " + line for line in plan.certificate.summary().splitlines()]
    return lines


def _jump_time(path, jp) -> float:
    """Time of the junction of ``path`` nearest to the jump point."""
    q = path.junctions
    k = int(np.argmin(np.hypot(q[:, 0] - jp.point[0], q[:, 1] - jp.point[1])))
    return float(path.switch_times()[k])


def _write_text(name: str, text: str) -> None:
    if name == "-":
        sys.stdout.write(text)
    else:
        FsPath(name).write_text(text)


def _check_outputs(args) -> bool:
    """Validate the output options before planning; False (after a one-line error) if one cannot be written."""
    if args.frames < 2:
        raise _UsageError(f"argument --frames: must be at least 2, got {args.frames}")
    if args.samples < 2:
        raise _UsageError(f"argument --samples: must be at least 2, got {args.samples}")
    _check_suffix("--plot", args.plot)
    _check_suffix("--animate", args.animate, allowed=("gif",))
    for name in (args.plot, args.animate, args.json):
        if name not in (None, "-") and not FsPath(name).resolve().parent.is_dir():
            print(f"mwr: error: cannot write {name!r}: its directory does not exist", file=sys.stderr)
            return False
    return True


def _query(args, scene):
    """Start and goal (options, else the scene's) and, if one is not free, the scene's message naming the obstacle."""
    from .errors import InvalidSceneError

    start = scene.start if args.start is None else args.start
    goal = scene.goal if args.goal is None else args.goal
    for label, q in (("start", start), ("goal", goal)):
        if q is None:
            raise _UsageError(f"the scene has no {label}; give --{label} x,y,theta")
    try:
        scene.with_start_goal(start, goal)
        return start, goal, ""
    except InvalidSceneError as exc:
        return start, goal, str(exc)


def _write_outputs(args, result, scene, goal, quiet: bool) -> None:
    """The --json, --plot and --animate files (OSError propagates)."""
    if args.json is not None:
        doc = plan_document(result, scene, samples=args.samples, goal=goal)
        _write_text(args.json, json.dumps(doc, indent=1, allow_nan=False) + "\n")
        if not quiet:
            print(f"json:     {args.json}")
    if args.plot is not None:
        _save_plan_figure(result, scene, args.plot)
        if not quiet:
            print(f"figure:   {args.plot}")
    if args.animate is not None:
        if not quiet and not sys.stdout.isatty():      # on a terminal a progress bar shows instead
            print(f"animation: writing {args.frames} frames to {args.animate} (tens of seconds) ...", flush=True)
        _save_animation(result, scene, args.animate, args.frames)
        if not quiet:
            print(f"animation: {args.animate}")


def _plan(args) -> int:
    from . import plan as run_plan

    if not _check_outputs(args):
        return EXIT_OUTPUT
    scene = load_scene_arg(args.scene)
    start, goal, reason = _query(args, scene)
    crosscheck = _ocp_crosscheck() if args.check_ocp else None     # fail before planning
    result = run_plan(scene, start, goal, resolution=args.chain_search)
    if result.path is None:
        print("mwr: infeasible: " + " ".join((reason or result.reason or result.status).split()), file=sys.stderr)
        return EXIT_INFEASIBLE
    quiet = args.json == "-"
    if not quiet:
        print("\n".join(_summary(result, scene, start, goal)))
    try:
        _write_outputs(args, result, scene, goal, quiet)
    except OSError as exc:
        print(f"mwr: error: cannot write {exc.filename or 'output'!r}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_OUTPUT
    return _run_crosscheck(crosscheck, result, scene, quiet) if crosscheck is not None else EXIT_OK


def _save_plan_figure(result, scene, name: str) -> None:
    _use_headless_backend()
    import matplotlib.pyplot as plt

    from .plot import plot_plan

    fig = plot_plan(result, scene)
    try:
        fig.savefig(name, dpi=150)
    finally:
        plt.close(fig)


def _save_animation(result, scene, name: str, frames: int) -> None:
    _use_headless_backend()
    import matplotlib.pyplot as plt

    from .plot import animate_path, save_animation

    anim = animate_path(result.path, scene.robot, scene=scene, frames=frames)
    try:
        save_animation(anim, name, fps=15, dpi=80, progress=True)
    finally:
        plt.close(anim._fig)


class _OcpUnavailable(Exception):
    pass


def _ocp_crosscheck():
    """``ocp.crosscheck`` or a one-line error (exit 4) naming what is missing."""
    try:
        import ocp
    except ImportError as exc:
        raise _OcpUnavailable(f"--check-ocp needs the ocp package, which cannot be imported ({exc})") from None
    fn = getattr(ocp, "crosscheck", None)
    if not callable(fn):
        raise _OcpUnavailable("--check-ocp needs ocp.crosscheck(plan, scene), which the installed ocp package "
                              "does not provide yet")
    return fn


def _ocp_found_cheaper(report) -> bool:
    """Whether an OCP of the cross-check found a path cheaper than the plan beyond its own error bound.

    ``ocp.CrossCheck.found_cheaper`` when the report has it; otherwise from its relative
    gaps (ocp − graph)/graph: of the converged uniform grids, each against its
    discretisation bound, and of the phase-structured OCP (switch times exact, so only a
    rounding-level gap is allowed).
    """
    if isinstance(getattr(report, "found_cheaper", None), bool):      # ocp.CrossCheck states it itself
        return report.found_cheaper
    graph_cost = float(getattr(report, "graph_cost", float("nan")))
    for u in (getattr(report, "uniform", None) or {}).values():
        if u.get("success") and graph_cost > 0 and u["gap"] < -u.get("bound", 0.0) / graph_cost - 1e-9:
            return True
    phase = getattr(report, "phase", None)
    return bool(phase and phase.get("success") and phase["gap"] < -1e-6)


def _run_crosscheck(crosscheck, result, scene, quiet: bool) -> int:
    report = crosscheck(result, scene)
    text = report.table() if callable(getattr(report, "table", None)) else " ".join(str(report).split())
    out = sys.stderr if quiet else sys.stdout
    print("ocp:      " + text.replace("\n", "\n          "), file=out)
    if _ocp_found_cheaper(report):
        print("mwr: error: the OCP cross-check found a path cheaper than the plan (see the table above)",
              file=sys.stderr)
        return EXIT_OCP
    return EXIT_OK


# --------------------------------------------------------------------------------------
# JSON export
def _q(q) -> list[float]:
    return [float(v) for v in q]


def _segment_dict(i: int, seg, q0, q1, t0: float, t1: float, b: float) -> dict:
    d = {"index": i, "kind": seg.kind, "gear": int(seg.sign), "amount": float(seg.amount), "word": str(seg),
         "t0": float(t0), "t1": float(t1), "duration": float(t1 - t0), "cost": float(seg.cost(b)),
         "start": _q(q0), "end": _q(q1)}
    if seg.kind == "B":
        d.update({"obstacle": seg.obstacle, "s0": float(seg.s0), "ds": float(seg.ds),
                  "heading_class": int(seg.heading_class)})
    else:
        d["wheels"] = [float(w) for w in seg.wheels]
    return d


def _boundary_breaks(seg) -> list[float]:
    """Arc lengths where ∂P changes piece (curvature may jump) inside the segment, in travel order."""
    g = seg.boundary
    starts = np.asarray(getattr(g, "_starts", np.zeros(0)), dtype=float)
    lo, hi = sorted((seg.s0, seg.s1))
    out = []
    for k in range(int(math.floor(lo / g.length)) - 1, int(math.ceil(hi / g.length)) + 1):
        for s in starts + k * g.length:
            if lo + 1e-12 < s < hi - 1e-12:
                out.append(float(s))
    return sorted(out, reverse=seg.ds < 0)


def _piece_kind(boundary, s: float) -> str:
    pieces = getattr(boundary, "_pieces", None)
    if pieces is None:
        return "curve"
    _, idx = boundary._locate(s)
    return pieces[int(idx)].kind


def _boundary_wheel_pieces(i: int, seg, q0, t0: float, b: float) -> list[dict]:
    """Wheel commands along a boundary segment, split where ∂P changes piece.

    On arcs and flats of ∂P the curvature is constant, so the wheel speeds are too (law
    "constant"); on curved smooth pieces (grown ellipses, superellipses, support-function
    shapes) they vary with the curvature and are exported sampled (law "sampled": an
    odd number of evenly spaced samples, ends included, at most WHEEL_SAMPLE_STEP apart, but
    at most WHEEL_MAX_SAMPLES of them: the samples' own times show the spacing used).
    """
    total = seg.duration(b)
    marks = [seg.s0] + _boundary_breaks(seg) + [seg.s1]
    times = [0.0] + [abs(s - seg.s0) + b * float(seg.turning(s)) for s in marks[1:-1]] + [total]
    out = []
    for sa, sb, ta, tb in zip(marks[:-1], marks[1:], times[:-1], times[1:]):
        if tb - ta <= 0:
            continue
        kind = _piece_kind(seg.boundary, 0.5 * (sa + sb))
        base = {"segment": i, "kind": "B", "t0": float(t0 + ta), "t1": float(t0 + tb), "duration": float(tb - ta)}
        if kind in ("arc", "flat"):
            u1, u2 = seg.wheels_at(q0, b, np.array([0.5 * (ta + tb) / total]))
            out.append({**base, "law": "constant", "u1": float(u1[0]), "u2": float(u2[0])})
        else:
            m = min((WHEEL_MAX_SAMPLES - 1) // 2, max(1, math.ceil(min((tb - ta) / (2 * WHEEL_SAMPLE_STEP), 1e9))))
            frac = np.linspace(ta, tb, 2 * m + 1) / total
            u1, u2 = seg.wheels_at(q0, b, frac)
            out.append({**base, "law": "sampled", "t": [float(t0 + f * total) for f in frac],
                        "u1": [float(v) for v in np.broadcast_to(u1, frac.shape)],
                        "u2": [float(v) for v in np.broadcast_to(u2, frac.shape)]})
    return out


def plan_document(plan, scene, *, samples: int = 400, goal=None) -> dict:
    """The machine-readable form of a feasible :class:`mwr.Plan` (what ``mwr plan --json`` writes).

    Keys: ``format``, ``scene``, ``robot``, ``start``, ``goal``, ``status``, ``cost``,
    ``duration``, ``word``, ``conventions``; ``segments`` (kind, gear, amount, times,
    cost, start and end configurations; boundary pieces with obstacle, s0, ds, heading
    class); ``wheel_speeds``, a list of time pieces covering [0, duration] in order, each
    ``{"law": "constant", "u1", "u2"}`` or ``{"law": "sampled", "t", "u1", "u2"}`` (see
    :func:`_boundary_wheel_pieces`); ``trajectory`` (t, x, y, theta at ``samples``
    evenly spaced times plus every switch time; heading unwrapped); ``jump_points``,
    ``counts`` and ``timings`` of the plan. ``goal`` is the requested goal (default:
    the path's end, heading wrapped).
    """
    path = plan.path
    b = path.b
    ts = path.switch_times()
    q = path.junctions
    segments, wheels = [], []
    for i, seg in enumerate(path.segments):
        segments.append(_segment_dict(i, seg, q[i], q[i + 1], ts[i], ts[i + 1], b))
        if ts[i + 1] <= ts[i]:
            continue
        if seg.kind == "B":
            wheels.extend(_boundary_wheel_pieces(i, seg, tuple(q[i]), float(ts[i]), b))
        else:
            u1, u2 = seg.wheels
            wheels.append({"segment": i, "kind": seg.kind, "t0": float(ts[i]), "t1": float(ts[i + 1]),
                           "duration": float(ts[i + 1] - ts[i]), "law": "constant", "u1": float(u1),
                           "u2": float(u2)})
    t = np.union1d(np.linspace(0.0, path.duration, samples), ts)
    states = path.state_at(t)
    jps = [{"obstacle": jp.obstacle, "s": jp.s, "point": list(jp.point), "heading": jp.heading,
            "joins": jp.joins, "tangent_error": jp.tangent_error, "lambda3": jp.lambda3,
            "phi": None if jp.phi is None else list(jp.phi)} for jp in plan.jump_points]
    counts = {k: (list(v) if isinstance(v, tuple) else v) for k, v in plan.counts.items()}
    return {
        "format": JSON_FORMAT,
        "scene": scene.name,
        "robot": {"b": scene.robot.b, "r": scene.robot.r},
        "start": _q(path.start), "goal": _q(path.end if goal is None else goal),
        "status": plan.status, "cost": float(plan.cost), "duration": float(path.duration), "word": path.word,
        "conventions": {
            "u1": "left wheel speed", "u2": "right wheel speed", "time": "time at full wheel speed",
            "kinematics": "dx/dt = (u1+u2)/2 cos(theta), dy/dt = (u1+u2)/2 sin(theta), "
                          "dtheta/dt = (u2-u1)/(2b)",
            "cost": "integral of (|u1|+|u2|)/2 dt", "theta": "radians, unwrapped along the path",
            "wheel_speeds": "pieces in time order; 'constant' holds u1, u2 over [t0, t1]; 'sampled' (curved "
                            "smooth obstacle boundaries, where the speeds vary with the curvature) lists "
                            "samples at the times t, an odd number evenly spaced, ends included",
        },
        "segments": segments,
        "wheel_speeds": wheels,
        "trajectory": {"t": [float(v) for v in t], "x": [float(v) for v in states[:, 0]],
                       "y": [float(v) for v in states[:, 1]], "theta": [float(v) for v in states[:, 2]]},
        "jump_points": jps,
        "counts": counts,
        "timings": {k: float(v) for k, v in plan.timings.items()},
        "certificate": _certificate_json(plan.certificate),
    }


def _certificate_json(c) -> dict | None:
    """The plan's certificate (mwr.certificate) as plain JSON: costs, the search's accounting, the chain, residuals."""
    if c is None:
        return None
    res = c.resolution
    num = (lambda v: None if v is None or not math.isfinite(v) else float(v))
    return {"families_cost": num(c.families_cost), "polished_cost": num(c.polished_cost),
            "search_cost": num(c.search_cost), "final_cost": num(c.final_cost), "source": c.source,
            "resolution": None if res is None else {"samples_per_b": res.samples_per_b, "headings": res.headings},
            "bound": num(c.bound), "exhaustive": bool(c.exhaustive), "configurations": int(c.configurations),
            "tube": int(c.tube), "expanded": int(c.expanded), "checked": int(c.checked),
            "chain": [{"kind": ev.kind, "obstacle": ev.obstacle, "params": [float(v) for v in ev.params]}
                      for ev in c.chain.events],
            "gradient_norm": num(c.gradient_norm), "max_tangent_error": num(c.max_tangent_error),
            "max_lambda3": num(c.max_lambda3), "max_residual": num(c.max_residual), "max_abs_phi": num(c.max_abs_phi),
            "grid_spacing": {str(j): {k: float(h) for k, h in grids.items()}
                             for j, grids in sorted(getattr(c, "grid_spacing", {}).items())},
            "limit_gap": num(c.limit_gap)}


# --------------------------------------------------------------------------------------
# figures
def _figures(args) -> int:
    import importlib.util

    script = FsPath(__file__).resolve().parents[1] / "paper_figures" / "make_all.py"
    if not script.is_file():
        print(f"mwr: error: mwr figures needs a source checkout with paper_figures/make_all.py (not found at "
              f"{script})", file=sys.stderr)
        return EXIT_OUTPUT
    spec = importlib.util.spec_from_file_location("_mwr_make_all", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    argv = (["--out", args.out] if args.out else []) + (["--fast"] if args.fast else []) \
        + (["--only", *args.only] if args.only else [])
    return int(module.main(argv))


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
        _say("mwr: error: " + " ".join(str(exc).split()) + " (see mwr --help)", sys.stderr)
        return 2
    except MwrError as exc:
        _say("mwr: error: " + " ".join(str(exc).split()), sys.stderr)
        return EXIT_INPUT
    except _OcpUnavailable as exc:
        _say("mwr: error: " + " ".join(str(exc).split()), sys.stderr)
        return EXIT_OCP
