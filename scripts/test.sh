#!/usr/bin/env bash
# The whole test suite (README command 2; .ci/run runs it):
#  0. scripts/check-format.sh (clang-format, ~2 s);
#  1. every GoogleTest case of the Release build in build/ under ctest (extra args go to this ctest);
#  1b. scripts/test-slurm.sh: sweeps as Slurm batches on a single-node Slurm it starts itself
#     (ROCKSWEEP_SKIP_SLURM=1 skips it);
#  2. scripts/test-hardening.sh: one clang tree (built beside step 1, see below) (ASan + UBSan + fuzzer coverage) running the unit and
#     hardening labels again, less the slow full-length runs it names (ASAN_LABELS=. and
#     ASAN_EXCLUDE= for everything; CI time: docs/HARDENING.md), then each of the three libFuzzer
#     harnesses for FUZZ_SECONDS (10 s here unless set).
# ROCKSWEEP_SKIP_HARDENING=1 runs step 1 only (a quick local check; CI runs both).
# Step 2 takes its settings from the environment: see scripts/test-hardening.sh.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
TIMEFORMAT='== %R s wall, %U s user + %S s sys CPU'  # printed after each step (bash `time`)
echo "== format (scripts/check-format.sh)"
time bash "$root/scripts/check-format.sh"
# The sanitized tree (step 2) is built at nice 19 beside the Release suite, in its own process
# group: it takes the CPU the suite leaves idle (its slow tail, waits) and yields the rest. It is
# paused during the Slurm step, whose time-limited batch must not speed up half way.
export ASAN_LABELS=${ASAN_LABELS:-unit|hardening} FUZZ_SECONDS=${FUZZ_SECONDS:-10}
hardening_build=
if [[ "${ROCKSWEEP_SKIP_HARDENING:-0}" != 1 ]]; then
  echo "== hardening build in the background (nice 19, log build-hardening/background-build.log)"
  mkdir -p "$root/build-hardening"
  set -m
  HARDENING_BUILD_ONLY=1 nice -n 19 bash "$root/scripts/test-hardening.sh" >"$root/build-hardening/background-build.log" 2>&1 &
  hardening_build=$!
  set +m
  trap '[[ -n "$hardening_build" ]] && kill -CONT -- -"$hardening_build" 2>/dev/null && kill -- -"$hardening_build" 2>/dev/null; true' EXIT
fi
echo "== Release tests (build)"
time (cd "$root/build" && ctest --output-on-failure -j "$(nproc)" "$@")
if [[ "${ROCKSWEEP_SKIP_SLURM:-0}" != 1 ]]; then
  [[ -n "$hardening_build" ]] && kill -STOP -- -"$hardening_build" 2>/dev/null || true
  echo "== Slurm batches (scripts/test-slurm.sh; the hardening build paused)"
  time bash "$root/scripts/test-slurm.sh"
  [[ -n "$hardening_build" ]] && kill -CONT -- -"$hardening_build" 2>/dev/null || true
fi
if [[ "${ROCKSWEEP_SKIP_HARDENING:-0}" == 1 ]]; then
  echo "== hardening skipped (ROCKSWEEP_SKIP_HARDENING=1)"
  exit 0
fi
echo "== waiting for the hardening build"
if ! time wait "$hardening_build"; then
  echo "hardening build: FAILED"; tail -n 60 "$root/build-hardening/background-build.log"; exit 1
fi
hardening_build=
grep -E "^== " "$root/build-hardening/background-build.log" || true
time bash "$root/scripts/test-hardening.sh"
