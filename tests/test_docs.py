"""The README's API tour and the docstring examples run as written."""

from __future__ import annotations

import doctest
import importlib
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_readme_python_blocks_run():
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README has no python example"
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})


def _modules_with_examples():
    """Every module of mwr and ocp whose source holds a ``>>>`` example, as a dotted name."""
    found = []
    for pkg in ("mwr", "ocp"):
        for f in sorted((ROOT / pkg).rglob("*.py")):
            if ">>>" in f.read_text():
                parts = f.relative_to(ROOT).with_suffix("").parts
                found.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return found


# every module with an example is run (discovered, so a new example cannot be left out); the list is not empty
DOCTESTED = _modules_with_examples()


def test_the_examples_are_found():
    assert {"mwr.collision", "mwr.reeds_shepp", "mwr.scene", "mwr.scenes"} <= set(DOCTESTED)


@pytest.mark.parametrize("name", DOCTESTED)
def test_docstring_examples(name):
    """Each module runs at least one example (``attempted > 0``): a module without examples would pass
    ``failed == 0`` with nothing run, which is how path/robot/extremal/loose sat in this list before."""
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0


def test_readme_scene_files_load():
    import json

    import mwr

    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```json\n(.*?)```", text, flags=re.S)
    assert blocks
    for block in blocks:
        scene = mwr.load_scene(json.loads(block))
        assert scene.obstacles and scene.start is not None


# --- the README's commands -------------------------------------------------------------------------------------

def _readme_blocks(lang: str) -> list[str]:
    text = (ROOT / "README.md").read_text()
    return [body for tag, body in re.findall(r"```(\w*)\n(.*?)```", text, flags=re.S) if tag == lang]


def _readme_commands() -> list[str]:
    """Every ``mwr ...`` command of the README's shell blocks (continuations joined, comments dropped)."""
    out = []
    for body in _readme_blocks(""):
        for line in body.replace("\\\n", " ").splitlines():
            line = line.split("#", 1)[0].strip()
            for part in line.split("&&"):
                part = part.strip()
                if part.startswith("mwr "):
                    out.append(" ".join(part.split()))
    return out


# commands run with small inputs: the README's form, the form run here (a cap on rows, an output directory)
_SMALL = {"mwr figures [--fast] [--out DIR]": "mwr figures --fast --out figs"}
# the ones that take minutes (the GIF, the OCP, the figures, a Dask cluster) run under -m slow
_SLOW_WORDS = ("--animate", "--check-ocp", "mwr figures", "mwr sweep")


def _workdir(tmp_path):
    """my_scene.json and density.json from the README's own JSON blocks (the sweep spec cut to a few rows)."""
    import json

    scene = next(b for b in _readme_blocks("json") if '"robot"' in b)
    (tmp_path / "my_scene.json").write_text(scene)
    spec = next(b for b in _readme_blocks("") if b.lstrip().startswith('{"name"'))
    json.loads(spec)
    (tmp_path / "density.json").write_text(spec)
    return tmp_path


def _small(cmd: str, scheduler: str | None = None) -> str:
    """The form of a README command run here (small inputs, outputs into the working directory)."""
    cmd = _SMALL.get(cmd, cmd)
    if cmd.startswith("mwr sweep"):
        cmd += " --limit 3 --quiet"
        if "--scheduler" in cmd:
            cmd = re.sub(r"--scheduler \S+", f"--scheduler {scheduler}", cmd)
    if cmd == "mwr demo":
        cmd += " --out demo.png"
    return cmd


def _run(cmd: str, cwd, scheduler: str | None = None):
    """``python -m mwr ...`` in ``cwd``, as a shell would run the README's command."""
    import os
    import shlex
    import subprocess
    import sys

    cmd = _small(cmd, scheduler)
    env = dict(os.environ, MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, "-m", "mwr", *shlex.split(cmd)[1:]], cwd=cwd, env=env,
                         capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, (cmd, res.stdout[-2000:], res.stderr[-2000:])
    return res


def test_readme_commands_are_found():
    cmds = _readme_commands()
    assert {"mwr demo", "mwr scenes", "mwr plan mixed_shapes"} <= set(cmds)
    assert any(c.startswith("mwr sweep") for c in cmds) and len(cmds) >= 9


_QUICK = [c for c in _readme_commands() if not any(w in c for w in _SLOW_WORDS)]


@pytest.mark.parametrize("cmd", _QUICK)
def test_readme_command_runs(cmd, tmp_path, monkeypatch, capsys):
    """Each quick README command exits 0 in a directory holding the README's own scene file: the command line's
    ``main`` in this process (no second interpreter to start; ``python -m mwr`` itself is tests/test_cli.py's, and
    each of these commands as its own process is the slow test below)."""
    import shlex

    from mwr import cli

    monkeypatch.chdir(_workdir(tmp_path))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    rc = cli.main(shlex.split(_small(cmd))[1:])
    out, err = capsys.readouterr()
    assert rc == 0, (cmd, out[-2000:], err[-2000:])
    assert out.strip()


@pytest.mark.slow
@pytest.mark.parametrize("cmd", _QUICK)
def test_readme_command_runs_as_a_process(cmd, tmp_path):
    """The same commands as ``python -m mwr ...`` in their own process."""
    res = _run(cmd, _workdir(tmp_path))
    assert res.stdout.strip()


@pytest.mark.slow
@pytest.mark.parametrize("cmd", [c for c in _readme_commands() if any(w in c for w in _SLOW_WORDS)])
def test_readme_slow_command_runs(cmd, tmp_path):
    """The README's long commands (GIF, OCP cross-check, figures, sweeps), with a cap of 3 rows on sweeps."""
    scheduler = None
    if "--scheduler" in cmd:
        distributed = pytest.importorskip("distributed")
        cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None)
        scheduler = cluster.scheduler_address
    try:
        _run(cmd, _workdir(tmp_path), scheduler)
    finally:
        if scheduler is not None:
            cluster.close()
