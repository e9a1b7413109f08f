#!/usr/bin/env bash
# Checks that the C++ sources follow .clang-format (clang-format 14, Debian's). Run by
# scripts/test.sh. With --fix it formats them instead.
# Every tracked and every new (untracked, not ignored) .cpp/.hpp file is checked: no skip list.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "check-format: clang-format is not installed (scripts/install-deps.sh)"; exit 2; }
mapfile -t files < <({ git ls-files '*.cpp' '*.hpp'; git ls-files --others --exclude-standard '*.cpp' '*.hpp'; } | sort -u)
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
