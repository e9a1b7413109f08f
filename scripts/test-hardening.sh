#!/usr/bin/env bash
# Hardening checks (issue 8; docs/HARDENING.md). scripts/test.sh runs this after the Release suite
# (with FUZZ_SECONDS=10 and ASAN_LABELS="unit|hardening", run as gtest shards: see run_shards), so CI runs it too.
#  1. ASan + UBSan build running the whole GoogleTest suite (all labels: unit, hardening, the CLI
#     integration suites, studies) on the sanitized libraries and CLI. ASAN_LABELS="unit|hardening"
#     runs the fast subset (every unit test, fault injection, corrupt stores, hostile input, MPI).
#  2. libFuzzer harnesses, each for FUZZ_SECONDS (default 45) from the seed corpora in fuzz/corpus/.
#     A crash fails the script; its reproducer is left in <build dir>/findings/<harness>/.
# HARDENING_COMPILER picks how the two are built:
#   clang (default): one tree, build-hardening (clang, -DROCKSWEEP_FUZZ=ON: ASan + UBSan + fuzzer
#     coverage on every target), builds the tests and the harnesses once.
#   gcc: step 1 in build-asan (GCC, -DROCKSWEEP_SANITIZE=ON), step 2 in build-fuzz (clang,
#     -DROCKSWEEP_FUZZ=ON, libraries and harnesses only): two builds of the libraries.
# Both use -O1 -g1, the unity build of the top-level CMakeLists.txt, and build only the targets the
# selected tests and harnesses need. CI's last GCC per-file run took 2200 s to build the two trees
# (docs/HARDENING.md "CI time").
# Env: FUZZ_SECONDS, JOBS (default nproc), SKIP_ASAN=1, SKIP_FUZZ=1, HARDENING_COMPILER,
#      HARDENING_BUILD_ONLY=1 (build the tree(s) and stop),
#      ASAN_LABELS (ctest -L regex, default "." = the whole suite; "unit|hardening" builds and runs
#      only the fast subset), ASAN_EXCLUDE (ctest -E regex; default the slow runs below, "" none),
#      ASAN_TESTS (ctest -R regex).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${JOBS:-$(nproc)}
fuzz_seconds=${FUZZ_SECONDS:-45}
compiler=${HARDENING_COMPILER:-clang}
TIMEFORMAT='== %R s wall, %U s user + %S s sys CPU'  # printed after each build, test and fuzz step
labels=${ASAN_LABELS:-.}
# Left to the Release suite: full-length rockfall and drop-weight runs that repeat, at a size
# ASan makes minutes long, code that faster tests of the selection reach (BreakageEvent's
# re-breaking fragments stays in). CPU s under the clang tree on the loaded 2-core VM (engine
# 0.6.1; the clang selection with them took 1323 s; CalibrateCli's worker-count check, 269 s in CI):
slow_tests=(
  RockfallBreakage.HigherDropGivesLowerD50                   # 321 s
  BreakageEvent.AFragmentCloudAtTheTopOfItsReboundIsNotAtRest # 293 s
  Examples.SceneExamplesRunAndResultsValidate                # 182 s
  BreakageEvent.TheIssueScene1mFrom50mKeepsItsBooks          # 180 s
  CalibrateCli.TheSimulatedDropWeightTestReproducesItsT10Law # 96 s
  CalibrateCli.ResultsDoNotDependOnTheWorkerCount            # 269 s (CI, GCC tree)
  PolyhedraEngine.ElasticBoxesStrikingEdgeAcrossEdgeKeepTheirEnergy # 112 s (narrow phase: NarrowPhase.*)
  PolyhedraEngine.StackOfThreeCubesStands                    # 15 s (PolyhedraEngine's cube drop stays)
  # Engine 0.9.0, measured under this tree beside a 2-worker validation (so about twice their cost):
  StopRule.NoPieceBreaksAfterTheRuleHeldAndStoppingThereChangesNoFragment # 130 s (3 runs to the cap)
  PolyhedraDynamics.ElasticHullsCollidingInSpaceConserveEnergy            # 168 s (46,500 steps; the tumbling box stays)
  NarrowPhase.VolumeDepthGradientIsTheDerivativeOfTheVolumeDepth          # 132 s (22,000 clips; NarrowPhase.* stay)
)
default_exclude=$(IFS='|'; echo "^(${slow_tests[*]})\$")
exclude_tests=${ASAN_EXCLUDE-$default_exclude}
run_asan=1 run_fuzz=1
[[ "${SKIP_ASAN:-0}" == 1 ]] && run_asan=0
[[ "${SKIP_FUZZ:-0}" == 1 ]] && run_fuzz=0

