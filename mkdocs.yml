# The documentation site: `pip install -e ".[docs]" && mkdocs build --strict` (or `mkdocs serve`).
# Build-time switches (environment variables, read by docs/hooks.py and below):
#   MWR_DOCS_EXECUTE=true     execute the notebooks while building (several minutes on 2 cores);
#                             default false: they are rendered as stored, without outputs
#   MWR_DOCS_FIGURES=full     make the paper figures for the gallery (default; ~20 s quiet, ~1 min loaded)
#                   =fast     coarser grids (paper_figures/make_all.py --fast)
#                   =off      no figures: the gallery says how to make them
site_name: mwr — minimum wheel-rotation paths
site_description: Exact minimum wheel-rotation paths for a differential-drive disc robot among convex obstacles
repo_name: mwr
docs_dir: docs
site_dir: site
strict: false          # the test and CI pass --strict
use_directory_urls: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

exclude_docs: |
  hooks.py
  __pycache__/
  notebooks/.ipynb_checkpoints/

hooks:
  - docs/hooks.py

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - toc.follow
  palette:
    - scheme: default
      primary: indigo

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Command line: cli.md
  - Scenes and shapes: scenes.md
  - The planner and its certificate: planner.md
  - The OCP cross-check: ocp.md
  - Sweeps: sweeps.md
  - Theory: theory.md
  - Notebooks:
      - notebooks.md
      - Free space: notebooks/01_free_space.ipynb
      - The visibility graph: notebooks/02_visibility_graph.ipynb
      - Cross-validation with the OCP: notebooks/03_cross_validation.ipynb
      - New shapes: notebooks/04_new_shapes.ipynb
      - Experiments (a sweep): notebooks/05_experiments.ipynb
  - Paper figures: gallery.md
  - API reference:
      - api/index.md
      - The robot and paths: api/model.md
      - Geometry: api/geometry.md
      - Scenes and collision: api/scenes.md
      - The planner: api/planner.md
      - Drawings: api/plot.md
      - Sweeps: api/sweep.md
      - OCP: api/ocp.md
      - Command line and errors: api/cli.md

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details

plugins:
  - search
  - mkdocs-jupyter:
      execute: !ENV [MWR_DOCS_EXECUTE, false]
      allow_errors: false
      include_source: true
      cache: false         # a cached execution would hide a change in the library
      include: ["notebooks/*.ipynb"]
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
            merge_init_into_class: true
            show_signature_annotations: false
            separate_signature: true
