#!/usr/bin/env bash
# The registered held-out field validation of issue 26 (docs/FIELD_VALIDATION.md, "The registered
# protocol"): schemas/examples/validation_table3.json under schemas/examples/validation_protocol.json,
# every prediction given fragmentation, into docs/validation/ (held_out.{json,md,dat,gp,png}, and
# held_out.time: wall and CPU seconds). The report names the protocol file's SHA-256 and the commit
# the binary was built from, so it refuses to run on a tree with uncommitted changes to tracked
# files, and rebuilds first (the commit is read at build time). Every finished run is kept in
# OUT_DIR/held_out_runs.db (git ignores it there): run the script again after a kill and it resumes, running
# only what is not cached (held_out.time then times the last invocation; the report's cost block
# counts the cached runs and names every commit that ran some). Delete the file to start afresh.
# Usage: scripts/validation-protocol.sh [OUT_DIR]   (WORKERS=N to set the threads; default: all cores)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/validation}
if ! git diff --quiet HEAD --; then
  echo "validation-protocol: commit first (the report names the commit it ran on; tracked files differ from HEAD)" >&2
  exit 2
fi
cmake --build build -j"$(nproc)"
mkdir -p "$out"
workers=${WORKERS:-$(nproc)}
/usr/bin/time -f "wall_s %e user_s %U sys_s %S max_rss_kib %M" -o "$out/held_out.time" \
  ./build/cli/rocksweep validate schemas/examples/validation_table3.json --held-out --workers "$workers" --out "$out"
head=$(git rev-parse HEAD)
grep -q "\"source_commit\": \"$head\"" "$out/held_out.json" ||
  echo "validation-protocol: warning: the report's source_commit is not HEAD ($head)" >&2
cat "$out/held_out.time"
