"""The sweep table: its columns and types, rows to a pandas DataFrame, Parquet/CSV on disk.

Every row goes through one Arrow schema (:func:`schema`), so that a table built from
rows, read back from Parquet or read back from CSV has the same columns and dtypes
(integers as pandas ``Int64``, flags as ``boolean``: both nullable, since an error row
has neither). Files are replaced atomically (written beside, then renamed), so an
interrupted sweep leaves the last complete table.
"""

from __future__ import annotations

import os
import pathlib

__all__ = ["COLUMNS", "check_columns", "is_volatile", "column_type", "schema", "to_frame", "combine", "records",
           "read_table", "write_table", "table_format"]

_S, _F, _I, _B = "string", "float64", "int64", "bool"

COLUMNS: tuple[tuple[str, str], ...] = (
    ("key", _S), ("scene_id", _S), ("options_id", _S), ("query", _I),
    # the scene's recipe (param_* as given in the spec) and what was built
    ("scene_source", _S), ("scene_file", _S), ("param_seed", _I), ("param_n_obstacles", _I), ("param_b", _F),
    ("param_r", _F), ("param_density", _F), ("param_margin", _F), ("param_kinds", _S), ("param_kind", _S),
    ("scene_name", _S), ("obstacles", _I), ("obstacle_types", _S), ("coverage", _F), ("b", _F), ("r", _F),
    # the query and the planner options
    ("query_set", _S), ("start_x", _F), ("start_y", _F), ("start_theta", _F), ("goal_x", _F), ("goal_y", _F),
    ("goal_theta", _F), ("resolution_samples", _I), ("resolution_headings", _I), ("slack", _F),
    ("max_expansions", _I),
    # the answer
    ("status", _S), ("cost", _F), ("rs_bound", _F), ("cost_ratio", _F), ("word", _S), ("segments", _I),
    ("boundary_segments", _I), ("n_arc", _I), ("n_touch", _I), ("n_rotation", _I), ("chain", _S),
    ("families", _S), ("jump_points", _I),
    ("cert_families_cost", _F), ("cert_polished_cost", _F), ("cert_search_cost", _F), ("cert_final_cost", _F),
    ("cert_source", _S), ("cert_bound", _F), ("cert_exhaustive", _B), ("cert_configurations", _I),
    ("cert_tube", _I), ("cert_expanded", _I), ("cert_checked", _I), ("cert_gradient_norm", _F),
    ("cert_max_tangent_error", _F), ("cert_max_lambda3", _F), ("cert_max_residual", _F), ("cert_max_abs_phi", _F),
    ("error_type", _S), ("message", _S),
    # where and how long
    ("worker", _S), ("time_scene", _F), ("time_plan", _F), ("time_plan_cpu", _F), ("time_families", _F),
    ("time_polish", _F), ("time_restarts", _F), ("time_chain_search", _F), ("time_verify", _F), ("time_total", _F),
)
"""The fixed columns in order; the optional checks add theirs after them (:func:`column_type`)."""

CSV_NULL = r"\N"
"""How CSV files mark a missing value (an empty field is the empty string, e.g. the chain of a free path)."""

_OPTIONAL = (("ocp_status", _S), ("ocp_N", _I), ("ocp_cost", _F), ("ocp_gap", _F), ("ocp_bound", _F),
             ("ocp_phase_cost", _F), ("ocp_phase_gap", _F), ("ocp_found_cheaper", _B), ("time_ocp", _F))
_OMPL_PREFIX = (("ompl_status_", _S), ("ompl_verified_", _B), ("ompl_cost_", _F), ("ompl_excess_", _F),
                ("time_ompl_", _F))


def check_columns(ocp: bool, budgets=()) -> list[str]:
    """The columns that the optional checks add: the OCP's when ``ocp``, OMPL's for each budget (in seconds)."""
    names = [n for n, _ in _OPTIONAL if n.startswith("ocp_") or n == "time_ocp"] if ocp else []
    return names + [f"{prefix}{b:g}s" for b in budgets for prefix, _ in _OMPL_PREFIX]


def is_volatile(name: str) -> bool:
    """Whether a column differs between two runs of the same sweep (timings, the worker, OMPL's random runs)."""
    return name == "worker" or name.startswith(("time_", "ompl_"))


