#!/usr/bin/env bash
# rocksweep vs LIGGGHTS 3.8 on the reference pile (monodisperse 0.1 m spheres from a lattice file falling
# onto the ground, Hertz-Mindlin with history, fixed dt; its inputs are read from $ROCKSWEEP_SHARED/bench,
# which is not part of this repository), one core each
# (taskset -c 0), side by side: particle-timesteps per second from each engine's own loop timer,
# peak RSS from /usr/bin/time -v, and the ratio.
# usage: bench/run_vs_liggghts.sh [BUILD_DIR] [STEPS] [CASES...]
#   BUILD_DIR defaults to build (needs target rocksweep_bench); STEPS defaults to 4000;
#   CASES default to "10k:soft 10k:stiff 100k:soft 100k:stiff".
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
shared=${ROCKSWEEP_SHARED:-$root/../shared}/bench
build=${1:-$root/build}; steps=${2:-4000}; shift $(( $# > 2 ? 2 : $# )) || true
cases=${*:-"10k:soft 10k:stiff 100k:soft 100k:stiff"}
bench_exe=$build/bench/rocksweep_bench
[ -x "$bench_exe" ] || cmake --build "$build" --target rocksweep_bench
command -v liggghts >/dev/null || { echo "liggghts not installed (apt-get install -y liggghts)" >&2; exit 2; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT

peak_mib() { awk '/Maximum resident/ {printf "%.1f", $6/1024}' "$1"; }

# PTS/s from each engine's loop timer (wall). The CPU columns use user+sys time of the whole
# process instead: steadier when the machine is shared. "plain" reruns rocksweep with the peers'
# rebuild rule only (any particle moved > skin/2), for an exact like-for-like neighbour cost.
printf '%-11s %11s %8s %11s %8s %7s %6s %9s %11s  %s\n' case lig_PTS/s lig_MiB rs_PTS/s rs_MiB speedup mem cpu_ratio plain_PTS/s "rocksweep check"
cpu_s() { awk '/User time/ {u=$4} /System time/ {s=$4} END {print u+s}' "$1"; }
for c in $cases; do
  size=${c%%:*}; kind=${c##*:}
  case $size in
    10k) dims="25 25 16" ;;
    100k) dims="50 50 40" ;;
    *) echo "size is 10k or 100k" >&2; exit 2 ;;
  esac
  case $kind in
    soft) E=52e6; dt=4.064481e-04 ;;
    stiff) E=52e9; dt=1.285302e-05 ;;
    *) echo "kind is soft or stiff" >&2; exit 2 ;;
  esac
  python3 "$shared/gen_lattice.py" $dims "$work/scene" >/dev/null
  (cd "$work" && /usr/bin/time -v taskset -c 0 liggghts -in "$shared/liggghts/in.bench" -log none \
      -var datafile scene.data -var E $E -var dt $dt -var steps "$steps" -var thevery 500 \
      >lig.log 2>lig.time)
  lig_loop=$(grep -m1 'Loop time of' "$work/lig.log" | awk '{print $4}')
  n=$(wc -l <"$work/scene.xyz")
  lig_pts=$(python3 -c "print('%.3g' % ($n*$steps/float('$lig_loop')))")
  lig_mem=$(peak_mib "$work/lig.time")
  /usr/bin/time -v taskset -c 0 "$bench_exe" "$work/scene.xyz" "$kind" "$steps" >"$work/rs.log" 2>"$work/rs.time"
  rs_pts=$(sed -n 's/.*PTS\/s=\([^ ]*\).*/\1/p' "$work/rs.log")
  rs_mem=$(peak_mib "$work/rs.time")
  check=$(sed -n 's/.*\(contacts=[^ ]* rebuilds=[^ ]* zmax=[^ ]* balance=[^ ]*\).*/\1/p' "$work/rs.log")
  taskset -c 0 "$bench_exe" "$work/scene.xyz" "$kind" "$steps" plain >"$work/rs_plain.log"
  plain_pts=$(sed -n 's/.*PTS\/s=\([^ ]*\).*/\1/p' "$work/rs_plain.log")
  plain_rebuilds=$(sed -n 's/.*rebuilds=\([^ ]*\).*/\1/p' "$work/rs_plain.log")
  lig_cpu=$(cpu_s "$work/lig.time"); rs_cpu=$(cpu_s "$work/rs.time")
  lig_zmax=$(awk '$1 == "Step" {f=1; next} f && $1 ~ /^[0-9]+$/ {z=$5} /^Loop time/ {f=0} END {print z}' "$work/lig.log")
  python3 -c "
lp, rp, lm, rm = float('$lig_pts'), float('$rs_pts'), float('$lig_mem'), float('$rs_mem')
print('%-11s %11.3g %8.1f %11.3g %8.1f %6.2fx %5.2fx %8.2fx %11.3g  %s plain_rebuilds=%s lig_zmax=%s' % ('$size-$kind', lp, lm, rp, rm, rp/lp, rm/lm, float('$lig_cpu')/float('$rs_cpu'), float('$plain_pts'), '$check', '$plain_rebuilds', '$lig_zmax'))"
done
