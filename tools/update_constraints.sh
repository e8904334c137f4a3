#!/usr/bin/env bash
# Re-pin constraints.txt, the versions the test suite passes with, for every Python that requires-python admits
# (uv's universal resolution: one file, with markers where a Python needs other versions). Pins already in the
# file are kept; `tools/update_constraints.sh --upgrade` takes the newest releases instead (then run the suite).
set -euo pipefail
cd "$(dirname "$0")/.."
python -m pip install -q uv
python -m uv pip compile pyproject.toml --all-extras --universal --python-version 3.10 \
  --no-emit-package sb3-olpomdp -o constraints.txt "$@"
