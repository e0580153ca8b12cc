"""The notebooks run from top to bottom without error; their cells assert what they show."""

from __future__ import annotations

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def test_notebooks_are_there_and_stored_without_outputs():
    nbformat = pytest.importorskip("nbformat")
    names = {p.name for p in NOTEBOOKS}
    assert {"01_free_space.ipynb", "02_visibility_graph.ipynb", "03_cross_validation.ipynb",
            "04_new_shapes.ipynb", "05_experiments.ipynb"} <= names
    for p in NOTEBOOKS:
        book = nbformat.read(p, as_version=4)
        nbformat.validate(book)
        code = [c for c in book.cells if c.cell_type == "code"]
        assert code and any("assert" in c.source for c in code), f"{p.name} checks nothing"
        assert all(not c.get("outputs") and c.get("execution_count") is None for c in code), \
            f"{p.name} is stored with outputs"


# Two notebooks execute under ``pytest -m slow`` only, each the second run of code the default suite runs:
# 03_cross_validation (13 s: ocp.crosscheck on three scenes, as tests/test_ocp_crosscheck.py and
# `mwr plan --check-ocp` in tests/test_cli.py) and 04_new_shapes (9 s: a SupportShape scene planned and not above
# the reference, with Lemma 3 at its jump points, as the README's new-shape example in tests/test_docs.py).
SLOW_NOTEBOOKS = {"03_cross_validation", "04_new_shapes"}


@pytest.mark.parametrize("path", [pytest.param(p, id=p.stem, marks=pytest.mark.slow if p.stem in SLOW_NOTEBOOKS else ())
                                  for p in NOTEBOOKS])
def test_notebook_executes(path, monkeypatch, tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("PYTHONPATH", str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    book = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(book, timeout=240, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()                     # raises CellExecutionError (with the failing cell) on any error
    errors = [o for c in book.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors


@pytest.mark.slow
def test_experiments_notebook_at_full_size(monkeypatch, tmp_path):
    """05_experiments with its full sweep: ≥ 500 planner queries (the default run above has 16) and 8 OMPL queries."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("PYTHONPATH", str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    monkeypatch.setenv("MWR_SWEEP_QUERIES", "500")
    monkeypatch.setenv("MWR_SWEEP_OMPL_QUERIES", "8")
    monkeypatch.setenv("MWR_SWEEP_OMPL_BUDGETS", "0.25,1,4")
    book = nbformat.read(ROOT / "notebooks" / "05_experiments.ipynb", as_version=4)
    client = nbclient.NotebookClient(book, timeout=3600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    printed = "".join(o.get("text", "") for c in book.cells if c.cell_type == "code" for o in c.get("outputs", []))
    rows = int(printed.split(" rows in ")[0].split()[-1])
    assert rows >= 500
