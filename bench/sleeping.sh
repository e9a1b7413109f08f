#!/usr/bin/env bash
# Sleeping benchmark (issue 4: "particles that are settled and can no longer break cost nearly
# nothing"). A 0.5 m block dropped 5 m onto a granular bed of 4 cm grains (about 8,000 grains),
# with breakage, END_TIME_S (default 0.3 s) simulated; the same scene with sleeping on (default) and off (numerics.sleep_speed_m_s = 0),
# interleaved, REPS times each, on one core. Prints wall times, their ratio and the result keys
# that must agree. Usage: bench/sleeping.sh [build dir] (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build}/cli/rocksweep
reps=${REPS:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 - "$tmp" "${END_TIME_S:-0.3}" <<'PY'
import json, sys
tmp = sys.argv[1]
scene = {
  "materials": {"limestone": {"youngs_modulus_Pa": 52e9, "poisson_ratio": 0.25, "density_kg_m3": 2930,
                              "friction": 0.6, "restitution": 0.5}},
  "block": {"diameter_m": 0.5}, "drop_height_m": 5,
  "ground": {"type": "plane", "z_m": 0, "bed": {"thickness_m": 0.16, "grain_diameter_m": 0.04, "extent_factor": 1.5}},
  "breakage": {"d_ref_m": 0.005, "e_min_ref_J_kg": 100, "selection_S_kg_J": 0.002, "t10_max_pct": 47.5,
               "d_min_fraction": 0.1, "laguerre_iterations": 5},
  "numerics": {"end_time_s": float(sys.argv[2])}, "output": {"particles": False}, "seed": 1}
json.dump(scene, open(f"{tmp}/on.json", "w"))
scene["numerics"]["sleep_speed_m_s"] = 0.0
json.dump(scene, open(f"{tmp}/off.json", "w"))
PY
for k in $(seq "$reps"); do
  for mode in on off; do
    taskset -c 0 "$bin" simulate "$tmp/$mode.json" > "$tmp/$mode.$k.out"
  done
done
python3 - "$tmp" "$reps" <<'PY'
import json, sys, statistics
tmp, reps = sys.argv[1], int(sys.argv[2])
rows = {}
for mode in ("on", "off"):
    rs = [json.load(open(f"{tmp}/{mode}.{k}.out")) for k in range(1, reps + 1)]
    rows[mode] = rs
    w = [r["numerics"]["wall_time_s"] for r in rs]
    r = rs[0]; n = r["numerics"]
    print(f"sleep {mode:3}: wall {statistics.median(w):.3f} s (median of {reps}: {', '.join(f'{x:.3f}' for x in w)}), "
          f"particles {r['n_particles']}, steps {n['steps']}, sleeping at end {n['sleeping_particles']}, "
          f"particle-steps skipped {n['sleeping_particle_steps'] / (n['steps'] * r['n_particles']):.0%}, wake-ups {n['wake_ups']}, "
          f"status {r['status']}, stop {r['stop_reason']}, fragments {r.get('n_fragments')}, "
          f"largest fraction {r.get('largest_fragment_fraction', 0):.3f}, balance {r['energy']['balance_error']:.1e}")
on = statistics.median(r["numerics"]["wall_time_s"] for r in rows["on"])
off = statistics.median(r["numerics"]["wall_time_s"] for r in rows["off"])
print(f"ratio off/on = {off / on:.2f}x")
PY
