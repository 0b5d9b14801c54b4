#!/usr/bin/env bash
# `idvo evaluate depth` from a cached ground truth against the same protocol in NumPy
# (bench/depth_numpy.py), side by side in one run: the Eigen split's size, 700 test images at
# 1242x375 with their Velodyne scans (generated; the real list has 697) and 416x128 predictions
# that are not constant (a constant survives any resize unchanged and would not check it).
#   idvo          `idvo evaluate depth --gt-cache gt.h5 --pred pred.npy --json` (whole process)
#   numpy dense   the published loops' form: each prediction resized whole, then masked
#   numpy sparse  the bilinear prediction sampled at the ground-truth pixels only
# Each is run REPEATS times (default 5; the dense form 3), interleaved; prints the median wall
# time, the peak RSS, the ratio to idvo and the largest difference of the seven metrics.
#
# Usage: bench/depth_peers.sh [WORK_DIR]   (data kept there and reused; default: a temporary
# folder). Needs a build (scripts/build.sh) and /usr/bin/python3 with numpy and h5py.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${IDVO_BUILD_DIR:-$root/build}"
idvo="$build/cli/idvo"
repeats="${REPEATS:-5}"
if [[ $# -gt 0 ]]; then
  work="$1"
  mkdir -p "$work"
else
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
fi
cd "$work"
if [[ ! -f gt.h5 ]]; then
  echo "== generating 700 test frames (cam2 + Velodyne) and the ground-truth cache =="
  "$idvo" -q synth --out raw --drives 4 --test-drives 4 --frames 175 --test-frames 175 \
    --sensors cam2,velodyne > /dev/null
  /usr/bin/python3 - <<'PY'
import numpy as np
r = np.random.default_rng(0)
coarse = r.uniform(2, 60, (700, 16, 52)).astype(np.float32)
fine = r.uniform(0.9, 1.1, (700, 128, 416)).astype(np.float32)
np.save("pred.npy", (np.repeat(np.repeat(coarse, 8, 1), 8, 2) * fine).astype(np.float32))
PY
  "$idvo" evaluate depth --data raw --pred pred.npy --export-gt gt.h5 > /dev/null
fi
sync

run() {  # NAME COMMAND...: appends "seconds rss_kib" to NAME.times
  local name="$1"
  shift
  /usr/bin/time -f "%e %M" -o "$name.time" "$@" > "$name.out" 2> "$name.err" ||
    { cat "$name.err"; exit 1; }
  cat "$name.time" >> "$name.times"
}
rm -f ./*.times
for ((i = 0; i < repeats; i++)); do
  rm -f idvo.json
  run idvo "$idvo" evaluate depth --gt-cache gt.h5 --pred pred.npy --json idvo.json
  run sparse /usr/bin/python3 "$root/bench/depth_numpy.py" gt.h5 pred.npy --sparse
  if ((i < (repeats < 3 ? repeats : 3))); then
    run dense /usr/bin/python3 "$root/bench/depth_numpy.py" gt.h5 pred.npy
  fi
done
/usr/bin/python3 - <<'PY'
import json, statistics
def load(name):
    rows = [line.split() for line in open(name + ".times")]
    return statistics.median(float(r[0]) for r in rows), max(int(r[1]) for r in rows) / 1024, len(rows)
idvo = json.load(open("idvo.json"))["metrics"]
keys = ["abs_rel", "sq_rel", "rmse", "rmse_log", "a1", "a2", "a3"]
base, base_rss, n = load("idvo")
print(f"| work (700 images, cached truth) | runs | median s | peak RSS MB | / idvo | max metric diff |")
print("|---|---:|---:|---:|---:|---:|")
print(f"| idvo evaluate depth | {n} | {base:.3f} | {base_rss:.0f} | 1.00 | — |")
for name, label in [("sparse", "NumPy, sampled at the truth"), ("dense", "NumPy, whole resize (published loops)")]:
    t, rss, n = load(name)
    peer = json.loads(open(name + ".out").read())
    diff = max(abs(peer[k] - idvo[k]) / max(abs(idvo[k]), 1e-300) for k in keys)
    print(f"| {label} | {n} | {t:.3f} | {rss:.0f} | {t / base:.1f} | {diff:.1e} (relative) |")
print()
print("idvo:  " + " ".join(f"{k} {idvo[k]:.10g}" for k in keys))
print("numpy: " + " ".join(f"{k} {json.loads(open('sparse.out').read())[k]:.10g}" for k in keys))
PY
