#!/usr/bin/env bash
# Generated vehicle motion against KITTI odometry ground truth (bench/motion_stats.py):
# speed, |a| and yaw-rate histograms with their Wasserstein-1 and KS distances, the stop
# share, and the mean-odometry 5-frame snippet ATE of held-out sequences.
#
# Generates, at 64x32 with one camera (only the poses matter), the demo's drives: the
# training drives of seed 7 (in the odometry layout, so that their poses are poses/NN.txt;
# the motion is the same as the raw layout's for the same seed and drive index) and two
# held-out sequences for each held-out seed, 200 frames each.
#
# Usage: motion_stats.sh [HELD_OUT_SEED...]   (default: 8)
# Environment: IDVO_BUILD_DIR (build), KITTI_ODOMETRY (/work/shared/data/kitti/odometry:
# poses/00.txt..10.txt), IDVO_FRAMES (200), IDVO_DRIVES (6: the demo's 5 training drives
# and its Eigen test drive), IDVO_STOP_TRAIN / IDVO_STOP_HELD_OUT (--stop-interval of each,
# default: the default), PYTHON (/usr/bin/python3, with numpy and scipy).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${IDVO_BUILD_DIR:-$root/build}"
kitti="${KITTI_ODOMETRY:-/work/shared/data/kitti/odometry}"
frames="${IDVO_FRAMES:-200}"
drives="${IDVO_DRIVES:-6}"
seeds=("$@")
[ ${#seeds[@]} -eq 0 ] && seeds=(8)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

synth() {  # OUT SEED DRIVES STOP
  local stop=()
  [ -n "$4" ] && stop=(--stop-interval "$4")
  "$build/cli/idvo" -q synth --out "$1" --layout odometry --seed "$2" --drives "$3" \
    --frames "$frames" --width 64 --height 32 --sensors cam2 "${stop[@]}" > /dev/null
}

synth "$tmp/train" 7 "$drives" "${IDVO_STOP_TRAIN:-}"
tests=()
for seed in "${seeds[@]}"; do
  synth "$tmp/held_out_$seed" "$seed" 2 "${IDVO_STOP_HELD_OUT:-}"
  tests+=(--test "$tmp/held_out_$seed")
done
"${PYTHON:-/usr/bin/python3}" "$root/bench/motion_stats.py" --kitti "$kitti" --train "$tmp/train" "${tests[@]}" |
  sed "s|$tmp/||g"
