# The same checks as .ci/run, before each commit: `pre-commit install` once in a checkout
# with the dev extra (`pip install -e ".[dev]"`). Local hooks use the versions the dev extra installed.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff (lint)
        entry: ruff check --fix
        language: system
        types: [python]
      - id: ruff-format
        name: ruff (format)
        entry: ruff format
        language: system
        types: [python]
      - id: import-contracts
        name: import contracts (layers)
        entry: lint-imports
        language: system
        pass_filenames: false
        types: [python]
      - id: mypy
        name: mypy
        entry: mypy
        language: system
        pass_filenames: false
        types: [python]
