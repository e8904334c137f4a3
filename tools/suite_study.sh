#!/usr/bin/env bash
# The suite study (comparisons/results/suite/README.md) end to end, resumable: run it again after a stop and every
# step goes on where it stopped (a finished step does nothing). About 4 hours of tuning, then about 8 of study, on
# 2 cores. Commit comparisons/results/suite/ and zoo_configs/ as it goes.
#   bash tools/suite_study.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out=comparisons/results/suite
sb3-olpomdp tune comparisons/suite_tuning.yml --out "$out/tuning" --jobs 2     # 8 trials per tuned cell
sb3-olpomdp tune comparisons/suite_tuning.yml --out "$out/tuning" --export     # into zoo_configs/, idempotent
if [ ! -f "$out/cost.csv" ]; then                                              # C2, before the study: an idle machine
    python benchmarks/suite_cost.py --out "$out/cost.csv" | tee "$out/cost.md"
fi
sb3-olpomdp compare comparisons/suite.yml --out "$out" --jobs 2 --resume --no-progress
sb3-olpomdp report "$out"
python tools/suite_claims.py "$out"                                             # C1-C3 by the fixed rules
