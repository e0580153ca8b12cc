"""Shared helpers of the figure scripts: command line, output directory, saving PNG and PDF.

Every figure script has ``make(out_dir, fast=False) -> list[pathlib.Path]`` and runs on
its own (``python paper_figures/fig1_robot.py [--fast] [--out DIR]``); ``make_all.py``
runs them all. Matplotlib is switched to the headless Agg backend here.
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
OUT = HERE / "out"
DPI = 150


def save(fig, name: str, out_dir) -> list[pathlib.Path]:
    """Write ``fig`` as ``name.png`` and ``name.pdf`` into ``out_dir`` (created), close it, return the paths."""
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f"{name}.png", out / f"{name}.pdf"]
    try:
        for p in paths:
            fig.savefig(p, dpi=DPI)
    finally:
        plt.close(fig)
    return paths


def parser(description: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--out", default=str(OUT), help=f"output directory (default {OUT})")
    p.add_argument("--fast", action="store_true", help="coarser grids, for tests")
    return p


def run(make, description: str, argv=None) -> int:
    """Command-line entry of one figure script."""
    args = parser(description).parse_args(sys.argv[1:] if argv is None else argv)
    for p in make(args.out, fast=args.fast):
        print(p)
    return 0
