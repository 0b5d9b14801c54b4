#!/usr/bin/env bash
# Fuzzes every reader (tests/fuzz, issue 17) with libFuzzer, ASan and UBSan.
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]
#
# Configures and builds build-fuzz/ with clang (-DIDVO_FUZZ=ON: every idvo library
# instrumented), then runs each target for SECONDS (default 60) on a copy of its seed corpus
# tests/fuzz/corpus/<name>/ (new inputs go to the scratch folder, never into the repository),
# with -timeout=1 (an input running over a second is a hang), -rss_limit_mb=2048 and -max_len.
# Prints a table (target, executions, coverage edges, crashes) and exits 1 if any target
# crashed, hung, leaked, ran out of memory or hit a sanitizer report; the reproducers are
# left in <scratch>/<target>/artifacts/. Seeds named crash-* / timeout-* / oom-* / leak-*
# (saved reproducers) are not fuzzed from; they are replayed first and counted as "known".
#
# Environment:
#   IDVO_FUZZ_TORCH=1        also build and run the checkpoint target (links LibTorch: slow)
#   IDVO_FUZZ_BUILD_DIR      build folder (default <root>/build-fuzz)
#   IDVO_FUZZ_SCRATCH        scratch folder: logs, corpora, reproducers (default
#                            $TMPDIR/idvo-fuzz-run.<pid>, kept)
#   IDVO_FUZZ_TMPDIR         the targets' per-input files (default /dev/shm/idvo-fuzz-run.<pid>)
#   IDVO_FUZZ_MAX_LEN        -max_len (default 65536; the targets ignore inputs above 1 MB)
#   IDVO_FUZZ_JOBS           build jobs (default 2)
#   IDVO_FUZZ_KEEP_GOING=1   go on after a crash, hang, leak or OOM (-fork=1 -ignore_crashes=1
#                            ...), collecting every reproducer instead of stopping at the first
#   IDVO_FUZZ_EXTRA          extra libFuzzer flags, e.g. "-dict=... -only_ascii=1"
#   IDVO_HDF5_PROBE_MS       the HDF5 metadata probe's limit (h5/h5.cc), default 300 here
#   IDVO_CHECKPOINT_PROBE_MS the checkpoint probe's limit (model/checkpoint.cc), default 600 here
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
build="${IDVO_FUZZ_BUILD_DIR:-$root/build-fuzz}"
scratch="${IDVO_FUZZ_SCRATCH:-${TMPDIR:-/tmp}/idvo-fuzz-run.$$}"
max_len="${IDVO_FUZZ_MAX_LEN:-65536}"
jobs="${IDVO_FUZZ_JOBS:-2}"
torch="${IDVO_FUZZ_TORCH:-0}"

all_targets=(trajectory snippets times relative_pose extrinsic npy manifest_json manifest_toml
             calib_raw calib_odometry oxts timestamps velodyne split_lists png json cli_config
             store store_validate depth_gt depth_pred)
if [[ "$torch" == 1 ]]; then all_targets+=(checkpoint); fi
if (( $# > 0 )); then targets=("$@"); else targets=("${all_targets[@]}"); fi

mkdir -p "$scratch"
export CCACHE_SLOPPINESS="${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
with_torch=OFF
[[ "$torch" == 1 ]] && with_torch=ON
# -O1 with line tables and without NDEBUG: the project's assertions stay on while fuzzing.
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DIDVO_FUZZ=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" \
  -DIDVO_BUILD_BENCH=OFF -DIDVO_WITH_TORCH="$with_torch" >"$scratch/configure.log" 2>&1 ||
  { cat "$scratch/configure.log"; exit 2; }
build_targets=()
for t in "${targets[@]}"; do build_targets+=("idvo_fuzz_$t"); done
[[ " ${targets[*]} " == *" checkpoint "* ]] && build_targets+=(idvo_fuzz_checkpoint_seed)
# Keep going past a target that does not build: it is reported as not built.
echo "building ${build_targets[*]} in $build (log: $scratch/build.log)"
if ! cmake --build "$build" -j "$jobs" --target "${build_targets[@]}" -- -k 0 \
    >"$scratch/build.log" 2>&1; then
  grep -E '^FAILED:|error:' "$scratch/build.log" | head -20 || true
fi

# The targets' per-process scratch files: in memory where possible (every input is written
# to a file; on a disk that costs a flush per input).
if [[ -z "${IDVO_FUZZ_TMPDIR:-}" ]]; then
  if [[ -d /dev/shm && -w /dev/shm ]]; then
    export TMPDIR="/dev/shm/idvo-fuzz-run.$$"
  else
    export TMPDIR="$scratch/tmp"
  fi
  mkdir -p "$TMPDIR"
  trap 'rm -rf "$TMPDIR"' EXIT  # ours: removed at the end
else
  export TMPDIR="$IDVO_FUZZ_TMPDIR"
  mkdir -p "$TMPDIR"
fi
keep_going=()
if [[ "${IDVO_FUZZ_KEEP_GOING:-0}" == 1 ]]; then
  keep_going=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
fi
# abort_on_error: a sanitizer report ends the process with SIGABRT, which is what h5/h5.cc's
# metadata probe (a child process) recognises as a crash (an exit status of 1 it does not).
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:symbolize=1}"
# libhdf5's own leaks on corrupted files (scripts/lsan.supp, each entry with its reason): without
# the suppressions the HDF5 targets stop at the first corrupted store, seconds in.
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/scripts/lsan.supp}"
# The HDF5 metadata probe's time limit (h5/h5.cc; 5 s by default): below -timeout=1 so that a
# file looping libhdf5 is refused in time rather than reported as a hang at every open.
export IDVO_HDF5_PROBE_MS="${IDVO_HDF5_PROBE_MS:-300}"
# The same for the checkpoint probe (LibTorch's reader in a child; 120 s by default).
export IDVO_CHECKPOINT_PROBE_MS="${IDVO_CHECKPOINT_PROBE_MS:-600}"
if symbolizer="$(command -v llvm-symbolizer)"; then export ASAN_SYMBOLIZER_PATH="$symbolizer"; fi

