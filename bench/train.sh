#!/usr/bin/env bash
# Training speed (issue: the iDVO model): one iteration at batch 4, 416x128, for the full iDVO
# configuration (5-frame windows) and the sfmlearner preset (3 frames), at the paper's width
# and the CPU preset's; the loader's throughput on a 416x128 store; peak memory of each.
# The peer's step (SfmLearner-Pytorch) is measured beside idvo's in bench/train_step_peers.sh;
# the term-by-term profile is `idvo_bench_train_step terms`. The loader must be faster than a
# step.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${IDVO_BUILD_DIR:-$root/build}"
bench="$build/bench/idvo_bench_train_step"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for preset in sfmlearner idvo; do
  for size in full cpu; do
    "$bench" step --preset "$preset" --size "$size" --batch 4 --width 416 --height 128 --iterations 3
  done
done
"$build/cli/idvo" -q synth --out "$tmp/raw" --drives 2 --test-drives 0 --frames 100 --width 832 \
  --height 256 --sensors cam2,cam3 > /dev/null
"$build/cli/idvo" -q prepare --raw "$tmp/raw" --out "$tmp/store.h5" --width 416 --height 128 --window 5 > /dev/null
"$bench" loader --store "$tmp/store.h5" --batch 4 --batches 50
