#!/usr/bin/env bash
# Data-parallel training (issue: distributed training on c10d): on this machine, 1 worker x 2
# threads against 2 workers x 1 thread (Gloo over loopback) at the same global batch, for the
# CPU demo's network at 208x64 and the paper's full network at 416x128 (the idvo objective);
# iterations and windows per second, the time per step in all-reduces against the step, and
# the size of what is all-reduced per step (a ring all-reduce sends 2 (W-1)/W times it per
# worker); for 2 workers, one fused all-reduce after the backward (--dist-bucket-mb 0) against
# 25 MB buckets overlapped with it (the default; the time shown is then what the step waited).
#
# Usage: bench/distributed.sh  (environment: DIST_ITERATIONS, default 12 at 208x64 and 4 at
# full width; IDVO_BUILD_DIR)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${IDVO_BUILD_DIR:-$root/build}"
idvo="$build/cli/idvo-model"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

"$idvo" -q synth --out "$tmp/raw" --drives 4 --test-drives 0 --frames 60 --width 832 \
  --height 256 --sensors cam2,cam3 > /dev/null
for size in 208x64 416x128; do
  "$idvo" -q prepare --raw "$tmp/raw" --out "$tmp/store_$size.h5" --width "${size%x*}" \
    --height "${size#*x}" --window 5 > /dev/null
done

# run NAME STORE NETWORK ITERATIONS BATCH_PER_WORKER WORKERS THREADS [FLAGS...]
run() {
  local name="$1" store="$2" network="$3" iterations="$4" batch="$5" workers="$6" threads="$7"
  shift 7
  local launch=("$@")
  [ "$workers" -gt 1 ] && launch+=(--nproc-per-node "$workers")
  # The first iteration (allocation, warm caches) is left out: iterations 2.. are timed.
  "$idvo" -q train --store "$store" --run "$tmp/$name" --size "$network" \
    --iterations "$iterations" --batch "$batch" --threads "$threads" --validate-every 0 \
    --checkpoint-every 0 --log-every 1 --warmup 0 "${launch[@]}" > "$tmp/$name.out" 2> "$tmp/$name.err" \
    || { cat "$tmp/$name.err" >&2; exit 1; }
  /usr/bin/python3 - "$tmp/$name" "$tmp/$name.out" "$name" "$batch" "$workers" <<'EOF'
import csv, re, sys
run, out, name, batch, workers = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
rows = list(csv.DictReader(open(run + "/log.csv")))
elapsed = [float(r["elapsed_s"]) for r in rows]
steps = len(elapsed) - 1
seconds = (elapsed[-1] - elapsed[0]) / steps
text = open(out).read()
m = re.search(r"([0-9.e+-]+) ms per step in all-reduces of ([0-9.e+-]+) MB", text)
exchange = f"{float(m.group(1)):8.1f} ms all-reduce ({100 * float(m.group(1)) / 1000 / seconds:4.1f} % of the step), {float(m.group(2)):7.1f} MB per step" if m else "-"
print(f"{name:28s} {1 / seconds:7.3f} it/s {batch * workers / seconds:7.2f} windows/s  {seconds:7.3f} s/step  {exchange}")
EOF
}

echo "# 1 worker x 2 threads against 2 workers x 1 thread, global batch 4 (idvo objective)"
it="${DIST_ITERATIONS:-12}"
run cpu_1x2 "$tmp/store_208x64.h5" cpu "$it" 4 1 2
run cpu_2x1_fused "$tmp/store_208x64.h5" cpu "$it" 2 2 1 --dist-bucket-mb 0
run cpu_2x1_buckets "$tmp/store_208x64.h5" cpu "$it" 2 2 1
it="${DIST_ITERATIONS:-4}"
run full_1x2 "$tmp/store_416x128.h5" full "$it" 4 1 2
run full_2x1_fused "$tmp/store_416x128.h5" full "$it" 2 2 1 --dist-bucket-mb 0
run full_2x1_buckets "$tmp/store_416x128.h5" full "$it" 2 2 1
