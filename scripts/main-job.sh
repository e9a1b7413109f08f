#!/usr/bin/env bash
# The main job: the default design-chart sweep (a 20-point field-set subset of the paper's Table 4, replicates by precision) into
# results/default.db, then the charts into results/charts/ and the one-file report results/report.html.
# Interrupt it and run it again: it resumes.
set -euo pipefail
cd "$(dirname "$0")/.."
db=results/default.db
./build/cli/rocksweep run schemas/examples/default.json --db "$db"
./build/cli/rocksweep charts --db "$db" --out results/charts
# The validation table joins the report when `rocksweep validate ... --out results/validation` has run.
validation=()
[[ -f results/validation/validation.json ]] && validation=(--validation results/validation/validation.json)
./build/cli/rocksweep report --db "$db" "${validation[@]}" --out results/report.html
echo "charts written to results/charts/ (PNG, SVG, PDF, CSV and the gnuplot scripts)"
echo "report written to results/report.html (one self-contained HTML file: open it in any browser)"
