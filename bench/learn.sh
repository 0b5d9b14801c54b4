#!/usr/bin/env bash
# Proof that it learns (issue: the iDVO model): the CPU demo preset trained on generated drives,
# scored on held-out generated sequences against the mean-odometry baseline and the untrained
# network (5-frame snippet ATE), depth against a constant-depth prediction, and the velocity
# smoothness with and without the inertia loss. About 20 minutes on the 2-core machine.
# Usage: bench/learn.sh [OUT_DIR]  (default build/bench-learn); IDVO_ITERATIONS etc. as in
# scripts/pipeline.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export IDVO="${IDVO:-$root/build/cli/idvo}"
export IDVO_ITERATIONS="${IDVO_ITERATIONS:-450}"  # the figures in the README
out="${1:-$root/build/bench-learn}"
echo "##### with the inertia loss (the paper's iDVO)"
IDVO_RUN=run bash "$root/scripts/pipeline.sh" "$out"
echo
echo "##### without the inertia loss (--no-inertia)"
IDVO_RUN=run_no_inertia bash "$root/scripts/pipeline.sh" "$out" --no-inertia
