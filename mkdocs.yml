# The user guide and API reference: `mkdocs build --strict` (scripts/test runs it; no network).
site_name: halfcar-mj
site_description: Vehicle active suspension in MuJoCo, and the controllers people compare on it.
repo_url: https://github.com/halfcar-mj/halfcar-mj
repo_name: halfcar-mj/halfcar-mj
copyright: Copyright &copy; 2026 halfcar-mj developers (MIT licence)
strict: true
# README.md is the repository's front page; the docs' is index.md.
exclude_docs: |
  hooks/
theme:
  name: material
  # No web fonts: the build and the site need no network.
  font: false
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
  palette:
    scheme: default
    primary: indigo
hooks:
  - docs/hooks/cli_reference.py
  - docs/hooks/sphinx_roles.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            docstring_options:
              # Types live in the signatures (annotations), not repeated in the docstrings.
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
            heading_level: 2
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details
nav:
  - Home: index.md
  - User guide:
      - Getting started: guide/getting-started.md
      - Python API tour: guide/python-api.md
      - Scenarios: guide/scenarios.md
      - Engines: guide/engines.md
      - Nonlinear suspension: guide/suspension.md
      - Contact tire: guide/tire.md
      - Many cars, sweeps and the league: guide/sweeps.md
      - The paper league:
          - guide/league-paper.md
          - All results (league.md): league/league.md
          - Quarter car report: league/quarter/report.md
          - Pitch car report: league/pitch/report.md
          - Roll car report: league/roll/report.md
          - Full car report: league/full/report.md
      - Video: guide/video.md
      - Reinforcement learning: guide/rl.md
      - Speed: guide/speed.md
  - Vehicles:
      - vehicles/index.md
      - Quarter car: vehicles/quarter.md
      - Pitch car: vehicles/pitch.md
      - Roll car: vehicles/roll.md
      - Full car: vehicles/full.md
  - Controllers:
      - controllers/index.md
      - Passive and policies: controllers/passive.md
      - LQR and preview: controllers/lqr.md
      - Fuzzy PD: controllers/fuzzy.md
      - Skyhook, groundhook, semi-active: controllers/skyhook.md
      - H∞: controllers/hinf.md
      - MPC: controllers/mpc.md
      - Learned policy: controllers/learned.md
  - Roads and metrics: roads-metrics.md
  - The seed paper: seed-paper.md
  - Validation: validation.md
  - Gallery: gallery.md
  - CLI reference: cli.md
  - API reference:
      - reference/index.md
      - Simulation: reference/simulate.md
      - Engine: reference/engine.md
      - Parameters and models: reference/models.md
      - Controllers: reference/controllers.md
      - Roads and scenarios: reference/roads.md
      - Metrics: reference/metrics.md
      - Reports, tuning, frequency: reference/compare.md
      - Rendering: reference/render.md
      - Sweeps and league: reference/sweeps.md
      - Environments: reference/envs.md
      - Errors: reference/errors.md
