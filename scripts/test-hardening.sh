#!/usr/bin/env bash
# Hardening checks (issue 8; docs/HARDENING.md):
#  1. ASan + UBSan build (build-asan, -DROCKSWEEP_SANITIZE=ON, -O1) running the fast test subset:
#     every unit test and the hardening tests (fault injection, corrupt stores, hostile input, MPI).
#     The first build dominates the time (~20 min on 2 cores); later runs are incremental.
#  2. libFuzzer harnesses (build-fuzz, clang, -DROCKSWEEP_FUZZ=ON), each for FUZZ_SECONDS
#     (default 45) from the seed corpora in fuzz/corpus/. A crash fails the script; its reproducer
#     is left in build-fuzz/findings/<harness>/.
# Env: FUZZ_SECONDS, JOBS (default 2), SKIP_ASAN=1, SKIP_FUZZ=1, ASAN_TESTS (ctest -R regex).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${JOBS:-2}
fuzz_seconds=${FUZZ_SECONDS:-45}

# Leaks in third-party one-time initialisation (Open MPI, HDF5) are not ours; everything else aborts.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

if [[ "${SKIP_ASAN:-0}" != 1 ]]; then
  echo "== ASan + UBSan build (build-asan)"
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROCKSWEEP_SANITIZE=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" >/dev/null
  # Fast subset: every unit-test executable and the hardening tests (which drive the sanitized
  # CLI through faults and hostile input). The long integration suites run in the ordinary build.
  cmake --build build-asan -j "$jobs" --target rocksweep engine_tests breakage_tests sweep_tests results_tests hardening_tests
  echo "== ASan + UBSan tests"
  (cd build-asan && ctest --output-on-failure -j "$jobs" --timeout 600 -L "unit|hardening" -R "${ASAN_TESTS:-.}")
fi

if [[ "${SKIP_FUZZ:-0}" != 1 ]]; then
  echo "== libFuzzer build (build-fuzz, clang)"
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROCKSWEEP_FUZZ=ON \
    -DROCKSWEEP_WERROR=OFF -DROCKSWEEP_BUILD_TESTS=OFF -DROCKSWEEP_ENABLE_MPI=OFF >/dev/null
  cmake --build build-fuzz -j "$jobs" --target fuzz_scene fuzz_sweep_spec fuzz_store
  status=0
  for h in scene sweep_spec store; do
    work="$root/build-fuzz/corpus/$h" findings="$root/build-fuzz/findings/$h"
    mkdir -p "$work" "$findings"
    max_len=8192
    [[ $h == store ]] && max_len=32768
    echo "== fuzz_$h for ${fuzz_seconds} s"
    # New inputs go to build-fuzz/corpus/<h>; fuzz/corpus/<h> (the seeds) is only read.
    if ! "$root/build-fuzz/fuzz/fuzz_$h" "$work" "$root/fuzz/corpus/$h" -max_total_time="$fuzz_seconds" -max_len=$max_len \
        -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$findings/" -print_final_stats=1 2>"$root/build-fuzz/fuzz_$h.log"; then
      echo "fuzz_$h: FINDING (reproducer in $findings/)"; tail -n 40 "$root/build-fuzz/fuzz_$h.log"; status=1
    fi
    grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+.*DONE" "$root/build-fuzz/fuzz_$h.log" || true
  done
  exit $status
fi
