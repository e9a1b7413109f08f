#!/usr/bin/env bash
# Cluster batches on a real single-node Slurm (issue 16), driven through sweep/slurm/rocksweep.sbatch:
#  1. a time-limited job (sbatch --time=1, no warning) killed by Slurm mid-sweep, then resubmitted;
#  2. a job warned by --signal=B:USR1@30 that stops taking jobs, with its store staged on "node-local"
#     disk and copied back, then resubmitted;
#  3. a job array of 3 shards, one SIGKILLed mid-run (scancel -s KILL) and resubmitted alone, then
#     `rocksweep merge` in a dependent job;
#  4. MPI in an allocation of 2 tasks, through srun --mpi=pmix and through mpirun.
# Every final store of the small sweep must equal an uninterrupted local run's byte for byte (job
# ids, states, result bytes); the long sweep's two stores, each interrupted another way and resumed,
# must be complete and equal each other byte for byte (a local run of it would cost CI another
# ~120-200 CPU s; the small sweep and the SIGKILL tests of tests/sweep compare with uninterrupted runs). It starts munged, slurmctld and slurmd on localhost from a slurm.conf generated in a temp
# dir (one node, 2 CPUs, no accounting, non-default ports) and stops them on exit, pass or fail.
# Needs root (SlurmUser=root) and the Debian packages slurm-wlm, munge, sqlite3, openmpi-bin: without
# them it prints why and exits 77 (skipped), except in CI (CI=true) or with ROCKSWEEP_REQUIRE_SLURM=1,
# where that is a failure. Env: ROCKSWEEP_BINARY (default build/cli/rocksweep),
# ROCKSWEEP_KEEP_SLURM_DIR=1 keeps the temp dir (logs, stores) for a look.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${ROCKSWEEP_BINARY:-$root/build/cli/rocksweep}
job_script=$root/sweep/slurm/rocksweep.sbatch
t_start=$(date +%s.%N)

calc() { awk "BEGIN { printf \"%.6f\\n\", $* }"; }  # floating-point arithmetic
before() { awk "BEGIN { exit !($1 < $2) }"; }             # floating-point $1 < $2
since() { calc "$(date +%s.%N) - $1"; }
say() { printf '[slurm %6.1f s] %s\n' "$(since "$t_start")" "$*"; }
fail() { say "FAILED: $*"; exit 1; }
skip() {
  if [[ "${ROCKSWEEP_REQUIRE_SLURM:-0}" == 1 || "${CI:-false}" == true ]]; then fail "cannot run here: $*"; fi
  echo "SKIPPED: $*"
  exit 77
}

# The README's Slurm section must be this very job script (checked before anything can skip).
readme_script=$(awk '/^<!-- slurm-script-begin -->$/{f=1; next} /^<!-- slurm-script-end -->$/{f=0} f' "$root/sweep/README.md" | sed '1d;$d')
[[ "$readme_script" == "$(cat "$job_script")" ]] ||
  fail "sweep/README.md's Slurm section differs from sweep/slurm/rocksweep.sbatch (diff them; the README shows the script verbatim)"

[[ $(id -u) == 0 ]] || skip "needs root: munged, slurmctld and slurmd run as root here (SlurmUser=root)"
for c in munged slurmctld slurmd sbatch squeue scontrol scancel sinfo sqlite3 mpirun; do
  command -v "$c" >/dev/null || skip "$c not found (bash scripts/install-deps.sh installs slurm-wlm, munge, sqlite3, openmpi-bin)"
done
[[ -x "$bin" ]] || fail "no rocksweep at $bin (build first)"

dir=$(mktemp -d "${TMPDIR:-/tmp}/rocksweep-slurm.XXXXXX")
chmod 755 "$dir"
mkdir -p "$dir"/{munge,state,spool,log,jobs,node-local}
chmod 755 "$dir/munge"
export SLURM_CONF=$dir/slurm.conf

