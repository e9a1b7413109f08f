#!/usr/bin/env bash
# Checks that the C++ sources follow .clang-format (clang-format 14, Debian's). Run by
# scripts/test.sh. With --fix it formats them instead.
# Files still being rewritten by other work (the lead's breakage physics and the polyhedral
# shapes) are left out until that work lands; the list below names them. Everything else,
# including every new file, is checked.
set -euo pipefail
cd "$(dirname "$0")/.."
exclude='^engine/src/breakage/|^engine/include/rocksweep/engine/breakage/|^engine/src/(simulation|contact_forces|rockfall_setup)\.cpp$|^engine/include/rocksweep/engine/(simulation|breakage_hook|particle_store|neighbor_list|contact_law)\.hpp$|^cli/calibrate_command\.cpp$|^engine/src/shape/|^engine/include/rocksweep/engine/shape/|^tests/shape/|^bench/polyhedra_bench\.cpp$'
command -v clang-format >/dev/null || { echo "check-format: clang-format is not installed (scripts/install-deps.sh)"; exit 2; }
mapfile -t files < <({ git ls-files '*.cpp' '*.hpp'; git ls-files --others --exclude-standard '*.cpp' '*.hpp'; } | grep -v -E "$exclude" | sort -u)
if [[ "${1:-}" == --fix ]]; then
  printf '%s\0' "${files[@]}" | xargs -0 -n 20 -P "$(nproc)" clang-format -i
  echo "formatted ${#files[@]} files"
  exit 0
fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! printf '%s\0' "${files[@]}" | xargs -0 -n 20 -P "$(nproc)" clang-format --dry-run --Werror 2>"$log"; then
  grep -o '^[^:]*\.[ch]pp' "$log" | sort -u | sed 's/^/  not formatted: /'
  echo "check-format: run scripts/check-format.sh --fix (or clang-format -i FILE)"
  exit 1
fi
echo "check-format: ${#files[@]} files follow .clang-format"