# Leaks in third-party one-time initialisation (Open MPI, HDF5) are not ours; everything else aborts.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG")
# The sanitized tests run 2-10x slower than Release: raise the per-test limit (default 300 s).
test_flags=(-DROCKSWEEP_TEST_TIMEOUT=900)
# The whole suite needs every target; the fast subset needs the sanitized CLI (the hardening tests
# drive it) and every executable holding unit or hardening tests.
# The executables holding unit or hardening tests, read from tests/*/CMakeLists.txt (rocksweep_add_gtest
# NAME ... LABELS ...), so a new one cannot be left out of the sanitized build.
mapfile -t labelled_tests < <(awk '/rocksweep_add_gtest\(/ { n = $0; sub(/.*rocksweep_add_gtest\(/, "", n); sub(/[ \t].*/, "", n) }
  /^[ \t]*LABELS/ && /(unit|hardening)/ && n != "" { print n; n = "" }' tests/*/CMakeLists.txt)
((${#labelled_tests[@]} >= 10)) || { echo "found only ${#labelled_tests[@]} unit/hardening test executables in tests/*/CMakeLists.txt" >&2; exit 2; }
test_targets=(rocksweep "${labelled_tests[@]}")
[[ "$labels" == "." ]] && test_targets=(all)
fuzz_targets=(fuzz_scene fuzz_sweep_spec fuzz_store)

case "$compiler" in
  clang)
    asan_dir=build-hardening fuzz_dir=build-hardening
    targets=()
    ((run_asan)) && targets+=("${test_targets[@]}")
    ((run_fuzz)) && targets+=("${fuzz_targets[@]}")
    if ((${#targets[@]})); then
      echo "== ASan + UBSan + libFuzzer build (build-hardening, clang): ${targets[*]}"
      CC=clang CXX=clang++ cmake -S . -B build-hardening -G Ninja "${flags[@]}" "${test_flags[@]}" \
        -DROCKSWEEP_FUZZ=ON -DROCKSWEEP_WERROR=OFF >/dev/null
      time cmake --build build-hardening -j "$jobs" --target "${targets[@]}"
    fi
    ;;
  gcc)
    asan_dir=build-asan fuzz_dir=build-fuzz
    if ((run_asan)); then
      echo "== ASan + UBSan build (build-asan, gcc): ${test_targets[*]}"
      cmake -S . -B build-asan -G Ninja "${flags[@]}" "${test_flags[@]}" -DROCKSWEEP_SANITIZE=ON >/dev/null
      time cmake --build build-asan -j "$jobs" --target "${test_targets[@]}"
    fi
    if ((run_fuzz)); then
      echo "== libFuzzer build (build-fuzz, clang)"
      CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja "${flags[@]}" -DROCKSWEEP_FUZZ=ON \
        -DROCKSWEEP_WERROR=OFF -DROCKSWEEP_BUILD_TESTS=OFF -DROCKSWEEP_ENABLE_MPI=OFF >/dev/null
      time cmake --build build-fuzz -j "$jobs" --target "${fuzz_targets[@]}"
    fi
    ;;
  *) echo "HARDENING_COMPILER must be gcc or clang, not '$compiler'" >&2; exit 2 ;;
esac
[[ "${HARDENING_BUILD_ONLY:-0}" == 1 ]] && exit 0

# The default selection (unit|hardening less the slow runs) runs each executable in a few gtest
# shards instead of one process per case: under ASan a process costs ~0.2 s to start, ~50 s over
# the ~260 cases (docs/HARDENING.md). ParaView.* is labelled integration inside shape_tests.
run_shards() {
  local filter="-$(IFS=':'; echo "${slow_tests[*]}"):ParaView.*" logs="$root/$asan_dir/gtest-logs" shards=3
  rm -rf "$logs" && mkdir -p "$logs"
  local tasks=()
  for t in "${labelled_tests[@]}"; do
    for ((k = 0; k < shards; ++k)); do tasks+=("$t $k"); done
  done
  printf '%s\n' "${tasks[@]}" | ROOT=$root DIR=$asan_dir LOGS=$logs FILTER=$filter SHARDS=$shards xargs -P "$jobs" -L 1 bash -c '
    exe=$(find "$ROOT/$DIR/tests" -name "$0" -type f -perm -u+x | head -n 1)
    log=$LOGS/$0-$1.log
    [[ -n "$exe" ]] || { echo "$0: not built" >&2; exit 1; }
    start=$(date +%s.%N)
    if (cd "$(dirname "$exe")" && GTEST_TOTAL_SHARDS=$SHARDS GTEST_SHARD_INDEX=$1 timeout 1800 "$exe" --gtest_filter="$FILTER" >"$log" 2>&1); then
      printf "%-26s shard %s/%s: %s passed, %.0f s\n" "$0" "$1" "$SHARDS" "$(grep -o "\[  PASSED  \] [0-9]*" "$log" | tail -n 1 | grep -o "[0-9]*$")" "$(awk -v a="$start" -v b="$(date +%s.%N)" "BEGIN { print b - a }")"
    else
      echo "$0 shard $1/$SHARDS: FAILED"; grep -E "^\[  FAILED  \]|ERROR: AddressSanitizer|runtime error:|Failure$" "$log" | head -n 20; tail -n 40 "$log"; exit 1
    fi'
}
status=0
if ((run_asan)); then
  if [[ "$labels" == "unit|hardening" && -z "${ASAN_TESTS:-}" && "$exclude_tests" == "$default_exclude" ]]; then
    echo "== ASan + UBSan tests ($asan_dir: ${#labelled_tests[@]} executables x 3 gtest shards, less the slow runs)"
    if ! time run_shards; then echo "ASan + UBSan tests: FAILED"; status=1; fi
  else
    select=(-L "$labels" -R "${ASAN_TESTS:-.}")
    [[ -n "$exclude_tests" ]] && select+=(-E "$exclude_tests")
    echo "== ASan + UBSan tests ($asan_dir, ctest ${select[*]})"
    if ! time (cd "$asan_dir" && ctest --output-on-failure -j "$jobs" "${select[@]}"); then
      echo "ASan + UBSan tests: FAILED"; status=1
    fi
  fi
fi

if ((run_fuzz)); then
  for h in scene sweep_spec store; do
    work="$root/$fuzz_dir/corpus/$h" findings="$root/$fuzz_dir/findings/$h" log="$root/$fuzz_dir/fuzz_$h.log"
    mkdir -p "$work" "$findings"
    max_len=8192
    [[ $h == store ]] && max_len=32768
    echo "== fuzz_$h for ${fuzz_seconds} s"
    # New inputs go to <build dir>/corpus/<h>; fuzz/corpus/<h> (the seeds) is only read.
    if ! "$root/$fuzz_dir/fuzz/fuzz_$h" "$work" "$root/fuzz/corpus/$h" -max_total_time="$fuzz_seconds" \
        -max_len=$max_len -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$findings/" \
        -print_final_stats=1 2>"$log"; then
      echo "fuzz_$h: FINDING (reproducer in $findings/)"; tail -n 40 "$log"; status=1
    fi
    grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+.*DONE" "$log" || true
  done
fi
exit $status
