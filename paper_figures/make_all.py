"""Make every figure: ``python paper_figures/make_all.py [--fast] [--out DIR] [--only NAME ...]``.

Runs the ``make(out_dir, fast)`` of each figure script below (also ``mwr figures``) and
writes ``NAME.png`` and ``NAME.pdf`` to ``paper_figures/out/`` (git-ignored). Every
figure is built from the library's own results; see each script's docstring.
``--fast`` uses coarser grids (for the test suite). A progress bar (tqdm) shows the
figures as they are made; the total time is printed at the end.
"""

from __future__ import annotations

import argparse
import importlib
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import _common  # noqa: E402
from tqdm import tqdm  # noqa: E402

#: Figure scripts in paper order: seed Figs. 1–4, then the cost-to-go and the full plan.
FIGURES = ("fig1_robot", "fig2_jump_point", "fig3_bitangents", "fig4_equal_angle", "fig5_cost_to_go",
           "fig6_full_plan")


def make_all(out_dir=_common.OUT, fast: bool = False, only=None) -> list[pathlib.Path]:
    """Make the figures (all, or those named in ``only``); return the files written."""
    names = list(FIGURES if not only else only)
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ValueError(f"unknown figure(s) {', '.join(unknown)}; known: {', '.join(FIGURES)}")
    written = []
    bar = tqdm(names, desc="figures", unit="fig")
    for name in bar:
        bar.set_postfix_str(name)
        written += importlib.import_module(name).make(out_dir, fast=fast)
    return written


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=str(_common.OUT), help=f"output directory (default {_common.OUT})")
    p.add_argument("--fast", action="store_true", help="coarser grids (for tests)")
    p.add_argument("--only", nargs="+", metavar="NAME", choices=FIGURES, help="make only these figures")
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    t0 = time.perf_counter()
    written = make_all(args.out, fast=args.fast, only=args.only)
    for path in written:
        print(path)
    print(f"{len(written)} files in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
