"""Mutation check: apply deliberate faults and report which default tests catch each (issue 17).

Each fault (``benchmarks/mutation_plugin.py``) is applied by monkeypatching inside a pytest
subprocess (``MWR_MUTATION=<fault> pytest -p mutation_plugin``); no package source is edited.
To keep the cost bounded, each fault runs a selected list of default test files (those that
should notice it), stopping after ``--maxfail`` failures. A fault is *caught* when at least one
test fails; every fault must be caught. ``--control`` first runs the same files without a fault,
which must pass (so a failure under a fault is the fault's doing).

Usage::

    python benchmarks/mutation_check.py [--maxfail 3] [--control] [fault ...]

Prints one block per fault (files run, tests that failed, wall time) and a summary; exits 1
when a fault is not caught.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import re
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]

#: fault -> (what it does, the default test files run against it)
FAULTS = {
    "planner_cost": ("planner cost +3e-4", ["tests/test_reference.py", "tests/test_planner.py"]),
    "reference_inf": ("reference returns inf", ["tests/test_reference.py", "tests/test_planner.py"]),
    "ocp_bound": ("OCP bound x1e9", ["tests/test_ocp_bound.py", "tests/test_contacts.py"]),
    "contacts_empty": ("contact edges empty", ["tests/test_contacts.py", "tests/test_planner.py"]),
    "swing_sign": ("a swing sign flipped", ["tests/test_path.py", "tests/test_reeds_shepp.py"]),
}


def run(fault: str | None, files: list[str], maxfail: int) -> tuple[list[str], str, float]:
    """(failed test ids, last summary line, seconds) of the default tests in ``files`` under ``fault``."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "benchmarks"), str(ROOT),
                                                       os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
    env.pop("MWR_MUTATION", None)
    if fault:
        env["MWR_MUTATION"] = fault
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "mutation_plugin", "-p", "no:cacheprovider",
           f"--maxfail={maxfail}", "-rf", "--tb=no", *files]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    failed = re.findall(r"^FAILED (\S+)", out.stdout, flags=re.M)
    errors = re.findall(r"^ERROR (\S+)", out.stdout, flags=re.M)
    lines = [ln for ln in out.stdout.strip().splitlines() if ln.strip()]
    summary = lines[-1] if lines else out.stderr.strip().splitlines()[-1:]
    return failed + [f"{e} (error)" for e in errors], str(summary), dt


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("faults", nargs="*", help=f"faults to apply (default all): {', '.join(FAULTS)}")
    ap.add_argument("--maxfail", type=int, default=3)
    ap.add_argument("--control", action="store_true", help="run each file list without a fault first")
    args = ap.parse_args(argv)
    names = args.faults or list(FAULTS)
    unknown = [n for n in names if n not in FAULTS]
    if unknown:
        ap.error(f"unknown fault(s) {', '.join(unknown)}; known: {', '.join(FAULTS)}")
    missed = []
    if args.control:
        files = sorted({f for n in names for f in FAULTS[n][1]})
        failed, summary, dt = run(None, files, args.maxfail)
        print(f"control (no fault): {' '.join(files)}\n  {summary}  [{dt:.0f} s]", flush=True)
        if failed:
            print("  the control run fails: the check below would mean nothing", flush=True)
            return 1
    for name in names:
        what, files = FAULTS[name]
        failed, summary, dt = run(name, files, args.maxfail)
        status = "CAUGHT" if failed else "MISSED"
        print(f"{name} ({what}): {status}  [{dt:.0f} s]\n  files: {' '.join(files)}", flush=True)
        for t in failed:
            print(f"  caught by {t}", flush=True)
        print(f"  {summary}", flush=True)
        if not failed:
            missed.append(name)
    print(f"\n{len(names) - len(missed)} of {len(names)} faults caught by default tests"
          + (f"; missed: {', '.join(missed)}" if missed else ""))
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
