"""``mwr sweep``: run a sweep spec (:mod:`mwr.sweep`) from the shell and write its table.

::

    mwr sweep SPEC.json [-o OUT.parquet|OUT.csv] [--workers N] [--scheduler ADDRESS] [--no-resume]
                        [--limit K] [--checkpoint SECONDS] [--check-ocp] [--ompl SECONDS[,SECONDS...]] [--quiet]

Runs on a local Dask cluster with one worker process per core by default, on a running
Dask cluster with ``--scheduler ADDRESS``, or in this process with ``--workers 0``. The
output (default ``SPEC-stem.parquet`` in the current directory) is resumed: rows already
in it are kept and their queries skipped. Prints one summary line (rows, statuses, time,
throughput) unless ``--quiet``; a progress bar on the terminal.

Exit codes as for the other subcommands: 0 done (queries that failed are rows with
status "error", not a failure of the command); 1 the output cannot be written; 2 a bad
spec or argument (one line ``mwr: error: ...``); 130 interrupted (the rows so far are in
the output: run the same command again to resume).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path as FsPath

__all__ = ["add_sweep_parser"]


def _count(what: str, hint: str = ""):
    """An argparse type: an integer ≥ 0 counting ``what`` (``hint`` explains 0)."""
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number of {what} (an integer ≥ 0), got {text!r}") from None
        if n < 0:
            raise argparse.ArgumentTypeError(f"expected a number of {what} ≥ 0{hint}, got {n}")
        return n
    return parse


_workers = _count("workers", " (0: in this process)")
_limit = _count("rows")


def _seconds(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds ≥ 0, got {text!r}") from None
    if not 0 <= v < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a finite number of seconds ≥ 0, got {text!r}")
    return v


def _budgets(text: str) -> list[float]:
    out = []
    for part in text.split(","):
        try:
            v = float(part)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected budgets in seconds, e.g. 0.5,2, got {text!r}") from None
        if not v > 0 or v == float("inf"):
            raise argparse.ArgumentTypeError(f"a budget must be a finite number of seconds > 0, got {part!r}")
        out.append(v)
    return out


def add_sweep_parser(sub) -> None:
    """Register ``mwr sweep`` on the subparsers ``sub`` of :func:`mwr.cli._build_parser`."""
    p = sub.add_parser(
        "sweep", help="run a sweep spec (scenes x queries x planner options) on Dask; one table row per query",
        description="Plan every query of a sweep spec (JSON: scenes, query sets, planner options; see "
                    "mwr.sweep.spec) and write one row per query (Parquet, or CSV for a .csv output). Local Dask "
                    "cluster by default, --scheduler ADDRESS for a running one, --workers 0 in this process. "
                    "Rows already in the output are kept and their queries skipped (resume).")
    p.add_argument("spec", metavar="SPEC", help="the sweep spec, a JSON file")
    p.add_argument("-o", "--out", metavar="FILE", help="output table (default: SPEC's stem + .parquet, here)")
    p.add_argument("--format", choices=("parquet", "csv"), help="output format (default: from the suffix)")
    p.add_argument("--workers", type=_workers, metavar="N",
                   help="worker processes of the local cluster (default: one per core); 0: in this process")
    p.add_argument("--scheduler", metavar="ADDRESS", help="address of a running Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--no-resume", action="store_true", help="start afresh: replace the output instead of resuming")
    p.add_argument("--limit", type=_limit, metavar="K", help="stop after K new rows (run again to go on)")
    p.add_argument("--checkpoint", type=_seconds, default=2.0, metavar="SECONDS",
                   help="seconds between writes of the output while running (default 2; 0: after every row)")
    p.add_argument("--check-ocp", action="store_true", help="add the OCP cross-check's columns (ocp.crosscheck)")
    p.add_argument("--ompl", type=_budgets, metavar="SECONDS",
                   help="add OMPL's cost at these budgets (comma-separated seconds; needs ompl)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary line")
    p.set_defaults(run=_sweep)


def _sweep(args) -> int:
    from .errors import InvalidInputError
    from .sweep import sweep
    from .sweep.table import read_table, table_format

    if args.workers is not None and args.scheduler is not None:
        raise InvalidInputError("--workers", "runs a local cluster; it excludes --scheduler")
    out = FsPath(args.out) if args.out else FsPath(FsPath(args.spec).stem + ".parquet")
    fmt = table_format(out, args.format)
    planned = []
    t0 = time.perf_counter()
    try:
        frame = sweep(args.spec, out, format=fmt, workers=args.workers, scheduler=args.scheduler,
                      resume=not args.no_resume, limit=args.limit, progress=None if not args.quiet else False,
                      check_ocp=True if args.check_ocp else None, ompl=args.ompl,
                      on_row=lambda row: planned.append(row["key"]), checkpoint=args.checkpoint)
    except KeyboardInterrupt:
        done = read_table(out, fmt)
        print(f"mwr: interrupted: {0 if done is None else len(done)} rows in {out}; run the same command again to "
              f"resume", file=sys.stderr)
        return 130
    except OSError as exc:
        print(f"mwr: error: cannot write {str(out)!r}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    wall = time.perf_counter() - t0
    new = len(planned)
    if not args.quiet:
        counts = frame["status"].value_counts()
        statuses = ", ".join(f"{s} {int(counts[s])}" for s in ("optimal", "infeasible", "error") if s in counts)
        rate = f", {new / wall:.3g} queries/s" if new and wall > 0 else ""
        print(f"sweep: {len(frame)} row{'s' if len(frame) != 1 else ''} ({new} new) in {out}: "
              f"{statuses or 'none'}; {wall:.1f} s{rate}")
    return 0