def column_type(name: str) -> str:
    for n, t in COLUMNS + _OPTIONAL:
        if n == name:
            return t
    for prefix, t in _OMPL_PREFIX:
        if name.startswith(prefix):
            return t
    raise KeyError(name)


def _names(rows, extra=()) -> list[str]:
    fixed = [n for n, _ in COLUMNS]
    seen = set(fixed)
    more = []
    for n in list(extra) + [k for r in rows for k in r]:
        if n not in seen:
            seen.add(n)
            more.append(n)
    order = {n: i for i, (n, _) in enumerate(_OPTIONAL)}
    return fixed + sorted(more, key=lambda n: (order.get(n, len(order)), n))


def schema(names):
    import pyarrow as pa

    types = {_S: pa.string(), _F: pa.float64(), _I: pa.int64(), _B: pa.bool_()}
    return pa.schema([(n, types[column_type(n)]) for n in names])


def _pandas(table):
    import pandas as pd
    import pyarrow as pa

    mapping = {pa.int64(): pd.Int64Dtype(), pa.bool_(): pd.BooleanDtype()}
    return table.to_pandas(types_mapper=mapping.get)


def to_frame(rows, columns=()):
    """A DataFrame of row dicts in the fixed column order (missing entries are null)."""
    import pyarrow as pa

    names = _names(rows, columns)
    return _pandas(pa.Table.from_pylist(list(rows), schema=schema(names)))


def table_format(path, fmt: str | None = None) -> str:
    """"csv" or "parquet": ``fmt`` if given, else from the file's suffix (Parquet unless .csv)."""
    if fmt is not None:
        if fmt not in ("parquet", "csv"):
            from .spec import SweepSpecError
            raise SweepSpecError("format", f"must be 'parquet' or 'csv', got {fmt!r}")
        return fmt
    return "csv" if pathlib.Path(path).suffix.lower() == ".csv" else "parquet"


def read_table(path, fmt: str | None = None):
    """The table stored at ``path`` (None when there is no file), in the schema of :func:`to_frame`."""
    p = pathlib.Path(path)
    if not p.exists():
        return None
    if table_format(p, fmt) == "csv":
        import pandas as pd

        raw = pd.read_csv(p, dtype=str, keep_default_na=False, na_values=[CSV_NULL])
        rows = []
        for rec in raw.to_dict("records"):
            rows.append({k: _parse(k, v) for k, v in rec.items() if isinstance(v, str)})
        return to_frame(rows, raw.columns)
    import pyarrow.parquet as pq

    table = pq.read_table(p)
    return to_frame(table.to_pylist(), table.column_names)


def _parse(name: str, text: str):
    t = column_type(name)
    if t != _S and text == "":
        return None
    if t == _F:
        return float(text)
    if t == _I:
        return int(text)
    if t == _B:
        return text == "True"
    return text


def write_table(frame, path, fmt: str | None = None) -> None:
    """Write ``frame`` to ``path`` (Parquet via pyarrow, or CSV with round-trip exact floats), atomically."""
    import pyarrow as pa

    p = pathlib.Path(path)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    if table_format(p, fmt) == "csv":
        frame.to_csv(tmp, index=False, na_rep=CSV_NULL)
    else:
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(frame, schema=schema(list(frame.columns)), preserve_index=False)
        pq.write_table(table, tmp)
    os.replace(tmp, p)


def records(frame) -> list[dict]:
    """The rows of a table as plain dicts (null as None), through the schema."""
    import pyarrow as pa

    if frame is None or not len(frame):
        return []
    return pa.Table.from_pandas(frame, schema=schema(list(frame.columns)), preserve_index=False).to_pylist()


def combine(frames, order: dict, columns=()):
    """One table of ``frames`` (rows of a key kept once, the first), in the order of ``order`` (key → position);
    keys not in ``order`` follow, in their order of appearance. ``columns`` are there even if all null."""
    rows, seen, columns = [], set(), list(columns)
    for f in frames:
        if f is None:
            continue
        columns += list(f.columns)
        for r in records(f):
            if r["key"] not in seen:
                seen.add(r["key"])
                rows.append(r)
    rank = [order.get(r["key"], len(order) + i) for i, r in enumerate(rows)]
    rows = [rows[i] for i in sorted(range(len(rows)), key=rank.__getitem__)]
    return to_frame(rows, columns)
