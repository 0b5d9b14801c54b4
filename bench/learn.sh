#!/usr/bin/env bash
# Does the trainer learn? (issue: the trainer learns.) The demo's data and CPU preset
# (scripts/pipeline.sh: KITTI-like generated drives, 208x64, --size cpu, batch 4), trained in
# several configurations and seeds, each scored on the two held-out generated sequences (5-frame
# snippet ATE against mean odometry and the untrained network) and on the generated Eigen test
# images (depth abs_rel against a constant depth):
#   idvo            the paper's objective (inertia loss, DHEM, warm-up)
#   no-inertia      the same without the inertia loss (speed roughness and ATE side by side)
#   oracle-depth    the pose network trained with the store's true depth (an upper bound)
#   oracle-pose     the depth network trained with the store's true poses (an upper bound)
#   sfmlearner      the SfMLearner preset on the same drives (the paper's Table 1 baseline)
#   monodepth2      idvo with monodepth2's per-pixel minimum and auto-mask (--min-reprojection
#                   --auto-mask; not in the default set: LEARN_CONFIGS="idvo monodepth2")
#   no-rcnn         idvo with the LSTM replaced by kernel-1 convolutions (--no-rcnn; the paper's
#                   Table 2 ablation; not in the default set)
# and prints mean ± std over seeds of every figure (bench/learn_summary.py).
#
# Usage: bench/learn.sh [OUT_DIR]  (default build/bench-learn)
# Environment: LEARN_SEEDS (default "1 2 3"), LEARN_CONFIGS (default: all five above),
# IDVO_ITERATIONS etc. as in scripts/pipeline.sh. One run of the default length (the demo's 600
# iterations) takes 2-10 minutes here (the oracles are the fast ones); the whole default set is
# 5 x 3 runs, seed-major, about 2 hours, and a rerun into the same OUT_DIR keeps the runs that
# finished. LEARN_EXTRA: more idvo train flags for every configuration. IDVO_ITERATIONS=2400
# fits a run within the bench's 60 CPU minutes; with the demo's constant rate the depth then
# collapses after ~500 iterations, with LEARN_EXTRA="--lr-schedule cosine" (and IDVO_WARMUP=180)
# it held (README, "Does it learn?").
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export IDVO="${IDVO:-$root/build/cli/idvo}"
out="${1:-$root/build/bench-learn}"
seeds="${LEARN_SEEDS:-1 2 3}"
configs="${LEARN_CONFIGS:-idvo no-inertia oracle-depth oracle-pose sfmlearner}"
mkdir -p "$out"
# Seed-major: every configuration gets its first figure before any gets its second. A run that
# finished (its .seconds file) is kept, so an interrupted bench picks up where it stopped.
for seed in $seeds; do
  for config in $configs; do
    case "$config" in
      idvo) flags=() ;;
      no-inertia) flags=(--no-inertia) ;;
      oracle-depth) flags=(--oracle-depth) ;;
      oracle-pose) flags=(--oracle-pose) ;;
      sfmlearner) flags=(--preset sfmlearner) ;;  # keeps its own pose settings (pipeline.sh)
      monodepth2) flags=(--min-reprojection --auto-mask) ;;
      no-rcnn) flags=(--no-rcnn) ;;
      *) echo "learn.sh: unknown configuration $config" >&2; exit 2 ;;
    esac
    name="run_${config}_s${seed}"
    if [[ -f "$out/$name.seconds" && -f "$out/$name/pose_snippets.json" ]]; then
      echo "##### $config, seed $seed: finished before, kept"
      continue
    fi
    echo "##### $config, seed $seed"
    start=$(date +%s)
    # shellcheck disable=SC2086  # LEARN_EXTRA is a list of flags
    IDVO_RUN="$name" bash "$root/scripts/pipeline.sh" "$out" --seed "$seed" \
      "${flags[@]}" ${LEARN_EXTRA:-} > "$out/$name.log" 2>&1
    echo "$(( $(date +%s) - start )) s" > "$out/$name.seconds"
    tail -n 20 "$out/$name.log"
  done
done
/usr/bin/python3 "$root/bench/learn_summary.py" "$out"
