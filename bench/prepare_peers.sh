#!/usr/bin/env bash
# `idvo prepare` against SfmLearner-Pytorch's data/prepare_train_data.py on the same generated
# drives, side by side in one run: 2 drives x 300 frames, cameras 02 and 03 (1200 PNGs at
# 1242x375), to 416x128.
#   idvo   `idvo prepare` (PNG decode, resize, DIS optical flow on every frame pair to find the
#          static frames, augmentation-free 416x128 frames into one HDF5 store)
#   peer   prepare_train_data.py --dataset-format kitti_raw with 2 processes (--num-threads 2),
#          its static frames given as the generator's list (it runs no flow), JPEG per frame
# Each is run ROUNDS times (default 3), interleaved; prints the median wall time, input frames
# per second, the peak RSS (of the process tree: the peer's workers are summed at their peaks,
# an upper bound) and the ratio.
#   SFM_REPO=<clone or bare mirror of ClementPinard/SfmLearner-Pytorch> \
#     bench/prepare_peers.sh [BUILD_DIR]
# The peer runs with Debian's python3-numpy, -scipy, -skimage, -imageio, -pebble, -path and
# -tqdm, exported into a temporary folder outside the repository (never committed); numpy 1.24
# removed np.int, which its loader uses, so the bench gives it back (np.int = int) for the peer.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
rounds="${ROUNDS:-3}"
idvo="$build/cli/idvo"
: "${SFM_REPO:?set SFM_REPO to a git clone (or bare mirror) of ClementPinard/SfmLearner-Pytorch}"
work="$(mktemp -d /tmp/idvo-peers-XXXXXX)"
trap 'rm -rf "$work"' EXIT
source "$root/bench/peers.sh"
export_peer "$SFM_REPO" "$work" data
# The peer's loader lists five date folders and skips none: give it the missing ones, empty.
cat > "$work/sitecustomize.py" <<'PY'
import numpy
numpy.int = int  # removed in numpy 1.24; the peer's kitti_raw_loader still calls np.int
PY

echo "== generating 2 drives x 300 frames, cameras 02 and 03 (1200 PNGs at 1242x375) =="
"$idvo" -q synth --out "$work/raw" --drives 2 --test-drives 0 --frames 300 --sensors cam2,cam3 \
  --stop-interval 15 > /dev/null
mkdir -p "$work/peer_raw"
for date in 2011_09_26 2011_09_28 2011_09_29 2011_09_30 2011_10_03; do
  if [[ -d "$work/raw/$date" ]]; then ln -s "$work/raw/$date" "$work/peer_raw/$date"; else mkdir "$work/peer_raw/$date"; fi
done
frames=1200
sync

: > "$work/idvo.times"
: > "$work/peer.times"
for ((i = 0; i < rounds; i++)); do
  rm -rf "$work/store.h5" "$work/store.h5.frames.csv" "$work/dump"
  /usr/bin/time -f "%e %M" -o "$work/t" "$idvo" -q prepare --raw "$work/raw" --out "$work/store.h5" \
    --width 416 --height 128 > /dev/null
  cat "$work/t" >> "$work/idvo.times"
  # The peer's peak: GNU time reports its largest single process; the sum over its main process
  # and its two pool workers is sampled every 0.2 s.
  (cd "$work/data" && PYTHONPATH="$work" /usr/bin/time -f "%e %M" -o "$work/t" /usr/bin/python3 \
    prepare_train_data.py "$work/peer_raw" --dataset-format kitti_raw --dump-root "$work/dump" \
    --width 416 --height 128 --num-threads 2 --static-frames "$work/raw/static_frames.txt" \
    > "$work/peer.log" 2>&1) &
  peer=$!
  peak=0
  while kill -0 "$peer" 2> /dev/null; do
    total=$(pgrep -f "prepare_train_data.py $work" | xargs -r ps -o rss= -p 2> /dev/null |
      awk '{s += $1} END {print s + 0}')
    ((total > peak)) && peak=$total
    sleep 0.2
  done
  wait "$peer" || { cat "$work/peer.log"; exit 1; }
  read -r wall rss < "$work/t"
  echo "$wall $rss $peak" >> "$work/peer.times"
done
kept_peer=$(find "$work/dump" -name '*.jpg' | wc -l)
kept_idvo=$(/usr/bin/python3 -c "import h5py,sys; f=h5py.File(sys.argv[1], 'r'); \
print(sum(f['shots'][s]['frames'].shape[0] for s in f['shots']))" "$work/store.h5")
/usr/bin/python3 - "$work" "$frames" "$kept_idvo" "$kept_peer" <<'PY'
import statistics, sys
d, frames, kept_idvo, kept_peer = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
idvo = [l.split() for l in open(f"{d}/idvo.times")]
peer = [l.split() for l in open(f"{d}/peer.times")]
ti = statistics.median(float(r[0]) for r in idvo)
tp = statistics.median(float(r[0]) for r in peer)
print(f"| prepare, 1200 PNGs at 1242x375 -> 416x128 (median of {len(idvo)}) | wall s | input frames/s | peak RSS MB | frames kept |")
print("|---|---:|---:|---:|---:|")
print(f"| idvo prepare (DIS flow finds the static frames) | {ti:.2f} | {frames / ti:.1f} | {max(int(r[1]) for r in idvo) / 1024:.0f} | {kept_idvo} |")
print(f"| SfmLearner-Pytorch prepare_train_data.py, 2 processes (given the static list) | {tp:.2f} | {frames / tp:.1f} | {max(int(r[1]) for r in peer) / 1024:.0f} per process, {max(int(r[2]) for r in peer) / 1024:.0f} sampled over the tree | {kept_peer} |")
print(f"\nidvo: {tp / ti:.2f}x the peer's frames per second")
PY
