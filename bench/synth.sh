#!/usr/bin/env bash
# Times `idvo synth` at KITTI's 1242x375 on this machine:
#  1. per stage with Google Benchmark (one camera with depth, its ray casting through the screen
#     bins and through the world grid, the Velodyne scan, the PNG encodings, and a whole
#     frame: two cameras, scan and depth rendered in parallel, then also noised and encoded);
#  2. end to end: one drive of 50 frames with every sensor, PNGs and files written
#     (/usr/bin/time: wall per frame and peak memory).
# Needs a build (scripts/build.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${IDVO_BUILD_DIR:-$root/build}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "== 1. rendering stages (Google Benchmark) =="
"$build/bench/idvo_bench_synth" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true 2>&1 |
  grep -E "Benchmark|---|median"

echo
echo "== 2. idvo synth end to end: 1 drive x 50 frames, cam2 + cam3 + Velodyne + depth =="
/usr/bin/time -f "%e %M" -o "$tmp/time.txt" "$build/cli/idvo" -q synth --out "$tmp/out" --drives 1 \
  --test-drives 0 --frames 50 > /dev/null
read -r wall rss < "$tmp/time.txt"
size="$(du -sm "$tmp/out" | cut -f1)"
echo "wall ${wall} s: $(echo "$wall * 1000 / 50" | bc) ms per frame; peak RSS ${rss} KiB; ${size} MB written"
