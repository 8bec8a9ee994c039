site_name: hbjax
site_description: Differentiable harmonic balance, continuation and friction dampers in JAX
repo_name: hbjax
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  design.md
  hooks.py
  griffe_rst.py
  make_gallery.py
  vendor_js.py
  check_site.py
  gallery/captions.json

# The site works without a network, served or opened from disk (file://): MathJax and the offline search's
# iframe-worker shim are shipped with it (docs/vendor_js.py; extra.polyfills below stops the offline plugin from
# adding the shim from unpkg), the theme's Google fonts are off (system fonts), and the offline plugin makes the
# search work from file:// (it sets use_directory_urls: false, so links name page.html files, never folders).
# `make docs-check` loads pages in headless Chromium with the network blocked to keep it so.
theme:
  name: material
  font: false
  features:
    - navigation.indexes
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo

hooks:
  - docs/hooks.py

plugins:
  - search
  - offline
  - mkdocs-jupyter:
      execute: false
      include: ["*.ipynb"]
      include_source: true
      ignore_h1_titles: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null
            extensions:
              - docs/griffe_rst.py:RstToMarkdown
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: false
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: true
            merge_init_into_class: true

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

extra:
  polyfills:
    - javascripts/iframe-worker/shim/index.js

extra_javascript:
  - javascripts/mathjax.js
  - javascripts/mathjax/tex-mml-chtml.js

extra_css:
  - stylesheets/hbjax.css

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts:
      - Harmonic balance: concepts/harmonic-balance.md
      - The coefficient layout: concepts/layout.md
      - Continuation: concepts/continuation.md
      - Stability: concepts/stability.md
      - Events: concepts/events.md
      - Implicit gradients: concepts/implicit-gradients.md
  - Studies:
      - "Ch. 7: the Coulomb oscillator": studies/coulomb.md
      - "Ch. 8: the Griffin damper": studies/griffin.md
      - "Ch. 9: the self-excited ring": studies/ring.md
      - Damper design: studies/damper-design.md
      - Nonlinear modes: studies/nonlinear-modes.md
      - Sweeps: studies/sweeps.md
      - Bladed disks: studies/bladed-disk.md
      - Jointed structures: studies/jointed-structures.md
      - Structures (FE models, condensation): studies/structures.md
      - "The thesis reproduced (ch. 7–9)": reproduction/report.md
  - Notebooks:
      - Coulomb oscillator: notebooks/coulomb_oscillator.ipynb
      - Griffin damper: notebooks/griffin_damper.ipynb
      - Damper optimisation: notebooks/damper_optimisation.ipynb
      - Nonlinear modes: notebooks/nonlinear_modes.ipynb
      - Ring snaking: notebooks/ring_snaking.ipynb
      - Robust design: notebooks/robust_design.ipynb
      - Bladed disk: notebooks/bladed_disk.ipynb
  - Figure gallery: gallery.md
  - API reference:
      - api/index.md
      - hbjax: api/hbjax.md
      - hb.studies: api/studies.md
      - hb.elements: api/elements.md
      - hb.models: api/models.md
      - hb.timeint: api/timeint.md
      - hb.io: api/io.md
      - hb.reduce: api/reduce.md
      - hb.plot: api/plot.md
      - hb.sweep: api/sweep.md
  - Command line: cli.md
  - Benchmarks: benchmarks.md
  - Changelog: changelog.md
