#!/usr/bin/env bash
# The main job: the default design-chart sweep (paper Table 4, 2.5 <= Fr <= 100, replicates) into
# results/default.db, then the charts into results/charts/. Interrupt it and run it again: it resumes.
set -euo pipefail
cd "$(dirname "$0")/.."
db=results/default.db
./build/cli/rocksweep run schemas/examples/default.json --db "$db"
./build/cli/rocksweep charts --db "$db" --out results/charts
echo "charts written to results/charts/ (PNG, SVG, PDF, CSV and the gnuplot scripts)"
