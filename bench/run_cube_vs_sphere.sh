#!/usr/bin/env bash
# A polyhedral job against the sphere job on the same breaking scene (issue 28 item 2): the
# default sweep's base scene (schemas/examples/default.json, field breakage set) with a 1 m^3 cubic
# block and polyhedral fragments, and with a sphere block of the same volume (sphere fragments),
# from 10 m, run by each binary given, one after the other. Prints per run: user CPU s (GNU time),
# steps, end time step, ledger balance error, events, fragments, status.
# usage: bench/run_cube_vs_sphere.sh "SEEDS" ROCKSWEEP...   e.g. bench/run_cube_vs_sphere.sh "1 2 3" /tmp/old build/cli/rocksweep
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seeds=$1
shift
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for seed in $seeds; do
  python3 - "$root/schemas/examples/default.json" "$work" "$seed" <<'PY'
import json, sys
base = json.load(open(sys.argv[1]))["base_scene"]
base["seed"] = int(sys.argv[3])
cube = json.loads(json.dumps(base))
cube["block"] = {"shape": {"type": "box", "size_m": [1, 1, 1]}}
cube["breakage"]["fragment_shape"] = "polyhedron"
sphere = json.loads(json.dumps(base))
sphere["block"] = {"volume_m3": 1.0}
for name, scene in (("cube", cube), ("sphere", sphere)):
    json.dump(scene, open(f"{sys.argv[2]}/{name}_{sys.argv[3]}.json", "w"), indent=1)
PY
  for kind in cube sphere; do
    for bin in "$@"; do
      out="$work/$kind.$seed.out.json"
      /usr/bin/time -f "%U" -o "$work/time" "$bin" simulate "$work/${kind}_$seed.json" --out "$out" >/dev/null 2>&1 || true
      python3 - "$out" "$(cat "$work/time" | tail -1)" "$kind" "$seed" "$bin" <<'PY'
import json, sys
out, cpu, kind, seed, binary = sys.argv[1:]
try:
    d = json.load(open(out))
    n = d["numerics"]
    print(f"{kind:6} seed {seed}  {binary}: cpu {float(cpu):7.1f} s  steps {n['steps']:>9}  dt_end {n['dt_s']:.3g} s  "
          f"balance {100 * d['energy']['balance_error']:.3f} %  events {d['breakage_events']}  fragments {d['n_fragments']}  {d['status']}")
except Exception:
    print(f"{kind:6} seed {seed}  {binary}: cpu {cpu} s  failed (no result)")
PY
    done
  done
done
