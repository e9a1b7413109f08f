#!/usr/bin/env bash
# The whole test suite (README command 2; .ci/run runs it):
#  0. scripts/check-format.sh (clang-format, ~2 s);
#  1. every GoogleTest case of the Release build in build/ under ctest (extra args go to this ctest);
#  1b. scripts/test-slurm.sh: sweeps as Slurm batches on a single-node Slurm it starts itself
#     (ROCKSWEEP_SKIP_SLURM=1 skips it);
#  2. scripts/test-hardening.sh: one clang tree (ASan + UBSan + fuzzer coverage) running the unit and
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
echo "== Release tests (build)"
time (cd "$root/build" && ctest --output-on-failure -j "$(nproc)" "$@")
if [[ "${ROCKSWEEP_SKIP_SLURM:-0}" != 1 ]]; then
  echo "== Slurm batches (scripts/test-slurm.sh)"
  time bash "$root/scripts/test-slurm.sh"
fi
if [[ "${ROCKSWEEP_SKIP_HARDENING:-0}" == 1 ]]; then
  echo "== hardening skipped (ROCKSWEEP_SKIP_HARDENING=1)"
  exit 0
fi
time ASAN_LABELS=${ASAN_LABELS:-unit|hardening} FUZZ_SECONDS=${FUZZ_SECONDS:-10} bash "$root/scripts/test-hardening.sh"
