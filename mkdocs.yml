site_name: potplan
site_description: >-
  A benchmark suite for mobile-robot path planners around the potential-field + A*
  planner of Gupta & Jaiswal (2013), behind OMPL's planner interface.
docs_dir: docs
site_dir: site
strict: true
hooks:
  - docs/hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - toc.follow
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      # scenes/README.md and tests/README.md are included from where they live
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
              - docs/sphinx_roles.py:SphinxRoles
            scoped_crossrefs: true
            relative_crossrefs: true
            docstring_style: numpy
            show_source: false
            show_if_no_docstring: true
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Scenes: scenes.md
  - Planners: planners.md
  - Running sweeps: sweeps.md
  - Records and files: records.md
  - The report and its claims: report.md
  - Planner Arena: arena.md
  - Performance: performance.md
  - Limitations: limitations.md
  - Layout: layout.md
  - API reference:
      - api/index.md
      - potplan: api/potplan.md
      - potplan.globalmap: api/globalmap.md
      - potplan.localmap: api/localmap.md
      - baselines: api/baselines.md
      - benchmarks: api/benchmarks.md
      - benchmarks.world: api/benchmarks-world.md
      - benchmarks.harness: api/benchmarks-harness.md
      - benchmarks.report: api/benchmarks-report.md
      - benchmarks.cli: api/benchmarks-cli.md
