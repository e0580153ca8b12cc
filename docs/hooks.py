"""MkDocs hooks of the mwr site (``hooks:`` in ``mkdocs.yml``).

* **Formulas** are rendered at build time: ``pymdownx.arithmatex`` (generic mode) wraps
  ``$...$`` and ``$$...$$`` in ``<span class="arithmatex">`` / ``<div class="arithmatex">``,
  and :func:`on_page_content` replaces each by MathML from ``latex2mathml``, which the
  browser draws natively. The site needs no JavaScript and no network for its formulas, and
  a formula that cannot be converted fails the build (no raw LaTeX reaches a page).
* **Sphinx roles** left in docstrings (``:func:`name```) lose the role prefix on the API pages.
* **The gallery** (``gallery.md``) shows the paper figures. :func:`on_files` makes them with
  ``paper_figures/make_all.py`` into a temporary directory and adds the PNG and PDF files to
  the site under ``gallery/``. ``MWR_DOCS_FIGURES`` chooses ``full`` (default), ``fast``
  (coarser grids) or ``off``; with ``off`` each figure's image is replaced by a note naming
  the command that makes it.
"""

from __future__ import annotations

import html
import importlib
import logging
import os
import pathlib
import re
import sys
import tempfile

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File

log = logging.getLogger("mkdocs.hooks.mwr")

ROOT = pathlib.Path(__file__).resolve().parents[1]
FIGURES_DIR = ROOT / "paper_figures"
_IMAGE = re.compile(r"\[?!\[([^\]]*)\]\(gallery/([A-Za-z0-9_]+)\.png\)(?:\]\(gallery/[A-Za-z0-9_]+\.pdf\))?")
_INLINE = re.compile(r'<span class="arithmatex">\\\((.*?)\\\)</span>', re.S)
_BLOCK = re.compile(r'<div class="arithmatex">\\\[(.*?)\\\]</div>', re.S)
_tmp: tempfile.TemporaryDirectory | None = None


def _mode() -> str:
    mode = os.environ.get("MWR_DOCS_FIGURES", "full").strip().lower()
    if mode not in ("full", "fast", "off"):
        raise PluginError(f"MWR_DOCS_FIGURES must be full, fast or off, not {mode!r}")
    return mode


def on_files(files, config):
    global _tmp
    mode = _mode()
    if mode == "off":
        return files
    if str(FIGURES_DIR) not in sys.path:
        sys.path.insert(0, str(FIGURES_DIR))
    make_all = importlib.import_module("make_all")
    _tmp = tempfile.TemporaryDirectory(prefix="mwr-docs-figures-")
    log.info("making the paper figures (%s) for the gallery", mode)
    for path in make_all.make_all(_tmp.name, fast=(mode == "fast")):
        files.append(File.generated(config, f"gallery/{path.name}", abs_src_path=str(path)))
    return files


def on_page_markdown(markdown, page, config, files):
    if _mode() != "off":
        return markdown
    return _IMAGE.sub(
        lambda m: (f"*({m.group(1)}: not made in this build, `MWR_DOCS_FIGURES=off`; "
                   f"`python paper_figures/{m.group(2)}.py` makes it.)*"), markdown)


def _mathml(tex: str, display: str, where: str) -> str:
    from latex2mathml.converter import convert

    source = html.unescape(tex).strip()
    try:
        return convert(source, display=display)
    except Exception as exc:  # the converter raises several types; any of them is a broken formula
        raise PluginError(f"{where}: cannot render the formula {source!r}: {exc}") from exc


_ROLE = re.compile(r":(?:mod|func|class|meth|data|attr|exc|obj|py:\w+):(?=<code)")


def on_page_content(content, page, config, files):
    where = page.file.src_uri
    content = _ROLE.sub("", content)     # Sphinx roles in docstrings (``:func:`x```): keep the name, drop the role
    content = _BLOCK.sub(lambda m: f'<div class="math">{_mathml(m.group(1), "block", where)}</div>', content)
    return _INLINE.sub(lambda m: _mathml(m.group(1), "inline", where), content)


def on_post_build(config):
    global _tmp
    if _tmp is not None:
        _tmp.cleanup()
        _tmp = None
