#!/usr/bin/env bash
# One training step side by side in one run (issue: faster than the tools people use today):
#   sfmlearner   idvo's `--preset sfmlearner` step (DispNet + its snippet pose/mask network,
#                3 frames, L1 + explainability + smoothness, Adam), bench/train_step_bench.cc
#   peer         SfmLearner-Pytorch's DispNetS + PoseExpNet step (bench/sfmlearner_step.py),
#                the same weights, the same tensor sizes, torch.set_num_threads(2)
#   idvo         the full iDVO step (5 frames, every loss of the paper) at full width
# all at batch 4, 416x128, on random tensors, interleaved ROUNDS times (default 3; each run
# times 3 steps after a warm-up one); prints the medians, the peak RSS and the ratios.
# idvo's binaries run with glibc's huge-page heap as `idvo train` does (cli/handover.h); the
# peer runs as its users run it, and once more with the same heap for the record.
#   SFM_REPO=<clone or bare mirror of ClementPinard/SfmLearner-Pytorch> \
#     bench/train_step_peers.sh [BUILD_DIR]
# The peer is exported into a temporary folder outside the repository (never committed).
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
huge="glibc.malloc.hugetlb=1"
size=(--batch 4 --width 416 --height 128 --iterations 3)
for ((i = 0; i < rounds; i++)); do
  GLIBC_TUNABLES=$huge "$bench" step --preset sfmlearner --size full "${size[@]}" >> "$peers/sfmlearner.jsonl"
  /usr/bin/python3 "$root/bench/sfmlearner_step.py" "$peers" "${size[@]}" >> "$peers/peer.jsonl"
  GLIBC_TUNABLES=$huge "$bench" step --preset idvo --size full "${size[@]}" >> "$peers/idvo.jsonl"
  GLIBC_TUNABLES=$huge /usr/bin/python3 "$root/bench/sfmlearner_step.py" "$peers" "${size[@]}" \
    >> "$peers/peer_huge.jsonl"
done
/usr/bin/python3 - "$peers" <<'PY'
import json, statistics, sys
d = sys.argv[1]
def load(name, key):
    rows = [json.loads(line) for line in open(f"{d}/{name}.jsonl")]
    return statistics.median(r[key] for r in rows), max(r["peak_rss_mb"] for r in rows), len(rows)
sfm, sfm_rss, n = load("sfmlearner", "seconds_per_iteration")
peer, peer_rss, _ = load("peer", "median_s")
peer_huge, peer_huge_rss, _ = load("peer_huge", "median_s")
full, full_rss, _ = load("idvo", "seconds_per_iteration")
print(f"| step (batch 4, 416x128, 2 threads; median of {n} runs x 3 steps) | s | peak RSS MB | ratio |")
print("|---|---:|---:|---:|")
print(f"| idvo --preset sfmlearner, 3 frames | {sfm:.3f} | {sfm_rss:.0f} | {sfm / peer:.2f}x the peer |")
print(f"| SfmLearner-Pytorch DispNetS + PoseExpNet, 3 frames | {peer:.3f} | {peer_rss:.0f} | 1.00 |")
print(f"| the peer with the huge-page heap | {peer_huge:.3f} | {peer_huge_rss:.0f} | {peer_huge / peer:.2f}x the peer |")
print(f"| idvo full iDVO, 5 frames | {full:.3f} | {full_rss:.0f} | {full / sfm:.2f}x idvo sfmlearner |")
PY
