#!/usr/bin/env bash
# Cluster batches on a real single-node Slurm it starts and stops itself (tests/slurm/slurm_batches.sh):
# a time-limit kill, the --signal warning, a job array with a killed shard + merge, MPI through srun
# and mpirun, each ending equal to a local run. Needs root and the packages of install-deps.sh; elsewhere
# it says why and skips (exit 0), except in CI, where that fails. About 2-4 min.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
rc=0
bash "$root/tests/slurm/slurm_batches.sh" || rc=$?
((rc == 77)) && exit 0
exit "$rc"
