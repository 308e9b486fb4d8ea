#!/usr/bin/env bash
# A study on a real Slurm: a single-node cluster on this machine (munged, slurmctld and slurmd on
# localhost, a generated slurm.conf in a temporary folder) runs a small study as job arrays
# (`talus sweep --scheduler slurm`): three flume cases sharing one settled hopper (the two that
# reuse it held by Slurm until the first has ended) and two pours. One pour gets USR1 as before its
# time limit: it checkpoints and requeues itself, and continues. The other is scancelled: it
# checkpoints and stops, the report names it missing with its job, and the next submission sends
# it alone and it resumes. Every case's files are then the bytes of the local sweep, and the
# report's cases.csv is the local one (but for the wall times). Refused: an unknown scheduler,
# sbatch missing, a submission sbatch rejects (its message shown, nothing recorded or lost). A case
# over two MPI ranks (--ranks-per-case 2, srun with PMIx) gives the bytes of one process.
# Stops everything it started. Slurm and munge come from scripts/install-deps.sh.
#
# Usage (ctest does this): bash test_slurm.sh <talus binary> <source dir>
set -euo pipefail
TALUS=${1:?usage: test_slurm.sh <talus binary> <source dir>}
SRC=${2:?usage: test_slurm.sh <talus binary> <source dir>}
source "$SRC/tests/scripts/common.sh"
export OMP_WAIT_POLICY=passive
for p in munged slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
  command -v "$p" >/dev/null || fail "$p is not installed: scripts/install-deps.sh installs slurm-wlm and munge"
done
# slurmd starts every job as its user, which takes root
[[ $(id -u) == 0 ]] || fail "slurmd must run as root to start jobs (this test runs as $(id -un))"
TMP=$(mktemp -d "${TMPDIR:-/tmp}/talus_slurm.XXXXXX")
chmod 755 "$TMP"
pids=()
cleanup() {
  set +e
  if [[ -n ${SLURM_CONF:-} ]]; then scancel --user="$(id -un)" --quiet 2>/dev/null; fi
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null; done
  rm -rf "$TMP"
}
trap cleanup EXIT
log() { echo "[$(date +%T)] $*"; }

# ---- a one-node Slurm --------------------------------------------------------------------------
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
host=$(hostname -s)
S=$TMP/slurm
mkdir -p "$S/state" "$S/spool" "$S/log" "$S/munge"
chmod 700 "$S/munge"
dd if=/dev/urandom of="$S/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$S/munge/munge.key"
munged --force --key-file="$S/munge/munge.key" --socket="$S/munge/munge.sock" --pid-file="$S/munge/munged.pid" \
  --log-file="$S/log/munged.log" --seed-file="$S/munge/munge.seed" || fail "munged does not start: $(cat "$S/log/munged.log" 2>/dev/null)"
pids+=("$(cat "$S/munge/munged.pid")")
cat > "$S/slurm.conf" <<CONF
ClusterName=talustest
SlurmctldHost=$host
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
AuthType=auth/munge
CredType=cred/munge
# cred_expire: a requeued task may start again after it (120 s by default)
AuthInfo=socket=$S/munge/munge.sock,cred_expire=5
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=pmix
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=600
KillWait=20
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$S/slurm.conf
slurmctld -D > "$S/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D > "$S/log/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  [[ $(sinfo --noheader --format=%t 2>/dev/null) == idle ]] && break
  sleep 0.2
done
[[ $(sinfo --noheader --format=%t 2>/dev/null) == idle ]] ||
  fail "slurmd cannot run on this machine (the node is not idle after 20 s):"$'\n'"$(tail -5 "$S/log/slurmctld.out" "$S/log/slurmd.out")"
ok "a one-node Slurm runs here: $(sinfo --noheader --format='%P %D %c %t')"

