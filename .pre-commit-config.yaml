# Hooks run the project's own tools from .venv (`make venv`), so nothing is fetched.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        entry: .venv/bin/ruff format --force-exclude
        language: system
        types_or: [python, pyi]
      - id: pyright
        name: pyright
        entry: .venv/bin/pyright
        language: system
        types_or: [python, pyi]
        pass_filenames: false