is_reproducer() { [[ "$(basename "$1")" =~ ^(crash|timeout|oom|leak|slow-unit)- ]]; }

status=0
rows=()
for t in "${targets[@]}"; do
  bin="$build/tests/fuzz/idvo_fuzz_$t"
  work="$scratch/$t"
  if [[ ! -x "$bin" ]]; then
    status=1
    rows+=("$(printf '%-15s %12s %8s %7s  %s' "$t" - - - "NOT BUILT (see the build errors above)")")
    echo "   ${rows[-1]}"
    continue
  fi
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts"
  target_asan="$ASAN_OPTIONS"
  if [[ "$t" == checkpoint ]]; then
    # A corrupted length asks LibTorch's unpickler for gigabytes. In the commands the probe's
    # address-space limit makes that a std::bad_alloc, refused as "claims far more data than it
    # holds"; under ASan (which reserves terabytes of shadow) the limit cannot work, so ASan's
    # allocator is told to fail the same way (new throws) instead of printing an OOM report.
    target_asan="$ASAN_OPTIONS:allocator_may_return_null=1:max_allocation_size_mb=1024"
  fi
  known=0
  known_list=()
  for seed in "$root/tests/fuzz/corpus/$t"/*; do
    [[ -f "$seed" ]] || continue
    if is_reproducer "$seed"; then
      # A saved reproducer: does it still fail?
      if ! ASAN_OPTIONS="$target_asan" "$bin" -timeout=1 -rss_limit_mb=2048 "$seed" >"$work/known-$(basename "$seed").log" 2>&1; then
        known=$((known + 1))
        known_list+=("$(basename "$seed")")
      fi
    else
      cp "$seed" "$work/corpus/"
    fi
  done
  if [[ "$t" == checkpoint ]]; then
    ASAN_OPTIONS=detect_leaks=0 "$build/tests/fuzz/idvo_fuzz_checkpoint_seed" "$work/corpus" --models
  fi
  echo "== $t: fuzzing ${seconds}s (log: $work/fuzz.log)"
  set +e
  # shellcheck disable=SC2086
  ASAN_OPTIONS="$target_asan" "$bin" "$work/corpus" -max_total_time="$seconds" -timeout=1 -rss_limit_mb=2048 \
    -max_len="$max_len" -artifact_prefix="$work/artifacts/" -print_final_stats=1 \
    "${keep_going[@]}" ${IDVO_FUZZ_EXTRA:-} >"$work/fuzz.log" 2>&1
  rc=$?
  set -e
  # The final stats (-print_final_stats), or in fork mode the last status line "#N: cov: ...".
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$work/fuzz.log" | tail -1 |
          awk '{print $2}' || true)
  if [[ -z "$execs" ]]; then
    execs=$(grep -oE '^#[0-9]+' "$work/fuzz.log" | tail -1 | tr -d '#' || true)
  fi
  cov=$(grep -oE 'cov: [0-9]+' "$work/fuzz.log" | tail -1 | awk '{print $2}' || true)
  # Each reproducer is run once more on its own: one that no longer fails is set aside in
  # artifacts/not-reproduced/. (A crash of libhdf5 in h5/h5.cc's metadata probe, a forked child,
  # is written out by the child's copy of libFuzzer although the target itself handled it.)
  artifacts=()
  set_aside=0
  for a in "$work/artifacts"/*; do
    [[ -f "$a" ]] || continue
    limit=5
    [[ "$(basename "$a")" == timeout-* ]] && limit=1
    if ASAN_OPTIONS="$target_asan" "$bin" -timeout="$limit" -rss_limit_mb=2048 "$a" >"$a.rerun.log" 2>&1; then
      mkdir -p "$work/artifacts/not-reproduced"
      mv "$a" "$a.rerun.log" "$work/artifacts/not-reproduced/"
      set_aside=$((set_aside + 1))
    else
      artifacts+=("$a")
    fi
  done
  result="ok"
  if (( set_aside > 0 )); then result="ok ($set_aside not reproduced on a rerun: $work/artifacts/not-reproduced)"; fi
  if (( ${#artifacts[@]} > 0 || (rc != 0 && set_aside == 0) )); then
    status=1
    log="$work/fuzz.log"
    (( ${#artifacts[@]} > 0 )) && log="${artifacts[0]}.rerun.log"
    what=$(grep -m1 -oE 'ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer): [^ ]+( [^ ]+)?|runtime error: .{0,80}|terminate called after throwing.{0,80}' "$log" || true)
    result="FAIL rc=$rc ${what:-see the log}: ${#artifacts[@]} reproducer(s) in $work/artifacts"
  fi
  if (( known > 0 )); then
    status=1
    result="$result; known reproducers still failing: ${known_list[*]}"
  fi
  rows+=("$(printf '%-15s %12s %8s %7s  %s' "$t" "${execs:-?}" "${cov:-?}" "${#artifacts[@]}" "$result")")
  echo "   ${rows[-1]}"
done

echo
echo "scripts/fuzz.sh: ${seconds}s per target, scratch $scratch"
printf '%-15s %12s %8s %7s  %s\n' target executions cov crashes result
for r in "${rows[@]}"; do echo "$r"; done
exit "$status"
