#!/usr/bin/env bash
# The whole suite under AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/, Debug
# info, -O1): any report stops the test that raised it (halt_on_error), so ctest's verdict is
# the sanitizers' verdict. LibTorch's own code is not instrumented; what it needs is in
# scripts/lsan.supp and scripts/ubsan.supp, each entry
# with its reason.
# Usage: sanitize.sh [ctest arguments, e.g. -L evaluate]
# Environment:
#   IDVO_ASAN_CMAKE_ARGS  extra configure arguments (-DIDVO_WITH_TORCH=OFF: the LibTorch-free
#                         libraries and their tests only, a third of the build)
#   IDVO_SANITIZERS       the sanitizers (default address,undefined); "thread" builds
#                         build-tsan/ with ThreadSanitizer (suppressions: scripts/tsan.supp),
#                         for the stages that run on TBB: IDVO_SANITIZERS=thread
#                         IDVO_ASAN_CMAKE_ARGS=-DIDVO_WITH_TORCH=OFF sanitize.sh -L 'synth|dataset|evaluate_depth'
#   IDVO_ASAN_DIR         the build folder
#   IDVO_SANITIZE_TARGETS only these build targets (e.g. "idvo_synth_tests idvo_dataset_tests")
#   IDVO_SANITIZE_JOBS    build jobs (default 2)
#   IDVO_TSAN_TBB         with "thread": the folder of a ThreadSanitizer-built libtbb.so.12
#                         (scripts/tsan-tbb.sh), put first on LD_LIBRARY_PATH so that TSan sees
#                         the ordering inside TBB's scheduler; the suppressions are then
#                         scripts/tsan-tbb.supp (none for TBB's hand-overs) unless IDVO_TSAN_SUPP
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sanitizers="${IDVO_SANITIZERS:-address,undefined}"
export CCACHE_BASEDIR="$root"
if [[ "$sanitizers" == thread ]]; then
  build="${IDVO_ASAN_DIR:-$root/build-tsan}"
  flags=()
else
  build="${IDVO_ASAN_DIR:-$root/build-asan}"
  flags=(-DCMAKE_CXX_FLAGS="-fno-sanitize-recover=undefined")
fi
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DIDVO_SANITIZE="$sanitizers" "${flags[@]}" ${IDVO_ASAN_CMAKE_ARGS:-} >/dev/null
# shellcheck disable=SC2086
cmake --build "$build" -j "${IDVO_SANITIZE_JOBS:-2}" ${IDVO_SANITIZE_TARGETS:+--target $IDVO_SANITIZE_TARGETS}
# Tests whose timing depends on two processes keeping pace (tests/model/distributed_test.cc)
# scale their timeouts by this: the sanitizers slow the suite 3-5 times.
export IDVO_TEST_SLOWDOWN="${IDVO_TEST_SLOWDOWN:-5}"
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0:exitcode=86${ASAN_EXTRA:+:$ASAN_EXTRA}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$root/scripts/ubsan.supp"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp"
tsan_supp="$root/scripts/tsan.supp"
if [[ "$sanitizers" == thread && -n "${IDVO_TSAN_TBB:-}" ]]; then
  if [[ ! -f "$IDVO_TSAN_TBB/libtbb.so.12" ]]; then
    echo "sanitize.sh: IDVO_TSAN_TBB=$IDVO_TSAN_TBB has no libtbb.so.12 (build it with scripts/tsan-tbb.sh)" >&2
    exit 2
  fi
  export LD_LIBRARY_PATH="$IDVO_TSAN_TBB${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  tsan_supp="$root/scripts/tsan-tbb.supp"
  # The tests must load that library, not the system's.
  probe="$(find "$build/tests" -name 'idvo_*_tests' -type f -perm -u+x | head -1)"
  if [[ -n "$probe" ]] && ! ldd "$probe" | grep -q "libtbb.so.12 => $IDVO_TSAN_TBB"; then
    echo "sanitize.sh: $probe does not load $IDVO_TSAN_TBB/libtbb.so.12 (an RPATH?)" >&2
    exit 2
  fi
fi
export TSAN_OPTIONS="halt_on_error=1:exitcode=86:second_deadlock_stack=1:suppressions=${IDVO_TSAN_SUPP:-$tsan_supp}${TSAN_EXTRA:+:$TSAN_EXTRA}"
start=$(date +%s)
ctest --test-dir "$build" -j 2 --output-on-failure --timeout 1800 "$@"
echo "sanitize.sh: ctest passed under $sanitizers in $(( $(date +%s) - start )) s"
