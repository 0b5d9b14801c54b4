#!/usr/bin/env bash
# Times `idvo evaluate depth` at the Eigen split's size on generated data: 4 test drives x 175
# frames = 700 images at 1242x375 with their Velodyne scans (the real list has 697):
#  1. from the raw scans (ground truth built in parallel), against a constant-depth prediction;
#  2. from the ground-truth cache written by --export-gt (metrics only);
#  3. the raw read of the scans alone (cat), the I/O floor of step 1.
# Needs a build (scripts/build.sh) and /usr/bin/python3 with numpy (python3-h5py brings it).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${IDVO_BUILD_DIR:-$root/build}"
idvo="$build/cli/idvo"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "== generating 700 test frames (cam2 + Velodyne) =="
/usr/bin/time -f "%e s" "$idvo" -q synth --out "$tmp/raw" --drives 4 --test-drives 4 --frames 175 \
  --test-frames 175 --sensors cam2,velodyne > /dev/null
/usr/bin/python3 - "$tmp/pred.npy" <<'PY'
import sys, numpy as np
np.save(sys.argv[1], np.full((700, 128, 416), 15.0, dtype=np.float32))  # the constant-depth baseline
PY
sync
echo
echo "== 1. from the raw scans (cold page cache not forced) =="
/usr/bin/time -f "wall %e s, peak RSS %M KiB" "$idvo" evaluate depth --data "$tmp/raw" --pred "$tmp/pred.npy" \
  --export-gt "$tmp/gt.h5" 2>&1 | grep -E "idvo: ground|wall|^\| [0-9]"
echo
echo "== 2. from the cache =="
/usr/bin/time -f "wall %e s, peak RSS %M KiB" "$idvo" evaluate depth --gt-cache "$tmp/gt.h5" --pred "$tmp/pred.npy" \
  2>&1 | grep -E "idvo: ground|wall|^\| [0-9]"
echo
echo "== 3. reading the 700 scans and images alone =="
/usr/bin/time -f "wall %e s" sh -c "cat $tmp/raw/*/*/velodyne_points/data/*.bin $tmp/raw/*/*/image_02/data/*.png > /dev/null"
du -sh "$tmp/raw" | sed 's/^/data: /'