# ---- the study: three flume cases sharing a settled hopper, two pours ----------------------------
# Folders named so that a shell reading them unquoted would run commands (and % for sbatch's
# --output patterns): the batch script and the submission must run none of them.
ST="$TMP/study 'dir' \$(touch PWNED1)/study.toml"
mkdir -p "$(dirname "$ST")"
cat > "$ST" <<TOML
[study]
name = "slurm-test"
base = "$SRC/examples/quick_look.toml"
jobs = 2
[study.set]
"output.vtk_interval" = 0
"flume.animation_interval" = 0
$(flume_reduced_study_set)
"flume.picture_times" = []
"flume.plots" = false
[[case]]
name = "pour-requeued"
base = "$SRC/tests/data/pour.toml"
common = false
set = { "simulation.steps" = 60000, "simulation.seed" = 1 }
[[case]]
name = "pour-cancelled"
base = "$SRC/tests/data/pour.toml"
common = false
set = { "simulation.steps" = 60000, "simulation.seed" = 2 }
[grid]
"flume.deflector_angle_deg" = [90, 60, 30]
TOML
list=$("$TALUS" sweep "$ST" --list)
index() { awk -F'\t' -v n="$1" '$2 == n {print $1}' <<<"$list"; }
leader=$(index deflector_angle_deg=90)
[[ $(awk -F'\t' '!/^#/ && $4 != "-" {print $4}' <<<"$list" | sort -u) == "$leader" ]] ||
  fail "--list: the two other flume cases should wait for case $leader:"$'\n'"$list"
ok "--list: 5 cases, two of them after case $leader (its settled hopper)"

start=$(date +%s.%N)
"$TALUS" -q sweep "$ST" --out "$TMP/local" --jobs 2 || fail "the local sweep failed"
local_s=$(python3 -c "import time; print(f'{time.time() - $start:.1f}')")
ok "the local sweep (--jobs 2): $local_s s"

# ---- refusals: nothing recorded, nothing lost ----------------------------------------------------
D="$TMP/it's \$(touch PWNED2) %A \`touch PWNED3\`"
rc=0; out=$("$TALUS" sweep "$ST" --out "$D" --scheduler pbs 2>&1) || rc=$?
[[ $rc == 2 ]] && grep -q "scheduler = 'pbs' (expected slurm" <<<"$out" || fail "unknown scheduler: exit $rc: $out"
rc=0; out=$(PATH=/nonexistent "$TALUS" sweep "$ST" --out "$D" --scheduler slurm 2>&1) || rc=$?
[[ $rc == 1 ]] && grep -q "sbatch is not on PATH" <<<"$out" || fail "sbatch missing: exit $rc: $out"
[[ ! -e $D ]] || fail "a refused submission wrote $D"
rc=0; out=$("$TALUS" sweep "$ST" --out "$D" --scheduler slurm --partition nosuch 2>&1) || rc=$?
[[ $rc == 1 ]] && grep -q "sbatch refused the array of cases .*invalid partition" <<<"$out" ||
  fail "a rejected submission: exit $rc: $out"
[[ ! -e $D/slurm/jobs.json ]] || fail "a rejected submission was recorded"
[[ -z $(squeue --noheader) ]] || fail "a rejected submission left jobs: $(squeue)"
ok "refused: an unknown scheduler, sbatch missing, a submission sbatch rejects ($(grep -o 'invalid partition[^;]*' <<<"$out" | head -1))"

# ---- the arrays ---------------------------------------------------------------------------------
start=$(date +%s.%N)
out=$("$TALUS" sweep "$ST" --out "$D" --scheduler slurm --cpus-per-case 1 --max-running 2 --time 00:10:00 2>&1) ||
  fail "submission failed: $out"
log "submission:"$'\n'"$out"
grep -q "5 cases submitted in 2 array(s)" <<<"$out" || fail "expected 5 cases in 2 arrays: $out"
first=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['submissions'][0]['array'])" "$D/slurm/jobs.json")
grep -q "held until afterok:${first}_$leader" <<<"$out" || fail "the flume cases are not held for case $leader: $out"
log "squeue:"$'\n'"$(squeue --array --format='%i %T %r' 2>&1)"

