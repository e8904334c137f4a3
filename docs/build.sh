#!/usr/bin/env bash
# Build the documentation site into build/site/ with warnings as errors (what CI runs).
# Needs the project installed with the docs extra and the harness (the CLI pages run `sb3-olpomdp train --help`):
#   python -m pip install -e ".[all,docs]"
set -euo pipefail
cd "$(dirname "$0")/.."
export NO_MKDOCS_2_WARNING=1   # Material's notice about its successor, printed on every build
python -m mkdocs build --strict "$@"
