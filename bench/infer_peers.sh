#!/usr/bin/env bash
# Inference on the CPU side by side in one run, full width at 416x128, eval mode, no gradients:
#   idvo   DispNet images/s (batch 4), the pose network's windows/s (batch 4 windows of 5
#          frames), and its two readings of a 101-frame sequence: the carried pass (the full
#          trajectory, frames/s) and every cold 5-frame snippet (snippets/s), which encode each
#          frame pair once and share it (model/readout.h), bench/train_step_bench.cc `infer`
#   peer   SfmLearner-Pytorch's DispNetS forward (batch 4) and PoseExpNet forward (batch 4
#          windows of 3 frames), torch.set_num_threads(2), bench/sfmlearner_step.py --infer
# Interleaved ROUNDS times (default 3); prints the medians and the ratios, and the cost of the
# full-trajectory pose run of a 4541-frame sequence (KITTI 00's length) from the carried rate.
#   SFM_REPO=<clone or bare mirror of ClementPinard/SfmLearner-Pytorch> \
#     bench/infer_peers.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
rounds="${ROUNDS:-3}"
bench="$build/bench/idvo_bench_train_step"
: "${SFM_REPO:?set SFM_REPO to a git clone (or bare mirror) of ClementPinard/SfmLearner-Pytorch}"
peers="$(mktemp -d /tmp/idvo-peers-XXXXXX)"
trap 'rm -rf "$peers"' EXIT
source "$root/bench/peers.sh"
export_peer "$SFM_REPO" "$peers" models loss_functions.py inverse_warp.py
for ((i = 0; i < rounds; i++)); do
  GLIBC_TUNABLES=glibc.malloc.hugetlb=1 "$bench" infer --preset idvo --size full --batch 4 \
    --width 416 --height 128 >> "$peers/idvo.jsonl"
  /usr/bin/python3 "$root/bench/sfmlearner_step.py" "$peers" --infer --batch 4 --width 416 \
    --height 128 >> "$peers/peer.jsonl"
done
/usr/bin/python3 - "$peers" <<'PY'
import json, statistics, sys
d = sys.argv[1]
idvo = [json.loads(l) for l in open(f"{d}/idvo.jsonl")]
peer = [json.loads(l) for l in open(f"{d}/peer.jsonl")]
m = lambda rows, k: statistics.median(r[k] for r in rows)
n = len(idvo)
print(f"| inference, CPU, 416x128, 2 threads (median of {n}) | idvo | SfmLearner-Pytorch | ratio |")
print("|---|---:|---:|---:|")
print(f"| depth images/s (DispNet, batch 4) | {m(idvo, 'depth_images_per_s'):.2f} | {m(peer, 'depth_images_per_s'):.2f} | {m(idvo, 'depth_images_per_s') / m(peer, 'depth_images_per_s'):.1f}x |")
print(f"| pose windows/s (batch 4; idvo 5 frames, the peer 3) | {m(idvo, 'pose_windows_per_s'):.2f} | {m(peer, 'pose_windows_per_s'):.2f} | {m(idvo, 'pose_windows_per_s') / m(peer, 'pose_windows_per_s'):.1f}x |")
carried = m(idvo, "carried_frames_per_s")
print(f"| full trajectory, carried pass (frames/s) | {carried:.1f} | | |")
print(f"| every cold 5-frame snippet (snippets/s) | {m(idvo, 'cold_snippets_per_s'):.1f} | | |")
print(f"| peak RSS MB | {max(r['peak_rss_mb'] for r in idvo):.0f} | {max(r['peak_rss_mb'] for r in peer):.0f} | |")
print(f"\nfull-trajectory pose run of 4541 frames at the carried rate: {4541 / carried:.0f} s "
      f"(plain; twice that with --mirror-readout)")
PY