task_of() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['cases'][sys.argv[2]]['job'])" "$D/slurm/jobs.json" "$1"; }
raw_id() { squeue --noheader --array --states=all --format='%i %A' | awk -v t="$1" '$1 == t {print $2}'; }
slurm_state() { squeue --noheader --array --states=all --format='%i %T' | awk -v t="$1" '$1 == t {print $2}'; }
running() {  # case: its task running under Slurm, its run loop started (its time series open)
  [[ $(slurm_state "$(task_of "$1")") == RUNNING && -e $D/cases/$1/timeseries.csv ]]
}
wait_for() {  # seconds what command...
  local t=$1 what=$2
  shift 2
  for _ in $(seq $((t * 5))); do "$@" && return 0; sleep 0.2; done
  fail "$what: not after $t s; squeue: $(squeue --array --states=all 2>&1); $("$TALUS" sweep "$D" --status 2>&1)"
}
both_running() { running pour-requeued && running pour-cancelled; }
wait_for 60 "both pours running" both_running
sleep 0.5  # into their 60,000 steps (12 s or more each: wide enough for a slow poll of squeue on a loaded machine)
requeued=$(task_of pour-requeued)
cancelled=$(task_of pour-cancelled)
log "status, the pours running:"$'\n'"$("$TALUS" sweep "$D" --status)"
# As Slurm does before the time limit (--signal=B:USR1@120): USR1 to the batch shell alone (the
# task's own job id: this Slurm signals every task of the array for "<array>_<index>")
scancel --signal=USR1 --batch "$(raw_id "$requeued")"
log "USR1 to $requeued (as before its time limit)"
scancel "$cancelled"
log "scancel $cancelled"
log "status:"$'\n'"$("$TALUS" sweep "$D" --status)"
no_active_jobs() { [[ -z $(squeue --noheader --array --format=%T) ]]; }
wait_for 150 "the arrays to end" no_active_jobs
log "squeue, all ended:"$'\n'"$(squeue --array --states=all --format='%i %T %r')"
status=$("$TALUS" sweep "$D" --status)
log "status:"$'\n'"$status"
expect_line "$status" "pour-cancelled +stopped +job $cancelled CANCELLED" "the cancelled case in --status"
expect_line "$status" "deflector_angle_deg=60 +done +job [0-9]+_[0-9]+ COMPLETED" "a flume case in --status"
# the flume cases held by Slurm started only once their hopper's case had ended
ended=$(sed -n "s/^talus: case $leader ended with exit 0 at //p" "$D"/slurm/logs/*_"$leader".out)
for c in deflector_angle_deg=60 deflector_angle_deg=30; do
  i=$(index $c)
  began=$(sed -n "s/^talus: case $i, job .* at //p" "$D"/slurm/logs/*_"$i".out | head -1)
  [[ -n $ended && -n $began && ! $began < $ended ]] || fail "case $i began at '$began', before case $leader ended at '$ended'"
done
ok "the cases reusing the settled hopper began after case $leader had ended ($ended)"
grep -q "checkpointed before its time limit: requeued" "$D"/slurm/logs/*_"${requeued#*_}".out ||
  fail "the signalled task did not requeue: $(cat "$D"/slurm/logs/*_"${requeued#*_}".out)"
grep -q "(restart 1)" "$D"/slurm/logs/*_"${requeued#*_}".out || fail "the requeued task did not run again"
grep -q '"status": "completed"' "$D/cases/pour-requeued/summary.json" || fail "the requeued case did not finish"
grep -q '"segments": 2' "$D/cases/pour-requeued/summary.json" || fail "the requeued case did not resume from its checkpoint"
log "the log of $requeued:"$'\n'"$(grep -E '^talus:|stopped by signal|resum' "$D"/slurm/logs/*_"${requeued#*_}".out)"
ok "USR1: pour-requeued checkpointed, requeued itself ($requeued, restart 1) and finished from its checkpoint"

report=$("$TALUS" report "$D")
expect_line "$report" "missing case: pour-cancelled .*Slurm job $cancelled" "the report on the cancelled case"
ok "the report names the missing case with its job: $(grep pour-cancelled <<<"$report")"

out=$("$TALUS" sweep "$ST" --out "$D" --scheduler slurm --cpus-per-case 1 2>&1) || fail "resubmission failed: $out"
log "resubmission:"$'\n'"$out"
grep -q "1 cases submitted in 1 array(s), 0 queued or running already, 4 done" <<<"$out" ||
  fail "the resubmission should send the cancelled case alone: $out"
wait_for 60 "the resubmitted case to end" no_active_jobs
array_s=$(python3 -c "import time; print(f'{time.time() - $start:.1f}')")
grep -q '"segments": 2' "$D/cases/pour-cancelled/summary.json" || fail "the cancelled case did not resume from its checkpoint"
ok "resubmitted: the cancelled case alone, resumed from its checkpoint"

# ---- the same bytes as the local sweep -----------------------------------------------------------
for dir in "$TMP"/local/cases/*/; do
  c=$(basename "$dir")
  for f in "$dir"*.csv; do
    cmp -s "$f" "$D/cases/$c/$(basename "$f")" || fail "$c: $(basename "$f") differs from the local sweep's"
  done
done
"$TALUS" -q report "$TMP/local"
"$TALUS" -q report "$D"
drop_times() { python3 -c "
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
keep = [k for k, h in enumerate(rows[0]) if 'wall_time' not in h and 'per_s' not in h]
for r in rows: print(','.join(r[k] for k in keep))" "$1"; }
[[ $(drop_times "$D/report/cases.csv") == $(drop_times "$TMP/local/report/cases.csv") ]] ||
  fail "cases.csv differs from the local sweep's: $(diff <(drop_times "$D/report/cases.csv") <(drop_times "$TMP/local/report/cases.csv"))"
ok "every case's CSV files are the local sweep's bytes, cases.csv is the local one (wall times aside)"

# A case over two MPI ranks (srun inside the task): the bytes of one process
if [[ $(ldd "$TALUS") == *libmpi* ]]; then
  sed -n '/^\[grid\]/q;p' "$ST" > "$TMP/one.toml"  # the flume case alone, without the pours
  sed -i '/^\[\[case\]\]/,$d' "$TMP/one.toml"
  printf '[[case]]\nname = "deflector_angle_deg=90"\nset = { "flume.deflector_angle_deg" = 90 }\n' >> "$TMP/one.toml"
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_mpi_yield_when_idle=1
  out=$("$TALUS" sweep "$TMP/one.toml" --out "$TMP/ranks" --scheduler slurm --ranks-per-case 2 2>&1) ||
    fail "the submission over 2 ranks: $out"
  wait_for 120 "the case over 2 ranks to end" no_active_jobs
  c=deflector_angle_deg=90
  grep -q '"mpi_ranks": 2' "$TMP/ranks/cases/$c/summary.json" ||
    fail "the case did not run over 2 ranks: $(cat "$TMP"/ranks/slurm/logs/*)"
  for f in "$TMP/local/cases/$c/"*.csv; do
    cmp -s "$f" "$TMP/ranks/cases/$c/$(basename "$f")" || fail "over 2 ranks: $(basename "$f") differs from one process"
  done
  ok "--ranks-per-case 2: the task ran the case under srun over 2 ranks, the bytes of one process"
else
  echo "skipped: --ranks-per-case 2 (this talus is built without MPI)"
fi

out=$("$TALUS" sweep "$ST" --out "$D" --scheduler slurm 2>&1) || fail "third submission: $out"
grep -q "0 cases submitted in 0 array(s), 0 queued or running already, 5 done" <<<"$out" || fail "a done study was submitted again: $out"
ok "a done study submits nothing"
# squeue cannot answer (here: a configuration naming a controller that does not listen): a
# recorded job may still run, so nothing is submitted, and --status says the jobs' states are unknown
sed "s/^SlurmctldPort=.*/SlurmctldPort=$(free_port)/; \$a MessageTimeout=1" "$S/slurm.conf" > "$S/dead.conf"
rc=0; out=$(SLURM_CONF=$S/dead.conf "$TALUS" sweep "$ST" --out "$D" --scheduler slurm 2>&1) || rc=$?
[[ $rc == 1 ]] && grep -q "cannot tell which of the jobs recorded in .* nothing submitted" <<<"$out" &&
  grep -q "squeue failed (exit 1)" <<<"$out" || fail "squeue failing: exit $rc: $out"
status=$(SLURM_CONF=$S/dead.conf "$TALUS" sweep "$D" --status)
expect_line "$status" "squeue failed .*the jobs' states are not shown" "--status without squeue"
ok "squeue failing: nothing submitted, --status says so ($(head -1 <<<"$out" | cut -c1-120))"

found=$(find "$TMP" "$PWD" -maxdepth 3 -name 'PWNED*' 2>/dev/null)
[[ -z $found ]] || fail "a folder name ran a command: $found"
ok "folder names with quotes, \$(...), backquotes and % ran nothing"
ok "times on $(lscpu | sed -n 's/^Model name: *//p' | head -1): the local sweep $local_s s, the arrays $array_s s (with one requeue and one resubmission)"
