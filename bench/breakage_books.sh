#!/usr/bin/env bash
# What the breakage books cost when nothing can break (issue 12, item 6): the 10k reference pile
# (0.1 m spheres falling onto the ground, soft or stiff) run side by side without a breakage block and
# with one no grain can ever use (E_min above all the energy in the scene), interleaved, one core
# each (taskset -c 0). Prints each run's CPU time and the ratio of the medians.
# usage: bench/breakage_books.sh [BUILD_DIR] [STEPS] [REPEATS] [soft|stiff]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
shared=${ROCKSWEEP_SHARED:-$root/../shared}/bench
build=${1:-$root/build}; steps=${2:-4000}; repeats=${3:-3}; kind=${4:-soft}
bench_exe=$build/bench/rocksweep_bench
[ -x "$bench_exe" ] || cmake --build "$build" --target rocksweep_bench
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
python3 "$shared/gen_lattice.py" 25 25 16 "$work/scene" >/dev/null
lattice="$work/scene.xyz"
cpu() { /usr/bin/time -f "%U %S" -o "$work/t" taskset -c 0 "$bench_exe" "$lattice" "$kind" "$steps" "$@" > "$work/out"; awk '{print $1 + $2}' "$work/t"; }
without=() with=()
for ((k = 0; k < repeats; ++k)); do
  without+=("$(cpu)")
  with+=("$(cpu breakage)")
  grep -o "breakage_active_steps=[0-9]*" "$work/out" | sed "s/^/  run $k with the block: /"
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }
mw=$(median "${without[@]}"); mb=$(median "${with[@]}")
echo "without breakage block: ${without[*]} s CPU (median $mw)"
echo "with an unusable block: ${with[*]} s CPU (median $mb)"
awk -v a="$mb" -v b="$mw" 'BEGIN {printf "ratio with / without: %.3f\n", a / b}'