teardown() {
  local rc=$?
  set +e
  trap - EXIT INT TERM
  if [[ -f "$dir/slurmctld.pid" ]]; then
    scancel --quiet --full --signal=KILL --user=root 2>/dev/null
    scancel --quiet --user=root 2>/dev/null
    for _ in $(seq 100); do [[ -z "$(squeue -h 2>/dev/null)" ]] && break; sleep 0.1; done
  fi
  for d in slurmd slurmctld munged; do
    local f=$dir/$d.pid
    [[ $d == munged ]] && f=$dir/munge/munged.pid
    [[ -f "$f" ]] || continue
    local p
    p=$(cat "$f")
    kill "$p" 2>/dev/null
    for _ in $(seq 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null
  done
  if ((rc != 0 && rc != 77)); then
    for f in "$dir"/log/*.log "$dir"/jobs/*.log; do [[ -f "$f" ]] && { echo "--- $f (last 25 lines)"; tail -n 25 "$f"; }; done
  fi
  if [[ "${ROCKSWEEP_KEEP_SLURM_DIR:-0}" == 1 ]]; then echo "kept $dir"; else rm -rf "$dir"; fi
  say "daemons stopped, exit $rc"
  exit "$rc"
}
trap teardown EXIT
trap 'exit 130' INT TERM

# --- the cluster ------------------------------------------------------------------------------
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
for _ in $(seq 50); do
  port=$((20000 + RANDOM % 20000))
  port_free "$port" && port_free $((port + 1)) && break
done
node=$(hostname -s)
dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$dir/munge/munge.key"
munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.sock" --pid-file="$dir/munge/munged.pid" \
  --seed-file="$dir/munge/munged.seed" --log-file="$dir/log/munged.log" || skip "munged does not start: $(tail -n 3 "$dir/log/munged.log")"
cat >"$SLURM_CONF" <<EOF
ClusterName=rocksweep-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.sock
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# debug2 logs slurmctld's time-limit check (every 30 s); the test aligns its time-limited jobs with it.
SlurmctldDebug=debug2
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
KillWait=5
MinJobAge=3600
InactiveLimit=0
NodeName=$node NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -c || skip "slurmctld does not start: $(tail -n 3 "$dir/log/slurmctld.log" 2>/dev/null)"
slurmd -N "$node" || skip "slurmd does not start: $(tail -n 3 "$dir/log/slurmd.log" 2>/dev/null)"
for _ in $(seq 200); do
  [[ "$(sinfo -h -n "$node" -o %T 2>/dev/null)" == idle ]] && break
  sleep 0.1
done
[[ "$(sinfo -h -n "$node" -o %T 2>/dev/null)" == idle ]] ||
  skip "the Slurm node does not come up idle: $(sinfo -h 2>&1 | head -n 2); $(tail -n 3 "$dir/log/slurmd.log")"
say "munged, slurmctld (port $port) and slurmd up; node $node idle with 2 CPUs"

# --- helpers ----------------------------------------------------------------------------------
rows() {
  sqlite3 "$1" "SELECT j.job_id || ' ' || j.state || ' ' || coalesce(r.result_json, '-') FROM jobs j LEFT JOIN results r USING(job_id) ORDER BY j.job_id"
}
same_store() {  # same_store STORE REFERENCE WHAT [REFERENCE'S NAME]
  local ref=${4:-the uninterrupted local run}
  cmp -s <(rows "$1") <(rows "$2") || { diff <(rows "$1") <(rows "$2") | head -n 5; fail "$3: store differs from $ref"; }
  say "$3: store equals $ref byte for byte ($(rows "$1" | wc -l) jobs)"
}
count() { sqlite3 "$1" "SELECT count(*) FROM jobs WHERE state='$2'" 2>/dev/null || echo 0; }
submit() { sbatch --parsable "$@" | cut -d';' -f1; }
job_state() { scontrol -o show job "$1" | grep -o 'JobState=[A-Z_]*' | head -n 1 | cut -d= -f2; }
wait_job() {  # wait_job ID [TIMEOUT_S]: until no task of the job is pending or running
  local until=$(($(date +%s) + ${2:-240}))
  while [[ -n "$(squeue -h -r -j "$1" 2>/dev/null)" ]]; do
    (($(date +%s) < until)) || fail "job $1 still queued or running after ${2:-240} s"
    sleep 0.2
  done
}
# Seconds since the epoch of slurmctld's latest time-limit check.
last_check() {
  local line
  line=$(grep 'Testing job time limits' "$dir/log/slurmctld.log" | tail -n 1 | sed -E 's/^\[([^]]+)\].*/\1/')
  [[ -n "$line" ]] && date -d "$line" +%s.%N
}
export ROCKSWEEP=$bin
unset ROCKSWEEP_STAGE_DIR ROCKSWEEP_LAUNCHER ROCKSWEEP_SHARDS

# Two sweeps of a free two-sphere collision (no gravity, no ground; dt = 1 us, the simulated time set by the probe below):
# "small" has 6 points x 2 replicates; "long" has one point and enough replicates to keep one
# worker busy for at least 120 s on this machine, so that Slurm's time limit (1 minute, the least it
# has) falls mid-sweep.
spec() {  # spec NAME VELOCITIES REPLICATES END_TIME_S
  cat <<EOF
{"name": "$1", "description": "Slurm test sweep (tests/slurm/slurm_batches.sh)",
 "base_scene": {"materials": {"rock": {"youngs_modulus_Pa": 1e9, "poisson_ratio": 0.25, "density_kg_m3": 2600, "restitution": 0.9}},
   "ground": {"type": "none"}, "gravity_m_s2": 0,
   "particles": [{"position_m": [0, 0, 0], "radius_m": 0.01, "velocity_m_s": [1, 0, 0]},
                 {"position_m": [0.03, 0, 0], "radius_m": 0.01, "velocity_m_s": [-1, 0, 0]}],
   "numerics": {"end_time_s": $4, "dt_s": 1e-6, "energy_tolerance": 0.5, "ballistic_flight": false}},
 "parameters": [{"path": "particles[0].velocity_m_s", "values": $2}],
 "replicates": $3}
EOF
}
# Jobs must last: engine 0.5 flies free spheres ballistically to the end (4 s took 0.03-0.05 s,
# and a 12-job sweep ended before the time-limit warning arrived), so the scenes step every
# microsecond ("ballistic_flight": false), and the engine's speed still varies. A one-job probe
# measures the step rate here; the simulated time is then chosen so that one job lasts ~0.5 s
# (load only makes it longer): a shard's 4 jobs outlast the poll that SIGKILLs it after its first.
spec probe '[[2,0,0]]' 1 4 >"$dir/probe.json"
"$bin" run "$dir/probe.json" --db "$dir/probe.db" --workers 1 --quiet
probe_s=$(sqlite3 "$dir/probe.db" "SELECT wall_time_s FROM jobs")
end_s=$(awk "BEGIN { e = int(4 * 0.5 / $probe_s) + 1; if (e < 4) e = 4; if (e > 2000) e = 2000; print e }")
say "probe: 4 s simulated in $(printf %.3f "$probe_s") s wall; the test sweeps simulate $end_s s per job"
spec small '[[1,0,0],[1.5,0,0],[2,0,0],[2.5,0,0],[3,0,0],[3.5,0,0]]' 2 "$end_s" >"$dir/small.json"

# --- local references -------------------------------------------------------------------------
# One worker, and the fastest job seen (the reference runs' or the probe's): sized on it, the long
# sweep lasts at least ~120 s on one worker. The time-limited job below must still be running when
# its limit comes (65-90 s after it starts), and this machine's speed drifts: one CI run measured
# 0.65 s per job here and then ran the long sweep at 0.42 s per job, so an 80 s sizing ended in 52 s.
"$bin" run "$dir/small.json" --db "$dir/ref-small.db" --workers 1 --quiet
job_s=$(sqlite3 "$dir/ref-small.db" "SELECT min(wall_time_s) FROM jobs JOIN sweep_jobs USING(job_id) WHERE params_json LIKE '%[2,0,0]%'")
job_s=$(awk "BEGIN { p = $probe_s * $end_s / 4; print (p < $job_s ? p : $job_s) }")
long_jobs=$(awk "BEGIN { print int(120 / $job_s) + 1 }")
((long_jobs >= 60)) || long_jobs=60
spec long '[[2,0,0]]' "$long_jobs" "$end_s" >"$dir/long.json"
say "small sweep: 12 jobs run locally, the long sweep's job in $(printf %.3f "$job_s") s; long sweep: $long_jobs jobs (>= 120 s on one worker)"

# --- 3: job array of 3 shards; shard 2 SIGKILLed mid-run and resubmitted alone; merge -----------
arr=$(submit --array=1-3 --cpus-per-task=1 -o "$dir/jobs/array-%A_%a.log" "$job_script" "$dir/small.json" "$dir/array.db")
shard2=$dir/array.shard-2-of-3.db
until=$(($(date +%s) + 120))
while (($(count "$shard2" done) < 1)); do
  (($(date +%s) < until)) || fail "shard 2 of array $arr never finished a job"
  sleep 0.02
done
scancel --full --signal=KILL "${arr}_2"
wait_job "$arr" 120
shard2_done=$(count "$shard2" done)
((shard2_done < 4)) || fail "shard 2 finished all its 4 jobs before the SIGKILL"
say "array $arr: shard 2 SIGKILLed with $shard2_done/4 done ($(count "$shard2" running) left running); resubmitting it alone"
arr2=$(ROCKSWEEP_SHARDS=3 submit --array=2 --cpus-per-task=1 -o "$dir/jobs/array-%A_%a.log" "$job_script" "$dir/small.json" "$dir/array.db")
merge=$(submit --dependency=afterok:"$arr2" -o "$dir/jobs/merge.log" --wrap \
  "$bin merge $dir/array.db $dir/array.shard-1-of-3.db $dir/array.shard-2-of-3.db $dir/array.shard-3-of-3.db")
wait_job "$merge" 120
[[ "$(job_state "$merge")" == COMPLETED ]] || fail "merge job $merge: $(job_state "$merge"): $(cat "$dir/jobs/merge.log")"
grep -q "12 jobs: 12 done, 0 failed, 0 pending" "$dir/jobs/merge.log" || fail "merge: $(cat "$dir/jobs/merge.log")"
same_store "$dir/array.db" "$dir/ref-small.db" "array of 3 shards + resubmitted shard 2 + merge"

# --- 4: MPI in an allocation of 2 tasks (rank 0 schedules, rank 1 runs jobs) -----------------------
m1=$(ROCKSWEEP_LAUNCHER="srun --mpi=pmix" submit --ntasks=2 -o "$dir/jobs/mpi-srun.log" "$job_script" "$dir/small.json" "$dir/mpi-srun.db")
m2=$(ROCKSWEEP_LAUNCHER="mpirun" OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 submit --ntasks=2 \
  -o "$dir/jobs/mpi-mpirun.log" "$job_script" "$dir/small.json" "$dir/mpi-mpirun.db")
for m in "$m1" "$m2"; do wait_job "$m" 120; done
for m in srun mpirun; do
  grep -q "1 MPI worker ranks" "$dir/jobs/mpi-$m.log" || fail "MPI through $m did not run master-worker: $(cat "$dir/jobs/mpi-$m.log")"
  same_store "$dir/mpi-$m.db" "$dir/ref-small.db" "MPI, 2 tasks, $m"
done

# --- 1 + 2: time limit without and with the warning, aligned with slurmctld's 30 s check --------
# The limit is enforced at slurmctld's periodic check, so a 1-minute job ends 60-90 s after it
# starts. Submitted 5 s before a check (Slurm takes up to ~2 s to start a job on a loaded
# machine; a job started after the check meets its limit 30 s later), it ends at ~65 s, and the
# warning of the other job (@30 s: sent at the first check once "now + 30 s" passes the warning
# time) comes at ~4 s, or at ~34 s if the job started late. Both jobs run the long sweep (>= 120 s
# on one worker), so the warning and the limit fall mid-sweep either way.
say "waiting for slurmctld's time-limit check to submit just before the next one"
for _ in $(seq 400); do [[ -n "$(last_check)" ]] && break; sleep 0.1; done
[[ -n "$(last_check)" ]] || fail "no 'Testing job time limits' line in slurmctld.log (SlurmctldDebug=debug2)"
next=$(last_check)
while before "$(calc "$next - 5")" "$(date +%s.%N)"; do next=$(calc "$next + 30.1"); done
sleep "$(calc "$next - 5 - $(date +%s.%N)")"
t_limit=$(date +%s.%N)
a1=$(submit --time=1 --cpus-per-task=1 -o "$dir/jobs/limit-1.log" "$job_script" "$dir/long.json" "$dir/long.db")
b1=$(ROCKSWEEP_STAGE_DIR=$dir/node-local submit --time=1 --signal=B:USR1@30 --cpus-per-task=1 -o "$dir/jobs/warned-1.log" \
  "$job_script" "$dir/long.json" "$dir/warned.db")
say "submitted job $a1 (--time=1, long sweep, store in place) and job $b1 (--time=1 --signal=B:USR1@30, long sweep, staged)"

wait_job "$b1" 120
t_b1=$(since "$t_limit")
grep -q "time-limit warning (SIGUSR1)" "$dir/jobs/warned-1.log" || fail "job $b1 never saw the warning: $(cat "$dir/jobs/warned-1.log")"
grep -q "store copied back to $dir/warned.db" "$dir/jobs/warned-1.log" || fail "job $b1 did not copy its store back"
b1_done=$(count "$dir/warned.db" done)
((b1_done > 0 && b1_done < long_jobs)) || fail "job $b1: $b1_done of $long_jobs done after the warning (want some, not all)"
((b1_done + $(count "$dir/warned.db" pending) == long_jobs)) || fail "job $b1 left jobs neither done nor pending"
say "job $b1: warned, stopped taking jobs, $b1_done/$long_jobs done, ended $(job_state "$b1") after $(printf %.1f "$t_b1") s; resubmitting"
# One CPU each: the node has two, so the resubmission runs beside the time-limited job instead of
# waiting for it (a 2-CPU job would wait, and the node would idle on one CPU for ~60 s).
b2=$(ROCKSWEEP_STAGE_DIR=$dir/node-local submit --cpus-per-task=1 -o "$dir/jobs/warned-2.log" "$job_script" "$dir/long.json" "$dir/warned.db")

# --- 1 continued: the time-limited job -----------------------------------------------------------
wait_job "$a1" 150
t_a1=$(since "$t_limit")
[[ "$(job_state "$a1")" == TIMEOUT ]] ||
  fail "job $a1 ended $(job_state "$a1") after $(printf %.1f "$t_a1") s, not TIMEOUT ($(count "$dir/long.db" done)/$long_jobs done): $(cat "$dir/jobs/limit-1.log")"
grep -q "terminated (SIGTERM" "$dir/jobs/limit-1.log" || fail "job $a1: no SIGTERM seen: $(cat "$dir/jobs/limit-1.log")"
a1_done=$(count "$dir/long.db" done)
((a1_done > 0 && a1_done < long_jobs)) || fail "job $a1: $a1_done of $long_jobs done at the time limit (want some, not all)"
a1_running=$(count "$dir/long.db" running)
say "job $a1: killed by Slurm at its time limit (TIMEOUT) after $(printf %.1f "$t_a1") s with $a1_done/$long_jobs done, $a1_running left running; resubmitting"
a2=$(submit --cpus-per-task=1 -o "$dir/jobs/limit-2.log" "$job_script" "$dir/long.json" "$dir/long.db")

wait_job "$b2" 480
[[ "$(job_state "$b2")" == COMPLETED ]] || fail "job $b2: $(job_state "$b2")"
((b2_done = $(count "$dir/warned.db" done), b2_done == long_jobs)) || fail "warned job + resubmission: $b2_done of $long_jobs done"
say "warned job + resubmission (staged store): $long_jobs/$long_jobs done"
wait_job "$a2" 480
[[ "$(job_state "$a2")" == COMPLETED ]] || fail "job $a2: $(job_state "$a2")"
same_store "$dir/long.db" "$dir/warned.db" "time-limited job + resubmission" "the warned job + resubmission's"
total=$(since "$t_start")
echo "slurm summary: jobs: small sweep 12, long sweep $long_jobs (fastest job $(printf %.3f "$job_s") s); kills: time limit 1 (job $a1," \
  "TIMEOUT after $(printf %.1f "$t_a1") s, $a1_done/$long_jobs done), warning 1 (job $b1, $b1_done/$long_jobs done), SIGKILL 1 (array" \
  "shard 2, $shard2_done/4 done); resubmissions: 3; MPI: srun and mpirun, 2 tasks; the 3 small-sweep stores equal the local run, the 2 long-sweep stores each other;" \
  "total $(printf %.0f "$total") s"
