#!/usr/bin/env bash
# The main job: the default design-chart sweep (a 20-point field-set subset of the paper's Table 4, replicates by precision) into
# out/default.db, then the charts into out/charts/ and the one-file report out/report.html (out/ is ignored by git).
# Interrupt it and run it again: it resumes.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p out
db=out/default.db
# Exit 3: the sweep finished but some jobs failed (recorded with their reason, README Open); the
# charts are drawn from the jobs that finished, and status says which failed.
rc=0
./build/cli/rocksweep run schemas/examples/default.json --db "$db" || rc=$?
((rc == 0 || rc == 3)) || exit "$rc"
./build/cli/rocksweep charts --db "$db" --out out/charts
# The validation table joins the report when `rocksweep validate ... --out out/validation` has run.
validation=()
[[ -f out/validation/validation.json ]] && validation=(--validation out/validation/validation.json)
./build/cli/rocksweep report --db "$db" "${validation[@]}" --out out/report.html
echo "charts written to out/charts/ (PNG, SVG, PDF, CSV and the gnuplot scripts)"
echo "report written to out/report.html (one self-contained HTML file: open it in any browser)"
((rc == 0)) || echo "note: some jobs failed (see: ./build/cli/rocksweep status --db $db); the charts use the jobs that finished"
