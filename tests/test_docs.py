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


@pytest.mark.parametrize("name", ["reeds_shepp", "path", "robot", "extremal", "loose", "collision", "scenes"])
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(f"mwr.{name}"), optionflags=doctest.ELLIPSIS)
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
