#!/usr/bin/env bash
# ParaView reads the polyhedral snapshots (issue 14 item 5; docs/POLYHEDRA.md §12): simulate a box,
# an irregular hull and a sphere with snapshots, then open the .xdmf with pvpython.
# usage: paraview_check.sh ROCKSWEEP SOURCE_DIR. Exit 77 (ctest: skipped) without pvpython, which
# scripts/install-deps.sh leaves out (Debian's paraview is large; CI does not install it).
set -euo pipefail
cli=$1 src=$2
command -v pvpython >/dev/null || { echo "skipped: pvpython not installed (apt-get install paraview)"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$src/tests/shape/paraview_scene.json" "$work/scene.json"
(cd "$work" && "$cli" simulate scene.json >result.json)
# The XDMF3 reader resolves the HDF5 path against the .xdmf's folder: give it an absolute path.
pvpython "$src/tests/shape/paraview_check.py" "$work/snap.xdmf" 2 1 2>"$work/pv.err" || {
  grep -v '^\s*$' "$work/pv.err" | tail -n 20 >&2
  exit 1
}
