#!/usr/bin/env bash
# The main job on its embedded default: installs, builds, then evaluates the real ORB-SLAM2
# and S-PTAM estimates of KITTI odometry sequence 00 against the ground truth, with every
# metric family, writing JSON and CSV next to the printed tables (build/demo/).
# (Once `idvo synth`, `prepare` and `train` land, this becomes the full pipeline.)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh" > /dev/null
build="${IDVO_BUILD_DIR:-$root/build}"
data="${IDVO_SHARED_DATA:-$root/../shared/data}"
if [ -d "$data" ]; then data="$(cd "$data" && pwd)"; fi
if [ ! -d "$data/kitti/odometry/poses" ]; then
  echo "demo: $data not found: the default job evaluates the real KITTI trajectories there" >&2
  echo "demo: (set IDVO_SHARED_DATA to the folder holding kitti/ and trajectories/)" >&2
  exit 1
fi
out="$build/demo"
mkdir -p "$out"
for method in ORB SPTAM; do
  echo
  echo "=== KITTI 00: $method against ground truth ==="
  "$build/cli/idvo" evaluate pose \
    --gt "$data/kitti/odometry/poses/00.txt" \
    --pred "$data/trajectories/kitti_00/KITTI_00_$method.txt" \
    --name "00-$method" \
    --json "$out/00_$method.json" --csv-dir "$out/00_${method}_csv" --force
done
echo
echo "demo: JSON and CSV written under $out"
