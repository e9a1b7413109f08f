#!/usr/bin/env bash
# Runs the whole GoogleTest suite under ctest.
set -euo pipefail
cd "$(dirname "$0")/../build"
ctest --output-on-failure -j "$(nproc)" "$@"
