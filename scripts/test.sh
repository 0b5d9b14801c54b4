#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs the dependencies, builds,
# runs every test (unit, real-data on ../shared/data when present, end-to-end, package).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
start=$(date +%s)
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
build="${IDVO_BUILD_DIR:-$root/build}"
# The browser test must run here, not skip: chromium is one of the dependencies above.
IDVO_REQUIRE_BROWSER=1 ctest --test-dir "$build" -j 2 --output-on-failure --timeout 900
echo "test.sh: all tests passed in $(( $(date +%s) - start )) s"
