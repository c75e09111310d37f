# The documentation site: python -m mkdocs build --strict (needs the docs extra:
# python -m pip install -e ".[docs]"); python -m mkdocs serve for a live preview. The build writes
# only into site_dir (the API sources are staged in a temporary folder, docs/hooks/source_tree.py).
site_name: frictiongym
# the placeholder of pyproject.toml's [project.urls]: replace both with the published address
site_url: https://example.invalid/frictiongym/
site_description: Reinforcement learning on a semi-active dry-friction vibration damper
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  font: false  # the system fonts: no request to a font service, the site works offline
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.suggest

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Scenarios: scenarios.md
  - Environments: environments.md
  - Agents: agents.md
  - Evaluation & suites: evaluation.md
  - Training & compare: training.md
  - Identification: identification.md
  - Deploying a policy: deploying.md
  - Pretrained policies: pretrained.md
  - Architecture: architecture.md
  - CLI reference: cli.md
  - API reference:
      - api/index.md
      - Scenario: api/scenario.md
      - Environments: api/envs.md
      - Physics core: api/core.md
      - Agents: api/agents.md
      - Evaluation: api/eval.md
      - Training: api/train.md

hooks:
  - docs/hooks/source_tree.py
  - docs/hooks/cli_reference.py
  - docs/hooks/sphinx_roles.py
  - docs/hooks/env_tables.py
  - docs/hooks/env_render.py

exclude_docs: |
  hooks/

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details
  - pymdownx.snippets:
      base_path: ["."]  # made the folder of this file by docs/hooks/source_tree.py
      check_paths: true

plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: []  # the staged package, set by docs/hooks/source_tree.py
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            heading_level: 2
