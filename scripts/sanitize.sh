#!/usr/bin/env bash
# The whole suite under AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/, Debug
# info, -O1): any report stops the test that raised it (halt_on_error), so ctest's verdict is
# the sanitizers' verdict. LibTorch's own code is not instrumented; what it needs is in
# scripts/lsan.supp and scripts/ubsan.supp, each entry
# with its reason.
# Usage: sanitize.sh [ctest arguments, e.g. -L evaluate]
# Environment: IDVO_ASAN_CMAKE_ARGS, extra configure arguments (-DIDVO_WITH_TORCH=OFF: the
# LibTorch-free libraries and their tests only, a third of the build).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${IDVO_ASAN_DIR:-$root/build-asan}"
export CCACHE_BASEDIR="$root"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DIDVO_SANITIZE=address,undefined -DCMAKE_CXX_FLAGS="-fno-sanitize-recover=undefined" \
  ${IDVO_ASAN_CMAKE_ARGS:-} >/dev/null
cmake --build "$build" -j 2
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0:exitcode=86${ASAN_EXTRA:+:$ASAN_EXTRA}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$root/scripts/ubsan.supp"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp"
start=$(date +%s)
ctest --test-dir "$build" -j 2 --output-on-failure --timeout 1800 "$@"
echo "sanitize.sh: ctest passed under address,undefined in $(( $(date +%s) - start )) s"
