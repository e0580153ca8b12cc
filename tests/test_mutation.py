"""The mutation check (benchmarks/mutation_check.py) as a slow test: every deliberate fault is caught."""

from __future__ import annotations

import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_every_fault_is_caught_by_a_default_test():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "mutation_check.py")], cwd=ROOT,
                         capture_output=True, text=True)
    print(out.stdout)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "MISSED" not in out.stdout and "5 of 5 faults caught" in out.stdout
