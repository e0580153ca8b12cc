"""Sweeps (mwr.sweep, mwr sweep): cluster and in-process rows agree with mwr.plan; resumption; error rows."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")
pytest.importorskip("dask.distributed")

import mwr  # noqa: E402
from mwr import cli  # noqa: E402
from mwr.scenes.generate import random_scene  # noqa: E402
from mwr.sweep import COLUMNS, SweepSpecError, is_volatile, load_spec, read_table, sweep  # noqa: E402
from mwr.sweep.table import column_type  # noqa: E402

# 8 random scenes with 1–2 obstacles × (own query + 4 random) = 40 queries, each planned in well under a second
SPEC40 = {"name": "forty", "scenes": [{"random": {"seed": [0, 2, 3, 4], "n_obstacles": [1, 2]}}],
          "queries": ["own", {"random": 4, "seed": 7}]}
SMALL = {"scenes": [{"random": {"seed": [0, 2, 4], "n_obstacles": 1}}], "queries": ["own", {"random": 3, "seed": 1}]}


def _stable(frame):
    return frame[[c for c in frame.columns if not is_volatile(c)]]


def assert_same_rows(a, b, rel=1e-12):
    """The deterministic columns agree row by row: floats to ``rel`` (relative), everything else exactly."""
    a, b = _stable(a), _stable(b)
    assert list(a.columns) == list(b.columns)
    assert len(a) == len(b)
    assert list(a["key"]) == list(b["key"])
    for c in a.columns:
        x, y = a[c], b[c]
        assert list(x.isna()) == list(y.isna()), c
        if column_type(c) == "float64":
            u, v = x.to_numpy(dtype=float), y.to_numpy(dtype=float)
            with np.errstate(invalid="ignore"):
                ok = np.isnan(u) | (u == v) | (np.abs(u - v) <= rel * np.maximum(1.0, np.abs(u)))
            assert ok.all(), (c, u[~ok], v[~ok])
        else:
            assert list(x[x.notna()]) == list(y[y.notna()]), c


@pytest.fixture(scope="module")
def in_process():
    return sweep(SPEC40, workers=0, progress=False)


@pytest.fixture(scope="module")
def small_whole():
    """The uninterrupted in-process table of SMALL, swept once for the tests that compare against it (each sweep
    plans its queries afresh, cache=False); they only read it."""
    return sweep(SMALL, workers=0, progress=False)


def test_cluster_and_in_process_tables_agree_with_direct_plans(in_process, tmp_path):
    assert len(in_process) == 40
    out = tmp_path / "forty.parquet"
    on_cluster = sweep(SPEC40, out, workers=2, progress=False)      # a 2-worker LocalCluster (processes)
    assert_same_rows(on_cluster, in_process)
    assert_same_rows(read_table(out), on_cluster)
    # tasks are grouped by scene: each scene's rows come from one worker, which built its graph once
    assert (on_cluster.groupby("scene_id")["worker"].nunique() == 1).all()
    assert (on_cluster.groupby("scene_id")["time_scene"].nunique() == 1).all()
    assert set(on_cluster["worker"]) != set(in_process["worker"])

    # every row is what mwr.plan says for that query, read independently of the sweep's row code
    res = mwr.Resolution(2, 16)
    for row in in_process.itertuples():
        scene = random_scene(int(row.param_seed), int(row.param_n_obstacles))
        start = (row.start_x, row.start_y, row.start_theta)
        goal = (row.goal_x, row.goal_y, row.goal_theta)
        if row.query_set == "own":
            assert start == scene.start and goal == scene.goal
        assert scene.is_free(start) and scene.is_free(goal)
        plan = mwr.plan(scene, start, goal, resolution=res, slack=0.0, max_expansions=1000, cache=False)
        assert row.status == plan.status == "optimal"
        assert abs(row.cost - plan.cost) <= 1e-12 * plan.cost
        assert row.word == plan.word
        assert row.rs_bound == mwr.free_distance(start, goal, scene.robot.b)
        assert row.cost >= row.rs_bound * (1 - 1e-12)           # the obstacle-free optimum is a lower bound
        kinds = [ev.kind for ev in mwr.Chain.from_path(plan.path, scene).events]
        assert (row.n_arc, row.n_touch, row.n_rotation) == tuple(kinds.count(k) for k in ("arc", "touch", "rotation"))
        c = plan.certificate
        assert row.cert_source == c.source and row.cert_exhaustive == c.exhaustive
        assert (row.cert_expanded, row.cert_configurations) == (c.expanded, c.configurations)
        assert abs(row.cert_families_cost - c.families_cost) <= 1e-12 * c.families_cost
        assert row.obstacles == len(scene.obstacles) and row.b == scene.robot.b and row.r == scene.robot.r
    # the sweep saw obstacles: some optimal paths follow a boundary, and then cost more than the RS bound
    arcs = in_process["n_arc"] > 0
    assert arcs.any() and (in_process.loc[arcs, "cost"] > in_process.loc[arcs, "rs_bound"]).all()


def test_interrupted_sweep_resumes_to_the_uninterrupted_table(tmp_path, small_whole):
    whole = small_whole
    assert len(whole) == 12
    out = tmp_path / "small.parquet"
    seen = []

    class Stop(Exception):
        pass

    def stop_after_5(row):
        seen.append(row["key"])
        if len(seen) == 5:
            raise Stop

    with pytest.raises(Stop):
        sweep(SMALL, out, workers=0, progress=False, on_row=stop_after_5, checkpoint=3600)
    part = read_table(out)
    assert list(part["key"]) == seen == list(whole["key"][:5])   # written on the way out, despite the checkpoint
    planned = []
    resumed = sweep(SMALL, out, workers=0, progress=False, on_row=lambda r: planned.append(r["key"]))
    assert planned == list(whole["key"][5:])                    # the 5 rows in the file were not planned again
    assert_same_rows(resumed, whole)
    assert_same_rows(read_table(out), whole)


def test_limit_then_resume_on_csv(tmp_path, small_whole):
    whole = small_whole
    out = tmp_path / "small.csv"
    first = sweep(SMALL, out, workers=0, progress=False, limit=7)
    assert len(first) == 7 and out.read_text().startswith("key,")
    assert_same_rows(read_table(out), first, rel=0.0)            # CSV floats round-trip exactly
    assert_same_rows(sweep(SMALL, out, workers=0, progress=False), whole)
    assert_same_rows(read_table(out), whole, rel=0.0)


def test_invalid_scene_and_infeasible_query_are_rows(tmp_path):
    overlap = {"robot": {"b": 0.5, "r": 0.6}, "start": [-4, 0, 0], "goal": [4, 0, 0],
               "obstacles": [{"type": "disc", "center": [0, 0], "radius": 1}, {"type": "disc", "center": [2, 0],
                                                                                "radius": 1}]}
    inside = [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0]]                 # a start inside single_disc's obstacle
    spec = {"scenes": ["single_disc", {"scene": overlap, "id": "overlap"}, {"file": "missing.json"},
                       {"random": {"seed": 0, "n_obstacles": 1}}],
            "queries": ["own", {"pairs": [inside]}]}
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    t = sweep(tmp_path / "spec.json", workers=0, progress=False).set_index("key")
    assert len(t) == 8
    for sid, words in (("overlap", "overlap"), ("file:missing.json", "missing.json")):
        for q in (0, 1):
            row = t.loc[f"{sid}|res=2x16,slack=0.0,max_expansions=1000|q{q}"]
            assert row["status"] == "error" and row["message"].startswith("scene: ") and words in row["message"]
            assert row["error_type"] == "InvalidSceneError" and pd.isna(row["cost"])
    ok = t[t["scene_id"].isin(["shipped:single_disc", "random:seed=0,n_obstacles=1"]) & (t["query"] == 0)]
    assert (ok["status"] == "optimal").all() and len(ok) == 2
    for c in ("cost", "rs_bound", "word", "n_arc", "families", "cert_final_cost", "time_plan"):
        assert ok[c].notna().all(), c
    assert (ok["message"].isna()).all()
    bad = t.loc["shipped:single_disc|res=2x16,slack=0.0,max_expansions=1000|q1"]
    plan = mwr.plan(mwr.scenes.load("single_disc"), *map(tuple, inside))
    assert bad["status"] == plan.status == "infeasible" and bad["message"] == plan.reason
    # the random scene has no obstacle at the origin: the same pair is a plan there
    assert t.loc["random:seed=0,n_obstacles=1|res=2x16,slack=0.0,max_expansions=1000|q1", "status"] == "optimal"


def test_task_that_fails_on_a_worker_gives_error_rows(monkeypatch):
    """A task that does not come back from its worker (here it raises there) gives error rows; the others run."""
    from dask.distributed import Client

    from mwr.sweep import run

    real = run.run_task

    def flaky(task, skip):
        if task.scene_id == "random:seed=2,n_obstacles=1":
            raise RuntimeError("worker lost")
        return real(task, skip)

    monkeypatch.setattr(run, "run_task", flaky)
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as client:
        t = sweep(SMALL, client=client, progress=False)
    lost = t["scene_id"] == "random:seed=2,n_obstacles=1"
    assert len(t) == 12 and lost.sum() == 4
    assert (t.loc[lost, "status"] == "error").all()
    assert (t.loc[lost, "message"] == "worker: RuntimeError: worker lost").all()
    assert (t.loc[~lost, "status"] == "optimal").all()


def test_option_sets_and_spec_errors(tmp_path):
    spec = {"scenes": ["single_disc"], "options": [{"resolution": None}, {"resolution": [1, 8], "max_expansions": 5}]}
    sp = load_spec(spec)
    assert len(sp.tasks) == 1 and [oid for oid, _ in sp.tasks[0].options] == ["res=off,slack=0.0,max_expansions=1000",
                                                "res=1x8,slack=0.0,max_expansions=5"]
    t = sweep(spec, workers=0, progress=False)
    assert list(t["resolution_samples"].isna()) == [True, False] and list(t["max_expansions"]) == [1000, 5]
    scene = mwr.scenes.load("single_disc")
    direct = mwr.plan(scene, resolution=mwr.Resolution(1, 8), max_expansions=5, cache=False)
    assert abs(t["cost"][1] - direct.cost) <= 1e-12 * direct.cost
    assert t["cert_expanded"][1] == direct.certificate.expanded
    for bad, where in (({"scenes": []}, "scenes"), ({"scenes": ["single_disc"], "querys": []}, "querys"),
                       ({"scenes": [{"random": {"seed": 0}}]}, "n_obstacles"),
                       ({"scenes": [{"random": {"seed": 0, "n_obstacles": 1, "colour": 2}}]}, "colour"),
                       ({"scenes": ["single_disc"], "options": {"resolution": [0, 8]}}, "resolution"),
                       ({"scenes": ["single_disc"], "queries": [{"pairs": [[[0, 0], [1, 0, 0]]]}]}, "pairs[0][0]"),
                       ({"scenes": ["single_disc", {"shipped": "single_disc"}]}, "twice"),
                       ({"scenes": ["single_disc"], "ompl": -1}, "ompl")):
        with pytest.raises(SweepSpecError, match=re.escape(where)):
            load_spec(bad)
    with pytest.raises(SweepSpecError, match="workers"):
        sweep({"scenes": ["single_disc"]}, workers=-1)
    missing = tmp_path / "none.json"
    with pytest.raises(SweepSpecError, match="cannot read"):
        load_spec(missing)


def test_random_queries_are_stable_and_free():
    """Query k of a random set is the same in any sweep, is free, and depends on the scene id and the seed."""
    a = sweep({"scenes": [{"random": {"seed": 3, "n_obstacles": 2}}], "queries": [{"random": 6, "seed": 5}],
               "options": {"resolution": None}}, workers=0, progress=False)
    scene = random_scene(3, 2)
    pts = a[["start_x", "start_y", "start_theta"]].to_numpy()
    assert scene.is_free(pts).all() and (scene.clearance(pts) >= 0.05).all()
    spec = load_spec({"scenes": [{"random": {"seed": 3, "n_obstacles": 2}}], "queries": [{"random": 6, "seed": 5}]})
    from mwr.sweep.rows import task_queries

    qs = task_queries(spec.tasks[0], scene)
    assert [q[1] for q in qs] == [tuple(p) for p in pts]
    other = load_spec({"scenes": [{"random": {"seed": 3, "n_obstacles": 2}}], "queries": [{"random": 6, "seed": 6}]})
    assert task_queries(other.tasks[0], scene)[0][1] != qs[0][1]


def test_cli_sweep_in_process_and_resume(tmp_path, capsys, monkeypatch, small_whole):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.json").write_text(json.dumps(SMALL))
    assert cli.main(["sweep", "s.json", "--workers", "0", "--limit", "4"]) == 0
    out = capsys.readouterr().out
    assert "sweep: 4 rows (4 new) in s.parquet: optimal 4;" in out
    assert cli.main(["sweep", "s.json", "--workers", "0", "-o", "s.parquet"]) == 0
    assert "sweep: 12 rows (8 new) in s.parquet: optimal 12;" in capsys.readouterr().out
    assert_same_rows(read_table(tmp_path / "s.parquet"), small_whole)
    assert cli.main(["sweep", "s.json", "--workers", "0", "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    for argv, msg in ((["sweep", "s.json", "--workers", "x"], "--workers"),
                      (["sweep", "nope.json", "--workers", "0"], "cannot read the spec file"),
                      (["sweep", "s.json", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler"),
                      (["sweep", "s.json", "--ompl", "0"], "budget")):
        assert cli.main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("mwr: error: ") and msg in err and err.count("\n") == 1


def test_unreachable_scheduler_is_one_line(capsys, tmp_path):
    import dask

    (tmp_path / "s.json").write_text(json.dumps(SMALL))
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        rc = cli.main(["sweep", str(tmp_path / "s.json"), "-o", str(tmp_path / "o.parquet"),
                       "--scheduler", "tcp://127.0.0.1:9"])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("mwr: error: scheduler: cannot connect") and err.count("\n") == 1


def test_import_mwr_imports_no_sweep_dependency():
    code = ("import sys, mwr; bad = [m for m in ('dask', 'distributed', 'pandas', 'pyarrow') if m in sys.modules]; "
            "assert not bad, bad; import mwr.sweep; bad = [m for m in ('dask', 'pandas', 'pyarrow') "
            "if m in sys.modules]; assert not bad, bad; assert callable(mwr.sweep.sweep)")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_table_columns_are_typed():
    names = [n for n, _ in COLUMNS]
    assert len(set(names)) == len(names) and names[0] == "key"
    t = sweep({"scenes": ["single_disc"]}, workers=0, progress=False)
    assert list(t.columns) == names
    assert str(t["n_arc"].dtype) == "Int64" and str(t["cert_exhaustive"].dtype) == "boolean"
    assert t["cost"].dtype == np.float64 and math.isfinite(t["cost"][0])


@pytest.mark.slow
def test_scheduler_address_and_ocp_columns(tmp_path):
    """--scheduler ADDRESS on a running cluster; the OCP gap columns (the OCP is slow: two queries)."""
    from dask.distributed import LocalCluster

    spec = {"scenes": [{"random": {"seed": [0, 2], "n_obstacles": 1}}]}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        t = sweep(spec, tmp_path / "o.parquet", scheduler=cluster.scheduler_address, check_ocp=True, progress=False)
    assert_same_rows(t, sweep(spec, workers=0, progress=False, check_ocp=True).reindex(columns=t.columns))
    assert t["ocp_status"].notna().all() and (t["ocp_gap"] > -t["ocp_bound"]).all()
    assert (t["ocp_found_cheaper"] == False).all()  # noqa: E712


@pytest.mark.slow
def test_killed_command_resumes_to_the_uninterrupted_table(in_process, tmp_path):
    """``mwr sweep`` killed (SIGKILL) once its output holds some rows; run again, it ends with the whole table."""
    import os
    import signal
    import time

    spec = tmp_path / "forty.json"
    spec.write_text(json.dumps(SPEC40))
    out = tmp_path / "forty.parquet"
    argv = [sys.executable, "-m", "mwr", "sweep", str(spec), "-o", str(out), "--workers", "0", "--quiet",
            "--checkpoint", "0"]                   # the output rewritten after every row
    proc = subprocess.Popen(argv, cwd=tmp_path)
    try:
        deadline = time.monotonic() + 300
        while not out.exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert proc.poll() is None, "the sweep ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    part = read_table(out)                     # written atomically: a complete table, whenever the kill came
    assert 0 < len(part) < len(in_process)
    assert list(part["key"]) == list(in_process["key"][:len(part)])
    assert subprocess.run(argv[:-2], cwd=tmp_path).returncode == 0
    assert_same_rows(read_table(out), in_process)


def test_the_spec_default_cap_is_the_planners():
    import inspect

    from mwr.sweep import spec

    assert spec._PLAN_MAX_EXPANSIONS == inspect.signature(mwr.plan).parameters["max_expansions"].default
