#!/usr/bin/env bash
# Installs every build, test and chart dependency from Debian's packages. Idempotent: does
# nothing when all are present. Run as root (CI and the README run it as root).
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config
  libeigen3-dev nlohmann-json3-dev libvalijson-dev libsqlite3-dev sqlite3 libsqlitecpp-dev
  libhdf5-dev hdf5-tools libopenmpi-dev openmpi-bin voro++-dev libboost-dev libboost-math-dev
  libqhull-dev libcli11-dev libgtest-dev libgmock-dev gnuplot-nox libssl-dev
  clang libclang-rt-14-dev  # clang + its ASan/UBSan/libFuzzer runtimes: scripts/test-hardening.sh
  slurm-wlm munge           # a single-node Slurm for scripts/test-slurm.sh
  clang-format              # scripts/check-format.sh (run by scripts/test.sh)
  help2man                  # the man page generated from `rocksweep --help` at build time
  chromium)                 # headless browser of the report test (tests/results, `rocksweep report`)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
