# The documentation site: `.venv/bin/mkdocs serve` (http://127.0.0.1:8000) or `.venv/bin/mkdocs build --strict`.
# tests/test_docs.py builds it strictly, so every warning below fails the tests.
site_name: BoB — Bunch of Buoys
site_description: >-
  A ROS 2 Jazzy fleet of autonomous buoys that search for and track fast evasive targets, and the compiled
  batch simulator of the same model.
docs_dir: docs

theme:
  name: material
  font: false  # system fonts: the site makes no request outside itself
  features:
    - navigation.sections
    - navigation.top
    - navigation.footer
    - toc.follow
    - search.highlight
    - content.code.copy

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite

# A broken link, an anchor that does not exist, a link outside docs/ and a page missing from the nav are
# warnings, so `--strict` refuses them. Code and data outside docs/ are named as inline code, not linked.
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

nav:
  - Home: index.md
  - The model:
      - Specification: model.md
      - "The sea: how it is implemented": SEA.md
      - The adaptive agents: ADAPTIVE.md
  - Architecture: architecture.md
  - The fleet:
      - Running a fleet: fleet.md
      - Topic contract: topics.md
      - Deployment on a buoy: DEPLOY.md
      - Troubleshooting: troubleshooting.md
  - The paper:
      - Reproducing the paper: reproducing.md
      - Report (full fidelity): REPORT.md
      - Report (quick): REPORT-quick.md
      - The full run, step by step: FULL-RUN.md
      - Lost runs: LOST-RUNS.md
      - Split k: SPLIT-K.md
      - "Pre-registration: the confirmatory test": PREREGISTRATION.md
      - "The data: result rows": data.md
  - Benchmarks: benchmarks.md
