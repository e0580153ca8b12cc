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
