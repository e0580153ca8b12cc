"""Experiments at scale: sweeps of scenes × queries × planner options, on Dask or in-process, as one table.

``mwr.sweep.sweep(spec, "out.parquet")`` plans every query of the spec
(:mod:`mwr.sweep.spec`: shipped scenes, scene files, inline scenes, the random and
adversarial generators with parameter grids; the scenes' own queries, random ones or
listed ones; option sets of :func:`mwr.plan`) and returns a pandas DataFrame with one
row per query (:mod:`mwr.sweep.table`): the scene's parameters, the status, cost, the
Reeds–Shepp lower bound, word, contact events by kind, the families of the graph path,
the certificate's fields, timings, and the error of a query that failed. It runs on a
``dask.distributed.LocalCluster`` sized to the machine (default), on any Dask cluster
(``scheduler=`` or ``client=``), or in this process (``workers=0``); tasks are grouped by
scene, so each scene's graph is built once on the worker that plans its queries
(:mod:`mwr.sweep.run`). An interrupted sweep resumes from the rows in its output file.
The ``mwr sweep`` command is the same from the shell.

Needs the ``sweep`` extra (``pip install 'mwr[sweep]'``: dask[distributed], pyarrow,
pandas); ``import mwr`` does not import any of them, and this package imports them only
when a sweep runs.
"""

from .rows import plan_row, run_task
from .run import local_cluster, sweep
from .spec import SweepSpecError, load_spec
from .table import COLUMNS, is_volatile, read_table, write_table

__all__ = ["sweep", "local_cluster", "load_spec", "SweepSpecError", "COLUMNS", "is_volatile", "read_table",
           "write_table",
           "plan_row", "run_task"]
