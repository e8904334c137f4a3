#!/usr/bin/env bash
# Regenerates every setting under comparisons/results/paper/ from the spec comparisons/paper.yml
# (resumable: finished settings are skipped, a setting being trained continues from its checkpoint).
# The spec: the paper's 3 x 3 grid alpha x beta on the fixed protocol, seed 0, 100,000 episodes per run;
# 100 runs for the paper's best setting (a1e-05_b0.999), 20 runs for the other eight.
# A setting already saved (settings/<setting>.npz with at least as many runs) is not recomputed: to recompute
# everything (e.g. after an engine change), use a fresh OUT=<dir> or remove settings/ and runs/ first.
set -euo pipefail
OUT=${OUT:-comparisons/results/paper}  # OUT=<dir> bash run_all.sh writes elsewhere
JOBS=${JOBS:-1}                        # settings at once (each one uses every numba thread)
sb3-olpomdp reproduce --spec comparisons/paper.yml --out $OUT --jobs $JOBS --no-progress
