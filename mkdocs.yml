# Documentation of gearbox_mbs: `mkdocs serve` (preview) or `mkdocs build --strict` (what CI runs).
# Install with `pip install -e ".[docs]"`. The gallery figures are made by `python docs/gallery.py`.
site_name: gearbox_mbs
site_description: Dynamics of herringbone gear transmissions — Exudyn multibody model and lumped reduced models
docs_dir: docs
site_dir: out/site
strict: true
exclude_docs: |
  *.py
  run.json

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: blue grey

nav:
  - Home: index.md
  - User guide: user-guide.md
  - Architecture: architecture.md
  - References: references.md
  - API reference:
      - api/index.md
      - Simulation and results: api/simulation.md
      - Inputs: api/inputs.md
      - Geometry: api/geometry.md
      - Contact: api/contact.md
      - Multibody model: api/mbs.md
      - Housing FE: api/fem.md
      - Reduced models: api/reduced.md
      - Post-processing: api/post.md
      - Workflows: api/workflows.md
  - Gallery: gallery.md
  - Validation: validation.md

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: ["."]
          options:
            extensions:
              - docs/griffe_docstrings.py:UnitDocstrings
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            docstring_style: numpy
            docstring_section_style: list
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            separate_signature: false
            show_signature_annotations: true
            signature_crossrefs: false
            show_if_no_docstring: false
