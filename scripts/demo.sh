#!/usr/bin/env bash
# The main job on its embedded default: installs, builds, then runs the whole iDVO pipeline on
# generated KITTI-layout data (scripts/pipeline.sh: synth -> prepare -> train with the CPU
# preset, about ten minutes on 2 cores -> infer on held-out sequences -> evaluate) and prints
# the pose and depth tables next to the mean-odometry, untrained and constant-depth
# baselines. Everything is written under build/demo/ (IDVO_DEMO_DIR overrides it).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh" > /dev/null
build="${IDVO_BUILD_DIR:-$root/build}"
export IDVO="$build/cli/idvo"
out="${IDVO_DEMO_DIR:-$build/demo}"
rm -rf "$out"
start=$(date +%s)
bash "$root/scripts/pipeline.sh" "$out" "$@"
echo
echo "demo: finished in $(( $(date +%s) - start )) s; data, run folder and JSON under $out"
