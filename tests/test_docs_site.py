"""The documentation site builds in strict mode, its formulas render, and ``mwr.plot`` is lazy (issue 16).

* ``test_site_builds_strict``: ``mkdocs build --strict`` (broken links, missing anchors and
  unresolvable API references fail) with the notebooks rendered as stored and no paper
  figures (``MWR_DOCS_EXECUTE=false``, ``MWR_DOCS_FIGURES=off``), then checks the pages
  are there, the API reference was generated and no raw LaTeX reached a page.
* ``test_front_and_theory_pages_in_a_browser``: the same build opened in headless Chromium
  (Playwright's Python package driving Debian's ``/usr/bin/chromium``; skipped with the
  reason when either is missing): the formulas are MathML with a size on screen, no ``$$``
  or ``\\(`` is visible, no image is broken.
* ``test_docs_python_blocks_run`` / ``test_docs_json_blocks_parse``: every Python block of the
  site's pages runs (those also in the README run in ``tests/test_docs.py``) and every JSON
  block is a loadable scene or a sweep spec.
* ``test_full_site_with_figures_and_executed_notebooks`` (slow): the site as published,
  figures made (``fast``) and notebooks executed at build time, checked in the browser:
  every gallery image and the notebooks' figures load.
"""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
PAGES = ["index.html", "getting-started/index.html", "cli/index.html", "scenes/index.html", "planner/index.html",
         "ocp/index.html", "sweeps/index.html", "theory/index.html", "notebooks/index.html", "gallery/index.html",
         "api/index.html", "api/planner/index.html", "api/ocp/index.html",
         "notebooks/01_free_space/index.html", "notebooks/05_experiments/index.html"]


def _build(out: pathlib.Path, *, figures: str, execute: bool, timeout: float) -> subprocess.CompletedProcess:
    pytest.importorskip("mkdocs")
    pytest.importorskip("mkdocstrings")
    pytest.importorskip("mkdocs_jupyter")
    pytest.importorskip("latex2mathml")
    env = {**os.environ, "MWR_DOCS_FIGURES": figures, "MWR_DOCS_EXECUTE": "true" if execute else "false",
           "NO_MKDOCS_2_WARNING": "1"}
    env.pop("MPLBACKEND", None)     # the notebooks' kernel must keep its inline backend, or no figure is shown
    res = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout)
    assert res.returncode == 0, f"mkdocs build --strict failed:\n{res.stdout[-4000:]}\n{res.stderr[-8000:]}"
    return res


@pytest.fixture(scope="module")
def quick_site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    _build(out, figures="off", execute=False, timeout=600)
    return out


def _text_outside_math(html: str) -> str:
    import re

    html = re.sub(r"<math.*?</math>", "", html, flags=re.S)
    html = re.sub(r"<(pre|code|script|style)\b.*?</\1>", "", html, flags=re.S)
    return html


def test_site_builds_strict(quick_site):
    for page in PAGES:
        assert (quick_site / page).is_file(), f"{page} not built"
    api = (quick_site / "api/planner/index.html").read_text()
    assert 'id="mwr.planner.plan"' in api and 'id="mwr.reference.plan_reference"' in api   # from the docstrings
    front = (quick_site / "index.html").read_text()
    assert front.count("<math") >= 4                       # the formulas became MathML at build time
    for page in PAGES:
        text = _text_outside_math((quick_site / page).read_text())
        assert "$$" not in text and "arithmatex" not in text, f"raw LaTeX on {page}"
    gallery = (quick_site / "gallery/index.html").read_text()
    assert "MWR_DOCS_FIGURES=off" in gallery and "fig4_equal_angle.py" in gallery


def _doc_blocks(lang: str, dedupe: bool = True) -> list[tuple[str, str]]:
    import re

    readme = (ROOT / "README.md").read_text()
    found = []
    for f in sorted((ROOT / "docs").glob("*.md")):
        if f.name == "theory.md":          # the lead's page; its commands are checked by the tests it names
            continue
        for block in re.findall(rf"```{lang}\n(.*?)```", f.read_text(), flags=re.S):
            if not dedupe or block not in readme:        # the README's blocks run in tests/test_docs.py
                found.append((f.name, block))
    return found


