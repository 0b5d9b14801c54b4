#!/usr/bin/env bash
# idvo.evaluate_pose from Python against evo's core library (APE + RPE) on KITTI 00 with
# ORB-SLAM2's estimate, the same arrays, one run (bench/python_pose.py).
#   EVO_REPO=<a clone or mirror of MichaelGrupp/evo> bench/python_pose.sh [BUILD_DIR]
# evo is exported into a temporary folder outside the repository (never committed) and run
# with Debian's numpy and scipy (apt-get install python3-scipy).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
data="${IDVO_SHARED_DATA:-$root/../shared/data}"
: "${EVO_REPO:?set EVO_REPO to a git clone (or bare mirror) of MichaelGrupp/evo}"
/usr/bin/python3 -c "import scipy" 2>/dev/null || { echo "needs python3-scipy (apt-get install python3-scipy)"; exit 1; }
peers="$(mktemp -d /tmp/idvo-peers-XXXXXX)"
trap 'rm -rf "$peers"' EXIT
git_dir="$(git -C "$EVO_REPO" rev-parse --absolute-git-dir)"
git --git-dir="$git_dir" archive HEAD evo | tar -x -C "$peers"
# evo.tools.file_interface imports rosbags (not in Debian): a stub for the benchmark only.
mkdir -p "$peers/rosbags/rosbag1" "$peers/rosbags/rosbag2"
printf 'class Reader: pass\nclass Writer: pass\n' > "$peers/rosbags/rosbag1/__init__.py"
cp "$peers/rosbags/rosbag1/__init__.py" "$peers/rosbags/rosbag1/reader.py"
printf 'class Reader: pass\nclass Writer: pass\nclass StoragePlugin: MCAP = SQLITE3 = None\n' > "$peers/rosbags/rosbag2/__init__.py"
cp "$peers/rosbags/rosbag2/__init__.py" "$peers/rosbags/rosbag2/reader.py"
printf 'def get_typestore(*a): return None\nclass Stores: pass\n' > "$peers/rosbags/typesys.py"
touch "$peers/rosbags/__init__.py"
echo "evo at $(git --git-dir="$git_dir" log -1 --format='%h %s')"
PYTHONPATH="$build/python" /usr/bin/python3 "$root/bench/python_pose.py" "$peers" \
  "$data/kitti/odometry/poses/00.txt" "$data/trajectories/kitti_00/KITTI_00_ORB.txt" \
  "$data/kitti/odometry/sequences/00/times.txt" "${@:2}"
