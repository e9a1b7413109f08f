#!/bin/bash
# A rocksweep sweep as a Slurm batch job that survives its time limit: resubmit the same command
# until it says the sweep is done; every submission resumes where the last one stopped.
#
#   sbatch [sbatch options] sweep/slurm/rocksweep.sbatch SPEC STORE [more `rocksweep run` options]
#
#   one process, N worker threads:  sbatch --cpus-per-task=N ...
#   MPI over the allocation:        sbatch --ntasks=K ...        (rank 0 schedules, K-1 ranks run jobs)
#   a job array of N shards:        sbatch --array=1-N ...       (task K runs shard K/N into
#                                   STORE's shard file STORE-without-.db.shard-K-of-N.db; then
#                                   `rocksweep merge STORE shard files...`, e.g. in a job with
#                                   --dependency=afterok:ARRAY_JOB_ID)
#
# Environment:
#   ROCKSWEEP            the rocksweep executable (default: `rocksweep` on PATH)
#   ROCKSWEEP_LAUNCHER   MPI launcher when the job has more than one task (default: srun; e.g. "mpirun")
#   ROCKSWEEP_STAGE_DIR  node-local directory (e.g. /tmp): the store is copied there at the start
#                        and back (atomically, sqlite3 .backup + mv) at the end. Needed when STORE is
#                        on NFS/Lustre/GPFS, where rocksweep refuses to write a store.
#   ROCKSWEEP_SHARDS     N for a resubmitted part of an array (sbatch --array=2 with ROCKSWEEP_SHARDS=3)
#
# Time limit. Submit with --signal=B:USR1@300: Slurm sends this script SIGUSR1 five minutes before
# the limit; it passes it on, rocksweep stops taking jobs, lets running jobs finish and stores them,
# and the script copies the store back. Without the warning, Slurm's SIGTERM at the limit does the
# same within KillWait (30 s by default); what is still running at the SIGKILL that follows stays
# `running` in the store and re-runs next time. Nothing stored is lost either way.
#SBATCH --job-name=rocksweep
#SBATCH --time=12:00:00
#SBATCH --output=rocksweep-%j.log
set -uo pipefail

log() { echo "rocksweep-slurm: $(date -u +%H:%M:%S) job ${SLURM_JOB_ID:-?}${shard:+ shard $shard}: $*"; }
if (($# < 2)); then
  echo "usage: sbatch [options] $0 SPEC STORE [rocksweep run options]" >&2
  exit 2
fi
spec=$1 store=$2
shift 2
rocksweep=${ROCKSWEEP:-rocksweep}
shard=""
if [[ -n "${SLURM_ARRAY_TASK_ID:-}" ]]; then
  count=${ROCKSWEEP_SHARDS:-${SLURM_ARRAY_TASK_COUNT:-1}}
  if ((SLURM_ARRAY_TASK_ID < 1 || SLURM_ARRAY_TASK_ID > count)); then
    echo "rocksweep-slurm: array task $SLURM_ARRAY_TASK_ID is not in 1..$count: submit --array=1-N (ROCKSWEEP_SHARDS=N for a part)" >&2
    exit 2
  fi
  shard="$SLURM_ARRAY_TASK_ID/$count"
  store="${store%.db}.shard-$SLURM_ARRAY_TASK_ID-of-$count.db"
fi

db=$store
if [[ -n "${ROCKSWEEP_STAGE_DIR:-}" ]]; then
  db="$ROCKSWEEP_STAGE_DIR/rocksweep-${SLURM_JOB_ID:-$$}/$(basename "$store")"
  mkdir -p "$(dirname "$db")"
  rm -f "$db" "$db-wal" "$db-shm"
  if [[ -f "$store" ]]; then
    sqlite3 "$store" ".backup '$db'" || { log "cannot copy $store to $db"; exit 1; }
  fi
  log "store staged at $db"
fi

run=("$rocksweep" run "$spec" --db "$db" "$@")
[[ -n "$shard" ]] && run+=(--shard "$shard")
if ((${SLURM_NTASKS:-1} > 1)); then
  read -r -a launcher <<<"${ROCKSWEEP_LAUNCHER:-srun}"
  run=("${launcher[@]}" "${run[@]}")
else
  run+=(--workers "${SLURM_CPUS_PER_TASK:-1}")
fi

# The warning goes to this shell only (B:): pass it on. At the limit Slurm signals every process
# of the job itself, so SIGTERM is not passed on (a second one would make rocksweep quit at once).
trap 'log "time-limit warning (SIGUSR1): no new jobs, running jobs finish"; kill -USR1 "$pid" 2>/dev/null' USR1
trap 'log "terminated (SIGTERM: time limit or scancel): waiting for rocksweep to store running jobs"' TERM
log "start: ${run[*]}"
"${run[@]}" &
pid=$!
rc=0
while :; do
  wait "$pid"
  rc=$?
  kill -0 "$pid" 2>/dev/null || break  # wait returned for a trapped signal, not for the exit
done
log "rocksweep exited with $rc"

if [[ "$db" != "$store" ]]; then
  # A half-written copy must never replace the last good store: write beside it, then rename.
  if sqlite3 "$db" ".backup '$store.tmp-$$'" && mv -f "$store.tmp-$$" "$store"; then
    log "store copied back to $store"
    rm -rf "$(dirname "$db")"
  else
    log "copy back to $store failed; the staged store is kept at $db"
    rc=1
  fi
fi
"$rocksweep" status --db "$store" | sed -n '1,2p'
if ((rc == 0)); then log "sweep done"; else log "sweep not finished: resubmit the same command to resume"; fi
exit "$rc"