@pytest.mark.parametrize("page,block", _doc_blocks("python"), ids=lambda v: v if v.endswith(".md") else "")
def test_docs_python_blocks_run(page, block, tmp_path, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.chdir(tmp_path)            # the blocks write their figures to the working directory
    if "import ocp" in block:
        pytest.importorskip("casadi")
    if "mwr.sweep" in block:
        pytest.importorskip("dask.distributed")
    exec(compile(block, page, "exec"), {})
    __import__("matplotlib.pyplot").pyplot.close("all")


def test_docs_json_blocks_parse():
    import json

    import mwr

    blocks = _doc_blocks("json", dedupe=False)
    assert len(blocks) >= 2                # the scene file and the sweep spec
    for page, block in blocks:
        doc = json.loads(block)
        if "robot" in doc:
            assert mwr.load_scene(doc).obstacles
        else:
            assert doc["scenes"] and doc["queries"]


def test_import_mwr_keeps_plot_lazy():
    """``mwr.plot`` works after ``import mwr`` alone, and ``import mwr`` does not import matplotlib.pyplot."""
    code = ("import sys, mwr; assert 'matplotlib.pyplot' not in sys.modules and 'mwr.plot' not in sys.modules; "
            "f = mwr.plot.plot_plan; assert 'mwr.plot' in sys.modules and callable(f); "
            "import mwr.plot; assert mwr.plot.plot_plan is f; print('lazy')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         env={**os.environ, "MPLBACKEND": "Agg"})
    assert out.returncode == 0 and out.stdout.strip() == "lazy", out.stderr
    with pytest.raises(AttributeError, match="no attribute 'plott'"):
        import mwr

        mwr.plott


def _browser():
    sync_api = pytest.importorskip("playwright.sync_api", reason="Playwright's Python package is not installed "
                                   "(pip install playwright)")
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"no Chromium at {CHROMIUM} (Debian: apt-get install chromium)")
    return sync_api


def _check_page(page, url: str) -> dict:
    """Open ``url``; return what a reader sees: the visible text, the MathML sizes and the broken images."""
    page.goto(url)
    page.wait_for_load_state("load")
    return page.evaluate("""() => {
        const maths = [...document.querySelectorAll('math')].map(m => {
            const r = m.getBoundingClientRect(); return [r.width, r.height]; });
        const imgs = [...document.querySelectorAll('article img')];
        const broken = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute('src'));
        return {text: document.querySelector('article').innerText, maths, images: imgs.length, broken};
    }""")


def _assert_rendered(seen: dict, name: str, min_math: int = 0, min_images: int = 0):
    assert "$$" not in seen["text"] and "\\(" not in seen["text"] and "\\[" not in seen["text"], \
        f"raw LaTeX visible on {name}"
    assert len(seen["maths"]) >= min_math, f"{name}: {len(seen['maths'])} formulas"
    assert all(w > 0 and h > 0 for w, h in seen["maths"]), f"{name}: a formula has no size on screen"
    assert not seen["broken"], f"{name}: broken images {seen['broken']}"
    assert seen["images"] >= min_images, f"{name}: {seen['images']} images"


def test_front_and_theory_pages_in_a_browser(quick_site):
    sync_api = _browser()
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            page = browser.new_page()
            front = _check_page(page, (quick_site / "index.html").as_uri())
            _assert_rendered(front, "index.html", min_math=4)
            assert "minimum wheel-rotation" in front["text"]
            theory = _check_page(page, (quick_site / "theory/index.html").as_uri())
            _assert_rendered(theory, "theory/index.html")
            assert "Contact chains" in theory["text"]
        finally:
            browser.close()


@pytest.mark.slow
def test_full_site_with_figures_and_executed_notebooks(tmp_path):
    """The published form: paper figures made, notebooks executed at build time; all of it seen in a browser."""
    sync_api = _browser()
    _build(tmp_path, figures="fast", execute=True, timeout=3600)
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            page = browser.new_page()
            _assert_rendered(_check_page(page, (tmp_path / "index.html").as_uri()), "index", 4, 1)
            _assert_rendered(_check_page(page, (tmp_path / "theory/index.html").as_uri()), "theory")
            _assert_rendered(_check_page(page, (tmp_path / "gallery/index.html").as_uri()), "gallery", 1, 6)
            for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
                seen = _check_page(page, (tmp_path / "notebooks" / nb.stem / "index.html").as_uri())
                assert not seen["broken"], f"{nb.stem}: broken images {seen['broken']}"
                assert seen["images"] >= 1, f"{nb.stem} shows no figure"
        finally:
            browser.close()
    shutil.rmtree(tmp_path, ignore_errors=True)
