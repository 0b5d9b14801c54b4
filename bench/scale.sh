#!/usr/bin/env bash
# idvo evaluate pose on generated TUM trajectories of 10^5, 10^6 (and, with FULL=1, 10^7)
# poses, every metric family: wall time and peak memory per size, to show that both grow
# linearly (no quadratic pass, no copy per pose). Prints a Markdown table.
# Usage: bench/scale.sh [BUILD_DIR]   (FULL=1 for 10^7 poses: about 1 GB of text per file)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
idvo="${1:-$root/build}/cli/idvo"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
sizes="100000 1000000"
[ "${FULL:-0}" = 1 ] && sizes="$sizes 10000000"
echo "| poses | wall (s) | peak memory (MB) | bytes per pose |"
echo "|---:|---:|---:|---:|"
for n in $sizes; do
  /usr/bin/python3 - "$work" "$n" <<'PY'
import math, sys
work, n = sys.argv[1], int(sys.argv[2])
with open(f"{work}/gt.txt", "w") as g, open(f"{work}/pred.txt", "w") as p:
    for i in range(n):
        t, x, y = i * 0.1, i * 1.0, 5 * math.sin(i * 0.001)
        g.write(f"{t:.6f} {x:.6f} {y:.6f} 0 0 0 0 1\n")
        p.write(f"{t:.6f} {x + 0.01 * math.sin(i):.6f} {y:.6f} 0 0 0 0 1\n")
PY
  /usr/bin/time -f "%e %M" -o "$work/time" "$idvo" -q evaluate pose --gt "$work/gt.txt" \
    --pred "$work/pred.txt" --format tum > /dev/null
  read -r wall kb < "$work/time"
  echo "| $n | $wall | $(( kb / 1024 )) | $(( kb * 1024 / n )) |"
done
