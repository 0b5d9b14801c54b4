#!/usr/bin/env bash
# `idvo evaluate pose` as a whole process on KITTI 00 (4541 poses, ORB-SLAM2), all five
# metric families, against the KITTI devkit's t_rel/r_rel alone and evo's APE + RPE, each a
# whole process, interleaved in one run (medians of --repeats); then the start-up of every
# subcommand (`--help`).
#   DEVKIT_REPO=<clone of mylxiaoyi/kitti_devkit> EVO_REPO=<clone of MichaelGrupp/evo> \
#     bench/evaluate_pose_peers.sh [BUILD_DIR] [REPEATS]
# The peers are exported into a temporary folder outside the repository (never committed):
# the devkit's cpp/evaluate_odometry.cpp is built with -O3 and a minimal driver (its
# loadPoses + calcSequenceErrors, the mean of the segment errors: no plots, no files); evo runs
# its evo.core library from a small script with Debian's numpy and scipy.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
repeats="${2:-11}"
data="${IDVO_SHARED_DATA:-$root/../shared/data}"
: "${DEVKIT_REPO:?set DEVKIT_REPO to a git clone (or bare mirror) of mylxiaoyi/kitti_devkit}"
peers="$(mktemp -d /tmp/idvo-peers-XXXXXX)"
trap 'rm -rf "$peers"' EXIT
gt="$data/kitti/odometry/poses/00.txt"
est="$data/trajectories/kitti_00/KITTI_00_ORB.txt"

source "$root/bench/peers.sh"
export_peer "$DEVKIT_REPO" "$peers" cpp
cat > "$peers/cpp/driver.cpp" <<'CPP'
// t_rel / r_rel of one sequence with the devkit's own functions (evaluate_odometry.cpp).
#define main devkit_main
#include "evaluate_odometry.cpp"
#undef main
int main(int argc, char** argv) {
  std::vector<Matrix> gt = loadPoses(argv[1]), est = loadPoses(argv[2]);
  std::vector<errors> err = calcSequenceErrors(gt, est);
  double t = 0, r = 0;
  for (const errors& e : err) { t += e.t_err; r += e.r_err; }
  std::printf("segments %zu t_rel %.4f %% r_rel %.4f deg/100m\n", err.size(),
              100.0 * t / err.size(), 100.0 * r / err.size() * 180.0 / M_PI);
  return 0;
}
CPP
g++ -O3 -w -o "$peers/devkit" "$peers/cpp/driver.cpp" "$peers/cpp/matrix.cpp"

evo_cmd=()
if [ -n "${EVO_REPO:-}" ] && /usr/bin/python3 -c "import scipy" 2>/dev/null; then
  export_peer "$EVO_REPO" "$peers" evo
  cat > "$peers/evo_ape_rpe.py" <<'PY'
import sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from evo.core import metrics, trajectory
from evo.core.units import Unit
def poses(path):
    rows = np.loadtxt(path)
    p = np.tile(np.eye(4), (len(rows), 1, 1)); p[:, :3, :] = rows.reshape(-1, 3, 4)
    return list(p)
ref, est = trajectory.PosePath3D(poses_se3=poses(sys.argv[2])), poses(sys.argv[3])
for align, scale in ((False, False), (True, False), (True, True)):
    e = trajectory.PosePath3D(poses_se3=est)
    if align: e.align(ref, correct_scale=scale)
    ape = metrics.APE(metrics.PoseRelation.translation_part); ape.process_data((ref, e))
    print("ape", align, scale, ape.get_statistic(metrics.StatisticsType.rmse))
for delta, unit in ((1, Unit.frames), (100, Unit.meters)):
    e = trajectory.PosePath3D(poses_se3=est); e.align(ref, correct_scale=True)
    rpe = metrics.RPE(metrics.PoseRelation.translation_part, delta=delta, delta_unit=unit)
    rpe.process_data((ref, e)); print("rpe", delta, rpe.get_statistic(metrics.StatisticsType.rmse))
PY
  evo_cmd=(/usr/bin/python3 "$peers/evo_ape_rpe.py" "$peers" "$gt" "$est")
fi

echo "devkit: $("$peers/devkit" "$gt" "$est")"
"$build/cli/idvo" -q evaluate pose --gt "$gt" --pred "$est" --json "$peers/idvo.json" > /dev/null
/usr/bin/python3 -c "import json, sys; k = json.load(open(sys.argv[1]))['sequences'][0]['kitti']; print(f\"idvo:   segments {k['segments']} t_rel {k['t_rel_pct']:.4f} % r_rel {k['r_rel_deg_per_100m']:.4f} deg/100m\")" "$peers/idvo.json"
BUILD="$build" GT="$gt" EST="$est" DEVKIT="$peers/devkit" REPEATS="$repeats" \
  /usr/bin/python3 - "${evo_cmd[@]}" <<'PY'
import os, statistics, subprocess, sys, time
def run(cmd):
    t = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t
b, gt, est = os.environ["BUILD"], os.environ["GT"], os.environ["EST"]
cmds = {
    "idvo evaluate pose (5 families)": [f"{b}/cli/idvo", "evaluate", "pose", "--gt", gt, "--pred", est],
    "devkit t_rel/r_rel alone": [os.environ["DEVKIT"], gt, est],
}
if len(sys.argv) > 1:
    cmds["evo.core APE x3 + RPE x2"] = sys.argv[1:]
times = {k: [] for k in cmds}
for _ in range(int(os.environ["REPEATS"])):
    for k, c in cmds.items():
        times[k].append(run(c))
med = {k: statistics.median(v) for k, v in times.items()}
idvo = med["idvo evaluate pose (5 families)"]
print("| whole process | median | against idvo |")
print("|---|---|---|")
for k, v in med.items():
    print(f"| {k} | {v * 1e3:.1f} ms | {v / idvo:.2f}x |")
print()
print("| start-up (`--help`) | idvo | median |")
print("|---|---|---|")
for sub in ["", "evaluate pose", "evaluate batch", "evaluate depth", "evaluate presets",
            "synth", "prepare", "inspect", "report", "version", "train", "infer"]:
    cmd = [f"{b}/cli/idvo", *sub.split(), "--help"] if sub else [f"{b}/cli/idvo", "--help"]
    v = statistics.median(run(cmd) for _ in range(int(os.environ["REPEATS"])))
    runs_in = ("idvo-model" if sub in ("train", "infer") else
               "idvo" if sub in ("", "evaluate pose", "evaluate batch", "version") else "idvo-data")
    print(f"| idvo {sub or ''} --help | {runs_in} | {v * 1e3:.1f} ms |")
PY
