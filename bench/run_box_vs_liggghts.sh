#!/usr/bin/env bash
# A 10k-box pile against LIGGGHTS' 10k-sphere pile, one run, one core each (taskset -c 0), one
# after the other (issue 14 item 6; docs/POLYHEDRA.md §13):
#  1. LIGGGHTS 3.8 on the reference 10k soft sphere pile ($ROCKSWEEP_SHARED/bench, not part of
#     this repository): CPU ns per particle-step (user+sys of the process over N x steps);
#  2. rocksweep on the same sphere pile (rocksweep_bench): the sphere engines side by side;
#  3. rocksweep_box_pile_bench N BOX_STEPS: N touching boxes and N touching spheres at rock
#     stiffness (its thread CPU time per body-step).
# The box scene is not LIGGGHTS' scene (LIGGGHTS has no polyhedra): the ratio box / LIGGGHTS places
# the cost of a box pile against the sphere code users know; box / rocksweep sphere lattice is
# the like-for-like ratio.
# usage: bench/run_box_vs_liggghts.sh [BUILD_DIR] [SPHERE_STEPS] [BOX_STEPS] [N]
#   defaults: build, 4000, 20, 10000
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
shared=${ROCKSWEEP_SHARED:-$root/../shared}/bench
build=${1:-$root/build}
steps=${2:-4000}
box_steps=${3:-20}
n_box=${4:-10000}
for t in rocksweep_bench rocksweep_box_pile_bench; do
  [ -x "$build/bench/$t" ] || cmake --build "$build" --target "$t"
done
command -v liggghts >/dev/null || { echo "liggghts not installed (apt-get install -y liggghts)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cpu_s() { awk '/User time/ {u=$4} /System time/ {s=$4} END {print u+s}' "$1"; }

python3 "$shared/gen_lattice.py" 25 25 16 "$work/scene" >/dev/null
n=$(wc -l <"$work/scene.xyz")
(cd "$work" && /usr/bin/time -v taskset -c 0 liggghts -in "$shared/liggghts/in.bench" -log none \
  -var datafile scene.data -var E 52e6 -var dt 4.064481e-04 -var steps "$steps" -var thevery 500 \
  >lig.log 2>lig.time)
/usr/bin/time -v taskset -c 0 "$build/bench/rocksweep_bench" "$work/scene.xyz" soft "$steps" \
  >"$work/rs.log" 2>"$work/rs.time"
taskset -c 0 "$build/bench/rocksweep_box_pile_bench" "$n_box" "$box_steps" >"$work/box.log"
cat "$work/box.log"
box_cpu=$(sed -n 's/.*cpu: spheres \([^ ]*\) s boxes \([^ ]*\) s.*/\2/p' "$work/box.log")
lat_cpu=$(sed -n 's/.*cpu: spheres \([^ ]*\) s boxes.*/\1/p' "$work/box.log")
python3 - "$n" "$steps" "$(cpu_s "$work/lig.time")" "$(cpu_s "$work/rs.time")" "$n_box" "$box_steps" "$box_cpu" "$lat_cpu" <<'EOF'
import sys
n, steps, lig, rs, nb, bs, box, lat = sys.argv[1:]
n, steps, nb, bs = int(n), int(steps), int(nb), int(bs)
per = lambda cpu, bodies, st: 1e9 * float(cpu) / (bodies * st)
lig_ns, rs_ns = per(lig, n, steps), per(rs, n, steps)
box_ns, lat_ns = per(box, nb, bs), per(lat, nb, bs)
print(f"LIGGGHTS 10k soft sphere pile: {lig_ns:.0f} ns CPU per particle-step ({steps} steps, process CPU)")
print(f"rocksweep same sphere pile:    {rs_ns:.0f} ns ({rs_ns / lig_ns:.2f}x LIGGGHTS)")
print(f"rocksweep touching spheres:    {lat_ns:.0f} ns per body-step ({nb} bodies, {bs} steps, thread CPU)")
print(f"rocksweep touching boxes:      {box_ns:.0f} ns per body-step: {box_ns / lig_ns:.0f}x LIGGGHTS' sphere pile, "
      f"{box_ns / lat_ns:.0f}x rocksweep's touching spheres")
EOF
