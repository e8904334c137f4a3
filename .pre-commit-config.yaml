# pre-commit install   (then every commit runs these; `pre-commit run --all-files` runs them on the tree)
# Local hooks: they run the ruff and mypy of the active environment, the same tools and versions as CI.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types_or: [python, pyi]
        require_serial: true
      - id: ruff-format
        name: ruff format --check
        entry: ruff format --check --force-exclude
        language: system
        types_or: [python, pyi]
        require_serial: true
      - id: mypy
        name: mypy (sb3_olpomdp, envs)
        # the packages as [tool.mypy] names them (files = ...), whatever files changed
        entry: mypy
        language: system
        pass_filenames: false
        files: ^(sb3_olpomdp|envs)/.*\.pyi?$
