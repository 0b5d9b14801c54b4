#!/usr/bin/env bash
# Times `idvo report` on KITTI odometry 00 (4541 poses) with ORB-SLAM2 and S-PTAM against the
# ground truth: the page alone and with every plot as PNG (median wall of 10 runs, peak RSS),
# and the sizes of what it writes. Needs a build (scripts/build.sh) and ../shared/data (or
# IDVO_SHARED_DATA).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${IDVO_BUILD_DIR:-$root/build}"
data="${IDVO_SHARED_DATA:-$root/../shared/data}"
idvo="$build/cli/idvo"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

for m in ORB SPTAM; do
  "$idvo" -q evaluate pose --gt "$data/kitti/odometry/poses/00.txt" \
    --pred "$data/trajectories/kitti_00/KITTI_00_$m.txt" --name 00 \
    --json "$tmp/$m.json" --csv-dir "$tmp/${m}_csv" > /dev/null
done

median_of_10() {  # command... ; prints "median_wall_s peak_rss_KiB"
  local walls=() rss=0
  for i in $(seq 1 10); do
    /usr/bin/time -f "%e %M" -o "$tmp/time.txt" "$@" > /dev/null
    walls+=("$(cut -d' ' -f1 "$tmp/time.txt")")
    rss="$(cut -d' ' -f2 "$tmp/time.txt")"
  done
  echo "$(printf '%s\n' "${walls[@]}" | sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}') $rss"
}

read -r wall rss < <(median_of_10 "$idvo" -q report --pose "ORB-SLAM2=$tmp/ORB.json" \
  --pose "S-PTAM=$tmp/SPTAM.json" -o "$tmp/report.html" --force)
echo "page only:      median wall ${wall} s, peak RSS ${rss} KiB, page $(( $(stat -c %s "$tmp/report.html") / 1024 )) KiB"
read -r wall rss < <(median_of_10 "$idvo" -q report --pose "ORB-SLAM2=$tmp/ORB.json" \
  --pose "S-PTAM=$tmp/SPTAM.json" -o "$tmp/report.html" --png-dir "$tmp/png" --force)
echo "page + 12 PNGs: median wall ${wall} s, peak RSS ${rss} KiB, PNGs $(( $(du -sk "$tmp/png" | cut -f1) )) KiB"
