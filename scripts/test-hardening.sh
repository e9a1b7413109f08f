#!/usr/bin/env bash
# Hardening checks (issue 8; docs/HARDENING.md). scripts/test.sh runs this after the Release suite
# (with FUZZ_SECONDS=15), so CI runs it too.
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
  PolyhedraDynamics.StackOfThreeCubesStands                  # 79 s (resting contact: the cube drop)
  NarrowPhase.PairEnergyNeverFallsBelowOnePointAtTheThickness # 26 s (400 random clips; NarrowPhase.* stay)
  PolyhedraEngine.StackOfThreeCubesStands                    # 15 s (PolyhedraEngine's cube drop stays)
)
exclude_tests=${ASAN_EXCLUDE-$(IFS='|'; echo "^(${slow_tests[*]})\$")}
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
test_targets=(rocksweep common_tests engine_tests overlap_regression_tests breakage_tests shape_tests
  polyhedra_engine_tests sweep_tests results_tests hardening_tests)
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

status=0
if ((run_asan)); then
  select=(-L "$labels" -R "${ASAN_TESTS:-.}")
  [[ -n "$exclude_tests" ]] && select+=(-E "$exclude_tests")
  echo "== ASan + UBSan tests ($asan_dir, ctest ${select[*]})"
  if ! time (cd "$asan_dir" && ctest --output-on-failure -j "$jobs" "${select[@]}"); then
    echo "ASan + UBSan tests: FAILED"; status=1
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
