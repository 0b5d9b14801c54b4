#!/usr/bin/env bash
# idvo against the tools people use today, every pair measured side by side in one run on this
# machine (its speed drifts by a third within minutes, so only ratios within a row mean much):
#   1. evaluate pose on KITTI 00: the KITTI devkit's t_rel, evo's APE + RPE (evaluate_pose_peers.sh)
#   2. one training step: SfmLearner-Pytorch's DispNetS + PoseExpNet step (train_step_peers.sh)
#   3. prepare: SfmLearner-Pytorch's data/prepare_train_data.py, 2 processes (prepare_peers.sh)
#   4. inference: its DispNetS and PoseExpNet forward passes (infer_peers.sh)
#   5. evaluate depth on 700 images from cached truth: the protocol in NumPy (depth_peers.sh)
# Each row prints its own table (the work, idvo's median, the peer's, the ratio, peak RSS).
#   DEVKIT_REPO=<mylxiaoyi/kitti_devkit> EVO_REPO=<MichaelGrupp/evo> \
#   SFM_REPO=<ClementPinard/SfmLearner-Pytorch> bench/compare.sh [BUILD_DIR] [ROWS]
# (clones or bare mirrors, exported into temporary folders outside the repository); ROWS picks
# rows, e.g. "2 5" (default: all). About 25 minutes here.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
rows="${2:-1 2 3 4 5}"
for row in $rows; do
  case "$row" in
    1) title="evaluate pose, KITTI 00 (4541 poses)"; cmd=(bash "$root/bench/evaluate_pose_peers.sh" "$build") ;;
    2) title="training step, batch 4, 416x128"; cmd=(bash "$root/bench/train_step_peers.sh" "$build") ;;
    3) title="prepare, 1200 PNGs at 1242x375 to 416x128"; cmd=(bash "$root/bench/prepare_peers.sh" "$build") ;;
    4) title="inference on the CPU, 416x128"; cmd=(bash "$root/bench/infer_peers.sh" "$build") ;;
    5) title="evaluate depth, 700 images from cached truth"; cmd=(env IDVO_BUILD_DIR="$build" bash "$root/bench/depth_peers.sh") ;;
    *) echo "compare.sh: no row $row (1-5)" >&2; exit 2 ;;
  esac
  echo
  echo "### $row. $title"
  echo
  start=$(date +%s)
  "${cmd[@]}" 2> >(grep -v "invalid object" >&2)
  echo
  echo "($(( $(date +%s) - start )) s)"
done
