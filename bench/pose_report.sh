#!/usr/bin/env bash
# Times the full pose report (snippet ATE, APE, RPE, KITTI t_rel/r_rel, smoothness; Markdown,
# JSON and CSV) on KITTI odometry 00 (4541 poses, ORB-SLAM2 against ground truth):
#  1. in-process with Google Benchmark (each stage and the whole report);
#  2. the `idvo` command end to end with /usr/bin/time -v (median wall of 20 runs, peak RSS);
#  3. peak RSS for the trajectory chained 1x, 4x and 16x, to show memory linear in length.
# Needs a build (scripts/build.sh) and ../shared/data (or IDVO_SHARED_DATA).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${IDVO_BUILD_DIR:-$root/build}"
data="${IDVO_SHARED_DATA:-$root/../shared/data}"
idvo="$build/cli/idvo"
gt="$data/kitti/odometry/poses/00.txt"
pred="$data/trajectories/kitti_00/KITTI_00_ORB.txt"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "== 1. in-process (Google Benchmark) =="
"$build/bench/idvo_bench_pose_report" --benchmark_min_time=0.5

echo
echo "== 2. idvo evaluate pose end to end (process start, parsing, all metrics, JSON + CSV) =="
walls=()
for i in $(seq 1 20); do
  /usr/bin/time -f "%e %M" -o "$tmp/time.txt" "$idvo" -q evaluate pose --gt "$gt" --pred "$pred" \
    --json "$tmp/m.json" --csv-dir "$tmp/csv" --force > /dev/null
  walls+=("$(cut -d' ' -f1 "$tmp/time.txt")")
  rss="$(cut -d' ' -f2 "$tmp/time.txt")"
done
median="$(printf '%s\n' "${walls[@]}" | sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')"
echo "median wall over 20 runs: ${median} s (target < 0.050 s); peak RSS ${rss} KiB"

echo
echo "== 3. memory against trajectory length =="
printf "%8s %10s %10s %12s\n" poses wall_s rss_KiB KiB_per_pose
for k in 1 4 16; do
  "$build/bench/idvo_tile_trajectory" "$gt" "$k" "$tmp/gt_$k.txt"
  "$build/bench/idvo_tile_trajectory" "$pred" "$k" "$tmp/pred_$k.txt"
  /usr/bin/time -f "%e %M" -o "$tmp/time.txt" "$idvo" -q evaluate pose --gt "$tmp/gt_$k.txt" \
    --pred "$tmp/pred_$k.txt" --json "$tmp/m$k.json" --csv-dir "$tmp/csv$k" > /dev/null
  read -r wall rss < "$tmp/time.txt"
  n=$((4541 * k))
  printf "%8d %10s %10s %12.3f\n" "$n" "$wall" "$rss" "$(echo "$rss / $n" | bc -l)"
done
