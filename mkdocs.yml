# Build the documentation with:   pip install -e ".[docs]" && mkdocs build --strict
# (serve it locally with: mkdocs serve).  The API reference is generated from the docstrings.
site_name: granular_transport
site_description: Chapman-Enskog transport coefficients of a dilute granular gas of smooth inelastic hard spheres and disks
docs_dir: docs
site_dir: site
strict: false
theme:
  name: mkdocs
nav:
  - Home: index.md
  - Theory and conventions: theory.md
  - Architecture: architecture.md
  - Hydrodynamic stability: hydrodynamics.md
  - Kinetic spectrum: spectrum.md
  - Python API: api.md
  - Command line: cli.md
  - Accuracy: accuracy.md
  - Float64 precision: precision.md
  - Beyond Sonine: beyond_sonine.md
  - Strong dissipation compared: comparison.md
  - Validation: validation.md
  - DSMC: dsmc.md
  - Performance: performance.md
  - How to cite: citing.md
markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - tables
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
extra_javascript:
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
