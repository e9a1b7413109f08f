#!/usr/bin/env bash
# Bit-identity of a refactor (issue 27): every scene here and the example scenes, run by two
# binaries, compared key by key (compare_results.py; only wall-clock keys may differ).
# Usage: bench/bit_identity/run.sh OLD_ROCKSWEEP NEW_ROCKSWEEP [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/../.."
old=$1 new=$2 out=${3:-$(mktemp -d)}
mkdir -p "$out"
rc=0
for scene in bench/bit_identity/*.json schemas/examples/scene_*.json; do
  name=$(basename "$scene" .json)
  "$old" simulate "$scene" --out "$out/$name.old.json"
  "$new" simulate "$scene" --out "$out/$name.new.json"
  printf '%-28s ' "$name"
  python3 bench/bit_identity/compare_results.py "$out/$name.old.json" "$out/$name.new.json" || rc=1
done
exit $rc
