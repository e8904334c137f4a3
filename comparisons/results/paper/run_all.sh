#!/usr/bin/env bash
# Regenerates every setting under comparisons/results/paper/ (resumable: finished settings are skipped).
# Full protocol (100 runs x 100,000 episodes, fixed protocol) for the paper's best setting,
# then 20 runs x 100,000 episodes for the other eight (alpha, beta) pairs of Figs. 6-8.
set -euo pipefail
OUT=${OUT:-comparisons/results/paper}  # OUT=<dir> bash run_all.sh writes elsewhere
sb3-olpomdp reproduce --alpha 1e-5 --beta 0.999 --runs 100 --episodes 100000 --protocol fixed --seed 0 --out $OUT --no-progress
for a in 1e-4 1e-5 1e-6; do
  sb3-olpomdp reproduce --alpha $a --beta 0.999 0.99 0.97 --runs 20 --episodes 100000 --protocol fixed --seed 0 --out $OUT --no-progress
done
