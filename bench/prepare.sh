#!/usr/bin/env bash
# Measures `idvo prepare` on generated drives at KITTI's 1242x375 (PNG sources):
#  1. input frames per second from PNGs to the finished store, flow included, for DIS and
#     Farneback (/usr/bin/time: wall and peak memory);
#  2. precision and recall of the static-frame decisions against the generator's stops, for a
#     range of thresholds (from the per-frame report), for both flow methods;
#  3. the frame encoding choice: raw + deflate against PNG and JPEG (size and decode time).
# Needs a build (scripts/build.sh) and python3 (standard library only).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${IDVO_BUILD_DIR:-$root/build}"
idvo="$build/cli/idvo"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "== generating 2 drives x 300 frames, cameras 02 and 03 (1200 PNGs) =="
"$idvo" -q synth --out "$tmp/raw" --drives 2 --test-drives 0 --frames 300 --sensors cam2,cam3 --stop-interval 15 >/dev/null

for method in dis farneback; do
  echo
  echo "== prepare with $method =="
  /usr/bin/time -f "%e %M" -o "$tmp/time.txt" "$idvo" -q prepare --raw "$tmp/raw" --out "$tmp/$method.h5" \
    --flow "$method" --static-truth "$tmp/raw/static_frames.txt"
  read -r wall rss < "$tmp/time.txt"
  echo "wall ${wall} s: $(echo "1200 / $wall" | bc -l | cut -c1-5) input frames/s (target >= 60); peak RSS ${rss} KiB"
  python3 - "$tmp/$method.h5.frames.csv" "$tmp/raw/static_frames.txt" <<'PY'
import csv, sys
truth = {(l.split()[1], int(l.split()[2])) for l in open(sys.argv[2]) if l.strip()}
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["flow_px"]]
print("threshold (px per 416 px) | precision | recall")
for t in [0.01, 0.02, 0.05, 0.1, 0.2, 0.5]:
    removed = [(r["drive"], int(r["frame"])) in truth for r in rows if float(r["flow_px"]) < t]
    tp = sum(removed); fp = len(removed) - tp
    fn = sum(1 for r in rows if float(r["flow_px"]) >= t and (r["drive"], int(r["frame"])) in truth)
    p = tp / (tp + fp) if tp + fp else float("nan"); rc = tp / (tp + fn) if tp + fn else float("nan")
    print(f"{t:>25} | {p:9.3f} | {rc:6.3f}")
PY
done

echo
echo "== frame encoding: raw + deflate (levels 1, 3, 6), PNG, JPEG 95 =="
"$build/bench/idvo_bench_store" 2>&1 | grep -E "^BM_"
