"""Running a sweep: in-process, on a local Dask cluster, or on any Dask cluster; resumable; one table.

:func:`sweep` expands the spec (:mod:`mwr.sweep.spec`) into tasks, one per scene (its
queries under every option set), drops the rows whose keys are already in the output
file, and runs the tasks: in this process one after the other (``workers=0``), or as
Dask futures (:func:`mwr.sweep.rows.run_task`) on a ``dask.distributed.LocalCluster`` of
``workers`` single-threaded processes (default: one per core), on the scheduler at
``scheduler``, or on a given ``client``. Every task builds its scene and the scene's
graph once, on the worker that plans its queries. Rows are written to the output as
they arrive (at most every ``checkpoint`` seconds, and at the end, also when
interrupted), so a sweep stopped at any point resumes where it stopped.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import time

from .rows import iter_task, ompl_peer, run_task
from .spec import SweepSpecError, load_spec
from .table import check_columns, combine, read_table, table_format, to_frame, write_table

__all__ = ["sweep", "local_cluster", "error_rows"]


def error_rows(task, skip, exc: BaseException, where: str = "worker") -> list[dict]:
    """Rows with status "error" for the queries of ``task`` not in ``skip`` (a task that did not come back)."""
    msg = f"{where}: {type(exc).__name__}: {' '.join(str(exc).split())}"
    return [{"key": task.key(oid, i), "scene_id": task.scene_id, "options_id": oid, **task.params, "query": i,
             "status": "error", "error_type": type(exc).__name__, "message": msg}
            for oid, _, i in task.rows if task.key(oid, i) not in skip]


def _existing(output, fmt):
    """The table already at ``output`` (None: no file), or a SweepSpecError if it is not a sweep table."""
    try:
        table = read_table(output, fmt)
    except Exception as exc:  # noqa: BLE001 -- pyarrow's and pandas' errors for a file that is not a table
        raise SweepSpecError("output", f"{str(output)!r} exists and cannot be read as a sweep table ({fmt}): "
                                       f"{type(exc).__name__}: {' '.join(str(exc).split())}; move it away or "
                                       f"pass resume=False (--no-resume) to replace it") from None
    return table


def _check_args(workers, scheduler, client, limit, checkpoint) -> None:
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool) or workers < 0):
        raise SweepSpecError("workers", f"must be an integer ≥ 0 (0: in this process) or None, got {workers!r}")
    if scheduler is not None and client is not None:
        raise SweepSpecError("scheduler", "give a scheduler address or a client, not both")
    if workers == 0 and (scheduler is not None or client is not None):
        raise SweepSpecError("workers", "workers=0 runs in this process; it excludes a scheduler or a client")
    if limit is not None and (not isinstance(limit, int) or isinstance(limit, bool) or limit < 0):
        raise SweepSpecError("limit", f"must be an integer ≥ 0 or None, got {limit!r}")
    if not (isinstance(checkpoint, (int, float)) and checkpoint >= 0):
        raise SweepSpecError("checkpoint", f"must be a number of seconds ≥ 0, got {checkpoint!r}")


def _check_available(spec) -> None:
    """Fail before any work when an optional check asked for cannot run here."""
    if spec.check_ocp is not None:
        try:
            import ocp
            ocp.crosscheck                                    # noqa: B018
        except (ImportError, AttributeError) as exc:
            raise SweepSpecError("check_ocp", f"needs the ocp package with ocp.crosscheck ({exc})") from None
    if spec.ompl:
        try:
            ompl_peer()
        except ImportError as exc:
            raise SweepSpecError("ompl", f"cannot run OMPL: {exc}") from None


@contextlib.contextmanager
def _dask(workers, scheduler, client, ompl: bool):
    """A distributed.Client: the given one, one connected to ``scheduler``, or one on a new LocalCluster."""
    try:
        from dask.distributed import Client
    except ImportError as exc:
        raise SweepSpecError("workers", f"a Dask run needs dask[distributed] (pip install 'mwr[sweep]'), or "
                                        f"workers=0 to run in this process ({exc})") from None
    if client is not None:
        yield client
        return
    if scheduler is not None:
        try:
            c = Client(scheduler)              # times out after distributed.comm.timeouts.connect
        except (OSError, TimeoutError, ValueError) as exc:
            raise SweepSpecError("scheduler", f"cannot connect to the Dask scheduler at {scheduler!r}: "
                                              f"{' '.join(str(exc).split())}") from None
        with c:
            yield c
        return
    cluster = local_cluster(workers, ompl=ompl)
    with cluster, Client(cluster) as c:
        yield c


def local_cluster(workers: int | None = None, *, ompl: bool = False):
    """A ``dask.distributed.LocalCluster`` for sweeps: ``workers`` single-threaded processes (default: one per core).

    The planner is pure Python, so one process per core, not threads. With ``ompl``
    the worker processes are not daemonic: the OMPL peer runs each query in a child
    process, which a daemonic process may not start.
    """
    import dask
    from dask.distributed import LocalCluster

    n = workers or os.cpu_count() or 1
    with dask.config.set({"distributed.worker.daemon": not ompl}):
        return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                            silence_logs=logging.ERROR)


def sweep(spec, output=None, *, format: str | None = None, workers: int | None = None, scheduler: str | None = None,
          client=None, resume: bool = True, limit: int | None = None, progress: bool | None = None,
          on_row=None, check_ocp=None, ompl=None, checkpoint: float = 2.0):
    """Run a sweep of scenes × query sets × planner options; one row per query (module docstring).

    Parameters
    ----------
    spec : dict or path
        The sweep spec (:mod:`mwr.sweep.spec`), or a JSON file holding it.
    output : path, optional
        Where the table is written (Parquet, or CSV for a ``.csv`` name or ``format="csv"``)
        and, with ``resume``, read first: its rows are kept and their queries skipped.
    workers : int, optional
        0: run in this process (no Dask); n: a LocalCluster of n single-threaded worker
        processes; default: one per core. Ignored with ``scheduler`` or ``client``.
    scheduler : str, optional
        The address of a running Dask scheduler (its workers need mwr installed).
    client : distributed.Client, optional
        A client to submit to (not closed here).
    resume : bool
        Keep the rows already in ``output`` and skip their queries (default True); False
        starts afresh (the file is replaced).
    limit : int, optional
        Stop after this many new rows (a partial sweep; running it again resumes).
    progress : bool, optional
        A tqdm progress bar on stderr; default: when stdout is a terminal.
    on_row : callable, optional
        Called with each new row (a dict) as it arrives; an exception it raises stops
        the sweep (the rows so far are written first).
    check_ocp, ompl :
        Replace the spec's ``check_ocp`` and ``ompl`` fields when given.
    checkpoint : float
        Seconds between writes of the output while running (default 2).

    Returns
    -------
    pandas.DataFrame
        The whole table (kept rows and new ones), in the spec's order: columns in
        :data:`mwr.sweep.table.COLUMNS`, then those of the optional checks.

    Raises
    ------
    SweepSpecError
        A bad spec or argument, or a check that cannot run here (before anything runs).
        A query or a scene that fails is a row with ``status`` "error", never an exception.
    """
    _check_args(workers, scheduler, client, limit, checkpoint)
    sp = load_spec(spec, check_ocp=check_ocp, ompl=ompl)
    _check_available(sp)
    fmt = table_format(output, format) if output is not None else None
    existing = _existing(output, fmt) if output is not None and resume else None
    done = set(existing["key"]) if existing is not None else set()
    order = {k: i for i, k in enumerate(sp.keys)}
    todo = [(t, frozenset(k for k in t.keys if k in done)) for t in sp.tasks]
    todo = [(t, skip) for t, skip in todo if len(skip) < t.size]
    total = sum(t.size - len(skip) for t, skip in todo)
    if limit is not None:
        total = min(total, limit)
    if progress is None:
        progress = sys.stdout.isatty()

    from tqdm import tqdm

    new: list[dict] = []
    state = {"written": time.monotonic()}

    extra = check_columns(sp.check_ocp is not None, sp.ompl)

    def table():
        return combine([existing, to_frame(new)], order, extra)

    def save():
        if output is not None:
            write_table(table(), output, fmt)
        state["written"] = time.monotonic()

    def add(row) -> bool:
        """Take one row; False once the limit is reached."""
        if limit is not None and len(new) >= limit:
            return False
        new.append(row)
        bar.update(1)
        if on_row is not None:
            on_row(row)
        if output is not None and time.monotonic() - state["written"] >= checkpoint:
            save()
        return limit is None or len(new) < limit

    bar = tqdm(total=total, disable=not progress, unit="query", desc=sp.name or "sweep", file=sys.stderr)
    try:
        if total == 0:
            pass
        elif workers == 0:
            _in_process(todo, add)
        else:
            with _dask(workers, scheduler, client, bool(sp.ompl)) as c:
                _on_dask(c, todo, add)
    finally:
        bar.close()
        if output is not None and (new or not resume or existing is None):
            save()
    return table()


def _in_process(todo, add) -> None:
    for task, skip in todo:
        for row in iter_task(task, skip):
            if not add(row):
                return


def _on_dask(client, todo, add) -> None:
    from dask.distributed import as_completed

    futures = {client.submit(run_task, task, skip, pure=False, key=f"mwr-sweep-{i}-{os.getpid()}-{time.time_ns()}"):
               (task, skip) for i, (task, skip) in enumerate(todo)}
    try:
        for fut in as_completed(list(futures)):
            task, skip = futures[fut]
            try:
                rows = fut.result()
            except Exception as exc:  # noqa: BLE001 -- a task that fails (a killed worker) gives error rows
                rows = error_rows(task, skip, exc)
            for row in rows:
                if not add(row):
                    return
    finally:
        client.cancel(list(futures))

