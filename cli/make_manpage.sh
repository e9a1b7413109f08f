#!/usr/bin/env bash
# make_manpage.sh HELP2MAN ROCKSWEEP OUT: the man page rocksweep(1) from `rocksweep --help` plus a
# COMMANDS section holding every subcommand's --help (the build runs it; `man -l OUT` reads it).
set -euo pipefail
help2man=$1 bin=$2 out=$3
include=$(mktemp)
trap 'rm -f "$include"' EXIT
commands=$("$bin" --help | awk '/^Subcommands:/{on=1; next} on && NF {print $1}')
{
  echo "[COMMANDS]"
  for c in $commands; do
    echo ".SS $c"
    echo ".nf"
    "$bin" "$c" --help | sed -e 's/\\/\\e/g' -e 's/-/\\-/g' -e 's/^\./\\\&./'
    echo ".fi"
  done
  echo "[FILES]"
  echo "A sweep store is one SQLite file (default out/<name>.db, out/ created in the working folder); its schema is sweep/STORE.md."
  echo "[SEE ALSO]"
  echo "README.md, CONTRIBUTING.md, sweep/README.md and sweep/STORE.md in the source tree."
} > "$include"
"$help2man" --no-info --name "DEM rock-breakage parameter sweeps and rockfall design charts" --section 1 \
  --version-option=--version --help-option=--help --include "$include" --output "$out.tmp" "$bin"
mv "$out.tmp" "$out"
